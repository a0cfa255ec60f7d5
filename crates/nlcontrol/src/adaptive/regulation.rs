//! Approximate adaptive regulation: the regulation version of the paper's
//! `ApproximateAdaptiveTracking` (its reference [10] treats tracking and regulation), which
//! drives the outputs to zero and, unlike tracking, accepts parameters that enter the system in
//! any smooth way. The algorithm is described in the docs of [`crate::adaptive`].

use nalgebra::Complex;
use poincare_cas::{Expr, Matrix};
use serde::{Deserialize, Serialize};

use crate::adaptive::approximate::{ErrorObserver, NeglectedTerm, error_observer, robust_chain};
use crate::adaptive::reference::TrackingLaw;
use crate::adaptive::tracking::{Gain, fresh, output_dynamics, rows, symbolic_law};
use crate::design::PseudoInverse;
use crate::error::NlError;
use crate::system::System;
use crate::zero_test::{Generic, ZeroTest};

const METHOD: &str = "approximate adaptive regulation";

/// The approximate adaptive regulation design. Every expression is in the states `x`, the
/// estimates `θ̂` and (for the regressor and the update law, when `D` depends on the
/// parameters) the inputs `u`; the observer also in its states `Ê`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct ApproximateAdaptiveRegulation {
    /// The robust relative degree.
    pub r: Vec<usize>,
    /// The terms the robust relative degree neglected.
    pub neglected: Vec<NeglectedTerm>,
    /// The system's uncertain parameters `θ`.
    pub parameters: Vec<Expr>,
    /// Their estimates `θ̂` (symbols), one per parameter.
    pub estimates: Vec<Expr>,
    /// `D(x, θ̂)`, one row per output.
    pub D: Matrix,
    /// `c(x, θ̂)`.
    pub c: Vec<Expr>,
    /// The regressor `Φ_ik = ∂(c_i + D_i u)/∂θ_k` at `θ = θ̂`, so that
    /// `y^(r) = c(x, θ̂) + D(x, θ̂) u + Φ θ̃ + O(|θ̃|²)`.
    pub regressor: Matrix,
    /// `e_i^(j) = y_i^(j)(x, θ̂)`, `j = 0..r_i−1` (the outputs and their derivatives; the
    /// reference is zero).
    pub errors: Vec<Vec<Expr>>,
    /// Error-dynamics gains `k_ij` from the poles.
    pub gains: Vec<Vec<f64>>,
    /// The new inputs `v_i = −Σ_j k_ij e_i^(j)`.
    pub v: Vec<Expr>,
    /// Adaptation gains `Γ`.
    pub gamma: Vec<f64>,
    /// The update law `θ̂' = Γ Φᵀ s`, `s_i = (P_o,i (E_i − Ê_i))_{r_i}`.
    pub update: Vec<Expr>,
    /// Observer states `Ê_i,j` (estimates of `e_i^(j)`).
    pub observer_states: Vec<Vec<Expr>>,
    /// Their dynamics `Ê' = A Ê + L (E − Ê)`.
    pub observer: Vec<Vec<Expr>>,
    /// Characteristic gains of the observer error dynamics `A − L`.
    pub observer_gains: Vec<Vec<f64>>,
    /// Lyapunov matrices of `A − L`.
    pub observer_lyapunov: Vec<Vec<Vec<f64>>>,
    /// How the inverse of `D` enters the law.
    pub inverse: PseudoInverse,
    /// `u = D⁺ (v − c)` when formed symbolically.
    pub law: Option<Vec<Expr>>,
    /// The zero test that decided.
    pub zero_test: String,
}

/// The approximate adaptive regulation design (the regulation version of the paper's
/// `ApproximateAdaptiveTracking[sys, poles, observerpoles, UpdateLawGain]`), at the operating
/// point `point` (states not listed are 0) where small decoupling terms are recognized.
///
/// The chain of output derivatives is the robust one of approximate tracking; the law is
/// `u = D(x, θ̂)⁺ (v − c(x, θ̂))` with `v_i = −Σ_j k_ij y_i^(j)(x, θ̂)`. The parameters need not
/// enter linearly or polynomially: their estimates enter `c`, `D` and the lower derivatives as
/// they are, and the update `θ̂' = Γ Φᵀ s` uses the sensitivity `Φ = ∂(c + D u)/∂θ` at `θ̂`
/// (the linear term of the mismatch `c(θ) + D(θ) u − c(θ̂) − D(θ̂) u`), driven by the observer
/// of the error dynamics as in approximate tracking.
///
/// # Errors
/// [`NlError::NotApplicable`] for a system without uncertain parameters, more outputs than
/// inputs or unstable poles; [`NlError::NoRelativeDegree`] when every decoupling row within `n`
/// derivatives vanishes at the operating point; [`NlError::SingularDecoupling`];
/// [`NlError::Dimension`] for poles or gains of the wrong size.
///
/// # Example
/// ```
/// use poincare_cas::Expr;
/// use poincare_nlcontrol::make_system;
/// use poincare_nlcontrol::adaptive::{approximate_adaptive_regulation, real_poles};
/// // x1' = x2, x2' = u/(1 + th) + sin(th) x1: th enters neither linearly nor polynomially.
/// let [x1, x2, u, th] = ["x1", "x2", "u", "th"].map(Expr::symbol);
/// let sys = make_system().states(&[x1, x2]).inputs(&[u]).parameters(&[th])
///     .full_f(&[x2, u / (1 + th) + th.sin() * x1]).h(&[x1]).build().unwrap();
/// let d = approximate_adaptive_regulation(&sys, &real_poles(&[vec![-1.0, -2.0]]),
///     &real_poles(&[vec![-4.0, -5.0]]), 1.0.into(), &[]).unwrap();
/// assert_eq!(d.r, vec![2]);
/// assert_eq!(d.estimates.len(), 1);
/// ```
pub fn approximate_adaptive_regulation(
    sys: &System,
    poles: &[Vec<Complex<f64>>],
    observer_poles: &[Vec<Complex<f64>>],
    gain: Gain,
    point: &[(Expr, f64)],
) -> Result<ApproximateAdaptiveRegulation, NlError> {
    design(sys, poles, observer_poles, &gain, point, &Generic::default())
}

/// The design with a borrowed zero test (what the plugin and
/// [`approximate_adaptive_regulation`] run).
pub(crate) fn design(
    sys: &System,
    poles: &[Vec<Complex<f64>>],
    observer_poles: &[Vec<Complex<f64>>],
    gain: &Gain,
    point: &[(Expr, f64)],
    zt: &dyn ZeroTest,
) -> Result<ApproximateAdaptiveRegulation, NlError> {
    let th = sys.theta();
    if th.is_empty() {
        return Err(NlError::NotApplicable {
            method: METHOD.into(),
            reason: "the system declares no uncertain parameters".into(),
        });
    }
    let (ch, neglected) = robust_chain(sys, point, zt, METHOD)?;
    let dyns = output_dynamics(sys, &ch.r, poles, "poles")?;
    let obs = output_dynamics(sys, &ch.r, observer_poles, "observer poles")?;
    let (p, q) = (ch.r.len(), th.len());
    let gamma = gain.resolve(q)?;
    let est = fresh(sys, |pfx| (1..=q).map(|k| format!("{pfx}{k}")).collect(), "thetabar");
    let to_est: Vec<(Expr, Expr)> = th.iter().copied().zip(est.iter().copied()).collect();
    let hat = |e: Expr| e.subs(&to_est);
    let c_true: Vec<Expr> = (0..p).map(|i| ch.derivs[i][ch.r[i]]).collect();
    let c: Vec<Expr> = c_true.iter().map(|&e| hat(e)).collect();
    let d_hat = ch.d.subs(&to_est);
    let du = ch.d.mul_vec(sys.u())?;
    let regressor = Matrix::from_fn(p, q, |i, k| hat((c_true[i] + du[i]).diff(th[k])));
    let errors: Vec<Vec<Expr>> =
        (0..p).map(|i| ch.derivs[i][..ch.r[i]].iter().map(|&e| hat(e)).collect()).collect();
    let v: Vec<Expr> = (0..p)
        .map(|i| -Expr::add_all(errors[i].iter().zip(&dyns[i].gains).map(|(&e, &k)| Expr::float(k) * e)))
        .collect();
    let r = ch.r.clone();
    let ErrorObserver { states: observer_states, dynamics: observer, s } =
        error_observer(sys, &r, &errors, &dyns, &obs);
    let update: Vec<Expr> = (0..q)
        .map(|k| Expr::float(gamma[k]) * Expr::add_all((0..p).map(|i| regressor[(i, k)] * s[i])))
        .collect();
    let (inverse, law) = symbolic_law(&d_hat, &c, &v, zt)?;
    Ok(ApproximateAdaptiveRegulation {
        r,
        neglected,
        parameters: th.to_vec(),
        estimates: est,
        D: d_hat,
        c,
        regressor,
        errors,
        gains: dyns.iter().map(|d| d.gains.clone()).collect(),
        v,
        gamma,
        update,
        observer_states,
        observer,
        observer_gains: obs.iter().map(|o| o.gains.clone()).collect(),
        observer_lyapunov: obs.iter().map(|o| rows(&o.p)).collect(),
        inverse,
        law,
        zero_test: zt.name().into(),
    })
}

impl ApproximateAdaptiveRegulation {
    /// The law for a closed-loop simulation: `u = decoupling⁺ (reference − drift)`, the extra
    /// states the parameter estimates followed by the observer states, with their dynamics in
    /// `update`.
    pub fn closed_loop_law(&self) -> TrackingLaw {
        let mut estimates = self.estimates.clone();
        estimates.extend(self.observer_states.iter().flatten());
        let mut update = self.update.clone();
        update.extend(self.observer.concat());
        TrackingLaw {
            estimates,
            decoupling: self.D.clone(),
            drift: self.c.clone(),
            reference: self.v.clone(),
            update,
            errors: self.errors.clone(),
        }
    }
}
