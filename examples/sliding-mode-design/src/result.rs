//! What the sliding-mode design returns: the surface, the law and the numbers they were made
//! with; stored as a plugin result of its own kind.

use std::fmt;

use poincare_cas::Expr;
use serde::{Deserialize, Serialize};

/// A sliding-mode regulator `u(x)` for a single-input single-output system of relative degree
/// `r`: on the surface `s = (d/dt + λ)^(r-1) y = 0` the output decays as `e^(-λ t)` (with
/// `r - 1` repeated poles at `-λ`), and off it the law makes
/// `s' = -k tanh(s/φ)` (plus whatever matched disturbance acts on the input channel).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SlidingMode {
    /// The relative degree `r` of the output.
    pub relative_degree: usize,
    /// `y, y', …, y^(r-1)` as functions of the state (`L_f^i h`).
    pub output_derivatives: Vec<Expr>,
    /// The decoupling coefficient `a(x) = L_g L_f^(r-1) h` the law divides by.
    pub decoupling: Expr,
    /// The sliding variable `s(x) = Σ C(r-1, i) λ^(r-1-i) y^(i)`.
    pub surface: Expr,
    /// The control law `u(x)`.
    pub law: Expr,
    /// The surface's pole `λ`.
    pub lambda: f64,
    /// The switching gain `k`: matched disturbances below it in magnitude are rejected.
    pub switching_gain: f64,
    /// The boundary-layer width `φ` of the smoothed switching `tanh(s/φ)`.
    pub boundary_layer: f64,
}

impl SlidingMode {
    /// The bound on `|s|` that the closed loop reaches under a matched disturbance of
    /// magnitude at most `disturbance` (below the switching gain): `φ·atanh(d/k)`, where
    /// `s' = -k tanh(s/φ) + d` stops decreasing. `None` when `disturbance ≥ k`.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// # use sliding_mode_design::SlidingMode;
    /// let sm = SlidingMode {
    ///     relative_degree: 1, output_derivatives: vec![Expr::symbol("x")], decoupling: Expr::one(),
    ///     surface: Expr::symbol("x"), law: Expr::zero(), lambda: 1.0, switching_gain: 2.0,
    ///     boundary_layer: 0.1,
    /// };
    /// assert!((sm.surface_bound(1.0).unwrap() - 0.1 * 0.5f64.atanh()).abs() < 1e-15);
    /// assert_eq!(sm.surface_bound(2.0), None);
    /// ```
    pub fn surface_bound(&self, disturbance: f64) -> Option<f64> {
        let ratio = disturbance.abs() / self.switching_gain;
        (ratio < 1.0).then(|| self.boundary_layer * ratio.atanh())
    }
}

impl fmt::Display for SlidingMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "sliding mode (relative degree {}, lambda {}, switching gain {}, boundary layer {})",
            self.relative_degree, self.lambda, self.switching_gain, self.boundary_layer
        )?;
        writeln!(f, "s = {}", self.surface)?;
        write!(f, "u = {}", self.law)
    }
}
