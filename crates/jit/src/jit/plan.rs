//! How a tape is cut into chunk functions, and which values pass between them.
//!
//! The tape is cut into chunks of consecutive instructions, one function each. Inside a chunk
//! every slot value is an SSA value (Cranelift allocates its registers); a value read by a later
//! chunk, or an output computed before the last chunk, is also stored to the shared scratch
//! buffer at its tape slot, from which later chunks load it. The tape assigns slots by
//! liveness, so nothing else occupies a slot while its value is still to be read.

use std::ops::Range;

use poincare_cas::Tape;

/// The chunks of a tape and which instructions store their value to scratch.
pub(crate) struct Plan {
    /// Instruction ranges, in order (at least one, possibly empty).
    pub chunks: Vec<Range<usize>>,
    /// Per instruction: its value is read outside its chunk.
    pub store: Vec<bool>,
}

/// Splits the tape into chunks of at most `chunk_size` instructions and marks the values that
/// cross a chunk boundary.
pub(crate) fn plan(tape: &Tape, chunk_size: usize) -> Plan {
    let instrs = tape.instrs();
    let size = chunk_size.max(1);
    let n_chunks = instrs.len().div_ceil(size).max(1);
    let chunks: Vec<Range<usize>> =
        (0..n_chunks).map(|k| k * size..((k + 1) * size).min(instrs.len())).collect();
    let mut store = vec![false; instrs.len()];
    if n_chunks > 1 {
        let chunk_of = |i: usize| i / size;
        // Per slot: the instruction that last wrote it.
        let mut writer = vec![usize::MAX; tape.scratch_len()];
        let mut mark = |w: usize, reader_chunk: usize| {
            if w != usize::MAX && chunk_of(w) != reader_chunk {
                store[w] = true;
            }
        };
        for (i, op) in instrs.iter().enumerate() {
            for s in op.operands() {
                mark(writer[s as usize], chunk_of(i));
            }
            writer[op.dst() as usize] = i;
        }
        for &s in tape.output_slots() {
            mark(writer[s as usize], n_chunks - 1);
        }
    }
    Plan { chunks, store }
}
