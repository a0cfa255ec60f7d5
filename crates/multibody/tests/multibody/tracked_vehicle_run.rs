//! The tracked-vehicle run: energy is conserved without contact damping on a flat road, and the
//! bump crossing completes with a finite, nonzero peak pitch rate.

use crate::run;

#[test]
fn energy_is_conserved_without_contact_damping() {
    let v = run::vehicle().unwrap();
    let n = v.eq.q.len();
    let compiled = poincare_jit::CompiledModel::new(&v.ode, false).unwrap();
    let mut flat = compiled.bind(&[], &run::parameters(&v, &[]).unwrap()).unwrap();
    let mut x0 = run::equilibrium(&mut flat, n).unwrap();
    x0[n] = 0.3;
    x0[n + 1] = 0.1;
    x0[n + 2] = -0.05;
    let drift = run::energy_drift(&v, &x0, 1.0, 1e-9).unwrap();
    assert!(drift < 1e-5, "relative energy drift {drift:e}");
}

#[test]
fn bump_crossing_completes_with_a_sensible_pitch_rate() {
    let v = run::vehicle().unwrap();
    let (tr, peak) = run::bump_run(&v, 1e-6).unwrap();
    let (tf, _) = tr.last().unwrap();
    assert!((tf - 4.0).abs() < 1e-9, "stopped at t = {tf}");
    // A 10 cm bump at 5 m/s pitches the hull visibly but not wildly.
    assert!(peak.is_finite() && peak > 0.01 && peak < 5.0, "peak pitch rate {peak}");
}
