//! Numerics written separately from the designs: a fixed-step RK4 and tape evaluation.

use poincare_cas::{Expr, Tape};

/// Expressions compiled to a tape over `inputs`.
pub struct Eval {
    tape: Tape,
    scratch: Vec<f64>,
    /// The last values.
    pub out: Vec<f64>,
}

impl Eval {
    pub fn new(outputs: &[Expr], inputs: &[Expr]) -> Eval {
        let tape = Tape::compile(outputs, inputs).expect("tape");
        let scratch = vec![0.0; tape.scratch_len()];
        Eval { out: vec![0.0; tape.n_outputs()], tape, scratch }
    }
    pub fn at(&mut self, inputs: &[f64]) -> &[f64] {
        self.tape.eval(inputs, &mut self.scratch, &mut self.out).expect("eval");
        &self.out
    }
}

/// Classic RK4 with step `dt` from `t0` to `tf`; `observe` sees every step.
pub fn rk4(
    mut f: impl FnMut(f64, &[f64], &mut [f64]),
    t0: f64,
    x0: &[f64],
    tf: f64,
    dt: f64,
    mut observe: impl FnMut(f64, &[f64]),
) -> Vec<f64> {
    let n = x0.len();
    let mut x = x0.to_vec();
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) =
        (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let steps = ((tf - t0) / dt).round() as usize;
    observe(t0, &x);
    for s in 0..steps {
        let t = t0 + s as f64 * dt;
        f(t, &x, &mut k1);
        (0..n).for_each(|i| tmp[i] = x[i] + 0.5 * dt * k1[i]);
        f(t + 0.5 * dt, &tmp, &mut k2);
        (0..n).for_each(|i| tmp[i] = x[i] + 0.5 * dt * k2[i]);
        f(t + 0.5 * dt, &tmp, &mut k3);
        (0..n).for_each(|i| tmp[i] = x[i] + dt * k3[i]);
        f(t + dt, &tmp, &mut k4);
        (0..n).for_each(|i| x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        observe(t + dt, &x);
    }
    x
}
