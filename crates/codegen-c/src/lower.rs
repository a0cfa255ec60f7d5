//! A tape rewritten as single-assignment values, cut into chunks for separate functions.
//!
//! The tape reuses scratch slots by liveness; generated source reads better (and compiles
//! just as well) with one named value per instruction, `t<k>` for instruction `k`. Constants
//! and inputs are printed inline at their uses, so only operations become statements.
//!
//! Large tapes are cut into chunks of at most `max_ops` operations, each printed as its own
//! function so that compilers (whose optimizers are super-linear in function size) stay fast.
//! A value used outside the chunk that computes it travels through a shared buffer `w`, at an
//! index of its own: no two such values ever share an entry, whatever the tape's slot reuse.

use poincare_cas::{FuncId, Instr, Tape};

/// The operand of an operation, resolved to what it is rather than which slot it sits in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Operand {
    /// A literal constant.
    Const(f64),
    /// Position `i` of the tape's input vector.
    Input(u32),
    /// The value of operation `k` computed in the same chunk.
    Local(u32),
    /// The value of an operation of an earlier chunk, at this index of the shared buffer.
    Shared(u32),
}

/// The operations a statement performs (constants and inputs never need one).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Op {
    Add(Operand, Operand),
    Sub(Operand, Operand),
    Mul(Operand, Operand),
    Div(Operand, Operand),
    Neg(Operand),
    Square(Operand),
    /// Integer power by binary powering (see [`poincare_cas::powi_f64`]).
    Powi(Operand, i32),
    /// Real power with the tape's rule (`pow_f64`).
    Pow(Operand, Operand),
    Sqrt(Operand),
    Call1(FuncId, Operand),
    Call2(FuncId, Operand, Operand),
}

/// One statement: value `t<id>` is `op`; when `shared` is set it is also stored in `w`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Stmt {
    pub id: u32,
    pub op: Op,
    pub shared: Option<u32>,
}

/// One output assignment `out[index] = value`, done in the chunk where `value` is known.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct OutputAssign {
    pub index: usize,
    pub value: Operand,
}

/// The statements of one function.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Chunk {
    pub stmts: Vec<Stmt>,
    pub outputs: Vec<OutputAssign>,
}

/// A whole tape, lowered.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Lowered {
    pub chunks: Vec<Chunk>,
    /// Number of entries of the shared buffer (0 when there is one chunk).
    pub n_shared: usize,
}

/// What a slot holds at a point of the tape.
#[derive(Clone, Copy)]
enum Held {
    Const(f64),
    Input(u32),
    Op(u32),
}

/// Lowers `tape`, cutting it into chunks of at most `max_ops` operations (at least 1).
pub(crate) fn lower(tape: &Tape, max_ops: usize) -> Lowered {
    let max_ops = max_ops.max(1);
    let instrs = tape.instrs();
    let mut slots: Vec<Option<Held>> = vec![None; tape.scratch_len()];
    // Per operation (by instruction index): its chunk, and the raw operation with operands
    // naming what they hold.
    let mut chunk_of: Vec<usize> = vec![usize::MAX; instrs.len()];
    let mut raw: Vec<(u32, RawOp)> = Vec::new();
    let mut in_chunk = 0usize;
    let mut chunk = 0usize;
    for (k, ins) in instrs.iter().enumerate() {
        let held = |s: u32| slots.get(s as usize).copied().flatten().unwrap_or(Held::Const(f64::NAN));
        let k32 = k as u32;
        let new = match *ins {
            Instr::Const { value, .. } => Held::Const(value),
            Instr::Input { index, .. } => Held::Input(index),
            _ => {
                if in_chunk == max_ops {
                    chunk += 1;
                    in_chunk = 0;
                }
                in_chunk += 1;
                chunk_of[k] = chunk;
                raw.extend(RawOp::from_instr(ins, held).map(|op| (k32, op)));
                Held::Op(k32)
            }
        };
        if let Some(s) = slots.get_mut(ins.dst() as usize) {
            *s = Some(new);
        }
    }
    let outputs: Vec<Held> = tape
        .output_slots()
        .iter()
        .map(|&s| slots.get(s as usize).copied().flatten().unwrap_or(Held::Const(f64::NAN)))
        .collect();
    let n_chunks = chunk + 1;

    // Drop operations nobody reads (a C compiler warns about unused values, and `-Werror`
    // would make that fatal): a backward pass marks what outputs and live operations read.
    let mut live = vec![false; instrs.len()];
    for h in &outputs {
        if let Held::Op(j) = *h {
            live[j as usize] = true;
        }
    }
    for &(k, ref op) in raw.iter().rev() {
        if live[k as usize] {
            op.for_each_held(|h| {
                if let Held::Op(j) = h {
                    live[j as usize] = true;
                }
            });
        }
    }
    raw.retain(|&(k, _)| live[k as usize]);

    // Values read by a later chunk get a shared index (outputs are assigned in the chunk
    // that computes them, so they never need one).
    let mut shared_index: Vec<Option<u32>> = vec![None; instrs.len()];
    let mut n_shared = 0u32;
    for &(k, ref op) in &raw {
        let here = chunk_of[k as usize];
        op.for_each_held(|h| {
            if let Held::Op(j) = h {
                let j = j as usize;
                if chunk_of[j] != here && shared_index[j].is_none() {
                    shared_index[j] = Some(n_shared);
                    n_shared += 1;
                }
            }
        });
    }

    let mut chunks = vec![Chunk::default(); n_chunks];
    for &(k, ref op) in &raw {
        let here = chunk_of[k as usize];
        let resolve = |h: Held| resolve(h, here, &chunk_of, &shared_index);
        chunks[here].stmts.push(Stmt { id: k, op: op.resolve(resolve), shared: shared_index[k as usize] });
    }
    for (index, &h) in outputs.iter().enumerate() {
        // An output is assigned where its value is computed; constants and inputs in the last
        // chunk.
        let at = match h {
            Held::Op(j) => chunk_of[j as usize],
            _ => n_chunks - 1,
        };
        let value = resolve(h, at, &chunk_of, &shared_index);
        chunks[at].outputs.push(OutputAssign { index, value });
    }
    Lowered { chunks, n_shared: n_shared as usize }
}

fn resolve(h: Held, here: usize, chunk_of: &[usize], shared: &[Option<u32>]) -> Operand {
    match h {
        Held::Const(v) => Operand::Const(v),
        Held::Input(i) => Operand::Input(i),
        Held::Op(j) if chunk_of[j as usize] == here => Operand::Local(j),
        Held::Op(j) => Operand::Shared(shared[j as usize].unwrap_or(0)),
    }
}

/// An operation whose operands are still "what the slot held".
#[derive(Clone, Copy)]
enum RawOp {
    Bin(fn(Operand, Operand) -> Op, Held, Held),
    Un(fn(Operand) -> Op, Held),
    Powi(Held, i32),
    Call1(FuncId, Held),
    Call2(FuncId, Held, Held),
}

impl RawOp {
    /// The operation of `ins`; `None` for constants and inputs, which are not operations.
    fn from_instr(ins: &Instr, held: impl Fn(u32) -> Held) -> Option<RawOp> {
        Some(match *ins {
            Instr::Add { a, b, .. } => RawOp::Bin(Op::Add, held(a), held(b)),
            Instr::Sub { a, b, .. } => RawOp::Bin(Op::Sub, held(a), held(b)),
            Instr::Mul { a, b, .. } => RawOp::Bin(Op::Mul, held(a), held(b)),
            Instr::Div { a, b, .. } => RawOp::Bin(Op::Div, held(a), held(b)),
            Instr::Pow { a, b, .. } => RawOp::Bin(Op::Pow, held(a), held(b)),
            Instr::Neg { a, .. } => RawOp::Un(Op::Neg, held(a)),
            Instr::Square { a, .. } => RawOp::Un(Op::Square, held(a)),
            Instr::Sqrt { a, .. } => RawOp::Un(Op::Sqrt, held(a)),
            Instr::Powi { a, n, .. } => RawOp::Powi(held(a), n),
            Instr::Call1 { f, a, .. } => RawOp::Call1(f, held(a)),
            Instr::Call2 { f, a, b, .. } => RawOp::Call2(f, held(a), held(b)),
            Instr::Const { .. } | Instr::Input { .. } => return None,
        })
    }

    fn for_each_held(&self, mut f: impl FnMut(Held)) {
        match *self {
            RawOp::Bin(_, a, b) | RawOp::Call2(_, a, b) => {
                f(a);
                f(b);
            }
            RawOp::Un(_, a) | RawOp::Powi(a, _) | RawOp::Call1(_, a) => f(a),
        }
    }

    fn resolve(&self, r: impl Fn(Held) -> Operand) -> Op {
        match *self {
            RawOp::Bin(make, a, b) => make(r(a), r(b)),
            RawOp::Un(make, a) => make(r(a)),
            RawOp::Powi(a, n) => Op::Powi(r(a), n),
            RawOp::Call1(f, a) => Op::Call1(f, r(a)),
            RawOp::Call2(f, a, b) => Op::Call2(f, r(a), r(b)),
        }
    }
}

/// The multiplication plan of `a^|n|` by binary powering from the lowest bit, exactly as
/// [`poincare_cas::powi_f64`] runs it: each step is `(lhs, rhs)` of a product, naming the base
/// (`Base`), an earlier square (`Square(i)`), or an earlier partial result (`Partial(i)`).
/// The final partial result is the power (before the reciprocal for negative `n`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum PowTerm {
    Base,
    Square(usize),
    Partial(usize),
}

/// One product of the plan: the new value is `lhs * rhs`, a square or a partial result.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct PowStep {
    pub lhs: PowTerm,
    pub rhs: PowTerm,
    pub is_square: bool,
}

/// The plan for `|n|`, and the term holding the result (`Base` when `|n| == 1`).
pub(crate) fn powi_plan(n: i32) -> (Vec<PowStep>, PowTerm) {
    let mut bits = n.unsigned_abs();
    let mut steps = Vec::new();
    let mut p = PowTerm::Base;
    let mut r: Option<PowTerm> = None;
    let (mut n_sq, mut n_part) = (0usize, 0usize);
    loop {
        if bits & 1 != 0 {
            // r = 1 * p is exact, so the first factor needs no multiplication.
            r = Some(match r {
                None => p,
                Some(prev) => {
                    steps.push(PowStep { lhs: prev, rhs: p, is_square: false });
                    n_part += 1;
                    PowTerm::Partial(n_part - 1)
                }
            });
        }
        bits >>= 1;
        if bits == 0 {
            break;
        }
        steps.push(PowStep { lhs: p, rhs: p, is_square: true });
        n_sq += 1;
        p = PowTerm::Square(n_sq - 1);
    }
    (steps, r.unwrap_or(PowTerm::Base))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run_plan(x: f64, n: i32) -> f64 {
        let (steps, result) = powi_plan(n);
        let (mut sq, mut part) = (Vec::new(), Vec::new());
        let get = |t: PowTerm, sq: &Vec<f64>, part: &Vec<f64>| match t {
            PowTerm::Base => x,
            PowTerm::Square(i) => sq[i],
            PowTerm::Partial(i) => part[i],
        };
        for s in steps {
            let v = get(s.lhs, &sq, &part) * get(s.rhs, &sq, &part);
            if s.is_square { sq.push(v) } else { part.push(v) }
        }
        let r = get(result, &sq, &part);
        if n < 0 { 1.0 / r } else { r }
    }

    #[test]
    fn powi_plan_matches_powi_f64_bit_for_bit() {
        for n in (-64..=64).filter(|&n| n != 0) {
            for &x in &[1.1, -0.73, 3.7, 1e-3, 123.456] {
                assert_eq!(run_plan(x, n).to_bits(), poincare_cas::powi_f64(x, n).to_bits(), "x={x} n={n}");
            }
        }
    }
}
