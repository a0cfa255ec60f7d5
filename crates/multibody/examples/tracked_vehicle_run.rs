//! The run of `docs/benchmarks/tracked-vehicle.md`: the 13-DOF tracked vehicle settles to its
//! static equilibrium on flat ground (found by Newton's method on the momentum equations with
//! p = 0), then crosses the bump at 5 m/s for 4 s (DOPRI5). Plots hull bounce, pitch, roll and
//! the ten arm angles into `target/tracked_vehicle/`, reports the peak pitch rate, and checks
//! energy conservation on a flat road with zero contact damping.
//!
//! `cargo run --release -p poincare-multibody --example tracked_vehicle_run`

use std::f64::consts::PI;
use std::path::Path;

use poincare_cas::Expr;
use poincare_jit::{CompiledModel, ModelSystem};
use poincare_model::{MassBlock, Method, OdeModel, OdeSystem, SolverOptions, simulate};
use poincare_multibody::models::{TRACKED_VEHICLE_VALUES, tracked_vehicle};
use poincare_multibody::{Equations, FirstOrder, SystemKinematics, create_model_sim};

/// Bump start, length and height (m).
const BUMP: (f64, f64, f64) = (10.0, 1.5, 0.10);

/// The symbolic model with `zeta(X) = bump(X + X0)`, `X0` a parameter placing the bump.
pub struct Vehicle {
    /// The equations of motion.
    pub eq: Equations,
    /// Base-frame z of the ten wheel centres.
    pub wheel_z: Vec<Expr>,
    /// Base-frame x of the front-left wheel centre.
    pub front_x: Expr,
    /// The ODE in states (q, p).
    pub ode: OdeModel,
}

/// The bump as a C¹ expression: a raised cosine switched on by `sign` windows.
fn bump(x: Expr) -> (Expr, Expr) {
    let (x0, len, h) = BUMP;
    let window = ((x - x0).sign() - (x - (x0 + len)).sign()) / 2;
    let phase = (x - x0) * (2.0 * PI / len);
    let value = (1 - phase.cos()) * (h / 2.0) * window;
    let slope = phase.sin() * (h / 2.0 * 2.0 * PI / len) * window;
    (value, slope)
}

/// Derives the vehicle and its first-order ODE.
pub fn vehicle() -> Result<Vehicle, Box<dyn std::error::Error>> {
    let sys = tracked_vehicle()?;
    let eq = create_model_sim(&sys)?;
    let kin = SystemKinematics::new(&sys)?;
    let mut wheel_z = Vec::new();
    let mut front_x = Expr::zero();
    for i in 1..=10u32 {
        let x = kin.node_configuration(&sys, 100 + i)?;
        wheel_z.push(x[(2, 3)]);
        if i == 1 {
            front_x = x[(0, 3)];
        }
    }
    let shift = Expr::symbol("X0");
    let fo = FirstOrder::new(&eq).replace_function("zeta", |a| bump(a + shift).0, |a| bump(a + shift).1)?;
    let mut b = OdeModel::builder(Expr::symbol("t")).name("tracked_vehicle");
    b = b.states(&fo.q, &fo.q_dot).states(&fo.p, &fo.rhs);
    b = b.mass_block(MassBlock::new(fo.q.len(), fo.m.clone()));
    for (name, v) in TRACKED_VEHICLE_VALUES {
        b = b.parameter(Expr::symbol(name), Some(*v));
    }
    b = b.parameter(shift, Some(-1.0e3));
    Ok(Vehicle { eq, wheel_z, front_x, ode: b.build()? })
}

/// Parameter values with overrides by name.
pub fn parameters(v: &Vehicle, overrides: &[(&str, f64)]) -> Result<Vec<f64>, Box<dyn std::error::Error>> {
    Ok(v.ode.parameter_values(overrides)?)
}

/// Static equilibrium on flat ground: Newton's method (finite-difference Jacobian, halving
/// steps) on p' = 0 at p = 0, from the unloaded arms touching the ground.
pub fn equilibrium(sys: &mut ModelSystem, n: usize) -> Result<Vec<f64>, Box<dyn std::error::Error>> {
    let mut x = vec![0.0; 2 * n];
    let a0 = 0.9f64;
    x[0] = 0.30 + 0.45 + 0.35 * a0.sin();
    for xi in x.iter_mut().take(n).skip(3) {
        *xi = a0;
    }
    let mut dx = vec![0.0; 2 * n];
    let mut residual = |sys: &mut ModelSystem, x: &[f64]| -> Result<Vec<f64>, Box<dyn std::error::Error>> {
        sys.rhs(0.0, x, &mut dx)?;
        Ok(dx[n..].to_vec())
    };
    let norm = |r: &[f64]| r.iter().map(|v| v * v).sum::<f64>().sqrt();
    let mut r = residual(sys, &x)?;
    for _ in 0..100 {
        if norm(&r) < 1e-10 {
            return Ok(x);
        }
        let mut jac = nalgebra::DMatrix::zeros(n, n);
        for j in 0..n {
            let mut xp = x.clone();
            let h = 1e-7 * (1.0 + x[j].abs());
            xp[j] += h;
            let rp = residual(sys, &xp)?;
            for i in 0..n {
                jac[(i, j)] = (rp[i] - r[i]) / h;
            }
        }
        let step = jac.lu().solve(&-nalgebra::DVector::from_vec(r.clone())).ok_or("singular Jacobian")?;
        let mut lambda = 1.0;
        loop {
            let mut xt = x.clone();
            for j in 0..n {
                xt[j] += lambda * step[j];
            }
            let rt = residual(sys, &xt)?;
            if norm(&rt) < norm(&r) || lambda < 1e-6 {
                x = xt;
                r = rt;
                break;
            }
            lambda /= 2.0;
        }
    }
    Err(format!("Newton did not converge: residual {:e}", norm(&r)).into())
}

/// Potential of the smooth one-sided contact spring `k_c d (1 + tanh(d/ε))/2`, integrated
/// numerically (composite Simpson) from deep separation.
fn contact_potential(d: f64, kc: f64, eps: f64) -> f64 {
    let lo = -40.0 * eps;
    if d <= lo {
        return 0.0;
    }
    let f = |s: f64| kc * s * (1.0 + (s / eps).tanh()) / 2.0;
    let n = 4000;
    let h = (d - lo) / n as f64;
    let mut sum = f(lo) + f(d);
    for k in 1..n {
        sum += f(lo + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    sum * h / 3.0
}

/// Total energy (kinetic + gravity + torsion + contact spring) on a flat road.
pub fn energy(v: &Vehicle, x: &[f64], values: &[(&str, f64)]) -> Result<f64, Box<dyn std::error::Error>> {
    let mut at: Vec<(Expr, f64)> = values.iter().map(|(n, val)| (Expr::symbol(n), *val)).collect();
    for (k, s) in v.eq.q.iter().chain(&v.eq.p).enumerate() {
        at.push((*s, x[k]));
    }
    let get = |n: &str| values.iter().find(|(m, _)| *m == n).map(|p| p.1).unwrap_or(f64::NAN);
    let mut e = v.eq.kinetic_energy.eval(&at)? + v.eq.potential_energy.eval(&at)?;
    for z in &v.wheel_z {
        e += contact_potential(get("r_w") - z.eval(&at)?, get("k_c"), get("eps_c"));
    }
    Ok(e)
}

/// Relative energy drift over `tf` s from `x0` displaced, with c_c = 0, flat road.
pub fn energy_drift(v: &Vehicle, x0: &[f64], tf: f64, rtol: f64) -> Result<f64, Box<dyn std::error::Error>> {
    let over = [("c_c", 0.0), ("X0", -1.0e3)];
    let mut sys = CompiledModel::new(&v.ode, false)?.bind(&[], &parameters(v, &over)?)?;
    let opts = SolverOptions { rtol, atol: rtol * 1e-3, ..SolverOptions::default() };
    let tr = simulate(&mut sys, Method::Dopri5, 0.0, x0, tf, &opts, None)?;
    let mut values: Vec<(&str, f64)> = TRACKED_VEHICLE_VALUES.to_vec();
    values.retain(|(n, _)| *n != "c_c");
    values.push(("c_c", 0.0));
    let e0 = energy(v, x0, &values)?;
    let mut worst = 0.0f64;
    for k in 0..tr.len() {
        let x = tr.state(k).ok_or("missing state")?;
        worst = worst.max((energy(v, x, &values)? - e0).abs());
    }
    Ok(worst / e0.abs())
}

/// The compiled system placing the front wheel 5 m before the bump, and the flat-ground
/// equilibrium to start from.
pub fn bump_setup(v: &Vehicle) -> Result<(ModelSystem, Vec<f64>), Box<dyn std::error::Error>> {
    let n = v.eq.q.len();
    let compiled = CompiledModel::new(&v.ode, false)?;
    let mut flat = compiled.bind(&[], &parameters(v, &[])?)?;
    let x0 = equilibrium(&mut flat, n)?;
    let mut at: Vec<(Expr, f64)> = v.eq.q.iter().zip(&x0).map(|(s, x)| (*s, *x)).collect();
    at.extend(TRACKED_VEHICLE_VALUES.iter().map(|(s, x)| (Expr::symbol(s), *x)));
    let front = v.front_x.eval(&at)?;
    // At t = 0 the front wheel's terrain argument is x_w + X0 = BUMP.0 − 5.
    let shift = BUMP.0 - 5.0 - front;
    let sys = compiled.bind(&[], &parameters(v, &[("X0", shift)])?)?;
    Ok((sys, x0))
}

/// The 4 s bump crossing from equilibrium with the front wheel 5 m before the bump: the
/// trajectory and the peak pitch rate |wth|.
pub fn bump_run(
    v: &Vehicle,
    rtol: f64,
) -> Result<(poincare_model::Trajectory, f64), Box<dyn std::error::Error>> {
    let (mut sys, x0) = bump_setup(v)?;
    let opts = SolverOptions { rtol, atol: rtol * 1e-3, ..SolverOptions::default() };
    let tr = simulate(&mut sys, Method::Dopri5, 0.0, &x0, 4.0, &opts, None)?;
    let wth = tr.column("wth").ok_or("no wth")?;
    let peak = wth.iter().fold(0.0f64, |m, w| m.max(w.abs()));
    Ok((tr, peak))
}

/// Plots of the bump crossing, each as PNG and SVG in `dir`: hull bounce, pitch and roll, the
/// ten arm angles, and the pitch rate whose peak is the reported result.
pub fn write_plots(
    tr: &poincare_model::Trajectory,
    dir: &Path,
    peak: f64,
) -> Result<Vec<std::path::PathBuf>, Box<dyn std::error::Error>> {
    let arms: Vec<String> = (1..=10).map(|i| format!("a{i}")).collect();
    let arm_refs: Vec<&str> = arms.iter().map(String::as_str).collect();
    let pitch_title = format!("Pitch rate over the bump (peak |wth| = {peak:.4} rad/s)");
    let plots: [(&str, Vec<&str>, &str, &str); 4] = [
        ("hull_bounce", vec!["zh"], "Hull bounce zh", "m"),
        ("hull_pitch_roll", vec!["th", "ph"], "Hull pitch th and roll ph", "rad"),
        ("arm_angles", arm_refs, "Road-arm angles a1..a10", "rad"),
        ("pitch_rate", vec!["wth"], &pitch_title, "rad/s"),
    ];
    let mut written = Vec::new();
    for (name, vars, title, unit) in &plots {
        for ext in ["png", "svg"] {
            let path = dir.join(format!("{name}.{ext}"));
            tr.plot_with(vars, &path, (1000, 560), Some(title), Some(unit))?;
            written.push(path);
        }
    }
    Ok(written)
}

#[allow(dead_code)]
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let t0 = std::time::Instant::now();
    let v = vehicle()?;
    println!("derived in {:.3} s", t0.elapsed().as_secs_f64());
    let t1 = std::time::Instant::now();
    let (tr, peak) = bump_run(&v, 1e-6)?;
    let tf = tr.last().ok_or("empty")?.0;
    println!(
        "bump run: reached t = {tf:.3} s in {:.3} s ({} outputs); peak pitch rate {peak:.4} rad/s",
        t1.elapsed().as_secs_f64(),
        tr.len()
    );
    let dir = Path::new("target/tracked_vehicle");
    std::fs::create_dir_all(dir)?;
    tr.write(&dir.join("bump_run.csv"))?;
    println!("wrote {}", dir.join("bump_run.csv").display());
    for path in write_plots(&tr, dir, peak)? {
        println!("wrote {}", path.display());
    }
    let x0 = tr.state(0).ok_or("empty")?.to_vec();
    let mut kicked = x0.clone();
    kicked[13] = 0.3; // hull bounce velocity
    kicked[14] = 0.1; // pitch rate
    let drift = energy_drift(&v, &kicked, 1.0, 1e-9)?;
    println!("energy drift (c_c = 0, flat, rtol 1e-9, 1 s): {drift:.3e}");
    Ok(())
}
