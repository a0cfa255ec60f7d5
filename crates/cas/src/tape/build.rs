//! Compiling expressions to a [`Tape`]: the DAG is lowered to straight-line SSA code with value
//! numbering (so equal operations on equal operands are computed once, across all outputs),
//! dead code is dropped, and values are packed into slots by liveness.
//!
//! Lowering rules (they fix the operation order, which decides rounding):
//! - `c + Σ kᵢ·tᵢ` is summed left to right starting from `c` (from the first term when `c = 0`),
//!   with `+t`/`-t` for `k = ±1` and `±(|k|·t)` otherwise, so `3t` and `-3t` share `3·t`;
//! - `c · Π fᵢ` becomes `|c| · (N / D)`, where `N` multiplies the factors left to right and `D`
//!   the factors with negative numeric exponents (raised to the opposite exponent), so `y/x`
//!   is one division; with no such factors it is `|c| · N`, with only those `|c| / D`; the
//!   product without coefficient is shared by all multiples of it, and a negative `c` becomes a
//!   `Neg` (or a `Sub` inside a sum);
//! - `b^n` for an integer `n` with `|n| <= 64` is `Square` (2), `1/b` (−1) or `Powi`; `b^(1/2)`
//!   and `sqrt(b)` are `Sqrt`; every other power is `Pow`, as in [`crate::pow_f64`];
//! - operations on constants are folded with the same `f64` arithmetic the tape would use.
//!
//! The code is then reordered within windows so that instructions of one kind run back to back
//! (see `group_by_kind`), which changes no value.

use std::collections::VecDeque;

use rustc_hash::{FxHashMap, FxHashSet};

use super::interp::value;
use super::{Instr, Tape};
use crate::error::CasError;
use crate::number::Number;
use crate::store::{Expr, Node};

/// An SSA value: the index of the instruction that defines it.
type Val = u32;

/// Structural key of an SSA instruction for value numbering.
type Key = (u8, u64, u32, u32);

pub(super) fn compile(outputs: &[Expr], inputs: &[Expr]) -> Result<Tape, CasError> {
    let mut input_index: FxHashMap<Expr, u32> = FxHashMap::default();
    for (i, e) in inputs.iter().enumerate() {
        let i = u32::try_from(i).map_err(|_| too_large("more than 2^32 inputs"))?;
        input_index.entry(*e).or_insert(i);
    }
    let mut lower = Lowering { ssa: Ssa::default(), val: FxHashMap::default(), inputs: &input_index };
    for e in schedule(outputs, &input_index) {
        let v = lower.node(e)?;
        lower.val.insert(e, v);
    }
    let out_vals: Vec<Val> = outputs.iter().map(|e| lower.get(*e)).collect::<Result<_, _>>()?;
    Ok(allocate(&lower.ssa.ops, &out_vals, inputs.to_vec()))
}

fn too_large(detail: &str) -> CasError {
    CasError::TooLarge { op: "Tape::compile", detail: detail.to_string() }
}

/// All nodes the outputs need, children before parents, in depth-first order from the
/// outputs (which keeps values close to their uses); inputs are leaves.
fn schedule(outputs: &[Expr], inputs: &FxHashMap<Expr, u32>) -> Vec<Expr> {
    let mut seen: FxHashSet<Expr> = FxHashSet::default();
    let mut order = Vec::new();
    let mut stack: Vec<(Expr, bool)> = Vec::new();
    for &root in outputs {
        stack.push((root, false));
        while let Some((e, children_done)) = stack.pop() {
            if children_done {
                order.push(e);
                continue;
            }
            if !seen.insert(e) {
                continue;
            }
            stack.push((e, true));
            if !inputs.contains_key(&e) {
                let mut kids = Vec::new();
                e.node().for_each_child(|c| kids.push(c));
                stack.extend(kids.into_iter().rev().filter(|c| !seen.contains(c)).map(|c| (c, false)));
            }
        }
    }
    order
}

/// SSA code under construction: `ops[v]` defines value `v` (its `dst` is `v`).
#[derive(Default)]
struct Ssa {
    ops: Vec<Instr>,
    numbering: FxHashMap<Key, Val>,
    /// The value of each SSA value when it is a compile-time constant.
    known: Vec<Option<f64>>,
}

fn key(op: &Instr) -> Key {
    match *op {
        Instr::Const { value, .. } => (0, value.to_bits(), 0, 0),
        Instr::Input { index, .. } => (1, u64::from(index), 0, 0),
        Instr::Add { a, b, .. } => (2, 0, a.min(b), a.max(b)),
        Instr::Sub { a, b, .. } => (3, 0, a, b),
        Instr::Mul { a, b, .. } => (4, 0, a.min(b), a.max(b)),
        Instr::Div { a, b, .. } => (5, 0, a, b),
        Instr::Neg { a, .. } => (6, 0, a, 0),
        Instr::Square { a, .. } => (7, 0, a, 0),
        Instr::Powi { a, n, .. } => (8, u64::from(n as u32), a, 0),
        Instr::Pow { a, b, .. } => (9, 0, a, b),
        Instr::Sqrt { a, .. } => (10, 0, a, 0),
        Instr::Call1 { f, a, .. } => (11, u64::from(f.0), a, 0),
        Instr::Call2 { f, a, b, .. } => (12, u64::from(f.0), a, b),
    }
}

impl Ssa {
    /// Appends `op` (its `dst` is ignored) unless an equal operation exists or it folds to a
    /// constant; returns the value.
    fn emit(&mut self, op: Instr) -> Val {
        let op = self.fold(op);
        let k = key(&op);
        if let Some(&v) = self.numbering.get(&k) {
            return v;
        }
        let v = self.ops.len() as Val;
        let known = match op {
            Instr::Const { value, .. } => Some(value),
            _ => None,
        };
        self.ops.push(op.with_dst(v));
        self.known.push(known);
        self.numbering.insert(k, v);
        v
    }

    /// Folds an operation whose operands are all constants.
    fn fold(&self, op: Instr) -> Instr {
        if !op.is_op() {
            return op;
        }
        let mut all_known = true;
        op.operands().for_each(|s| all_known &= self.known(s).is_some());
        if !all_known {
            return op;
        }
        let value = value(&op, |s| self.known(s).unwrap_or(f64::NAN), &[]);
        Instr::Const { dst: 0, value }
    }

    fn known(&self, v: Val) -> Option<f64> {
        self.known.get(v as usize).copied().flatten()
    }

    fn constant(&mut self, value: f64) -> Val {
        self.emit(Instr::Const { dst: 0, value })
    }

    fn bin(&mut self, make: fn(u32, u32, u32) -> Instr, a: Val, b: Val) -> Val {
        self.emit(make(0, a, b))
    }

    fn mul(&mut self, a: Val, b: Val) -> Val {
        self.bin(|dst, a, b| Instr::Mul { dst, a, b }, a, b)
    }

    fn div(&mut self, a: Val, b: Val) -> Val {
        self.bin(|dst, a, b| Instr::Div { dst, a, b }, a, b)
    }

    fn neg(&mut self, a: Val) -> Val {
        // -(-x) is x exactly.
        if let Some(Instr::Neg { a: inner, .. }) = self.ops.get(a as usize) {
            return *inner;
        }
        self.emit(Instr::Neg { dst: 0, a })
    }

    /// `mag · x` (no multiplication when `mag = 1`).
    fn scale(&mut self, mag: f64, x: Val) -> Val {
        if mag == 1.0 {
            return x;
        }
        let k = self.constant(mag);
        self.mul(k, x)
    }

    /// `b ^ e` for a numeric exponent, by the rules of [`crate::pow_f64`].
    fn pow_num(&mut self, b: Val, e: f64) -> Val {
        if e == e.trunc() && e.abs() <= 64.0 {
            return match e as i32 {
                0 => self.constant(1.0),
                1 => b,
                2 => self.emit(Instr::Square { dst: 0, a: b }),
                -1 => {
                    let one = self.constant(1.0);
                    self.div(one, b)
                }
                n => self.emit(Instr::Powi { dst: 0, a: b, n }),
            };
        }
        if e == 0.5 {
            return self.emit(Instr::Sqrt { dst: 0, a: b });
        }
        let e = self.constant(e);
        self.emit(Instr::Pow { dst: 0, a: b, b: e })
    }
}

impl Instr {
    /// The same instruction writing `v`.
    fn with_dst(mut self, v: u32) -> Instr {
        *self.dst_mut() = v;
        self
    }
}

struct Lowering<'a> {
    ssa: Ssa,
    val: FxHashMap<Expr, Val>,
    inputs: &'a FxHashMap<Expr, u32>,
}

impl Lowering<'_> {
    /// The value of an already lowered node.
    fn get(&self, e: Expr) -> Result<Val, CasError> {
        // The schedule lowers children first; a miss would be a bug in `schedule`.
        self.val.get(&e).copied().ok_or_else(|| too_large("internal: node lowered before its children"))
    }

    fn node(&mut self, e: Expr) -> Result<Val, CasError> {
        if let Some(&index) = self.inputs.get(&e) {
            return Ok(self.ssa.emit(Instr::Input { dst: 0, index }));
        }
        Ok(match e.node() {
            Node::Num(n) => self.ssa.constant(n.to_f64()),
            Node::Const(c) => self.ssa.constant(c.value()),
            Node::Sym(s) => return Err(CasError::UnboundSymbol { name: s.to_string() }),
            Node::Add(c, terms) => self.sum(c, terms)?,
            Node::Mul(c, fs) => {
                let (v, negative) = self.scaled_product(c, fs)?;
                if negative { self.ssa.neg(v) } else { v }
            }
            Node::Pow(b, p) => {
                let vb = self.get(*b)?;
                match p.as_number() {
                    Some(n) => self.ssa.pow_num(vb, n.to_f64()),
                    None => {
                        let vp = self.get(*p)?;
                        self.ssa.bin(|dst, a, b| Instr::Pow { dst, a, b }, vb, vp)
                    }
                }
            }
            Node::Func(f, args) => {
                let a: Vec<Val> = args.iter().map(|x| self.get(*x)).collect::<Result<_, _>>()?;
                match a[..] {
                    [a] if f.name() == "sqrt" => self.ssa.emit(Instr::Sqrt { dst: 0, a }),
                    [a] => self.ssa.emit(Instr::Call1 { dst: 0, f: *f, a }),
                    [a, b] => self.ssa.emit(Instr::Call2 { dst: 0, f: *f, a, b }),
                    _ => return Err(CasError::NotCompilable { name: f.name().to_string(), arity: a.len() }),
                }
            }
            Node::Undef(name, _) | Node::Deriv(name, _, _) => {
                return Err(CasError::UndefinedFunction { name: name.to_string() });
            }
        })
    }

    /// `c + Σ kᵢ·tᵢ`, left to right.
    fn sum(&mut self, c: &Number, terms: &[(Number, Expr)]) -> Result<Val, CasError> {
        let mut parts: Vec<(Val, bool)> = Vec::with_capacity(terms.len() + 1);
        if !(c.is_exact() && c.is_zero()) {
            parts.push((self.ssa.constant(c.to_f64()), false));
        }
        for (k, t) in terms {
            parts.push(self.term(k, *t)?);
        }
        let mut rest = parts.into_iter();
        let Some((first, first_neg)) = rest.next() else { return Ok(self.ssa.constant(c.to_f64())) };
        let mut acc = if first_neg {
            match rest.next() {
                // `-a + b` is exactly `b - a`.
                Some((second, false)) => self.ssa.bin(|dst, a, b| Instr::Sub { dst, a, b }, second, first),
                Some((second, true)) => {
                    let neg_first = self.ssa.neg(first);
                    self.ssa.bin(|dst, a, b| Instr::Sub { dst, a, b }, neg_first, second)
                }
                None => self.ssa.neg(first),
            }
        } else {
            first
        };
        for (v, negative) in rest {
            acc = if negative {
                self.ssa.bin(|dst, a, b| Instr::Sub { dst, a, b }, acc, v)
            } else {
                self.ssa.bin(|dst, a, b| Instr::Add { dst, a, b }, acc, v)
            };
        }
        Ok(acc)
    }

    /// One term `k·t` of a sum, as a magnitude and a sign.
    fn term(&mut self, k: &Number, t: Expr) -> Result<(Val, bool), CasError> {
        match t.node() {
            Node::Mul(c, fs) => self.scaled_product(&k.mul(c), fs),
            _ => self.scaled_product(k, std::slice::from_ref(&t)),
        }
    }

    /// `c · Π fs` as `(|c| · N / D, c < 0)`.
    fn scaled_product(&mut self, c: &Number, fs: &[Expr]) -> Result<(Val, bool), CasError> {
        let (mut num, mut den): (Option<Val>, Option<Val>) = (None, None);
        for f in fs {
            let (slot, v) = match f.node() {
                Node::Pow(b, p) if p.as_number().is_some_and(|n| n.is_negative()) => {
                    let e = p.as_number().map_or(f64::NAN, Number::to_f64);
                    let vb = self.get(*b)?;
                    (&mut den, self.ssa.pow_num(vb, -e))
                }
                _ => (&mut num, self.get(*f)?),
            };
            *slot = Some(match *slot {
                Some(acc) => self.ssa.mul(acc, v),
                None => v,
            });
        }
        let cf = c.to_f64();
        let (mag, negative) = (cf.abs(), cf < 0.0);
        let v = match (num, den) {
            (Some(n), None) => self.ssa.scale(mag, n),
            (Some(n), Some(d)) => {
                let q = self.ssa.div(n, d);
                self.ssa.scale(mag, q)
            }
            (None, Some(d)) => {
                let k = self.ssa.constant(mag);
                self.ssa.div(k, d)
            }
            (None, None) => self.ssa.constant(mag),
        };
        Ok((v, negative))
    }
}

/// Instructions reordered together by [`group_by_kind`]: a bound on the extra live values.
const WINDOW: usize = 1024;

/// Drops dead values, reorders within windows (see [`group_by_kind`]) and assigns slots: a
/// value's slot is released after its last use and reused (most recently released first);
/// outputs keep theirs to the end.
fn allocate(ops: &[Instr], outputs: &[Val], inputs: Vec<Expr>) -> Tape {
    let n = ops.len();
    let mut live = vec![false; n];
    outputs.iter().for_each(|&o| live[o as usize] = true);
    for i in (0..n).rev() {
        if live[i] {
            ops[i].operands().for_each(|a| live[a as usize] = true);
        }
    }
    let mut order: Vec<usize> = (0..n).filter(|&i| live[i]).collect();
    group_by_kind(ops, &mut order);

    const FOREVER: usize = usize::MAX;
    let mut last_use = vec![0usize; n];
    for (pos, &i) in order.iter().enumerate() {
        ops[i].operands().for_each(|a| last_use[a as usize] = pos);
    }
    outputs.iter().for_each(|&o| last_use[o as usize] = FOREVER);

    let mut slot = vec![u32::MAX; n];
    let mut free: Vec<u32> = Vec::new();
    let mut n_slots = 0u32;
    let mut instrs = Vec::with_capacity(order.len());
    for (pos, &i) in order.iter().enumerate() {
        let op = ops[i];
        let mut released = [u32::MAX; 2];
        for (j, a) in op.operands().enumerate() {
            if last_use[a as usize] == pos && !released.contains(&a) {
                released[j] = a;
                free.push(slot[a as usize]);
            }
        }
        let s = free.pop().unwrap_or_else(|| {
            n_slots += 1;
            n_slots - 1
        });
        slot[i] = s;
        instrs.push(op.map_slots(|v| slot[v as usize]));
    }
    let op_count = instrs.iter().filter(|op| op.is_op()).count();
    let outputs = outputs.iter().map(|&o| slot[o as usize]).collect();
    Tape { inputs, instrs, outputs, n_slots, op_count }
}

/// Within each window of [`WINDOW`] consecutive instructions, reorders them so that
/// instructions of the same kind run back to back: a list scheduler that keeps taking ready
/// instructions of the current kind and otherwise switches to the kind with the most ready
/// ones. Long runs of one kind make an interpreter's dispatch predictable (1.5x faster than
/// depth-first order on the bearing benchmark); the order stays topological, and at most a window's worth of
/// extra values is live at once, so scratch stays small on huge tapes.
fn group_by_kind(ops: &[Instr], order: &mut [usize]) {
    const KINDS: usize = 13;
    let mut pos_of: FxHashMap<usize, usize> = FxHashMap::default();
    for window in order.chunks_mut(WINDOW) {
        pos_of.clear();
        pos_of.extend(window.iter().enumerate().map(|(p, &i)| (i, p)));
        let mut waiting = vec![0u32; window.len()];
        let mut users: Vec<Vec<usize>> = vec![Vec::new(); window.len()];
        for (p, &i) in window.iter().enumerate() {
            let mut seen = [usize::MAX; 2];
            for (j, a) in ops[i].operands().enumerate() {
                if let Some(&q) = pos_of.get(&(a as usize))
                    && !seen.contains(&q)
                {
                    seen[j] = q;
                    waiting[p] += 1;
                    users[q].push(p);
                }
            }
        }
        let kind = |p: usize| usize::from(key(&ops[window[p]]).0);
        // First in, first out: a value's users tend to run a while after it, not right after.
        let mut ready: [VecDeque<usize>; KINDS] = Default::default();
        for p in (0..window.len()).filter(|&p| waiting[p] == 0) {
            ready[kind(p)].push_back(p);
        }
        let mut scheduled = Vec::with_capacity(window.len());
        let mut current = 0;
        while scheduled.len() < window.len() {
            if ready[current].is_empty() {
                match (0..KINDS).max_by_key(|&k| (ready[k].len(), std::cmp::Reverse(k))) {
                    Some(k) if !ready[k].is_empty() => current = k,
                    _ => break,
                }
            }
            let Some(p) = ready[current].pop_front() else { break };
            scheduled.push(window[p]);
            for &u in &users[p] {
                waiting[u] -= 1;
                if waiting[u] == 0 {
                    ready[kind(u)].push_back(u);
                }
            }
        }
        window.copy_from_slice(&scheduled);
    }
}
