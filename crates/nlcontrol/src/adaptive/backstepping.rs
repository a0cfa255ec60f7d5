//! Adaptive backstepping for parametric strict-feedback systems, after Kanellakopoulos,
//! Kokotović and Morse (IEEE TAC 36(11), 1991), with one estimate vector per step.
//!
//! The form: `x_i' = x_{i+1} + f_i(x_1..x_i) + φ_i(x_1..x_i)ᵀ θ` for `i < n`,
//! `x_n' = f_n(x) + φ_n(x)ᵀ θ + β(x) u`, `y = x_1`, with `β` free of `θ` (the parameters may
//! enter polynomially; each monomial is one unknown). With `α_0 = y_r` and `z_0 = 0`, step `i`
//! defines
//!
//! - `z_i = x_i − α_{i−1}`,
//! - `w_i = φ_i − Σ_{k<i} ∂α_{i−1}/∂x_k φ_k`,
//! - `α_i = −z_{i−1} − c_i z_i − f_i − w_iᵀ ϑ_i + Σ_{k<i} ∂α_{i−1}/∂x_k (x_{k+1} + f_k)
//!   + Σ_{j<i} ∂α_{i−1}/∂ϑ_j ϑ_j' + Σ_{k<i} ∂α_{i−1}/∂y_r^(k) y_r^(k+1)`,
//! - `ϑ_i' = Γ w_i z_i`,
//!
//! and `u = α_n / β`. Then `z_i' = −z_{i−1} − c_i z_i + z_{i+1} + w_iᵀ (θ − ϑ_i)` and
//! `V = ½ Σ z_i² + ½ Σ (θ − ϑ_i)ᵀ Γ⁻¹ (θ − ϑ_i)` has `V' = −Σ c_i z_i²`.

use poincare_cas::{Expr, Matrix};
use serde::{Deserialize, Serialize};

use crate::adaptive::parameters::{Split, monomial_expr, split_monomials, summands};
use crate::adaptive::tracking::{Gain, fresh, unknowns};
use crate::error::NlError;
use crate::system::System;
use crate::zero_test::{Generic, ZeroTest};

const METHOD: &str = "adaptive backstepping";

/// The backstepping design; expressions are in the states, the estimates and the reference
/// symbols.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AdaptiveBackstepping {
    /// The unknowns (monomials of the system's parameters).
    pub theta: Vec<Expr>,
    /// `ϑ_i`: one estimate vector per step, row `i` (`n × q` symbols; a list of rows in JSON).
    #[serde(with = "poincare_cas::matrix_rows")]
    pub estimates: Matrix,
    /// Reference symbols `y_r^(0..=n)`.
    pub y_desired: Vec<Expr>,
    /// Error coordinates `z_1..z_n`.
    pub z: Vec<Expr>,
    /// Stabilizing functions `α_1..α_n` (`u = α_n / β`).
    pub alpha: Vec<Expr>,
    /// Regressors `w_i`, row `i` (`n × q`; a list of rows in JSON).
    #[serde(with = "poincare_cas::matrix_rows")]
    pub regressors: Matrix,
    /// Update laws `ϑ_i' = Γ w_i z_i`, row `i` (`n × q`; a list of rows in JSON).
    #[serde(with = "poincare_cas::matrix_rows")]
    pub update: Matrix,
    /// The control `u`.
    pub control: Expr,
    /// The gains `c_i`.
    pub gains: Vec<f64>,
    /// Adaptation gains `Γ`.
    pub gamma: Vec<f64>,
}

/// The strict-feedback pieces of one row: `f_i` and `φ_i` (as a monomial split).
struct Row {
    known: Expr,
    phi: Split,
}

/// Checks the parametric strict-feedback form, naming the term that breaks it.
fn strict_feedback(sys: &System, zt: &dyn ZeroTest) -> Result<(Vec<Row>, Expr), NlError> {
    let n = sys.n();
    let x = sys.x();
    let fail = |reason: String| NlError::NotApplicable { method: METHOD.into(), reason };
    if sys.m() != 1 || sys.h().len() != 1 {
        return Err(fail(format!(
            "needs one input and one output, the system has {} and {}",
            sys.m(),
            sys.h().len()
        )));
    }
    if sys.h()[0] != x[0] {
        return Err(fail(format!("the output must be the first state `{}`, not `{}`", x[0], sys.h()[0])));
    }
    let mut rows = Vec::with_capacity(n);
    for i in 0..n {
        let gi = sys.g()[(i, 0)];
        if i + 1 < n && !zt.is_zero(gi) {
            return Err(fail(format!(
                "the input enters the equation of `{}` (coefficient `{gi}`), not only the last",
                x[i]
            )));
        }
        let rest = if i + 1 < n { sys.f()[i] - x[i + 1] } else { sys.f()[i] };
        let beyond = &x[(i + 1).min(n)..];
        if let Some(&xj) = beyond.iter().find(|&&xj| rest.depends_on(xj)) {
            let term = summands(rest).into_iter().find(|t| t.depends_on(xj)).unwrap_or(rest);
            return Err(fail(format!(
                "equation of `{}` is not in strict-feedback form: term `{term}` depends on `{xj}`",
                x[i]
            )));
        }
        let phi = split_monomials(rest, sys.theta(), METHOD, &format!("the equation of `{}`", x[i]))?;
        let zero = vec![0; sys.theta().len()];
        rows.push(Row { known: phi.get(&zero).copied().unwrap_or(Expr::zero()), phi });
    }
    let beta = sys.g()[(n - 1, 0)];
    if zt.is_zero(beta) {
        return Err(fail(format!("the input does not enter the equation of `{}`", x[n - 1])));
    }
    if let Some(&p) = sys.theta().iter().find(|&&p| beta.depends_on(p)) {
        return Err(fail(format!("the input coefficient `{beta}` depends on the parameter `{p}`")));
    }
    Ok((rows, beta))
}

/// The adaptive backstepping design with gains `c` (one per state, positive) and adaptation
/// gain `Γ`.
///
/// # Errors
/// [`NlError::NotApplicable`] naming the term that breaks the strict-feedback form, a
/// non-positive gain, or a system without parameters; [`NlError::Dimension`] for `c` of the
/// wrong length.
///
/// # Example
/// ```
/// use poincare_cas::{Expr, Matrix};
/// use poincare_nlcontrol::make_system;
/// use poincare_nlcontrol::adaptive::adaptive_backstepping;
/// let [x1, x2, u, th] = ["x1", "x2", "u", "th"].map(Expr::symbol);
/// let sys = make_system().states(&[x1, x2]).inputs(&[u]).parameters(&[th])
///     .full_f(&[x2 + th * x1.powi(2), u]).h(&[x1]).build().unwrap();
/// let bs = adaptive_backstepping(&sys, &[1.0, 1.0], 1.0.into()).unwrap();
/// assert_eq!(bs.estimates.shape(), (2, 1));
/// let bad = make_system().states(&[x1, x2]).inputs(&[u]).parameters(&[th])
///     .full_f(&[x2 + th * x2.powi(2), u]).h(&[x1]).build().unwrap();
/// assert!(adaptive_backstepping(&bad, &[1.0, 1.0], 1.0.into()).unwrap_err().to_string().contains("x2^2"));
/// ```
pub fn adaptive_backstepping(sys: &System, c: &[f64], gain: Gain) -> Result<AdaptiveBackstepping, NlError> {
    design(sys, c, &gain, &Generic::default())
}

/// The design with the zero test deciding which input coefficients vanish (what the plugin and
/// [`adaptive_backstepping`] run).
pub(crate) fn design(
    sys: &System,
    c: &[f64],
    gain: &Gain,
    zt: &dyn ZeroTest,
) -> Result<AdaptiveBackstepping, NlError> {
    let n = sys.n();
    if sys.theta().is_empty() {
        return Err(NlError::NotApplicable {
            method: METHOD.into(),
            reason: "the system declares no uncertain parameters".into(),
        });
    }
    if c.len() != n {
        return Err(NlError::Dimension {
            what: "backstepping gains (one per state)".into(),
            expected: n,
            got: c.len(),
        });
    }
    if let Some(bad) = c.iter().find(|c| !(c.is_finite() && **c > 0.0)) {
        return Err(NlError::NotApplicable {
            method: METHOD.into(),
            reason: format!("gain {bad} is not positive"),
        });
    }
    let (rows, beta) = strict_feedback(sys, zt)?;
    let monos = unknowns(rows.iter().map(|r| &r.phi));
    let q = monos.len();
    let gamma = gain.resolve(q)?;
    let x = sys.x();
    let flat = fresh(
        sys,
        |p| (1..=n).flat_map(|i| (1..=q).map(move |k| format!("{p}{i}_{k}"))).collect(),
        "vartheta",
    );
    let est = Matrix::new(n, q, flat)?;
    let yr = fresh(sys, |p| (0..=n).map(|k| format!("{p}_d{k}")).collect(), "yr");
    let phi = Matrix::from_fn(n, q, |i, l| rows[i].phi.get(&monos[l]).copied().unwrap_or(Expr::zero()));
    let (mut z, mut alpha) = (Vec::new(), Vec::new());
    let (mut w, mut update) = (Matrix::zeros(n, q), Matrix::zeros(n, q));
    let mut prev_alpha = yr[0];
    for i in 0..n {
        let zi = x[i] - prev_alpha;
        let dax: Vec<Expr> = (0..i).map(|k| prev_alpha.diff(x[k])).collect();
        let wi: Vec<Expr> =
            (0..q).map(|l| phi[(i, l)] - Expr::add_all((0..i).map(|k| dax[k] * phi[(k, l)]))).collect();
        let mut drift = Vec::new();
        for k in 0..i {
            drift.push(dax[k] * (x[k + 1] + rows[k].known));
        }
        for j in 0..i {
            for l in 0..q {
                drift.push(prev_alpha.diff(est[(j, l)]) * update[(j, l)]);
            }
        }
        // α_{i−1} depends on y_r^(0..i−1): with 0-based `i` that is `yr[0..=i]`.
        for k in 0..=i {
            drift.push(prev_alpha.diff(yr[k]) * yr[k + 1]);
        }
        let z_prev = if i == 0 { Expr::zero() } else { z[i - 1] };
        let ai = -z_prev
            - Expr::float(c[i]) * zi
            - rows[i].known
            - Expr::add_all(wi.iter().zip(est.row_vec(i).unwrap_or_default()).map(|(&a, &b)| a * b))
            + Expr::add_all(drift);
        for (l, &wil) in wi.iter().enumerate() {
            update[(i, l)] = Expr::float(gamma[l]) * wil * zi;
            w[(i, l)] = wil;
        }
        z.push(zi);
        alpha.push(ai);
        prev_alpha = ai;
    }
    let control = prev_alpha.try_div(beta)?;
    Ok(AdaptiveBackstepping {
        theta: monos.iter().map(|a| monomial_expr(sys.theta(), a)).collect(),
        estimates: est,
        y_desired: yr,
        z,
        alpha,
        regressors: w,
        update,
        control,
        gains: c.to_vec(),
        gamma,
    })
}
