//! Translation of a [`Tape`] into Cranelift IR, one function per chunk of instructions.
//!
//! The instructions are those of the [`Plan`] (the tape in depth-first order, one SSA value
//! per instruction); values are SSA values within a chunk, and the plan decides which ones are
//! also stored to the shared scratch buffer, for later chunks to load. Chunks are small enough that
//! Cranelift's cost per function stays bounded, so the total compile time is linear in the
//! tape length.

use std::ops::Range;

use cranelift::codegen::ir::{ExtFuncData, ExternalName, FuncRef, MemFlagsData, UserExternalName};
use cranelift::prelude::*;
use poincare_cas::{Instr, Tape};

use super::plan::Plan;
use super::symbols::{Callee, callee};

/// A symbol declared once in the module, which any chunk may import.
pub(crate) struct Import {
    /// The symbol.
    pub name: &'static str,
    /// Its function id in the module (`UserExternalName` index, namespace 0).
    pub id: u32,
    /// Its signature.
    pub signature: Signature,
}

/// The external functions one chunk calls, imported into its IR function on first use.
/// Needs no access to the module, so chunks can be lowered on any thread.
pub(crate) struct Imports<'a> {
    table: &'a [Import],
    refs: Vec<Option<FuncRef>>,
}

impl<'a> Imports<'a> {
    pub(crate) fn new(table: &'a [Import]) -> Self {
        Imports { table, refs: vec![None; table.len()] }
    }

    fn get(&mut self, name: &'static str, b: &mut FunctionBuilder) -> FuncRef {
        let k = self
            .table
            .iter()
            .position(|i| i.name == name)
            .expect("every callee is declared (a test of `symbols` checks)");
        if let Some(r) = self.refs[k] {
            return r;
        }
        let import = &self.table[k];
        let func = &mut *b.func;
        let signature = func.import_signature(import.signature.clone());
        let name = func.declare_imported_user_function(UserExternalName { namespace: 0, index: import.id });
        let r = func.import_function(ExtFuncData {
            name: ExternalName::user(name),
            signature,
            // Host functions may be anywhere in the address space: call through a register.
            colocated: false,
            patchable: false,
        });
        self.refs[k] = Some(r);
        r
    }
}

/// What a chunk does after its instructions.
pub(crate) struct ChunkRole<'a> {
    /// Instruction range.
    pub range: Range<usize>,
    /// The tape's output slots when this is the last chunk (it writes `out`, the outputs'
    /// values as the plan names them), else `None`.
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
    _tape: &Tape,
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
    // The Cranelift value of each plan value used in this chunk; values of earlier chunks are
    // loaded from their scratch locations on first use.
    let mut vals: Vec<Option<Value>> = vec![None; plan.instrs.len()];
    let get = |b: &mut FunctionBuilder, vals: &mut [Option<Value>], s: u32| -> Value {
        *vals[s as usize].get_or_insert_with(|| load(b, scratch, plan.loc[s as usize]))
    };
    let instrs = &plan.instrs;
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
        vals[op.dst() as usize] = Some(v);
        if plan.loc[i] != u32::MAX {
            store(b, v, scratch, plan.loc[i]);
        }
    }
    if role.outputs.is_some() {
        for (k, &s) in plan.outputs.iter().enumerate() {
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
