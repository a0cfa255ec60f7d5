//! The tape interpreter and the shared definition of each instruction's value.

use super::Instr;
use crate::eval::pow_f64;

/// `x ^ n` by binary powering from the lowest bit, then a reciprocal for negative `n`.
///
/// This is the algorithm `f64::powi` uses at run time, so it agrees bit for bit with
/// [`crate::pow_f64`] on integer exponents; tapes and JITs use it for `Powi`.
///
/// # Example
/// ```
/// # use poincare_cas::powi_f64;
/// assert_eq!(powi_f64(3.0, 4), 81.0);
/// assert_eq!(powi_f64(2.0, -2), 0.25);
/// assert_eq!(powi_f64(f64::NAN, 0), 1.0);
/// ```
pub fn powi_f64(x: f64, n: i32) -> f64 {
    let mut bits = n.unsigned_abs();
    let mut p = x;
    let mut r = 1.0;
    loop {
        if bits & 1 != 0 {
            r *= p;
        }
        bits >>= 1;
        if bits == 0 {
            break;
        }
        p *= p;
    }
    if n < 0 { 1.0 / r } else { r }
}

/// The value `op` computes, reading operand slots through `slot` and inputs from `inputs`
/// (missing entries read as NaN, which cannot happen on a tape that passed its length checks).
#[inline(always)]
pub(super) fn value(op: &Instr, slot: impl Fn(u32) -> f64, inputs: &[f64]) -> f64 {
    match *op {
        Instr::Const { value, .. } => value,
        Instr::Input { index, .. } => inputs.get(index as usize).copied().unwrap_or(f64::NAN),
        Instr::Add { a, b, .. } => slot(a) + slot(b),
        Instr::Sub { a, b, .. } => slot(a) - slot(b),
        Instr::Mul { a, b, .. } => slot(a) * slot(b),
        Instr::Div { a, b, .. } => slot(a) / slot(b),
        Instr::Neg { a, .. } => -slot(a),
        Instr::Square { a, .. } => {
            let x = slot(a);
            x * x
        }
        Instr::Powi { a, n, .. } => powi_f64(slot(a), n),
        Instr::Pow { a, b, .. } => pow_f64(slot(a), slot(b)),
        Instr::Sqrt { a, .. } => slot(a).sqrt(),
        Instr::Call1 { f, a, .. } => (f.get().eval)(&[slot(a)]),
        Instr::Call2 { f, a, b, .. } => (f.get().eval)(&[slot(a), slot(b)]),
    }
}

/// Runs the instructions over `scratch` with one dispatch per instruction.
///
/// The tape invariants (every slot below `scratch_len`, every input index below `n_inputs`)
/// are established by `build`; the caller checks the slice lengths. Out-of-range accesses,
/// which these make impossible, would panic rather than read stray memory.
pub(super) fn run(instrs: &[Instr], inputs: &[f64], s: &mut [f64]) {
    for op in instrs {
        match *op {
            Instr::Const { dst, value } => s[dst as usize] = value,
            Instr::Input { dst, index } => s[dst as usize] = inputs[index as usize],
            Instr::Add { dst, a, b } => s[dst as usize] = s[a as usize] + s[b as usize],
            Instr::Sub { dst, a, b } => s[dst as usize] = s[a as usize] - s[b as usize],
            Instr::Mul { dst, a, b } => s[dst as usize] = s[a as usize] * s[b as usize],
            Instr::Div { dst, a, b } => s[dst as usize] = s[a as usize] / s[b as usize],
            Instr::Neg { dst, a } => s[dst as usize] = -s[a as usize],
            Instr::Square { dst, a } => {
                let x = s[a as usize];
                s[dst as usize] = x * x;
            }
            Instr::Powi { dst, a, n } => s[dst as usize] = powi_f64(s[a as usize], n),
            Instr::Pow { dst, a, b } => s[dst as usize] = pow_f64(s[a as usize], s[b as usize]),
            Instr::Sqrt { dst, a } => s[dst as usize] = s[a as usize].sqrt(),
            Instr::Call1 { dst, f, a } => s[dst as usize] = (f.get().eval)(&[s[a as usize]]),
            Instr::Call2 { dst, f, a, b } => {
                s[dst as usize] = (f.get().eval)(&[s[a as usize], s[b as usize]]);
            }
        }
    }
}
