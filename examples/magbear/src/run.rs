//! The closed-loop run of the benchmark, its assessment, figures and the sweep of `p`.

use std::path::Path;

use poincare_cas::Expr;
use poincare_jit::ClosedLoop;
use poincare_model::{ClosedLoopSpec, Method, SolverOptions, Trajectory, simulate};
use poincare_nlcontrol::models::magbear::FLUX_EQ;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;

use crate::design::Design;
use crate::error::MagbearError;

/// Every `|y_i|` must be below this after [`CONVERGED_AFTER`] \[m\].
pub const OUTPUT_BOUND: f64 = 1.0e-6;

/// The time after which the outputs must stay within [`OUTPUT_BOUND`] \[s\].
pub const CONVERGED_AFTER: f64 = 0.05;

/// Half-width of the initial gaps of the figures and the sweep \[m\]: just under the nominal gap
/// `D0` = 0.5 mm, the paper's "initial errors on the order of the equilibrium gap length".
pub const FIGURE_GAP: f64 = 4.5e-4;

/// The spins of the figures \[rad/s\]: the paper's captions (1e5) and its MATLAB rules (1e4).
pub const FIGURE_SPINS: [f64; 2] = [1.0e5, 1.0e4];

/// The spins of the sweep \[rad/s\].
pub const SWEEP: [f64; 9] =
    [10.0, 31.6227766, 100.0, 316.227766, 1.0e3, 3.16227766e3, 1.0e4, 3.16227766e4, 1.0e5];

/// Settings of one closed-loop run (the benchmark's by default).
#[derive(Clone, Debug, PartialEq)]
pub struct RunOptions {
    /// True spin `p`.
    pub p: f64,
    /// Seed of the random initial gaps.
    pub seed: u64,
    /// Half-width of the uniform initial gaps \[m\].
    pub gap: f64,
    /// Initial estimates relative to the truth (`θ̂(0) = factor · θ`).
    pub estimate_factor: f64,
    /// End time \[s\].
    pub tf: f64,
    /// Relative and absolute tolerance.
    pub tol: f64,
    /// The integrator.
    pub method: Method,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            p: 1.0e4,
            seed: 1,
            gap: 1.0e-4,
            estimate_factor: 1.1,
            tf: 1.0,
            tol: 1.0e-7,
            method: Method::Dopri5,
        }
    }
}

impl RunOptions {
    /// The run of the paper's Figs. 10 and 11 for the spin `p`: initial gaps uniform in
    /// ±[`FIGURE_GAP`], the rest as the benchmark ([`RunOptions::default`]).
    pub fn figure(p: f64) -> RunOptions {
        RunOptions { p, gap: FIGURE_GAP, ..RunOptions::default() }
    }
}

/// The closed loop for the true spin `p`: plant `f + g u`, law `u = D⁺(v − c)`, update `θ̂'`.
pub fn closed_loop_spec(d: &Design, p: f64) -> ClosedLoopSpec {
    ClosedLoopSpec {
        time: d.time,
        states: d.system.x().to_vec(),
        estimates: d.law.estimates.clone(),
        inputs: d.system.u().to_vec(),
        parameters: vec![(Expr::symbol("p"), p)],
        plant: d.system.rhs(),
        decoupling: d.law.decoupling.clone(),
        drift: d.law.drift.clone(),
        reference: d.law.reference.clone(),
        update: d.law.update.clone(),
    }
}

/// The compiled closed loop.
///
/// # Errors
/// Compilation errors.
pub fn closed_loop(d: &Design, p: f64) -> Result<ClosedLoop, MagbearError> {
    Ok(ClosedLoop::new(&closed_loop_spec(d, p))?)
}

/// The initial state `[x; θ̂]`: gaps uniform in `±gap` (seeded), rates 0, fluxes at the
/// equilibrium, `θ̂(0) = factor · (p, p²)`.
///
/// # Errors
/// [`MagbearError::Design`] if the unknowns cannot be evaluated.
pub fn initial_state(d: &Design, o: &RunOptions) -> Result<Vec<f64>, MagbearError> {
    let mut rng = StdRng::seed_from_u64(o.seed);
    let mut x: Vec<f64> = (0..5).map(|_| rng.random_range(-o.gap..=o.gap)).collect();
    x.extend([0.0; 5]);
    x.extend(FLUX_EQ);
    x.extend(d.tracking.theta_values(&[o.p])?.iter().map(|t| o.estimate_factor * t));
    Ok(x)
}

/// Integrates the closed loop over `[0, tf]`.
///
/// # Errors
/// Compilation and solver failures.
pub fn simulate_bearing(d: &Design, o: &RunOptions) -> Result<Trajectory, MagbearError> {
    let mut cl = closed_loop(d, o.p)?;
    let x0 = initial_state(d, o)?;
    let opts = SolverOptions { rtol: o.tol, atol: o.tol, ..SolverOptions::default() };
    Ok(simulate(&mut cl, o.method, 0.0, &x0, o.tf, &opts, None)?)
}

/// The benchmark's "must show" list, measured on a trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct Verdict {
    /// The spin.
    pub p: f64,
    /// `max |y_i|` over `t ≥` [`CONVERGED_AFTER`].
    pub max_output_after: f64,
    /// `max |y_i(0)|`.
    pub max_output_initial: f64,
    /// Largest `|θ̂_k(t) / θ_k − 1|` over the run.
    pub max_estimate_error: f64,
    /// Smallest flux over the run \[Wb\].
    pub min_flux: f64,
    /// The first recorded time after which every `|y_i|` stays below [`OUTPUT_BOUND`] (`None`
    /// if the outputs end above it).
    pub settled_at: Option<f64>,
    /// Accepted steps.
    pub steps: usize,
}

impl Verdict {
    /// Whether all three conditions hold (outputs converged and stay, estimates bounded by ten
    /// times the truth, fluxes positive).
    pub fn passed(&self) -> bool {
        self.max_output_after < OUTPUT_BOUND && self.max_estimate_error < 10.0 && self.min_flux > 0.0
    }

    /// One line: the verdict and the figures behind it.
    pub fn line(&self) -> String {
        format!(
            "p = {:>9.3e}: {} (max |y| after {CONVERGED_AFTER} s = {:.2e} m from {:.2e} m; below {OUTPUT_BOUND:e} m from t = {}; max |θ̂/θ − 1| = {:.3}; min flux = {:.6} Wb; {} steps)",
            self.p,
            if self.passed() { "tracks" } else { "FAILS" },
            self.max_output_after,
            self.max_output_initial,
            self.settled_at.map_or("never".to_string(), |t| format!("{:.1} ms", t * 1e3)),
            self.max_estimate_error,
            self.min_flux,
            self.steps
        )
    }
}

/// Measures the must-show list on `tr` (true spin `p`).
///
/// # Errors
/// [`MagbearError::Design`] if the unknowns cannot be evaluated.
pub fn assess(d: &Design, tr: &Trajectory, p: f64) -> Result<Verdict, MagbearError> {
    let theta = d.tracking.theta_values(&[p])?;
    let (mut after, mut initial, mut est, mut flux) = (0.0f64, 0.0f64, 0.0f64, f64::INFINITY);
    let mut settled_at = tr.times().first().copied();
    for (k, &t) in tr.times().iter().enumerate() {
        let z = tr.state(k).unwrap_or(&[]);
        let ymax = z[..5].iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if k == 0 {
            initial = ymax;
        }
        if ymax.is_nan() || ymax >= OUTPUT_BOUND {
            settled_at = tr.times().get(k + 1).copied();
        }
        if t >= CONVERGED_AFTER {
            after = after.max(ymax);
        }
        flux = z[10..18].iter().fold(flux, |a, &v| a.min(v));
        for (j, th) in theta.iter().enumerate() {
            est = est.max((z[18 + j] / th - 1.0).abs());
        }
    }
    Ok(Verdict {
        p,
        max_output_after: after,
        max_output_initial: initial,
        max_estimate_error: est,
        min_flux: flux,
        settled_at,
        steps: tr.stats.steps,
    })
}

/// Writes the figures like the paper's Figs. 10 and 11 into `dir` as PNG and SVG:
/// `gaps_p<p>.*` (x1..x5 in m over the first 0.03 s) and `estimate_p<p>.*` (the change of θ̂1,
/// the estimate of `p`, since `t = 0`, over the run), `<p>` the run's spin as `1e5`, titled with it and the initial
/// parameter error from `o`; plus the trajectory as `closed_loop_p<p>.csv`.
///
/// # Errors
/// [`MagbearError::Io`] or plotting failures.
pub fn write_figures(
    d: &Design,
    o: &RunOptions,
    tr: &Trajectory,
    dir: &Path,
) -> Result<Vec<String>, MagbearError> {
    std::fs::create_dir_all(dir).map_err(|e| MagbearError::Io { path: dir.to_path_buf(), source: e })?;
    let early = window(tr, 0.03);
    let gaps = ["x1", "x2", "x3", "x4", "x5"];
    let est = d.law.estimates[0].to_string();
    let run =
        format!("p = {:e}, {}% initial parameter error", o.p, ((o.estimate_factor - 1.0) * 100.0).round());
    let gaps_title = format!("Gap deviations, {run}");
    let est_title = format!("Parameter update: estimate of p minus its initial value, {run}");
    // The update moves the estimate by parts per 1e5 of its value: plotted as the change since
    // t = 0, so that the axis can show it.
    let change = format!("{est} - {est}(0)");
    let column =
        tr.column(&est).ok_or_else(|| MagbearError::Structure { what: format!("no column {est}") })?;
    let mut moved = Trajectory::new(vec![change.clone()]);
    for (&t, v) in tr.times().iter().zip(&column) {
        moved.push(t, &[v - column[0]]);
    }
    let mut written = Vec::new();
    for ext in ["png", "svg"] {
        let g = dir.join(format!("gaps_p{:e}.{ext}", o.p));
        early.plot_with(&gaps, &g, (900, 600), Some(&gaps_title), Some("m"))?;
        let e = dir.join(format!("estimate_p{:e}.{ext}", o.p));
        moved.plot_with(&[change.as_str()], &e, (900, 600), Some(&est_title), Some("rad/s"))?;
        written.extend([g.display().to_string(), e.display().to_string()]);
    }
    let csv = dir.join(format!("closed_loop_p{:e}.csv", o.p));
    tr.write(&csv)?;
    written.push(csv.display().to_string());
    Ok(written)
}

/// The part of `tr` with `t ≤ t_end`.
fn window(tr: &Trajectory, t_end: f64) -> Trajectory {
    let mut w = Trajectory::new(tr.names().to_vec());
    for (k, &t) in tr.times().iter().enumerate() {
        if t <= t_end {
            w.push(t, tr.state(k).unwrap_or(&[]));
        }
    }
    w
}

/// Runs the benchmark for every spin of `ps` in parallel (each case compiles its own closed
/// loop), returning the verdicts in order.
pub fn sweep(d: &Design, ps: &[f64], base: &RunOptions) -> Vec<Result<Verdict, MagbearError>> {
    ps.par_iter()
        .map(|&p| {
            let o = RunOptions { p, ..base.clone() };
            let tr = simulate_bearing(d, &o)?;
            assess(d, &tr, p)
        })
        .collect()
}
