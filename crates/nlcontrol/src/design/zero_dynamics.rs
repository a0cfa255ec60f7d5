//! Zero dynamics: the motion of the complementary coordinates `η` when the outputs are held at
//! zero by `u* = −D⁻¹ c` (least-norm `u*` for a wide `D`); and the local zero dynamics (the
//! paper's `LocalZeroDynamics`) as a Taylor series in shifted coordinates `w = η(x) − η(x0)`
//! around an operating point `x0` on the zero-output manifold.
//!
//! `η` may be any functions of the state for which `x ↦ (ξ(x), η(x))` is a local
//! diffeomorphism at `x0` (checked by the rank of its Jacobian there). The state on the
//! manifold is `x(w) = x0 + δ(w)`, the solution of `ξ(x) = 0`, `η(x) = η(x0) + w`: the states
//! that are entries of `η` are set to `x0 + w` directly, the others are computed as a series by
//! a chord Newton iteration with the Jacobian frozen at `x0`; each step gains one order in `w`,
//! so `order` steps give `x(w)` through total degree `order`.

use poincare_cas::{CasError, Expr, Matrix, Node, Number};
use serde::{Deserialize, Serialize};

use crate::analysis::Analysis;
use crate::design::manifold::{singular_at_point, singular_on_manifold};
use crate::design::normal_form::point_subs;
use crate::design::{Design, DesignOptions, fresh_symbols, io_linearize, normal_coordinates};
use crate::error::NlError;
use crate::system::System;
use crate::zero_test::ZeroTest;

/// Zero dynamics in the original state: `η' = (∂η/∂x)(f + g u*)` on `{ξ(x) = 0}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ZeroDynamics {
    /// The constraints `ξ(x) = 0` defining the zero-output manifold.
    pub constraints: Vec<Expr>,
    /// Complementary coordinates.
    pub eta: Vec<Expr>,
    /// The input holding the outputs at zero: expressions of `x`, or, when
    /// [`ZeroDynamics::u_star_numeric`], one symbol per input (`ustar1`, …) standing for it.
    pub u_star: Vec<Expr>,
    /// `η'` as functions of `x` (and of the symbols of `u_star` when it is numeric), valid on
    /// the manifold.
    pub eta_dot: Vec<Expr>,
    /// Whether `u*` is left to be solved numerically, state by state: the least-norm solution
    /// of `D(x) u* = −c(x)` (`D` and `c` as [`crate::io_linearize`] gives them), where `D` is
    /// too large for a symbolic inverse (the magnetic bearing's 5 × 8).
    #[serde(default)]
    pub u_star_numeric: bool,
}

/// The zero dynamics as a series around an operating point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LocalZeroDynamics {
    /// Series order (total degree in `w`).
    pub order: usize,
    /// The zero-dynamics coordinates `w = η(x) − η(x0)`.
    pub w: Vec<Expr>,
    /// The complementary coordinates `η(x)` (state symbols or expressions of the states).
    pub eta: Vec<Expr>,
    /// `η(x0)`, the value of `η` at the operating point.
    #[serde(default)]
    pub eta_at_point: Vec<Expr>,
    /// The state on the manifold as a series in `w`.
    pub x_of_w: Vec<Expr>,
    /// `w'` through degree `order`.
    pub w_dot: Vec<Expr>,
    /// The linearization `∂w'/∂w` at `w = 0`.
    pub linear: Matrix,
}

/// The largest series order [`local_zero_dynamics`] accepts. The work grows with the number of
/// monomials of total degree `order` in `w` and with the Newton steps (one per order); beyond
/// this bound a request is refused rather than left to run without end.
pub const MAX_ZERO_DYNAMICS_ORDER: usize = 12;

/// The zero dynamics (exact, on the manifold), with `η` as in [`normal_coordinates`].
///
/// `u*` is symbolic where [`io_linearize`] inverts `D` symbolically; otherwise
/// ([`ZeroDynamics::u_star_numeric`]) `η'` is written in symbols `ustar1, …` that stand for the
/// least-norm solution of `D u* = −c`, to be solved numerically at each state.
///
/// The decoupling matrix must keep full row rank on the zero-output manifold `{ξ(x) = 0}`,
/// not only somewhere in the state space: for `x1' = x2 + x1 u`, `x2' = u`, `y = x1` it is
/// `x1`, of relative degree 1, yet zero on `{x1 = 0}`, where `u* = −x2/x1` is not defined. The
/// test is numeric, at points of the manifold found by Newton steps from seeded random starts
/// (parameters and constants drawn in `[0.5, 1.5]`); the manifold counts as singular when the
/// rank drops at every point found.
///
/// # Errors
/// As [`io_linearize`] and [`normal_coordinates`]; [`NlError::SingularOnManifold`] when the
/// decoupling matrix is rank deficient on the zero-output manifold (naming the manifold, a
/// point of it and the outputs whose rows vanish or are dependent there).
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// use poincare_nlcontrol::{DesignOptions, Generic, NlError, make_system, zero_dynamics};
/// let [x1, x2, u] = ["x1", "x2", "u"].map(Expr::symbol);
/// let sys = make_system().states(&[x1, x2]).inputs(&[u]).full_f(&[x2 + x1 * u, u]).h(&[x1]).build().unwrap();
/// let e = zero_dynamics(&sys, &DesignOptions::default(), &Generic::default()).unwrap_err();
/// assert!(matches!(e, NlError::SingularOnManifold { rank: 0, .. }), "{e}");
/// ```
pub fn zero_dynamics(sys: &System, opts: &DesignOptions, zt: &dyn ZeroTest) -> Result<ZeroDynamics, NlError> {
    zero_dynamics_and_decoupling(sys, opts, zt, true).map(|(zd, _)| zd)
}

/// [`zero_dynamics`] with the decoupling matrix; `numeric_u_star`: whether a decoupling
/// matrix too large for a symbolic inverse leaves `u*` to a numeric solve (else an error).
fn zero_dynamics_and_decoupling(
    sys: &System,
    opts: &DesignOptions,
    zt: &dyn ZeroTest,
    numeric_u_star: bool,
) -> Result<(ZeroDynamics, Matrix), NlError> {
    let nc = normal_coordinates(sys, opts, zt)?;
    let io = io_linearize(sys, zt)?;
    let too_large = || NlError::NotApplicable {
        method: "zero_dynamics".into(),
        reason: format!("the decoupling matrix has {} rows, too many for a symbolic inverse", io.D.rows()),
    };
    let (law, u_star_numeric) = match io.law.clone() {
        Some(law) => (law, false),
        None if numeric_u_star => (fresh_symbols(sys, "ustar", sys.u().len()), true),
        None => return Err(too_large()),
    };
    if let Some(drop) = singular_on_manifold(sys, &nc.xi, &io.D) {
        return Err(NlError::SingularOnManifold {
            manifold: nc.xi.iter().map(|c| format!("{c} = 0")).collect::<Vec<_>>().join(", "),
            point: drop.point,
            rank: drop.rank,
            outputs: io.D.rows(),
            involved: drop.involved.iter().map(|&i| sys.y()[i].clone()).collect(),
        });
    }
    let v0: Vec<(Expr, Expr)> = io.v.iter().map(|&v| (v, Expr::zero())).collect();
    let u_star: Vec<Expr> = law.iter().map(|e| e.subs(&v0)).collect();
    let g_u = sys.g().mul_vec(&u_star)?;
    let closed: Vec<Expr> = sys.f().iter().zip(g_u).map(|(&fi, gu)| fi + gu).collect();
    let eta_dot = Matrix::jacobian(&nc.eta, sys.x()).mul_vec(&closed)?;
    Ok((ZeroDynamics { constraints: nc.xi, eta: nc.eta, u_star, eta_dot, u_star_numeric }, io.D))
}

/// The local zero dynamics through total degree `order` (default 3) around `opts.point`,
/// which must lie on the zero-output manifold; `η` from `opts.eta` (any expressions of the
/// states making `(ξ, η)` a local diffeomorphism at the point) or chosen among the states.
///
/// # Errors
/// [`NlError::InvalidOption`] for an order above [`MAX_ZERO_DYNAMICS_ORDER`]; as
/// [`zero_dynamics`]; [`NlError::SingularAtPoint`] when the decoupling matrix loses rank at the
/// operating point; [`NlError::Numeric`] when a coefficient of the series is not finite (a NaN
/// or infinity of the model reaching it); [`NlError::NotApplicable`] when the point is off the
/// manifold or `∂(ξ, η)/∂x` is singular there (the error gives its rank), or when the number of
/// states not among `η` exceeds the size of the CAS's symbolic inverse.
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// use poincare_nlcontrol::{DesignOptions, Generic, local_zero_dynamics, make_system};
/// // x1' = u, x2' = −x2 + x1², y = x1; with η = x1 + x2 the zero dynamics are η' = −η.
/// let [x1, x2, u] = ["x1", "x2", "u"].map(Expr::symbol);
/// let sys = make_system().states(&[x1, x2]).inputs(&[u]).full_f(&[u, -x2 + x1.powi(2)]).h(&[x1]).build().unwrap();
/// let opts = DesignOptions { order: Some(2), eta: vec![x1 + x2], ..Default::default() };
/// let lz = local_zero_dynamics(&sys, &opts, &Generic::default()).unwrap();
/// assert_eq!(lz.w_dot, vec![-lz.w[0]]);
/// ```
pub fn local_zero_dynamics(
    sys: &System,
    opts: &DesignOptions,
    zt: &dyn ZeroTest,
) -> Result<LocalZeroDynamics, NlError> {
    let order = opts.order.unwrap_or(3);
    if order > MAX_ZERO_DYNAMICS_ORDER {
        return Err(NlError::InvalidOption {
            option: "order".into(),
            value: order.to_string(),
            reason: format!(
                "local_zero_dynamics expands to order at most {MAX_ZERO_DYNAMICS_ORDER} (the work grows with the \
                 number of monomials of that degree)"
            ),
        });
    }
    let (zd, d) = zero_dynamics_and_decoupling(sys, opts, zt, false)?;
    let na = |reason: String| NlError::NotApplicable { method: "local_zero_dynamics".into(), reason };
    let at = point_subs(sys, &opts.point);
    for (i, c) in zd.constraints.iter().enumerate() {
        if !zt.is_zero(c.subs(&at)) {
            return Err(na(format!(
                "the operating point is not on the zero-output manifold (xi[{i}] = {c})"
            )));
        }
    }
    if let Some((rank, involved)) = singular_at_point(&d, &at, zt) {
        return Err(NlError::SingularAtPoint {
            point: at.iter().map(|(s, v)| format!("{s} = {v}")).collect::<Vec<_>>().join(", "),
            rank,
            outputs: d.rows(),
            involved: involved.iter().map(|&i| sys.y()[i].clone()).collect(),
        });
    }
    let n = sys.n();
    let eta0: Vec<Expr> = zd.eta.iter().map(|e| e.subs(&at).expand()).collect();
    let w = fresh_symbols(sys, "w", zd.eta.len());
    // An η entry that is a state fixes that state to x0 + w; the other states solve
    // F = (ξ(x), η_k(x) − η_k(x0) − w_k for the other η_k) = 0, whose Jacobian at x0 is
    // regular iff that of (ξ, η) is.
    let fixed: Vec<Option<usize>> = sys.x().iter().map(|s| zd.eta.iter().position(|e| e == s)).collect();
    let unknown: Vec<usize> = (0..n).filter(|&i| fixed[i].is_none()).collect();
    let equations: Vec<Expr> = zd
        .constraints
        .iter()
        .copied()
        .chain(
            zd.eta
                .iter()
                .zip(&eta0)
                .zip(&w)
                .filter(|((e, _), _)| !sys.x().contains(e))
                .map(|((&e, &e0), &wi)| e - e0 - wi),
        )
        .collect();
    let x_unknown: Vec<Expr> = unknown.iter().map(|&i| sys.x()[i]).collect();
    let jac0 = Matrix::jacobian(&equations, &x_unknown).subs(&at);
    let inverse = if equations.len() == unknown.len() {
        jac0.inverse()
    } else {
        Err(CasError::Singular { op: "local_zero_dynamics" })
    };
    let jinv = match inverse {
        Ok(m) => m,
        Err(CasError::TooLarge { detail, .. }) => return Err(na(detail)),
        Err(_) => {
            let map: Vec<Expr> = zd.constraints.iter().chain(&zd.eta).copied().collect();
            let full = Matrix::jacobian(&map, sys.x()).subs(&at);
            return Err(na(format!(
                "(xi, eta) is not a local diffeomorphism at the operating point: its Jacobian has rank \
                 {} < n = {n}",
                zt.rank(&full)
            )));
        }
    };
    let origin = vec![Expr::zero(); w.len()];
    let series = |e: Expr| e.series(&w, &origin, order);
    let state_of = |delta: &[Expr]| -> Vec<(Expr, Expr)> {
        let mut rest = delta.iter();
        at.iter()
            .zip(&fixed)
            .map(|(&(s, v), fx)| match fx {
                Some(k) => (s, v + w[*k]),
                None => (s, v + rest.next().copied().unwrap_or(Expr::zero())),
            })
            .collect()
    };
    let mut delta = vec![Expr::zero(); unknown.len()];
    for _ in 0..order {
        let s = state_of(&delta);
        let resid: Vec<Expr> = equations.iter().map(|c| c.subs(&s)).collect();
        let step = jinv.mul_vec(&resid)?;
        delta = delta.iter().zip(step).map(|(&d, st)| series(d - st)).collect::<Result<_, _>>()?;
    }
    let s = state_of(&delta);
    let x_of_w: Vec<Expr> = s.iter().map(|(_, v)| *v).collect();
    let w_dot: Vec<Expr> = zd.eta_dot.iter().map(|e| series(e.subs(&s))).collect::<Result<_, _>>()?;
    if let Some(bad) = Expr::postorder(&w_dot).into_iter().find(|&e| has_non_finite_number(e)) {
        return Err(NlError::Numeric {
            op: "local_zero_dynamics".into(),
            detail: format!("the series has the coefficient {bad} at the operating point"),
        });
    }
    let zero: Vec<(Expr, Expr)> = w.iter().map(|&s| (s, Expr::zero())).collect();
    let linear = Matrix::jacobian(&w_dot, &w).subs(&zero).expand();
    Ok(LocalZeroDynamics { order, w: w.clone(), eta: zd.eta, eta_at_point: eta0, x_of_w, w_dot, linear })
}

/// Whether the node itself carries a NaN or infinite number (as a constant, a coefficient of a
/// sum or a product).
fn has_non_finite_number(e: Expr) -> bool {
    let bad = |n: &Number| !n.to_f64().is_finite();
    match e.node() {
        Node::Num(n) => bad(n),
        Node::Mul(c, _) => bad(c),
        Node::Add(c, terms) => bad(c) || terms.iter().any(|(k, _)| bad(k)),
        _ => false,
    }
}

struct Zero;

impl Design for Zero {
    fn name(&self) -> &'static str {
        "zero_dynamics"
    }
    fn reads(&self) -> Option<&'static [&'static str]> {
        Some(&["point", "eta"])
    }
    fn description(&self) -> &'static str {
        "zero dynamics: eta' under u* = -D^-1 c on the zero-output manifold"
    }
    fn run(&self, sys: &System, opts: &DesignOptions, zt: &dyn ZeroTest) -> Result<Analysis, NlError> {
        zero_dynamics(sys, opts, zt).map(Analysis::ZeroDynamics)
    }
}

struct LocalZero;

impl Design for LocalZero {
    fn name(&self) -> &'static str {
        "local_zero_dynamics"
    }
    fn reads(&self) -> Option<&'static [&'static str]> {
        Some(&["order", "point", "eta"])
    }
    fn description(&self) -> &'static str {
        "local zero dynamics as a Taylor series of the requested order around the operating point"
    }
    fn run(&self, sys: &System, opts: &DesignOptions, zt: &dyn ZeroTest) -> Result<Analysis, NlError> {
        local_zero_dynamics(sys, opts, zt).map(Analysis::LocalZeroDynamics)
    }
}

crate::register_design!(Zero);
crate::register_design!(LocalZero);
