//! The identification experiment: the spin `p` estimated to within a fraction of a percent.
//!
//! Under regulation (`y_d ≡ 0`) the adaptive tracking law drives every output and its
//! derivatives to zero, and with them the rates `x6..x9` that carry `p` into the model (the
//! gyroscopic terms `± p Jx/(2Jy)(x8 − x9)`, `± p Jx/(2Jy)(x6 − x7)`): the regressor vanishes
//! on the zero-output manifold, nothing is persistently exciting, and no update law can tell the
//! true `p` from the estimate. This experiment supplies the excitation and an estimator whose
//! error converges:
//!
//! * the reference is a conical whirl of the rotor's axis on the tilt outputs, `y_d =
//!   ρ(t) a (sin ωt, −sin ωt, cos ωt, −cos ωt, 0)` with the ramp `ρ = (1 − e^{−t/τ})³` (so
//!   that `y_d` and its derivatives start at zero), which keeps the tilt rates, and so the
//!   regressor, away from zero;
//! * the estimate comes from a series–parallel identifier on the four equations in which `p`
//!   appears, `x_i' = f_i(x, u) + F_i(x) p` (`F_i = ∂f_i/∂p`): `x̂_i' = f_i(x, u)|_{p = p̂} +
//!   L (x_i − x̂_i)`, `p̂' = γ Σ_i F_i (x_i − x̂_i)`. With `ε = x − x̂` and `p̃ = p − p̂`,
//!   `ε' = −L ε + F p̃`, and `V = ½|ε|² + p̃²/(2γ)` has `V' = −L |ε|² ≤ 0`; with `F`
//!   persistently exciting, `p̃ → 0` exponentially;
//! * the gain is scaled to the regressor: `γ = r L / ⟨|F|²⟩`, with `⟨|F|²⟩` the mean of
//!   `Σ F_i²` over one period of the steady reference (evaluated on the reference, not on the
//!   run), so that the averaged error decays at about the rate `r` whatever the amplitude and
//!   frequency of the excitation;
//! * the tracking law is the design's certainty-equivalence law `u = D⁺(v − c)` with every
//!   unknown monomial evaluated at the estimate (`θ̂ = (p̂, p̂²)`); the design's own update law
//!   is not used.
//!
//! The same identifier under regulation (same gain, `y_d ≡ 0`) is the control experiment. At
//! `p = 1e4` its estimate stays where it started. At `p = 1e5` the regulated loop with
//! `p̂ = 1.1 p` does not hold the equilibrium (it does with `p̂ = 1.05 p`, and at any
//! tolerance): a rounding-level tilt grows into a whirl of about 0.1 mm, which excites the
//! identifier until `p̂` is near `1.05 p`, where the whirl dies out and learning stops.

use std::path::Path;

use poincare_cas::{Expr, Matrix};
use poincare_jit::ClosedLoop;
use poincare_model::{ClosedLoopSpec, Method, OutputTimes, SolverOptions, Trajectory, simulate};
use poincare_nlcontrol::models::magbear::FLUX_EQ;

use crate::design::Design;
use crate::error::MagbearError;

/// The name of the estimate `p̂` in the closed loop's states.
pub const ESTIMATE: &str = "phat";

/// Settings of the identification experiment.
#[derive(Clone, Debug, PartialEq)]
pub struct IdentifyOptions {
    /// True spin `p` \[rad/s\].
    pub p: f64,
    /// Whirl amplitude `a` of each tilt output \[m\].
    pub amplitude: f64,
    /// Whirl frequency `ω` \[rad/s\].
    pub omega: f64,
    /// Time constant `τ` of the ramp-in of the reference \[s\].
    pub ramp: f64,
    /// Whether the reference excites (`false`: regulation, `y_d ≡ 0`, with the same gain).
    pub excite: bool,
    /// Observer gain `L` \[1/s\].
    pub observer_gain: f64,
    /// Requested convergence rate `r` of the estimate \[1/s\], which sets `γ = r L / ⟨|F|²⟩`.
    pub rate: f64,
    /// Initial estimate relative to the truth (`p̂(0) = factor · p`).
    pub estimate_factor: f64,
    /// End time \[s\].
    pub tf: f64,
    /// Relative tolerance (the absolute one is `1e-3` of it: the gaps are of order `1e-4` m).
    pub tol: f64,
    /// Number of equally spaced output intervals.
    pub samples: usize,
}

impl Default for IdentifyOptions {
    fn default() -> Self {
        IdentifyOptions {
            p: 1.0e5,
            amplitude: 1.0e-4,
            omega: 300.0,
            ramp: 0.02,
            excite: true,
            observer_gain: 1.0e3,
            rate: 10.0,
            estimate_factor: 1.1,
            tf: 1.0,
            tol: 1.0e-8,
            samples: 1000,
        }
    }
}

/// The tilt reference of `o` as expressions of `t`: `ρ(t) a (sin ωt, −sin ωt, cos ωt, −cos ωt,
/// 0)`, or zeros under regulation; `steady` leaves out the ramp.
pub fn reference(o: &IdentifyOptions, t: Expr, steady: bool) -> Vec<Expr> {
    if !o.excite {
        return vec![Expr::zero(); 5];
    }
    let ramp = if steady { Expr::one() } else { (1 - (Expr::float(-1.0 / o.ramp) * t).exp()).powi(3) };
    let wt = Expr::float(o.omega) * t;
    let s = Expr::float(o.amplitude) * ramp * wt.sin();
    let c = Expr::float(o.amplitude) * ramp * wt.cos();
    vec![s, -s, c, -c, Expr::zero()]
}

/// The regressor of the identifier: `(i, F_i = ∂f_i/∂p)` for every state equation in which `p`
/// appears.
pub fn regressor(d: &Design) -> Vec<(usize, Expr)> {
    let p = Expr::symbol("p");
    d.system.rhs().iter().enumerate().map(|(i, f)| (i, f.diff(p))).filter(|(_, g)| !g.is_zero()).collect()
}

/// `⟨|F|²⟩`: the mean of `Σ F_i²` over one period of the steady whirl, the rates `x6..x10` set
/// to the derivatives of the reference (the gaps to the reference itself; the regressor of the
/// bearing holds rates only). Zero under regulation.
///
/// # Errors
/// [`MagbearError::Cas`] when the regressor cannot be evaluated there.
pub fn regressor_power(d: &Design, o: &IdentifyOptions) -> Result<f64, MagbearError> {
    let t = d.time;
    let yd = reference(&IdentifyOptions { excite: true, ..o.clone() }, t, true);
    let x = d.system.x();
    let f = regressor(d);
    let n = 256;
    let period = 2.0 * std::f64::consts::PI / o.omega;
    let mut sum = 0.0;
    for k in 0..n {
        let tk = period * k as f64 / n as f64;
        let mut point = vec![(t, tk)];
        for (i, y) in yd.iter().enumerate() {
            point.push((x[i], y.eval(&[(t, tk)])?));
            point.push((x[5 + i], y.diff(t).eval(&[(t, tk)])?));
        }
        for (j, &flux) in FLUX_EQ.iter().enumerate() {
            point.push((x[10 + j], flux));
        }
        for (_, g) in &f {
            sum += g.eval(&point)?.powi(2);
        }
    }
    Ok(sum / n as f64)
}

/// The adaptation gain `γ = r L / ⟨|F|²⟩` of `o` (computed for the exciting reference, also
/// when `o` regulates, so that the two experiments share it).
///
/// # Errors
/// As [`regressor_power`]; [`MagbearError::Structure`] when the regressor vanishes on the
/// reference.
pub fn identifier_gain(d: &Design, o: &IdentifyOptions) -> Result<f64, MagbearError> {
    let power = regressor_power(d, o)?;
    if !(power > 0.0 && power.is_finite()) {
        return Err(MagbearError::Structure { what: format!("regressor power {power} on the reference") });
    }
    Ok(o.rate * o.observer_gain / power)
}

/// The closed loop of the experiment: plant, the design's law with `θ̂ = (p̂, p̂²)` and the
/// reference of `o`, the identifier's `p̂` and observer states `x̂_i` as its estimates.
///
/// # Errors
/// As [`identifier_gain`]; [`MagbearError::Design`] from substituting the reference.
pub fn identification_spec(d: &Design, o: &IdentifyOptions) -> Result<ClosedLoopSpec, MagbearError> {
    let t = d.time;
    let p = Expr::symbol("p");
    let phat = Expr::symbol(ESTIMATE);
    let law = d.tracking.with_reference(&reference(o, t, false), t)?;
    // Every unknown monomial θ_k(p) evaluated at p̂.
    let at_estimate: Vec<(Expr, Expr)> = d
        .tracking
        .estimates
        .iter()
        .zip(&d.tracking.theta)
        .map(|(&e, th)| (e, th.subs(&[(p, phat)])))
        .collect();
    let sub = |v: &[Expr]| poincare_cas::subs_all(v, &at_estimate);
    let dm = &law.decoupling;
    let decoupling = Matrix::new(dm.rows(), dm.cols(), sub(dm.as_slice()))?;
    let gamma = identifier_gain(d, o)?;
    let x = d.system.x();
    let rhs = d.system.rhs();
    let f = regressor(d);
    let observers: Vec<Expr> = f.iter().map(|(i, _)| Expr::symbol(&format!("xhat{}", i + 1))).collect();
    let mut estimates = vec![phat];
    estimates.extend(&observers);
    let innovation: Vec<Expr> = f.iter().zip(&observers).map(|((i, _), &xh)| x[*i] - xh).collect();
    let mut update =
        vec![Expr::float(gamma) * Expr::add_all(f.iter().zip(&innovation).map(|((_, g), &e)| *g * e))];
    for ((i, _), &e) in f.iter().zip(&innovation) {
        update.push(rhs[*i].subs(&[(p, phat)]) + Expr::float(o.observer_gain) * e);
    }
    Ok(ClosedLoopSpec {
        time: t,
        states: x.to_vec(),
        estimates,
        inputs: d.system.u().to_vec(),
        parameters: vec![(p, o.p)],
        plant: rhs,
        decoupling,
        drift: sub(&law.drift),
        reference: sub(&law.reference),
        update,
    })
}

/// Runs the experiment from the equilibrium (gaps and rates zero, fluxes at equilibrium,
/// `x̂ = x`, `p̂(0) = factor · p`), recorded at `samples + 1` equally spaced times.
///
/// # Errors
/// As [`identification_spec`]; compilation and solver failures.
pub fn simulate_identification(d: &Design, o: &IdentifyOptions) -> Result<Trajectory, MagbearError> {
    let spec = identification_spec(d, o)?;
    let mut cl = ClosedLoop::new(&spec)?;
    let mut z0 = vec![0.0; 10];
    z0.extend(FLUX_EQ);
    z0.push(o.estimate_factor * o.p);
    z0.extend(spec.estimates[1..].iter().map(|_| 0.0));
    let opts = SolverOptions {
        rtol: o.tol,
        atol: 1e-3 * o.tol,
        output: OutputTimes::linspace(0.0, o.tf, o.samples),
        ..SolverOptions::default()
    };
    Ok(simulate(&mut cl, Method::Dopri5, 0.0, &z0, o.tf, &opts, None)?)
}

/// What the experiment shows, measured on a trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct Identification {
    /// The spin.
    pub p: f64,
    /// Whether the reference excited.
    pub excite: bool,
    /// `|p̂(tf)/p − 1|`.
    pub final_error: f64,
    /// The first recorded time after which `|p̂/p − 1| < 1 %` holds to the end (`None` if it
    /// does not hold at the end).
    pub within_one_percent_after: Option<f64>,
    /// `max |y_i − y_d,i|` over `t ≥ 0.1` s \[m\].
    pub max_tracking_error: f64,
    /// Smallest flux over the run \[Wb\].
    pub min_flux: f64,
    /// Accepted steps.
    pub steps: usize,
}

impl Identification {
    /// One line: the figures of the run.
    pub fn line(&self) -> String {
        let after = match self.within_one_percent_after {
            Some(t) => format!("within 1 % from t = {t:.3} s"),
            None => "not within 1 % at the end".into(),
        };
        format!(
            "p = {:>9.3e}, {}: |p̂/p − 1| at the end = {:.2e} ({after}); max |y − y_d| after 0.1 s = {:.2e} m; min flux = {:.6} Wb; {} steps",
            self.p,
            if self.excite { "exciting whirl" } else { "regulation" },
            self.final_error,
            self.max_tracking_error,
            self.min_flux,
            self.steps
        )
    }
}

/// Measures [`Identification`] on `tr`, a run of [`simulate_identification`] with `o`.
///
/// # Errors
/// [`MagbearError::Structure`] when the trajectory lacks the estimate; [`MagbearError::Cas`]
/// when the reference cannot be evaluated.
pub fn assess_identification(
    d: &Design,
    o: &IdentifyOptions,
    tr: &Trajectory,
) -> Result<Identification, MagbearError> {
    let est = tr
        .column(ESTIMATE)
        .ok_or_else(|| MagbearError::Structure { what: format!("no column {ESTIMATE}") })?;
    let err: Vec<f64> = est.iter().map(|e| (e / o.p - 1.0).abs()).collect();
    let final_error = *err.last().unwrap_or(&f64::NAN);
    let within = match err.iter().rposition(|e| e.is_nan() || *e >= 0.01) {
        None => tr.times().first().copied(),
        Some(k) if k + 1 < err.len() => Some(tr.times()[k + 1]),
        Some(_) => None,
    };
    let yd = reference(o, d.time, false);
    let (mut track, mut flux) = (0.0f64, f64::INFINITY);
    for (k, &t) in tr.times().iter().enumerate() {
        let z = tr.state(k).unwrap_or(&[]);
        if t >= 0.1 {
            for (i, y) in yd.iter().enumerate() {
                track = track.max((z[i] - y.eval(&[(d.time, t)])?).abs());
            }
        }
        flux = z[10..18].iter().fold(flux, |a, &v| a.min(v));
    }
    Ok(Identification {
        p: o.p,
        excite: o.excite,
        final_error,
        within_one_percent_after: within,
        max_tracking_error: track,
        min_flux: flux,
        steps: tr.stats.steps,
    })
}

/// Writes `identification_p<p>.{png,svg}` into `dir`: the estimate over `p` against time for the exciting run
/// `excited` and the regulation run `regulated` (recorded at the same times), and the two
/// estimates as `identification_p<p>.csv`.
///
/// # Errors
/// [`MagbearError::Io`] or plotting failures; [`MagbearError::Structure`] when the runs were
/// not recorded at the same times.
pub fn write_identification_figure(
    p: f64,
    excited: &Trajectory,
    regulated: &Trajectory,
    dir: &Path,
) -> Result<Vec<String>, MagbearError> {
    std::fs::create_dir_all(dir).map_err(|e| MagbearError::Io { path: dir.to_path_buf(), source: e })?;
    if excited.times() != regulated.times() {
        return Err(MagbearError::Structure { what: "the two runs were recorded at different times".into() });
    }
    let missing = || MagbearError::Structure { what: format!("no column {ESTIMATE}") };
    let a = excited.column(ESTIMATE).ok_or_else(missing)?;
    let b = regulated.column(ESTIMATE).ok_or_else(missing)?;
    let names = ["estimate/p, exciting whirl", "estimate/p, regulation (y_d = 0)"];
    let mut both = Trajectory::new(names.iter().map(|s| s.to_string()).collect());
    for (k, &t) in excited.times().iter().enumerate() {
        both.push(t, &[a[k] / p, b[k] / p]);
    }
    let stem = format!("identification_p{p:e}");
    let title = format!("Estimate of the spin, p = {p:e}, 10% initial error");
    let mut written = Vec::new();
    for ext in ["png", "svg"] {
        let f = dir.join(format!("{stem}.{ext}"));
        both.plot_with(&names, &f, (900, 600), Some(&title), None)?;
        written.push(f.display().to_string());
    }
    let csv = dir.join(format!("{stem}.csv"));
    both.write(&csv)?;
    written.push(csv.display().to_string());
    Ok(written)
}
