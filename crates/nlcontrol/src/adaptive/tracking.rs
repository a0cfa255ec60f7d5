//! Adaptive tracking after Ghanadan and Blankenship (the paper's `AdaptiveTracking`): a
//! certainty-equivalence decoupling law with a Lyapunov-based parameter update. See the module
//! docs of [`crate::adaptive`] for the algorithm.

use nalgebra::{Complex, DMatrix};
use poincare_cas::{Expr, Matrix};
use serde::{Deserialize, Serialize};

use crate::adaptive::error_dynamics::{ErrorDynamics, error_dynamics};
use crate::adaptive::parameters::{Monomial, Split, monomial_expr, split_monomials};
use crate::analysis::Analysis;
use crate::design::{PseudoInverse, SYMBOLIC_INVERSE_LIMIT};
use crate::error::NlError;
use crate::geometry::lie_derivatives;
use crate::relative_degree::{Decoupling, dependent_outputs};
use crate::system::System;
use crate::zero_test::{Generic, ZeroTest};

const METHOD: &str = "adaptive tracking";

/// The adaptation gain `Γ`: one value for every unknown, or one per unknown (in the order of
/// [`AdaptiveTracking::theta`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Gain {
    /// The same gain for all unknowns.
    Scalar(f64),
    /// The gain of each unknown.
    Vector(Vec<f64>),
}

impl From<f64> for Gain {
    fn from(g: f64) -> Gain {
        Gain::Scalar(g)
    }
}

impl From<Vec<f64>> for Gain {
    fn from(g: Vec<f64>) -> Gain {
        Gain::Vector(g)
    }
}

impl Gain {
    /// The gain of each of `q` unknowns.
    ///
    /// # Errors
    /// [`NlError::Dimension`] for a vector of the wrong length, [`NlError::NotApplicable`] for a
    /// gain that is not positive and finite.
    pub fn resolve(&self, q: usize) -> Result<Vec<f64>, NlError> {
        let g = match self {
            Gain::Scalar(g) => vec![*g; q],
            Gain::Vector(v) if v.len() == q => v.clone(),
            Gain::Vector(v) => {
                return Err(NlError::Dimension {
                    what: "adaptation gains (one per unknown)".into(),
                    expected: q,
                    got: v.len(),
                });
            }
        };
        if let Some(bad) = g.iter().find(|g| !(g.is_finite() && **g > 0.0)) {
            return Err(NlError::NotApplicable {
                method: METHOD.into(),
                reason: format!("adaptation gain {bad} is not positive"),
            });
        }
        Ok(g)
    }
}

/// What [`adaptive_tracking`] returns (the paper's `ReturnObject`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ReturnObject {
    /// The results only.
    #[default]
    Results,
    /// The system together with the results, which are also stored on it under
    /// [`STORED_AS`].
    System,
}

/// Options of [`adaptive_tracking`].
#[derive(Clone, Debug, Default)]
pub struct TrackingOptions {
    /// Print a summary (relative degree, unknowns, sizes) to standard output (the paper's
    /// `ScreenOutput`; off by default here).
    pub screen_output: bool,
    /// What to return.
    pub return_object: ReturnObject,
    /// The zero test deciding relative degrees and ranks (generic when `None`).
    pub zero_test: Option<Box<dyn ZeroTest>>,
}

/// The name under which [`ReturnObject::System`] and the `adaptive_tracking` design plugin store
/// the results on the system ([`System::get_results`]).
pub const STORED_AS: &str = "adaptive_tracking";

/// A system with the adaptive design attached.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AdaptiveSystem {
    /// The plant, with the results stored under [`STORED_AS`] (the paper's system with the
    /// results appended).
    pub system: System,
    /// The design.
    pub results: AdaptiveTracking,
}

/// The output of [`adaptive_tracking`], as chosen by [`TrackingOptions::return_object`].
#[derive(Clone, Debug, PartialEq)]
pub enum TrackingOutput {
    /// The results only.
    Results(Box<AdaptiveTracking>),
    /// The system with the results attached.
    System(Box<AdaptiveSystem>),
}

impl TrackingOutput {
    /// The design results, whichever form was returned.
    pub fn results(&self) -> &AdaptiveTracking {
        match self {
            TrackingOutput::Results(r) => r,
            TrackingOutput::System(s) => &s.results,
        }
    }
    /// The design results, by value.
    pub fn into_results(self) -> AdaptiveTracking {
        match self {
            TrackingOutput::Results(r) => *r,
            TrackingOutput::System(s) => s.results,
        }
    }
}

/// The adaptive tracking design in symbolic form: every expression is in the states `x`, the
/// estimates `θ̂`, the desired-output symbols `y_d` and (for the update law, when `D` depends on
/// the parameters) the inputs `u`. The pseudoinverse of `D` is left to run time unless `D` is
/// small ([`SYMBOLIC_INVERSE_LIMIT`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct AdaptiveTracking {
    /// Vector relative degree.
    pub r: Vec<usize>,
    /// The system's uncertain parameters.
    pub parameters: Vec<Expr>,
    /// The unknowns entering linearly: monomials in the parameters (`p`, `p^2`, …).
    pub theta: Vec<Expr>,
    /// Their estimates `θ̂` (symbols).
    pub estimates: Vec<Expr>,
    /// `D(x, θ̂)`, one row per output.
    pub D: Matrix,
    /// `c(x, θ̂) = c0(x) + W(x) θ̂`.
    pub c: Vec<Expr>,
    /// The parameter-free part `c0(x)`.
    pub c0: Vec<Expr>,
    /// The regressor of `c`: `W_ik = ∂c_i/∂θ_k`.
    pub W: Matrix,
    /// `∂D/∂θ_k` for every unknown (zero matrices when `D` is parameter-free).
    pub D_theta: Vec<Matrix>,
    /// The full regressor `Φ_ik = W_ik + (∂D/∂θ_k · u)_i`, so `y^(r) = c(x, θ̂) + D(x, θ̂) u + Φ θ̃`.
    pub regressor: Matrix,
    /// Desired-output symbols `y_d,i^(j)`, `j = 0..=r_i` (the paper's `outd`).
    pub y_desired: Vec<Vec<Expr>>,
    /// `y_i^(j)` in terms of `x` and `θ̂`, `j = 0..r_i−1` (the paper's `BuildSubRules`).
    pub y_derivatives: Vec<Vec<Expr>>,
    /// Tracking errors `e_i^(j) = y_i^(j) − y_d,i^(j)`, `j = 0..r_i−1`.
    pub errors: Vec<Vec<Expr>>,
    /// Error-dynamics gains `k_ij` from the poles.
    pub gains: Vec<Vec<f64>>,
    /// Lyapunov matrices `P_i` (row-major rows) of the companion matrices.
    pub lyapunov: Vec<Vec<Vec<f64>>>,
    /// The new inputs `v_i = y_d,i^(r_i) − Σ_j k_ij e_i^(j)`.
    pub v: Vec<Expr>,
    /// Adaptation gains `Γ`.
    pub gamma: Vec<f64>,
    /// The update law `θ̂' = Γ Φᵀ s`, `s_i = (P_i E_i)_{r_i} = b_iᵀ ∂V/∂E_i`.
    pub update: Vec<Expr>,
    /// How the inverse of `D` enters the law.
    pub inverse: PseudoInverse,
    /// `u = D⁺ (v − c)` when formed symbolically.
    pub law: Option<Vec<Expr>>,
    /// The zero test that decided.
    pub zero_test: String,
}

/// The adaptive tracking design (the paper's `AdaptiveTracking[sys, poles, adgain, opts]`).
///
/// `poles[i]` holds the `r_i` poles of output `i`'s error dynamics (or `poles` is a single list
/// of all `Σ r_i` poles, split over the outputs in order); `gain` is `Γ`.
///
/// # Errors
/// [`NlError::NoRelativeDegree`], [`NlError::SingularDecoupling`], [`NlError::Dimension`]
/// (poles or gains of the wrong size), [`NlError::NotApplicable`] for unstable poles, a
/// parameter that does not enter polynomially (naming the parameter and the term), more outputs
/// than inputs, or a system without uncertain parameters.
///
/// # Example
/// ```
/// use poincare_cas::Expr;
/// use poincare_nlcontrol::make_system;
/// use poincare_nlcontrol::adaptive::{TrackingOptions, adaptive_tracking, real_poles};
/// // y'' = θ x1² + u
/// let [x1, x2, u, th] = ["x1", "x2", "u", "th"].map(Expr::symbol);
/// let sys = make_system().states(&[x1, x2]).inputs(&[u]).parameters(&[th])
///     .full_f(&[x2, th * x1.powi(2) + u]).h(&[x1]).build().unwrap();
/// let out = adaptive_tracking(&sys, &real_poles(&[vec![-1.0, -2.0]]), 5.0.into(), TrackingOptions::default()).unwrap();
/// let at = out.results();
/// assert_eq!(at.theta, vec![th]);
/// assert_eq!(at.W[(0, 0)], x1.powi(2));
/// ```
pub fn adaptive_tracking(
    sys: &System,
    poles: &[Vec<Complex<f64>>],
    gain: Gain,
    opts: TrackingOptions,
) -> Result<TrackingOutput, NlError> {
    let generic = Generic::default();
    let zt: &dyn ZeroTest = opts.zero_test.as_deref().unwrap_or(&generic);
    let results = design(sys, poles, &gain, zt)?;
    if opts.screen_output {
        println!("{}", results.summary());
    }
    Ok(match opts.return_object {
        ReturnObject::Results => TrackingOutput::Results(Box::new(results)),
        ReturnObject::System => {
            let mut system = sys.clone();
            system.store(STORED_AS, Analysis::AdaptiveTracking(Box::new(results.clone())));
            TrackingOutput::System(Box::new(AdaptiveSystem { system, results }))
        }
    })
}

/// The output-derivative chain `L_f^j h_i`, `j = 0..=r_i`, with the decoupling matrix.
pub(crate) struct Chain {
    pub r: Vec<usize>,
    pub derivs: Vec<Vec<Expr>>,
    /// `D`, `p × m`: row `i` is `L_g L_f^{r_i − 1} h_i`.
    pub d: Matrix,
}

/// Relative degrees, derivative chains and the decoupling matrix, checked to have full row rank.
pub(crate) fn chain(sys: &System, zt: &dyn ZeroTest, method: &str) -> Result<Chain, NlError> {
    let (p, m) = (sys.h().len(), sys.m());
    if p > m {
        return Err(NlError::NotApplicable {
            method: method.into(),
            reason: format!("{p} outputs but only {m} inputs"),
        });
    }
    let rd = sys.vector_relative_degree(zt);
    let mut r = Vec::with_capacity(p);
    let mut derivs = Vec::with_capacity(p);
    let mut phis = Vec::with_capacity(p);
    for (i, d) in rd.degrees.iter().enumerate() {
        let ri = d.ok_or_else(|| NlError::NoRelativeDegree { output: sys.y()[i].clone(), bound: sys.n() })?;
        let ch = lie_derivatives(sys.f(), sys.h()[i], sys.x(), ri);
        phis.push(ch[ri - 1]);
        derivs.push(ch);
        r.push(ri);
    }
    let d = sys.lg_rows(&phis);
    let rank = zt.rank(&d);
    if rank < p {
        let dec = Decoupling {
            r: r.clone(),
            D: d,
            c: derivs.iter().zip(&r).map(|(ch, &ri)| ch[ri]).collect(),
            rank,
            zero_test: zt.name().into(),
        };
        return Err(NlError::SingularDecoupling {
            rank,
            outputs: p,
            involved: dependent_outputs(sys, &dec, zt),
        });
    }
    Ok(Chain { r, derivs, d })
}

/// Checks `poles` against the relative degrees and builds each output's error dynamics; a
/// single list of `Σ r_i` poles for several outputs is split over them in order.
pub(crate) fn output_dynamics(
    sys: &System,
    r: &[usize],
    poles: &[Vec<Complex<f64>>],
    what: &str,
) -> Result<Vec<ErrorDynamics>, NlError> {
    let total: usize = r.iter().sum();
    let split: Vec<Vec<Complex<f64>>>;
    let poles = if poles.len() == 1 && r.len() > 1 && poles[0].len() == total {
        let mut it = poles[0].iter().copied();
        split = r.iter().map(|&ri| it.by_ref().take(ri).collect()).collect();
        &split[..]
    } else {
        poles
    };
    if poles.len() != r.len() {
        return Err(NlError::Dimension {
            what: format!("{what} lists (one per output)"),
            expected: r.len(),
            got: poles.len(),
        });
    }
    r.iter()
        .zip(poles)
        .enumerate()
        .map(|(i, (&ri, pi))| {
            if pi.len() != ri {
                return Err(NlError::Dimension {
                    what: format!("{what} of output {} (its relative degree)", sys.y()[i]),
                    expected: ri,
                    got: pi.len(),
                });
            }
            error_dynamics(pi, &format!("output {}", sys.y()[i]))
        })
        .collect()
}

/// The unknowns: every non-constant monomial occurring in the splits, lowest degree first.
pub(crate) fn unknowns<'a>(splits: impl IntoIterator<Item = &'a Split>) -> Vec<Monomial> {
    let mut all: Vec<Monomial> =
        splits.into_iter().flat_map(|s| s.keys().cloned()).filter(|a| a.iter().any(|&k| k > 0)).collect();
    all.sort_by(|a, b| a.iter().sum::<u32>().cmp(&b.iter().sum::<u32>()).then(b.cmp(a)));
    all.dedup();
    all
}

/// `Σ_α coefficient_α · θ̂_α` (the constant term as is).
pub(crate) fn with_estimates(split: &Split, monos: &[Monomial], est: &[Expr]) -> Expr {
    Expr::add_all(split.iter().map(|(a, &c)| match monos.iter().position(|m| m == a) {
        Some(k) => c * est[k],
        None => c,
    }))
}

/// Symbols `prefix1, …` (or `prefix<i>_d<j>`) free of every system symbol.
pub(crate) fn fresh(sys: &System, names: impl Fn(&str) -> Vec<String>, prefix: &str) -> Vec<Expr> {
    let used: Vec<String> = sys
        .x()
        .iter()
        .chain(sys.u())
        .chain(sys.theta())
        .chain(sys.constants())
        .map(Expr::to_string)
        .collect();
    let mut p = prefix.to_string();
    loop {
        let cand = names(&p);
        if cand.iter().all(|c| !used.contains(c)) {
            return cand.iter().map(|n| Expr::symbol(n)).collect();
        }
        p.push('_');
    }
}

/// Desired-output symbols `yd<i>_d<j>`, `j = 0..=r_i`.
pub(crate) fn desired_symbols(sys: &System, r: &[usize]) -> Vec<Vec<Expr>> {
    let flat = fresh(
        sys,
        |p| {
            r.iter()
                .enumerate()
                .flat_map(|(i, &ri)| (0..=ri).map(move |j| format!("{p}{}_d{j}", i + 1)))
                .collect()
        },
        "yd",
    );
    let mut it = flat.into_iter();
    r.iter().map(|&ri| it.by_ref().take(ri + 1).collect()).collect()
}

/// The design with a borrowed zero test (what the plugin and [`adaptive_tracking`] run).
pub(crate) fn design(
    sys: &System,
    poles: &[Vec<Complex<f64>>],
    gain: &Gain,
    zt: &dyn ZeroTest,
) -> Result<AdaptiveTracking, NlError> {
    let th = sys.theta();
    if th.is_empty() {
        return Err(NlError::NotApplicable {
            method: METHOD.into(),
            reason: "the system declares no uncertain parameters".into(),
        });
    }
    let ch = chain(sys, zt, METHOD)?;
    let dyns = output_dynamics(sys, &ch.r, poles, "poles")?;
    build(sys, ch, &dyns, gain, zt, METHOD)
}

/// The design of the module docs (steps 1–4) on a given derivative chain.
pub(crate) fn build(
    sys: &System,
    ch: Chain,
    dyns: &[ErrorDynamics],
    gain: &Gain,
    zt: &dyn ZeroTest,
    method: &str,
) -> Result<AdaptiveTracking, NlError> {
    let th = sys.theta();
    let (p, m) = (ch.r.len(), sys.m());
    let mut c_split = Vec::with_capacity(p);
    let mut d_split = Vec::with_capacity(p * m);
    let mut y_split = Vec::new();
    for i in 0..p {
        let ri = ch.r[i];
        let name = &sys.y()[i];
        c_split.push(split_monomials(ch.derivs[i][ri], th, method, &format!("c of output {name}"))?);
        for (j, &d) in ch.d.row_vec(i).unwrap_or_default().iter().enumerate() {
            d_split.push(split_monomials(d, th, method, &format!("D[{i}][{j}]"))?);
        }
        for k in 0..ri {
            y_split.push(split_monomials(
                ch.derivs[i][k],
                th,
                method,
                &format!("derivative {k} of output {name}"),
            )?);
        }
    }
    let monos = unknowns(c_split.iter().chain(&d_split).chain(&y_split));
    let q = monos.len();
    let gamma = gain.resolve(q)?;
    let est = fresh(sys, |pfx| (1..=q).map(|k| format!("{pfx}{k}")).collect(), "thetabar");
    let coeff = |s: &Split, a: &Monomial| s.get(a).copied().unwrap_or(Expr::zero());
    let zero_mono = vec![0; th.len()];
    let c0: Vec<Expr> = c_split.iter().map(|s| coeff(s, &zero_mono)).collect();
    let W = Matrix::from_fn(p, q, |i, k| coeff(&c_split[i], &monos[k]));
    let D_theta: Vec<Matrix> =
        monos.iter().map(|a| Matrix::from_fn(p, m, |i, j| coeff(&d_split[i * m + j], a))).collect();
    let c: Vec<Expr> = c_split.iter().map(|s| with_estimates(s, &monos, &est)).collect();
    let d_hat = Matrix::from_fn(p, m, |i, j| with_estimates(&d_split[i * m + j], &monos, &est));
    // The (∂D/∂θ_k · u)_i: D_theta[k] is p × m, so the products cannot fail.
    let du = D_theta.iter().map(|dk| dk.mul_vec(sys.u())).collect::<Result<Vec<_>, _>>()?;
    let regressor = Matrix::from_fn(p, q, |i, k| W[(i, k)] + du[k][i]);
    let yd = desired_symbols(sys, &ch.r);
    let mut it = y_split.iter();
    let y_derivatives: Vec<Vec<Expr>> =
        ch.r.iter()
            .map(|&ri| it.by_ref().take(ri).map(|s| with_estimates(s, &monos, &est)).collect())
            .collect();
    let errors: Vec<Vec<Expr>> = y_derivatives
        .iter()
        .zip(&yd)
        .map(|(ys, ds)| ys.iter().zip(ds).map(|(&y, &d)| y - d).collect())
        .collect();
    let v: Vec<Expr> = (0..p)
        .map(|i| {
            yd[i][ch.r[i]]
                - Expr::add_all(errors[i].iter().zip(&dyns[i].gains).map(|(&e, &k)| Expr::float(k) * e))
        })
        .collect();
    let s: Vec<Expr> = (0..p).map(|i| last_row_times(&dyns[i].p, &errors[i])).collect();
    let update: Vec<Expr> = (0..q)
        .map(|k| Expr::float(gamma[k]) * Expr::add_all((0..p).map(|i| regressor[(i, k)] * s[i])))
        .collect();
    let (inverse_kind, law) = symbolic_law(&d_hat, &c, &v, zt)?;
    Ok(AdaptiveTracking {
        r: ch.r,
        parameters: th.to_vec(),
        theta: monos.iter().map(|a| monomial_expr(th, a)).collect(),
        estimates: est,
        D: d_hat,
        c,
        c0,
        W,
        D_theta,
        regressor,
        y_desired: yd,
        y_derivatives,
        errors,
        gains: dyns.iter().map(|d| d.gains.clone()).collect(),
        lyapunov: dyns.iter().map(|d| rows(&d.p)).collect(),
        v,
        gamma,
        update,
        inverse: inverse_kind,
        law,
        zero_test: zt.name().into(),
    })
}

/// `(P E)_{r}`: the last row of `P` times the error vector.
pub(crate) fn last_row_times(p: &DMatrix<f64>, e: &[Expr]) -> Expr {
    let r = p.nrows();
    Expr::add_all(e.iter().enumerate().map(|(j, &ej)| Expr::float(p[(r - 1, j)]) * ej))
}

pub(crate) fn rows(p: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..p.nrows()).map(|i| (0..p.ncols()).map(|j| p[(i, j)]).collect()).collect()
}

/// `u = D⁻¹(v − c)` or `Dᵀ(DDᵀ)⁻¹(v − c)` for small `D` (the zero test deciding
/// singularity); numeric at run time otherwise.
pub(crate) fn symbolic_law(
    d: &Matrix,
    c: &[Expr],
    v: &[Expr],
    zt: &dyn ZeroTest,
) -> Result<(PseudoInverse, Option<Vec<Expr>>), NlError> {
    let (p, m) = d.shape();
    let rhs: Vec<Expr> = v.iter().zip(c).map(|(&a, &b)| a - b).collect();
    if p > SYMBOLIC_INVERSE_LIMIT {
        return Ok((PseudoInverse::NumericAtRunTime, None));
    }
    let is_zero = |e: Expr| zt.is_zero(e);
    if p == m {
        return Ok((PseudoInverse::Inverse, Some(d.inverse_with(is_zero)?.mul_vec(&rhs)?)));
    }
    let dt = d.transpose();
    let w = d.mul(&dt)?.inverse_with(is_zero)?.mul_vec(&rhs)?;
    Ok((PseudoInverse::LeastNorm, Some(dt.mul_vec(&w)?)))
}

impl AdaptiveTracking {
    /// The values of the unknowns `θ` for values of the system's parameters (in the order of
    /// [`AdaptiveTracking::parameters`]).
    ///
    /// # Errors
    /// [`NlError::Dimension`] for a wrong number of values.
    pub fn theta_values(&self, values: &[f64]) -> Result<Vec<f64>, NlError> {
        if values.len() != self.parameters.len() {
            return Err(NlError::Dimension {
                what: "parameter values".into(),
                expected: self.parameters.len(),
                got: values.len(),
            });
        }
        let point: Vec<(Expr, f64)> = self.parameters.iter().copied().zip(values.iter().copied()).collect();
        Ok(self.theta.iter().map(|t| t.eval(&point)).collect::<Result<Vec<f64>, _>>()?)
    }

    /// Names of the unknowns (`p`, `p^2`, …).
    pub fn theta_names(&self) -> Vec<String> {
        self.theta.iter().map(Expr::to_string).collect()
    }

    /// A few lines on the design (what `screen_output` prints).
    pub fn summary(&self) -> String {
        let names = self.theta_names().join(", ");
        format!(
            "adaptive tracking: relative degree {:?}; unknowns ({names}) estimated by ({}); D {}x{} ({} DAG nodes), \
             c {} DAG nodes, update law {} DAG nodes; inverse {:?}",
            self.r,
            self.estimates.iter().map(Expr::to_string).collect::<Vec<_>>().join(", "),
            self.D.rows(),
            self.D.cols(),
            Expr::dag_size_all(self.D.as_slice()),
            Expr::dag_size_all(&self.c),
            Expr::dag_size_all(&self.update),
            self.inverse,
        )
    }
}
