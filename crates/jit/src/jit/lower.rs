//! Translation of a [`Tape`] into Cranelift IR, one function per chunk of instructions.
//!
//! Within a chunk every slot value is an SSA value (Cranelift allocates registers); a value
//! read by a later chunk, or an output computed before the last chunk, is also stored to the
//! shared scratch buffer at its slot, and a chunk reads slots written by earlier chunks from
//! there. Chunks are small enough that Cranelift's cost per function stays bounded, so the
//! total compile time is linear in the tape length.

use std::ops::Range;

use cranelift::codegen::ir::{FuncRef, Function, MemFlagsData};
use cranelift::prelude::*;
use poincare_cas::{Instr, Tape};
use rustc_hash::FxHashMap;

use super::symbols::{Callee, callee};

/// The chunks of a tape and which instructions must store their value to scratch.
pub(crate) struct Plan {
    /// Instruction ranges, in order (at least one, possibly empty).
    pub chunks: Vec<Range<usize>>,
    /// Per instruction: its value is read outside its chunk.
    pub store: Vec<bool>,
}

/// Splits the tape into chunks of at most `chunk_size` instructions.
pub(crate) fn plan(tape: &Tape, chunk_size: usize) -> Plan {
    let instrs = tape.instrs();
    let size = chunk_size.max(1);
    let n_chunks = instrs.len().div_ceil(size).max(1);
    let chunks: Vec<Range<usize>> =
        (0..n_chunks).map(|k| k * size..((k + 1) * size).min(instrs.len())).collect();
    let mut store = vec![false; instrs.len()];
    if n_chunks > 1 {
        let chunk_of = |i: usize| i / size;
        let mut writer = vec![usize::MAX; tape.scratch_len()];
        for (i, op) in instrs.iter().enumerate() {
            for s in op.operands() {
                let w = writer[s as usize];
                if w != usize::MAX && chunk_of(w) != chunk_of(i) {
                    store[w] = true;
                }
            }
            writer[op.dst() as usize] = i;
        }
        for &s in tape.output_slots() {
            let w = writer[s as usize];
            if w != usize::MAX && chunk_of(w) != n_chunks - 1 {
                store[w] = true;
            }
        }
    }
    Plan { chunks, store }
}

/// The external functions one chunk calls, imported into its IR function.
pub(crate) struct Imports<'a> {
    /// Declares (once per module) and imports the symbol into `func`.
    pub import: &'a mut dyn FnMut(&'static str, &mut Function) -> FuncRef,
    cache: FxHashMap<&'static str, FuncRef>,
}

impl<'a> Imports<'a> {
    pub(crate) fn new(import: &'a mut dyn FnMut(&'static str, &mut Function) -> FuncRef) -> Self {
        Imports { import, cache: FxHashMap::default() }
    }

    fn get(&mut self, name: &'static str, b: &mut FunctionBuilder) -> FuncRef {
        if let Some(&r) = self.cache.get(name) {
            return r;
        }
        let r = (self.import)(name, b.func);
        self.cache.insert(name, r);
        r
    }
}

/// What a chunk does after its instructions.
pub(crate) struct ChunkRole<'a> {
    /// Instruction range.
    pub range: Range<usize>,
    /// The output slots when this is the last chunk (it writes `out`), else `None`.
    pub outputs: Option<&'a [u32]>,
}

const F64_SIZE: i64 = 8;

/// `base[index]` as an address offset, folded into the memory instruction when it fits.
fn address(b: &mut FunctionBuilder, base: Value, index: u32) -> (Value, i32) {
    let offset = i64::from(index) * F64_SIZE;
    match i32::try_from(offset) {
        Ok(o) => (base, o),
        Err(_) => (b.ins().iadd_imm_s(base, offset), 0),
    }
}

fn load(b: &mut FunctionBuilder, base: Value, index: u32) -> Value {
    let (addr, off) = address(b, base, index);
    b.ins().load(types::F64, MemFlagsData::trusted(), addr, off)
}

fn store(b: &mut FunctionBuilder, v: Value, base: Value, index: u32) {
    let (addr, off) = address(b, base, index);
    b.ins().store(MemFlagsData::trusted(), v, addr, off);
}

/// Emits the body of one chunk function `fn(inputs, out, scratch)` into `b`.
pub(crate) fn lower_chunk(
    b: &mut FunctionBuilder,
    tape: &Tape,
    plan: &Plan,
    role: &ChunkRole,
    imports: &mut Imports,
    ptr: Type,
) {
    let block = b.create_block();
    b.append_block_params_for_function_params(block);
    b.switch_to_block(block);
    let params = b.block_params(block).to_vec();
    let (inputs, out, scratch) = (params[0], params[1], params[2]);
    // Current SSA value of each slot in this chunk (slots from earlier chunks load lazily).
    let mut vals: FxHashMap<u32, Value> = FxHashMap::default();
    let get = |b: &mut FunctionBuilder, vals: &mut FxHashMap<u32, Value>, s: u32| -> Value {
        *vals.entry(s).or_insert_with(|| load(b, scratch, s))
    };
    let instrs = tape.instrs();
    for i in role.range.clone() {
        let op = instrs[i];
        let v = match op {
            Instr::Const { value, .. } => b.ins().f64const(value),
            Instr::Input { index, .. } => load(b, inputs, index),
            Instr::Add { a, b: c, .. } => {
                let (x, y) = (get(b, &mut vals, a), get(b, &mut vals, c));
                b.ins().fadd(x, y)
            }
            Instr::Sub { a, b: c, .. } => {
                let (x, y) = (get(b, &mut vals, a), get(b, &mut vals, c));
                b.ins().fsub(x, y)
            }
            Instr::Mul { a, b: c, .. } => {
                let (x, y) = (get(b, &mut vals, a), get(b, &mut vals, c));
                b.ins().fmul(x, y)
            }
            Instr::Div { a, b: c, .. } => {
                let (x, y) = (get(b, &mut vals, a), get(b, &mut vals, c));
                b.ins().fdiv(x, y)
            }
            Instr::Neg { a, .. } => {
                let x = get(b, &mut vals, a);
                b.ins().fneg(x)
            }
            Instr::Square { a, .. } => {
                let x = get(b, &mut vals, a);
                b.ins().fmul(x, x)
            }
            Instr::Sqrt { a, .. } => {
                let x = get(b, &mut vals, a);
                b.ins().sqrt(x)
            }
            Instr::Powi { a, n, .. } => {
                let x = get(b, &mut vals, a);
                powi(b, x, n)
            }
            Instr::Pow { a, b: c, .. } => {
                let (x, y) = (get(b, &mut vals, a), get(b, &mut vals, c));
                let f = imports.get("poincare_pow", b);
                call(b, f, &[x, y])
            }
            Instr::Call1 { f, a, .. } => {
                let x = get(b, &mut vals, a);
                let func = f.get();
                match callee(func) {
                    Callee::Abs => b.ins().fabs(x),
                    Callee::Symbol(name) => {
                        let r = imports.get(name, b);
                        call(b, r, &[x])
                    }
                    Callee::Trampoline => {
                        let addr = b.ins().iconst(ptr, func as *const _ as i64);
                        let r = imports.get("poincare_call1", b);
                        call(b, r, &[addr, x])
                    }
                }
            }
            Instr::Call2 { f, a, b: c, .. } => {
                let (x, y) = (get(b, &mut vals, a), get(b, &mut vals, c));
                let func = f.get();
                match callee(func) {
                    Callee::Symbol(name) => {
                        let r = imports.get(name, b);
                        call(b, r, &[x, y])
                    }
                    Callee::Abs | Callee::Trampoline => {
                        let addr = b.ins().iconst(ptr, func as *const _ as i64);
                        let r = imports.get("poincare_call2", b);
                        call(b, r, &[addr, x, y])
                    }
                }
            }
        };
        vals.insert(op.dst(), v);
        if plan.store[i] {
            store(b, v, scratch, op.dst());
        }
    }
    if let Some(outputs) = role.outputs {
        for (k, &s) in outputs.iter().enumerate() {
            let v = get(b, &mut vals, s);
            store(b, v, out, k as u32);
        }
    }
    b.ins().return_(&[]);
}

fn call(b: &mut FunctionBuilder, f: FuncRef, args: &[Value]) -> Value {
    let inst = b.ins().call(f, args);
    b.inst_results(inst)[0]
}

/// `x ^ n` by the same multiplication sequence as [`poincare_cas::powi_f64`] (the leading
/// `1 * p` is exact and omitted).
fn powi(b: &mut FunctionBuilder, x: Value, n: i32) -> Value {
    let mut bits = n.unsigned_abs();
    let mut p = x;
    let mut r: Option<Value> = None;
    loop {
        if bits & 1 != 0 {
            r = Some(match r {
                None => p,
                Some(r) => b.ins().fmul(r, p),
            });
        }
        bits >>= 1;
        if bits == 0 {
            break;
        }
        p = b.ins().fmul(p, p);
    }
    let r = r.unwrap_or_else(|| b.ins().f64const(1.0));
    if n < 0 {
        let one = b.ins().f64const(1.0);
        b.ins().fdiv(one, r)
    } else {
        r
    }
}
