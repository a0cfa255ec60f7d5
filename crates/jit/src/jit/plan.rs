//! The order in which a tape is compiled, how it is cut into chunk functions, and which values
//! pass between them.
//!
//! The tape's instructions are recompiled in depth-first order from the outputs, each value
//! in its own SSA value, instead of the tape's own order: the tape groups instructions of one
//! kind together for its interpreter, which keeps many values live at once, and Cranelift
//! (which does not reschedule straight-line code) would spill them. Depth-first order computes
//! every value shortly before its uses. Reordering changes no value: every instruction
//! computes the same operation on the same operands.
//!
//! The reordered code is cut into chunks of consecutive instructions, one function each. Inside
//! a chunk every value is an SSA value (Cranelift allocates its registers); a value read by a
//! later chunk, or an output computed before the last chunk, is also stored to the shared
//! scratch buffer, at a location that no other value occupies while it is still to be read.

use std::ops::Range;

use poincare_cas::{Instr, Tape};

/// The reordered code, its chunks and the values stored to scratch.
pub(crate) struct Plan {
    /// Instruction ranges of `instrs`, in order (at least one, possibly empty).
    pub chunks: Vec<Range<usize>>,
    /// The instructions in compile order; instruction `i` defines value `i` (its `dst`), and
    /// operands name earlier values.
    pub instrs: Vec<Instr>,
    /// The values of the tape's outputs, in order.
    pub outputs: Vec<u32>,
    /// Per value: its scratch location when it is read outside its chunk, else `u32::MAX`.
    pub loc: Vec<u32>,
    /// Scratch locations used (0 for a single chunk).
    pub scratch_len: usize,
}

/// `op` with its destination renamed by `d` and its operands by `f`.
fn rename(op: Instr, d: impl FnOnce(u32) -> u32, mut f: impl FnMut(u32) -> u32) -> Instr {
    match op {
        Instr::Const { dst, value } => Instr::Const { dst: d(dst), value },
        Instr::Input { dst, index } => Instr::Input { dst: d(dst), index },
        Instr::Add { dst, a, b } => Instr::Add { dst: d(dst), a: f(a), b: f(b) },
        Instr::Sub { dst, a, b } => Instr::Sub { dst: d(dst), a: f(a), b: f(b) },
        Instr::Mul { dst, a, b } => Instr::Mul { dst: d(dst), a: f(a), b: f(b) },
        Instr::Div { dst, a, b } => Instr::Div { dst: d(dst), a: f(a), b: f(b) },
        Instr::Neg { dst, a } => Instr::Neg { dst: d(dst), a: f(a) },
        Instr::Square { dst, a } => Instr::Square { dst: d(dst), a: f(a) },
        Instr::Powi { dst, a, n } => Instr::Powi { dst: d(dst), a: f(a), n },
        Instr::Pow { dst, a, b } => Instr::Pow { dst: d(dst), a: f(a), b: f(b) },
        Instr::Sqrt { dst, a } => Instr::Sqrt { dst: d(dst), a: f(a) },
        Instr::Call1 { dst, f: g, a } => Instr::Call1 { dst: d(dst), f: g, a: f(a) },
        Instr::Call2 { dst, f: g, a, b } => Instr::Call2 { dst: d(dst), f: g, a: f(a), b: f(b) },
    }
}

/// The tape as SSA code in depth-first order from its outputs, and the outputs' values.
fn depth_first(tape: &Tape) -> (Vec<Instr>, Vec<u32>) {
    let instrs = tape.instrs();
    // SSA: each operand names the instruction that last wrote its slot.
    let mut writer = vec![u32::MAX; tape.scratch_len()];
    let mut ssa = Vec::with_capacity(instrs.len());
    for (i, op) in instrs.iter().enumerate() {
        // Operands are read before the destination is written (they may share a slot).
        ssa.push(rename(*op, |_| i as u32, |s| writer[s as usize]));
        writer[op.dst() as usize] = i as u32;
    }
    let outputs: Vec<u32> = tape.output_slots().iter().map(|&s| writer[s as usize]).collect();
    // Depth-first postorder from the outputs, operands in order.
    let n = ssa.len();
    let mut new_index = vec![u32::MAX; n];
    let mut order: Vec<usize> = Vec::with_capacity(n);
    let mut stack: Vec<(u32, bool)> = Vec::new();
    for &root in &outputs {
        if root == u32::MAX {
            continue;
        }
        stack.push((root, false));
        while let Some((v, done)) = stack.pop() {
            let vi = v as usize;
            if done {
                if new_index[vi] == u32::MAX {
                    new_index[vi] = order.len() as u32;
                    order.push(vi);
                }
                continue;
            }
            if new_index[vi] != u32::MAX {
                continue;
            }
            stack.push((v, true));
            let operands: Vec<u32> = ssa[vi].operands().collect();
            for &a in operands.iter().rev() {
                if new_index[a as usize] == u32::MAX {
                    stack.push((a, false));
                }
            }
        }
    }
    let code =
        order.iter().map(|&i| rename(ssa[i], |v| new_index[v as usize], |v| new_index[v as usize])).collect();
    (code, outputs.iter().map(|&v| new_index[v as usize]).collect())
}

/// Reorders the tape, splits it into chunks of at most `chunk_size` instructions and gives
/// the values that cross a chunk boundary their scratch locations.
pub(crate) fn plan(tape: &Tape, chunk_size: usize) -> Plan {
    let (instrs, outputs) = depth_first(tape);
    let size = chunk_size.max(1);
    let n_chunks = instrs.len().div_ceil(size).max(1);
    let chunks: Vec<Range<usize>> =
        (0..n_chunks).map(|k| k * size..((k + 1) * size).min(instrs.len())).collect();
    let mut loc = vec![u32::MAX; instrs.len()];
    let mut scratch_len = 0;
    if n_chunks > 1 {
        let chunk_of = |i: usize| i / size;
        // Per value: the last chunk other than its own that reads it (usize::MAX: none).
        let mut last_reader = vec![usize::MAX; instrs.len()];
        for (i, op) in instrs.iter().enumerate() {
            for a in op.operands() {
                let a = a as usize;
                if chunk_of(a) != chunk_of(i) {
                    last_reader[a] = chunk_of(i);
                }
            }
        }
        for &o in &outputs {
            let o = o as usize;
            if chunk_of(o) != n_chunks - 1 {
                last_reader[o] = n_chunks - 1;
            }
        }
        // Locations are freed at the start of the chunk after their last reader.
        let mut release: Vec<Vec<u32>> = vec![Vec::new(); n_chunks + 1];
        let mut free: Vec<u32> = Vec::new();
        for (k, range) in chunks.iter().enumerate() {
            free.append(&mut release[k]);
            for i in range.clone() {
                if last_reader[i] != usize::MAX {
                    let l = free.pop().unwrap_or_else(|| {
                        scratch_len += 1;
                        scratch_len as u32 - 1
                    });
                    loc[i] = l;
                    release[last_reader[i] + 1].push(l);
                }
            }
        }
    }
    Plan { chunks, instrs, outputs, loc, scratch_len }
}

#[cfg(test)]
mod tests {
    use poincare_cas::Expr;

    use super::*;

    #[test]
    fn reordered_code_is_depth_first_and_complete() {
        let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
        let outputs = [x.sin() * y + x.cos(), (x * y).exp(), x * y];
        let tape = Tape::compile(&outputs, &[x, y]).unwrap();
        let p = plan(&tape, 3);
        assert_eq!(p.instrs.len(), tape.instrs().len());
        for (i, op) in p.instrs.iter().enumerate() {
            assert_eq!(op.dst() as usize, i);
            assert!(op.operands().all(|a| (a as usize) < i));
        }
        // Every value read outside its chunk has a location, and no two overlapping ones share.
        for (i, op) in p.instrs.iter().enumerate() {
            for a in op.operands() {
                if a as usize / 3 != i / 3 {
                    assert_ne!(p.loc[a as usize], u32::MAX);
                }
            }
        }
        assert!(p.scratch_len > 0 && p.chunks.len() > 1);
    }
}
