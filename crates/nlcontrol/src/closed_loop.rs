//! Closed loops of a system under a control law, ready for the JIT
//! ([`poincare_model::ClosedLoop`]) and the code generators (`poincare-codegen-c`,
//! `poincare-codegen-matlab`): [`closed_loop`] runs the law's design and returns the
//! [`ClosedLoopSpec`] `x' = f(x) + g(x) u`, `u = D⁺(v − c)`, `θ̂' = update` on `z = [x; θ̂]`.
//!
//! Every law is a decoupling law; they differ in the pieces:
//!
//! - [`ControlLaw::IoLinearize`]: `D`, `c` the decoupling matrix and drift of
//!   [`System::decoupling`], `v_i = y_d,i^(r_i) − Σ_j k_ij (L_f^j h_i − y_d,i^(j))` with `k_ij`
//!   the coefficients of `Π (s − p_k)` over output `i`'s `r_i` poles (real and negative: one
//!   group per output, all `Σ r_i` poles in one list split in order, or one list of `max r_i`
//!   poles of which each output takes the first `r_i`; other counts are errors); no estimates;
//! - [`ControlLaw::AdaptiveTracking`] and [`ControlLaw::ApproximateAdaptiveTracking`]: the
//!   design's `D(x, θ̂)`, `c(x, θ̂)` and `v` with the reference substituted
//!   ([`crate::adaptive::TrackingLaw`]); the estimates `θ̂` (then, for the approximate design,
//!   the observer states `Ê`) are the extra states, their update law the extra right-hand sides;
//! - [`ControlLaw::AdaptiveBackstepping`]: `D = β(x)` (the input coefficient of the last
//!   equation), `c = 0`, `v = α_n`, so that `u = α_n / β`; one estimate vector per step.

use nalgebra::Complex;
use poincare_cas::{Expr, Matrix};
use poincare_model::ClosedLoopSpec;

use crate::adaptive::{TrackingLaw, output_dynamics};
use crate::analysis::Analysis;
use crate::design::{DesignOptions, design_by_name};
use crate::error::NlError;
use crate::system::System;
use crate::zero_test::{Generic, ZeroTest};

/// The control laws that close a loop ([`closed_loop`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ControlLaw {
    /// Input–output linearization with poles placed on the tracking error (`io_linearize`).
    IoLinearize,
    /// Ghanadan–Blankenship adaptive tracking (`adaptive_tracking`).
    AdaptiveTracking,
    /// Adaptive tracking on a robust relative degree with an error observer
    /// (`approximate_adaptive_tracking`).
    ApproximateAdaptiveTracking,
    /// Kanellakopoulos–Kokotović–Morse adaptive backstepping (`adaptive_backstepping`).
    AdaptiveBackstepping,
    /// The regulation version of the approximate design, parameters estimated themselves
    /// (`approximate_adaptive_regulation`; references must be zero).
    ApproximateAdaptiveRegulation,
}

impl ControlLaw {
    /// Every law, in the order of [`ControlLaw::names`].
    pub const ALL: [ControlLaw; 5] = [
        ControlLaw::IoLinearize,
        ControlLaw::AdaptiveTracking,
        ControlLaw::ApproximateAdaptiveTracking,
        ControlLaw::AdaptiveBackstepping,
        ControlLaw::ApproximateAdaptiveRegulation,
    ];

    /// The law's name: that of its design method (`poincare control methods`).
    pub fn name(self) -> &'static str {
        match self {
            ControlLaw::IoLinearize => "io_linearize",
            ControlLaw::AdaptiveTracking => "adaptive_tracking",
            ControlLaw::ApproximateAdaptiveTracking => "approximate_adaptive_tracking",
            ControlLaw::AdaptiveBackstepping => "adaptive_backstepping",
            ControlLaw::ApproximateAdaptiveRegulation => "approximate_adaptive_regulation",
        }
    }

    /// The law of a name, `None` for a name that is none of [`ControlLaw::names`].
    ///
    /// # Example
    /// ```
    /// use poincare_nlcontrol::ControlLaw;
    /// assert_eq!(ControlLaw::from_name("adaptive_tracking"), Some(ControlLaw::AdaptiveTracking));
    /// assert_eq!(ControlLaw::from_name("lqr"), None);
    /// ```
    pub fn from_name(name: &str) -> Option<ControlLaw> {
        ControlLaw::ALL.into_iter().find(|l| l.name() == name)
    }

    /// The options of [`crate::LawOptions`] the law reads (`poles`, `observer_poles`, `gain`,
    /// `step_gains`); a run refuses the others rather than ignore them.
    pub fn reads(self) -> &'static [&'static str] {
        match self {
            ControlLaw::IoLinearize => &["poles"],
            ControlLaw::AdaptiveTracking => &["poles", "gain"],
            ControlLaw::ApproximateAdaptiveTracking | ControlLaw::ApproximateAdaptiveRegulation => {
                &["poles", "observer_poles", "gain"]
            }
            ControlLaw::AdaptiveBackstepping => &["step_gains", "gain"],
        }
    }

    /// The names of all laws.
    pub fn names() -> Vec<&'static str> {
        ControlLaw::ALL.iter().map(|l| l.name()).collect()
    }
}

impl std::fmt::Display for ControlLaw {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A system's closed loop under a control law (see [`closed_loop`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ClosedLoopDesign {
    /// The law.
    pub law: ControlLaw,
    /// The loop on `z = [x; θ̂]`: compile it with [`poincare_model::ClosedLoop::new`] or generate
    /// code for it.
    pub spec: ClosedLoopSpec,
    /// What each extra state of [`ClosedLoopSpec::estimates`] estimates: the unknown `θ_k` (a
    /// monomial of the parameters, such as `p^2`) for a parameter estimate, `None` for an
    /// observer state of the approximate design.
    pub estimated: Vec<Option<Expr>>,
}

impl ClosedLoopDesign {
    /// The initial state `[x(0); θ̂(0)]`: `x0` for the plant, then each estimate at the value
    /// given for its symbol in `estimates` (zero when not given).
    ///
    /// # Errors
    /// [`NlError::Dimension`] when `x0` has not one value per state, [`NlError::UnknownSymbol`]
    /// naming an entry of `estimates` that is no estimate of the loop.
    pub fn initial_state(&self, x0: &[f64], estimates: &[(Expr, f64)]) -> Result<Vec<f64>, NlError> {
        let n = self.spec.states.len();
        if x0.len() != n {
            return Err(NlError::Dimension {
                what: "initial plant state".into(),
                expected: n,
                got: x0.len(),
            });
        }
        let mut z = x0.to_vec();
        z.extend(std::iter::repeat_n(0.0, self.spec.estimates.len()));
        for (s, v) in estimates {
            let k =
                self.spec.estimates.iter().position(|e| e == s).ok_or_else(|| NlError::UnknownSymbol {
                    symbol: s.to_string(),
                    location: format!("initial estimates ({} has {})", self.law, names(&self.spec.estimates)),
                })?;
            z[n + k] = *v;
        }
        Ok(z)
    }
}

fn names(symbols: &[Expr]) -> String {
    if symbols.is_empty() {
        "none".into()
    } else {
        symbols.iter().map(Expr::to_string).collect::<Vec<_>>().join(", ")
    }
}

/// The closed loop of `sys` under `law`, with the options of `poincare control design`
/// (`opts.adaptive`: `poles`, `observer_poles`, `gain`, `step_gains`; `opts.point` for the
/// approximate design), the references `y_d,i(t)` of the outputs (expressions of `time` and
/// the parameters; an empty slice for all zero) and the values of the fixed parameters (the
/// plant's uncertain parameters at their true values and the constants), which the spec
/// carries. The zero test is [`Generic`].
///
/// The law's design runs as the design plugin of the same name ([`design_by_name`]) does, so
/// `poincare control design --method <law>` prints the symbolic pieces of the same loop.
///
/// # Errors
/// [`NlError::MissingOption`] naming an option the law needs and `opts` lacks,
/// [`NlError::InvalidOption`] for a pole of `io_linearize` that is not real and negative,
/// [`NlError::NotApplicable`] when the law does not fit the system (too few poles, a
/// decoupling matrix of deficient generic rank, a system outside the strict-feedback form, …),
/// [`NlError::Dimension`] for references of the wrong number, and every error of the design.
///
/// # Example
/// ```
/// use poincare_cas::Expr;
/// use poincare_model::InterpretedClosedLoop;
/// use poincare_model::{Method, SolverOptions, simulate};
/// use poincare_nlcontrol::{ControlLaw, DesignOptions, closed_loop, make_system};
/// use poincare_nlcontrol::adaptive::AdaptiveOptions;
///
/// // y'' = th x1² + u with th unknown (true value 0.5), y driven to 0.
/// let [x1, x2, u, th, t] = ["x1", "x2", "u", "th", "t"].map(Expr::symbol);
/// let sys = make_system().states(&[x1, x2]).inputs(&[u]).parameters(&[th])
///     .full_f(&[x2, th * x1.powi(2) + u]).h(&[x1]).build().unwrap();
/// let adaptive = AdaptiveOptions { poles: vec![vec![(-1.0).into(), (-2.0).into()]], gain: vec![5.0], ..Default::default() };
/// let opts = DesignOptions { adaptive, ..Default::default() };
/// let design = closed_loop(&sys, ControlLaw::AdaptiveTracking, &opts, &[], t, &[(th, 0.5)]).unwrap();
/// assert_eq!(design.spec.estimates, vec![Expr::symbol("thetabar1")]);
/// assert_eq!(design.estimated, vec![Some(th)]);
/// let mut cl = InterpretedClosedLoop::new(&design.spec).unwrap();
/// let z0 = design.initial_state(&[0.5, 0.0], &[]).unwrap();
/// let tr = simulate(&mut cl, Method::Dopri5, 0.0, &z0, 10.0, &SolverOptions::default(), None).unwrap();
/// assert!(tr.last().unwrap().1[0].abs() < 1e-3);
/// ```
pub fn closed_loop(
    sys: &System,
    law: ControlLaw,
    opts: &DesignOptions,
    references: &[Expr],
    time: Expr,
    parameters: &[(Expr, f64)],
) -> Result<ClosedLoopDesign, NlError> {
    let p = sys.h().len();
    let yd: Vec<Expr> = match references.len() {
        0 => vec![Expr::zero(); p],
        n if n == p => references.to_vec(),
        n => {
            return Err(NlError::Dimension {
                what: "references (one per output)".into(),
                expected: p,
                got: n,
            });
        }
    };
    let pieces = match law {
        ControlLaw::IoLinearize => io_linearizing(sys, opts, &yd, time)?,
        _ => adaptive(sys, law, opts, &yd, time)?,
    };
    Ok(ClosedLoopDesign {
        law,
        spec: ClosedLoopSpec {
            time,
            states: sys.x().to_vec(),
            estimates: pieces.law.estimates,
            inputs: sys.u().to_vec(),
            parameters: parameters.to_vec(),
            plant: sys.rhs(),
            decoupling: pieces.law.decoupling,
            drift: pieces.law.drift,
            reference: pieces.law.reference,
            update: pieces.law.update,
        },
        estimated: pieces.estimated,
    })
}

/// A law's pieces with what each estimate stands for.
struct Pieces {
    law: TrackingLaw,
    estimated: Vec<Option<Expr>>,
}

/// The input–output linearizing law (no estimates).
fn io_linearizing(sys: &System, opts: &DesignOptions, yd: &[Expr], t: Expr) -> Result<Pieces, NlError> {
    const LAW: &str = "io_linearize";
    let given = opts.adaptive.poles_for(LAW)?;
    for pole in given.iter().flatten() {
        if pole.im != 0.0 || !(pole.re.is_finite() && pole.re < 0.0) {
            let value =
                if pole.im == 0.0 { format!("{}", pole.re) } else { format!("{}{:+}i", pole.re, pole.im) };
            return Err(NlError::InvalidOption {
                option: "poles".into(),
                value,
                reason: "pole is not real and negative (the error dynamics would not decay)".into(),
            });
        }
    }
    let d = sys.decoupling(&Generic::default())?;
    let not_applicable = |reason: String| NlError::NotApplicable { method: LAW.into(), reason };
    if d.rank < d.r.len() {
        return Err(not_applicable(format!(
            "the decoupling matrix has generic rank {} for {} outputs: no static feedback decouples them (try \
             `poincare control design --method dynamic_extension` or `--method singh`)",
            d.rank,
            d.r.len()
        )));
    }
    // One group per output with r_i poles, all Σ r_i poles in one list (split in order), or one
    // list of max r_i poles that every output takes the first r_i of; anything else is an error
    // (no pole is silently left out).
    let max_r = d.r.iter().copied().max().unwrap_or(0);
    let total: usize = d.r.iter().sum();
    let groups: Vec<Vec<Complex<f64>>> = match given {
        [one] if d.r.len() > 1 && one.len() == max_r && one.len() != total => {
            d.r.iter().map(|&ri| one[..ri].to_vec()).collect()
        }
        _ => given.to_vec(),
    };
    let dynamics = output_dynamics(sys, &d.r, &groups, "poles")?;
    let reference =
        d.r.iter()
            .enumerate()
            .map(|(i, &r)| {
                let k = &dynamics[i].gains;
                let mut v = yd[i].diff_n(t, r);
                let mut phi = sys.h()[i];
                for (j, kj) in k.iter().enumerate() {
                    v = v - Expr::float(*kj) * (phi - yd[i].diff_n(t, j));
                    phi = sys.lie_derivative(phi, 1);
                }
                v
            })
            .collect();
    let law = TrackingLaw {
        estimates: Vec::new(),
        decoupling: d.D.clone(),
        drift: d.c.clone(),
        reference,
        update: Vec::new(),
        errors: Vec::new(),
    };
    Ok(Pieces { law, estimated: Vec::new() })
}

/// The adaptive laws: the design plugin of the law's name, then its pieces with the reference
/// substituted.
fn adaptive(
    sys: &System,
    law: ControlLaw,
    opts: &DesignOptions,
    yd: &[Expr],
    t: Expr,
) -> Result<Pieces, NlError> {
    let zt: &dyn ZeroTest = &Generic::default();
    let design = design_by_name(law.name())?;
    opts.check_own_options(Some(design))?;
    let analysis = design.run(sys, opts, zt)?;
    match analysis {
        Analysis::AdaptiveTracking(at) => {
            let estimated = at.theta.iter().map(|&th| Some(th)).collect();
            Ok(Pieces { law: at.with_reference(yd, t)?, estimated })
        }
        Analysis::ApproximateAdaptiveTracking(ap) => {
            let mut estimated: Vec<Option<Expr>> = ap.tracking.theta.iter().map(|&th| Some(th)).collect();
            estimated.extend(ap.observer_states.iter().flatten().map(|_| None));
            Ok(Pieces { law: ap.with_reference(yd, t)?, estimated })
        }
        Analysis::AdaptiveBackstepping(bs) => {
            // One output: y_r^(k) ↦ d^k y_d/dt^k.
            let mut rules = Vec::new();
            let mut d = yd[0];
            for &s in &bs.y_desired {
                rules.push((s, d));
                d = d.diff(t);
            }
            let sub = |v: &[Expr]| poincare_cas::subs_all(v, &rules);
            let n = sys.n();
            let alpha = bs.alpha.last().copied().unwrap_or_else(Expr::zero);
            // Each row of the estimates is one step's estimate of θ: θ repeats once per row.
            let estimated =
                (0..bs.estimates.rows()).flat_map(|_| bs.theta.iter().map(|&th| Some(th))).collect();
            let law = TrackingLaw {
                estimates: bs.estimates.as_slice().to_vec(),
                decoupling: Matrix::row(&[sys.g()[(n - 1, 0)]]),
                drift: vec![Expr::zero()],
                reference: sub(&[alpha]),
                update: sub(bs.update.as_slice()),
                errors: Vec::new(),
            };
            Ok(Pieces { law, estimated })
        }
        Analysis::ApproximateAdaptiveRegulation(ar) => {
            if let Some(y) = yd.iter().position(|r| !r.is_zero()) {
                return Err(NlError::NotApplicable {
                    method: law.name().into(),
                    reason: format!(
                        "a regulation law drives the outputs to 0; output {} has a reference",
                        sys.y()[y]
                    ),
                });
            }
            let mut estimated: Vec<Option<Expr>> = ar.parameters.iter().map(|&th| Some(th)).collect();
            estimated.extend(ar.observer_states.iter().flatten().map(|_| None));
            Ok(Pieces { law: ar.closed_loop_law(), estimated })
        }
        _ => Err(NlError::NotApplicable {
            method: law.name().into(),
            reason: "the design plugin of this name returned no adaptive control law".into(),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_law_has_a_name() {
        for law in ControlLaw::ALL {
            assert_eq!(ControlLaw::from_name(law.name()), Some(law));
        }
        assert_eq!(ControlLaw::names().len(), 5);
    }
}
