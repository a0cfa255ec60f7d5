//! Approximate adaptive tracking (the paper's `ApproximateAdaptiveTracking`): the adaptive design
//! on a robust relative degree, with an observer of the error dynamics driving the update. The
//! algorithm is described in the docs of [`crate::adaptive`].

use nalgebra::Complex;
use poincare_cas::{Expr, Matrix};
use serde::{Deserialize, Serialize};

use crate::adaptive::error_dynamics::ErrorDynamics;
use crate::adaptive::reference::{TrackingLaw, reference_rules};
use crate::adaptive::tracking::{
    AdaptiveTracking, Chain, Gain, build, fresh, last_row_times, output_dynamics, rows,
};
use crate::error::NlError;
use crate::relative_degree::{Decoupling, dependent_outputs};
use crate::system::System;
use crate::zero_test::{Generic, ZeroTest};

const METHOD: &str = "approximate adaptive tracking";

/// Options of [`approximate_adaptive_tracking`].
#[derive(Clone, Debug, Default)]
pub struct ApproximateOptions {
    /// The operating point `(state, value)` at which small decoupling terms are recognized;
    /// states not listed are 0.
    pub point: Vec<(Expr, f64)>,
    /// Print a summary to standard output.
    pub screen_output: bool,
    /// The zero test (generic when `None`).
    pub zero_test: Option<Box<dyn ZeroTest>>,
}

/// A decoupling row neglected by the robust relative degree.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NeglectedTerm {
    /// The output.
    pub output: String,
    /// The derivative order `k` at which `L_g L_f^{k−1} h · u` was dropped.
    pub derivative: usize,
    /// The neglected row `L_g L_f^{k−1} h`.
    pub row: Vec<Expr>,
}

/// The approximate adaptive design.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ApproximateAdaptiveTracking {
    /// The adaptive design on the approximate chain; its `update` is the observer-driven law.
    pub tracking: AdaptiveTracking,
    /// The terms the robust relative degree neglected.
    pub neglected: Vec<NeglectedTerm>,
    /// Observer states `Ê_i,j` (estimates of `e_i^(j)`).
    pub observer_states: Vec<Vec<Expr>>,
    /// Their dynamics `Ê' = A Ê + L (E − Ê)`.
    pub observer: Vec<Vec<Expr>>,
    /// Characteristic gains of the observer error dynamics `A − L`.
    pub observer_gains: Vec<Vec<f64>>,
    /// Lyapunov matrices of `A − L`.
    pub observer_lyapunov: Vec<Vec<Vec<f64>>>,
}

/// The approximate adaptive tracking design (the paper's
/// `ApproximateAdaptiveTracking[sys, poles, observerpoles, UpdateLawGain]`).
///
/// # Errors
/// As [`crate::adaptive::adaptive_tracking`]; [`NlError::NoRelativeDegree`] when every
/// decoupling row within `n` derivatives vanishes at the operating point.
///
/// # Example
/// ```
/// use poincare_cas::Expr;
/// use poincare_nlcontrol::make_system;
/// use poincare_nlcontrol::adaptive::{ApproximateOptions, approximate_adaptive_tracking, real_poles};
/// // y' = x2 + x1 x2 u: the input's coefficient x1 x2 vanishes at the origin and is neglected.
/// let [x1, x2, u, th] = ["x1", "x2", "u", "th"].map(Expr::symbol);
/// let sys = make_system().states(&[x1, x2]).inputs(&[u]).parameters(&[th])
///     .full_f(&[x2 + x1 * x2 * u, th * x1 + u]).h(&[x1]).build().unwrap();
/// let d = approximate_adaptive_tracking(&sys, &real_poles(&[vec![-1.0, -2.0]]), &real_poles(&[vec![-4.0, -5.0]]),
///     1.0.into(), ApproximateOptions::default()).unwrap();
/// assert_eq!(d.tracking.r, vec![2]);
/// assert_eq!(d.neglected.len(), 1);
/// ```
pub fn approximate_adaptive_tracking(
    sys: &System,
    poles: &[Vec<Complex<f64>>],
    observer_poles: &[Vec<Complex<f64>>],
    gain: Gain,
    opts: ApproximateOptions,
) -> Result<ApproximateAdaptiveTracking, NlError> {
    let generic = Generic::default();
    let zt: &dyn ZeroTest = opts.zero_test.as_deref().unwrap_or(&generic);
    let out = design(sys, poles, observer_poles, &gain, &opts.point, zt)?;
    if opts.screen_output {
        println!("approximate {}; neglected {} decoupling rows", out.tracking.summary(), out.neglected.len());
    }
    Ok(out)
}

/// The design with a borrowed zero test (what the plugin and
/// [`approximate_adaptive_tracking`] run).
pub(crate) fn design(
    sys: &System,
    poles: &[Vec<Complex<f64>>],
    observer_poles: &[Vec<Complex<f64>>],
    gain: &Gain,
    point: &[(Expr, f64)],
    zt: &dyn ZeroTest,
) -> Result<ApproximateAdaptiveTracking, NlError> {
    if sys.theta().is_empty() {
        return Err(NlError::NotApplicable {
            method: METHOD.into(),
            reason: "the system declares no uncertain parameters".into(),
        });
    }
    let (ch, neglected) = robust_chain(sys, point, zt, METHOD)?;
    let dyns = output_dynamics(sys, &ch.r, poles, "poles")?;
    let obs = output_dynamics(sys, &ch.r, observer_poles, "observer poles")?;
    let mut tracking = build(sys, ch, &dyns, gain, zt, METHOD)?;
    let r = tracking.r.clone();
    let ErrorObserver { states: observer_states, dynamics: observer, s } =
        error_observer(sys, &r, &tracking.errors, &dyns, &obs);
    tracking.update = (0..tracking.theta.len())
        .map(|k| {
            Expr::float(tracking.gamma[k])
                * Expr::add_all((0..r.len()).map(|i| tracking.regressor[(i, k)] * s[i]))
        })
        .collect();
    Ok(ApproximateAdaptiveTracking {
        tracking,
        neglected,
        observer_states,
        observer,
        observer_gains: obs.iter().map(|o| o.gains.clone()).collect(),
        observer_lyapunov: obs.iter().map(|o| rows(&o.p)).collect(),
    })
}

/// The error observer of the approximate designs: its states `Ê_i,j` (fresh `ehat<i>_<j>`),
/// their dynamics and the signals `s_i = (P_o,i (E_i − Ê_i))_{r_i}` that drive the update law.
pub(crate) struct ErrorObserver {
    pub states: Vec<Vec<Expr>>,
    pub dynamics: Vec<Vec<Expr>>,
    pub s: Vec<Expr>,
}

/// The [`ErrorObserver`] of the errors `e_i^(j)` under the error dynamics `dyns` and the
/// observer dynamics `obs`.
pub(crate) fn error_observer(
    sys: &System,
    r: &[usize],
    errors: &[Vec<Expr>],
    dyns: &[ErrorDynamics],
    obs: &[ErrorDynamics],
) -> ErrorObserver {
    let flat = fresh(
        sys,
        |p| {
            r.iter()
                .enumerate()
                .flat_map(|(i, &ri)| (0..ri).map(move |j| format!("{p}{}_{j}", i + 1)))
                .collect()
        },
        "ehat",
    );
    let mut it = flat.into_iter();
    let states: Vec<Vec<Expr>> = r.iter().map(|&ri| it.by_ref().take(ri).collect()).collect();
    let dynamics =
        (0..r.len()).map(|i| observer_dynamics(&errors[i], &states[i], &dyns[i], &obs[i])).collect();
    let s = (0..r.len())
        .map(|i| {
            let eps: Vec<Expr> = errors[i].iter().zip(&states[i]).map(|(&e, &h)| e - h).collect();
            last_row_times(&obs[i].p, &eps)
        })
        .collect();
    ErrorObserver { states, dynamics, s }
}

/// `Ê_j' = Ê_{j+1}` (`j < r−1`), `Ê_{r−1}' = −k·Ê + (k_o − k)·(E − Ê)`.
fn observer_dynamics(e: &[Expr], eh: &[Expr], d: &ErrorDynamics, o: &ErrorDynamics) -> Vec<Expr> {
    let r = e.len();
    let mut out: Vec<Expr> = (0..r - 1).map(|j| eh[j + 1]).collect();
    let last =
        Expr::add_all((0..r).map(|j| {
            Expr::float(-d.gains[j]) * eh[j] + Expr::float(o.gains[j] - d.gains[j]) * (e[j] - eh[j])
        }));
    out.push(last);
    out
}

/// The robust relative degree: rows that vanish at the operating point are neglected.
pub(crate) fn robust_chain(
    sys: &System,
    point: &[(Expr, f64)],
    zt: &dyn ZeroTest,
    method: &str,
) -> Result<(Chain, Vec<NeglectedTerm>), NlError> {
    let (p, m) = (sys.h().len(), sys.m());
    if p > m {
        return Err(NlError::NotApplicable {
            method: method.into(),
            reason: format!("{p} outputs but only {m} inputs"),
        });
    }
    let at_point: Vec<(Expr, Expr)> = sys
        .x()
        .iter()
        .map(|&x| {
            let v = point.iter().find(|(s, _)| *s == x).map_or(0.0, |&(_, v)| v);
            // An exact zero lets products with it vanish structurally.
            (x, if v == 0.0 { Expr::zero() } else { Expr::float(v) })
        })
        .collect();
    let mut neglected = Vec::new();
    let (mut r, mut derivs, mut d) = (Vec::new(), Vec::new(), Matrix::zeros(0, m));
    for (i, &h) in sys.h().iter().enumerate() {
        let mut chain = vec![h];
        let mut found = None;
        for k in 0..sys.n() {
            let psi = chain[k];
            let row = sys.lg_row(psi);
            let next = sys.lie_derivative(psi, 1);
            chain.push(next);
            if row.iter().all(|&e| zt.is_zero(e)) {
                continue;
            }
            let vanishes = row.iter().all(|&e| e.try_subs(&at_point).map(|v| zt.is_zero(v)).unwrap_or(false));
            if vanishes {
                neglected.push(NeglectedTerm { output: sys.y()[i].clone(), derivative: k + 1, row });
                continue;
            }
            found = Some((k + 1, row));
            break;
        }
        let (ri, row) =
            found.ok_or_else(|| NlError::NoRelativeDegree { output: sys.y()[i].clone(), bound: sys.n() })?;
        r.push(ri);
        derivs.push(chain);
        d = d.vstack(&Matrix::row(&row))?;
    }
    let rank = zt.rank(&d);
    if rank < p {
        let dec = Decoupling {
            r: r.clone(),
            D: d,
            c: derivs.iter().zip(&r).map(|(c, &ri): (&Vec<Expr>, &usize)| c[ri]).collect(),
            rank,
            zero_test: zt.name().into(),
        };
        return Err(NlError::SingularDecoupling {
            rank,
            outputs: p,
            involved: dependent_outputs(sys, &dec, zt),
        });
    }
    Ok((Chain { r, derivs, d }, neglected))
}

impl ApproximateAdaptiveTracking {
    /// The law with the reference `y_d(t)` substituted; the closed-loop extra states are the
    /// parameter estimates followed by the observer states.
    ///
    /// # Errors
    /// [`NlError::Dimension`] when `y_d` has not one entry per output.
    pub fn with_reference(&self, yd: &[Expr], t: Expr) -> Result<TrackingLaw, NlError> {
        let mut law = self.tracking.with_reference(yd, t)?;
        let rules = reference_rules(&self.tracking.y_desired, yd, t)?;
        law.estimates.extend(self.observer_states.iter().flatten());
        law.update.extend(poincare_cas::subs_all(&self.observer.concat(), &rules));
        Ok(law)
    }
}
