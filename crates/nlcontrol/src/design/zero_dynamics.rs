//! Zero dynamics: the motion of the complementary coordinates `η` when the outputs are held at
//! zero by `u* = −D⁻¹ c` (least-norm `u*` for a wide `D`); and the local zero dynamics (the
//! seed's `LocalZeroDynamics`) as a Taylor series in shifted coordinates `w = η(x) − η(x0)`
//! around an operating point `x0` on the zero-output manifold.
//!
//! `η` may be any functions of the state for which `x ↦ (ξ(x), η(x))` is a local
//! diffeomorphism at `x0` (checked by the rank of its Jacobian there). The state on the
//! manifold is `x(w) = x0 + δ(w)`, the solution of `ξ(x) = 0`, `η(x) = η(x0) + w`, computed
//! as a series by a chord Newton iteration with the Jacobian frozen at `x0`: each step gains
//! one order in `w`, so `order` steps give `x(w)` through total degree `order`.

use poincare_cas::{CasError, Expr, Matrix};
use serde::{Deserialize, Serialize};

use crate::analysis::Analysis;
use crate::design::normal_form::point_subs;
use crate::design::{
    Design, DesignOptions, DesignRegistration, fresh_symbols, io_linearize, normal_coordinates,
};
use crate::error::NlError;
use crate::symbolic::{dot, jacobian, mat_vec, matrix_of, rows_of};
use crate::system::System;
use crate::zero_test::ZeroTest;

/// Zero dynamics in the original state: `η' = (∂η/∂x)(f + g u*)` on `{ξ(x) = 0}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ZeroDynamics {
    /// The constraints `ξ(x) = 0` defining the zero-output manifold.
    pub constraints: Vec<Expr>,
    /// Complementary coordinates.
    pub eta: Vec<Expr>,
    /// The input holding the outputs at zero.
    pub u_star: Vec<Expr>,
    /// `η'` as functions of `x`, valid on the manifold.
    pub eta_dot: Vec<Expr>,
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

/// The zero dynamics (exact, on the manifold), with `η` as in [`normal_coordinates`].
///
/// # Errors
/// As [`io_linearize`] and [`normal_coordinates`].
pub fn zero_dynamics(sys: &System, opts: &DesignOptions, zt: &dyn ZeroTest) -> Result<ZeroDynamics, NlError> {
    let nc = normal_coordinates(sys, opts, zt)?;
    let io = io_linearize(sys, zt)?;
    let Some(law) = io.law else {
        return Err(NlError::NotApplicable {
            method: "zero_dynamics".into(),
            reason: format!(
                "the decoupling matrix has {} rows, too many for a symbolic inverse",
                io.D.rows()
            ),
        });
    };
    let v0: Vec<(Expr, Expr)> = io.v.iter().map(|&v| (v, Expr::zero())).collect();
    let u_star: Vec<Expr> = law.iter().map(|e| e.subs(&v0)).collect();
    let closed: Vec<Expr> =
        sys.f().iter().zip(sys.g_rows()).map(|(&fi, gi)| fi + dot(&gi, &u_star)).collect();
    let eta_dot = nc.eta.iter().map(|&e| dot(&jacobian(&[e], sys.x())[0], &closed)).collect();
    Ok(ZeroDynamics { constraints: nc.xi, eta: nc.eta, u_star, eta_dot })
}

/// The local zero dynamics through total degree `order` (default 3) around `opts.point`,
/// which must lie on the zero-output manifold; `η` from `opts.eta` (any expressions of the
/// states making `(ξ, η)` a local diffeomorphism at the point) or chosen among the states.
///
/// # Errors
/// As [`zero_dynamics`]; [`NlError::NotApplicable`] when the point is off the manifold or
/// `∂(ξ, η)/∂x` is singular there (the error gives its rank), or when `n` exceeds the size of
/// the CAS's symbolic inverse.
pub fn local_zero_dynamics(
    sys: &System,
    opts: &DesignOptions,
    zt: &dyn ZeroTest,
) -> Result<LocalZeroDynamics, NlError> {
    let order = opts.order.unwrap_or(3);
    let zd = zero_dynamics(sys, opts, zt)?;
    let na = |reason: String| NlError::NotApplicable { method: "local_zero_dynamics".into(), reason };
    let at = point_subs(sys, &opts.point);
    for (i, c) in zd.constraints.iter().enumerate() {
        if !zt.is_zero(c.subs(&at)) {
            return Err(na(format!(
                "the operating point is not on the zero-output manifold (xi[{i}] = {c})"
            )));
        }
    }
    let n = sys.n();
    let eta0: Vec<Expr> = zd.eta.iter().map(|e| e.subs(&at).expand()).collect();
    let w = fresh_symbols(sys, "w", zd.eta.len());
    // F(x; w) = (ξ(x), η(x) − η(x0) − w) = 0 defines x(w); its Jacobian in x at x0 is that
    // of the normal coordinates.
    let map: Vec<Expr> = zd.constraints.iter().chain(&zd.eta).copied().collect();
    let jac0: Vec<Vec<Expr>> =
        jacobian(&map, sys.x()).iter().map(|r| r.iter().map(|e| e.subs(&at)).collect()).collect();
    let jinv = match matrix_of(&jac0, n).inverse() {
        Ok(m) => rows_of(&m),
        Err(CasError::TooLarge { detail, .. }) => return Err(na(detail)),
        Err(_) => {
            return Err(na(format!(
                "(xi, eta) is not a local diffeomorphism at the operating point: its Jacobian has rank \
                 {} < n = {n}",
                zt.rank(&jac0)
            )));
        }
    };
    let origin = vec![Expr::zero(); w.len()];
    let series = |e: Expr| e.series(&w, &origin, order);
    let state_of = |delta: &[Expr]| -> Vec<(Expr, Expr)> {
        at.iter().zip(delta).map(|(&(s, v), &d)| (s, v + d)).collect()
    };
    let mut delta = vec![Expr::zero(); n];
    for _ in 0..order {
        let s = state_of(&delta);
        let resid: Vec<Expr> = zd
            .constraints
            .iter()
            .map(|c| c.subs(&s))
            .chain(zd.eta.iter().zip(&eta0).zip(&w).map(|((e, &e0), &wi)| e.subs(&s) - e0 - wi))
            .collect();
        let step = mat_vec(&jinv, &resid);
        delta = delta.iter().zip(step).map(|(&d, st)| series(d - st)).collect::<Result<_, _>>()?;
    }
    let s = state_of(&delta);
    let x_of_w: Vec<Expr> = s.iter().map(|(_, v)| *v).collect();
    let w_dot: Vec<Expr> = zd.eta_dot.iter().map(|e| series(e.subs(&s))).collect::<Result<_, _>>()?;
    let zero: Vec<(Expr, Expr)> = w.iter().map(|&s| (s, Expr::zero())).collect();
    let lin: Vec<Vec<Expr>> =
        jacobian(&w_dot, &w).iter().map(|r| r.iter().map(|e| e.subs(&zero).expand()).collect()).collect();
    Ok(LocalZeroDynamics {
        order,
        w: w.clone(),
        eta: zd.eta,
        eta_at_point: eta0,
        x_of_w,
        w_dot,
        linear: matrix_of(&lin, w.len()),
    })
}

struct Zero;

impl Design for Zero {
    fn name(&self) -> &'static str {
        "zero_dynamics"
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
    fn description(&self) -> &'static str {
        "local zero dynamics as a Taylor series of the requested order around the operating point"
    }
    fn run(&self, sys: &System, opts: &DesignOptions, zt: &dyn ZeroTest) -> Result<Analysis, NlError> {
        local_zero_dynamics(sys, opts, zt).map(Analysis::LocalZeroDynamics)
    }
}

inventory::submit! { DesignRegistration { name: "zero_dynamics", constructor: || Box::new(Zero) } }
inventory::submit! { DesignRegistration { name: "local_zero_dynamics", constructor: || Box::new(LocalZero) } }
