//! Derivatives of the forward and inverse dynamics as shared DAGs.
//!
//! [`forward_dynamics_derivatives`] gives `∂p'/∂q`, `∂p'/∂p` and `∂p'/∂τ = M⁻¹` of the
//! articulated-body forward dynamics, [`inverse_dynamics_derivatives`] gives `∂τ/∂q`,
//! `∂τ/∂p` and `∂τ/∂a = M` of the recursive Newton–Euler inverse dynamics. Both differentiate
//! the algorithm's DAG with one memoized [`Differentiator`] per variable over all outputs, so
//! that what the outputs share their derivatives share too.
//!
//! **Two constructions, measured.** Measured on the robots of example-robot-data (URDF, data
//! folded in; `examples/derivative_sizes.rs`), the DAG of `p'` with `∂p'/∂q`, `∂p'/∂p` and
//! `M⁻¹` has 0.25–0.6 times the nodes of `2n` copies of the forward dynamics: UR5 5 426 nodes
//! (`p'` alone 742, n = 6), Panda 15 223 (1 321, n = 9), Solo12 27 525 (2 300, n = 18),
//! ANYmal C 31 597 (2 686, n = 18), Talos full 263 929 (8 729, n = 50); as tapes 12 358,
//! 36 777, 69 189, 94 713 and 630 072 operations. The structured alternative,
//! `∂p'/∂x = −M⁻¹ ∂τ/∂x` at `a = p'` (Carpentier and Mansard's identity, with `∂τ/∂x` the
//! differentiated inverse dynamics and the product formed symbolically), takes 8 364,
//! 29 613, 55 935, 71 659 and 634 213 operations: 19–32 % fewer on the arms and quadrupeds,
//! none on Talos, where the `n × n` products dominate; it also needs the inverse dynamics and
//! its derivatives derived (0.6 s more on Talos); the symbolic matrices here keep the plain
//! construction. Leaving the products to numbers is what [`derivative_factors`] and
//! [`CompiledDerivatives::from_factors`](crate::CompiledDerivatives::from_factors) do: `p'`,
//! `M⁻¹` and `∂τ/∂(q, p)` at `a = p'` as one tape of 7 398, 26 385, 40 087, 55 971 and
//! 383 093 operations (0.58–0.72 times the plain derivative's), then `2n³` multiply-adds per
//! call; measured with the JIT (`cargo xtask bench-robots --derivatives-only`, 2 cores, load
//! average about 4) it takes 0.60–0.88 times the plain construction's time per call, and it is
//! what `Model.derivatives` of the Python package compiles.
//!
//! **The tangent space of a free joint.** The derivatives are taken in the coordinates `q`,
//! for a free joint its three Euler angles and its position. A perturbation of the body by a
//! twist `δ` in its own frame, as Pinocchio's `integrate(q, δ)` is (its LOCAL convention),
//! moves the coordinates by `V(q) δ`, so the derivative in that tangent space is
//! `∂p'/∂q · V(q)` ([`DynamicsDerivatives::dpdot_dq_tangent`]), an `n × n` matrix in the
//! order of the quasi-velocities; for a revolute or prismatic joint `V` is 1 and both agree.

use poincare_cas::{Differentiator, Expr, Matrix};

use crate::articulated::forward_dynamics;
use crate::error::MultibodyError;
use crate::inverse_dynamics::{InverseDynamics, fresh_symbols, inverse_dynamics, refuse_uncovered};
use crate::system::{Force, MultibodySystem};
use crate::system_kinematics::SystemKinematics;

/// The forward dynamics `p' = f(q, p, τ)` with their first derivatives, as shared DAGs.
#[derive(Clone, Debug, PartialEq)]
pub struct DynamicsDerivatives {
    /// Configuration coordinates (`n_q`).
    pub q: Vec<Expr>,
    /// Quasi-velocities (`n`).
    pub p: Vec<Expr>,
    /// The symbols of the generalized forces `τ` on the quasi-velocities, added to the model's
    /// own forces (named `tau_<p>`, with `_` appended while a name is taken by a symbol of
    /// the model).
    pub tau: Vec<Expr>,
    /// `V(q)` of `q' = V(q) p` (`n_q × n`).
    pub v: Matrix,
    /// `p'` (`n`), the articulated-body forward dynamics with `τ` added.
    pub p_dot: Vec<Expr>,
    /// `∂p'/∂q` (`n × n_q`), in the coordinates `q`.
    pub dpdot_dq: Matrix,
    /// `∂p'/∂p` (`n × n`).
    pub dpdot_dp: Matrix,
    /// `∂p'/∂τ = M⁻¹` (`n × n`).
    pub dpdot_dtau: Matrix,
}

impl DynamicsDerivatives {
    /// `∂p'/∂q · V(q)` (`n × n`): the derivative along the quasi-velocities' directions, the
    /// tangent space in which Pinocchio's `computeABADerivatives` differentiates (for a free
    /// joint, a twist in the body's own frame; see the module docs).
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// # use poincare_multibody::{Body, Joint, MultibodySystem, forward_dynamics_derivatives};
    /// let joint = Joint::revolute(1, [0, 0, 1].map(Expr::int), "a", "w").unwrap();
    /// let body = Body::rigid(1).mass(Expr::int(2)).com([Expr::int(1), 0.into(), 0.into()]).build().unwrap();
    /// let sys = MultibodySystem::builder().joint(joint).body(body).chain(&[(1, 1)]).build().unwrap();
    /// let d = forward_dynamics_derivatives(&sys).unwrap();
    /// assert_eq!(d.dpdot_dq_tangent(), d.dpdot_dq);
    /// ```
    pub fn dpdot_dq_tangent(&self) -> Matrix {
        let (n, nq) = (self.p.len(), self.q.len());
        Matrix::from_fn(n, n, |r, c| Expr::add_all((0..nq).map(|k| self.dpdot_dq[(r, k)] * self.v[(k, c)])))
    }
}

/// The inverse dynamics `τ(q, p, a)` with their first derivatives, as shared DAGs.
#[derive(Clone, Debug, PartialEq)]
pub struct InverseDynamicsDerivatives {
    /// The inverse dynamics.
    pub id: InverseDynamics,
    /// `V(q)` of `q' = V(q) p` (`n_q × n`).
    pub v: Matrix,
    /// `∂τ/∂q` (`n × n_q`), in the coordinates `q`.
    pub dtau_dq: Matrix,
    /// `∂τ/∂p` (`n × n`).
    pub dtau_dp: Matrix,
    /// `∂τ/∂a = M(q)` (`n × n`).
    pub dtau_da: Matrix,
}

impl InverseDynamicsDerivatives {
    /// `∂τ/∂q · V(q)` (`n × n`), the tangent-space derivative of Pinocchio's
    /// `computeRNEADerivatives` (see [`DynamicsDerivatives::dpdot_dq_tangent`]).
    pub fn dtau_dq_tangent(&self) -> Matrix {
        let (n, nq) = (self.id.p.len(), self.id.q.len());
        Matrix::from_fn(n, n, |r, c| Expr::add_all((0..nq).map(|k| self.dtau_dq[(r, k)] * self.v[(k, c)])))
    }
}

/// `∂f/∂x` for each of `xs` (columns) of each of `f` (rows), one memoized differentiator per
/// variable over all of `f`.
fn jacobian(f: &[Expr], xs: &[Expr]) -> Matrix {
    let mut m = Matrix::zeros(f.len(), xs.len());
    for (c, x) in xs.iter().enumerate() {
        let mut d = Differentiator::new(*x);
        for (r, e) in f.iter().enumerate() {
            m[(r, c)] = d.diff(*e);
        }
    }
    m
}

/// The articulated-body forward dynamics of `sys` with generalized forces `τ` added on every
/// quasi-velocity, and `∂p'/∂q`, `∂p'/∂p`, `∂p'/∂τ = M⁻¹`, as shared DAGs (see the module
/// docs for the construction and the free joint's tangent space).
///
/// # Errors
/// Those of [`forward_dynamics`]: constraints and flexible bodies are not covered.
///
/// # Example
/// ```
/// use poincare_cas::Expr;
/// use poincare_multibody::{Body, Joint, MultibodySystem, forward_dynamics_derivatives};
///
/// // A pendulum: m l² a'' = τ − m g l cos a.
/// let (m, l, g) = (Expr::symbol("m"), Expr::symbol("l"), Expr::symbol("g"));
/// let joint = Joint::revolute(1, [0, 0, 1].map(Expr::int), "a", "w").unwrap();
/// let body = Body::rigid(1).mass(m).com([l, 0.into(), 0.into()]).build().unwrap();
/// let sys = MultibodySystem::builder()
///     .joint(joint)
///     .body(body)
///     .chain(&[(1, 1)])
///     .gravity([0.into(), -g, 0.into()])
///     .build()
///     .unwrap();
/// let d = forward_dynamics_derivatives(&sys).unwrap();
/// let a = Expr::symbol("a");
/// let at = [(a, 0.3), (m, 1.5), (l, 0.7), (g, 9.81)];
/// let dq = d.dpdot_dq[(0, 0)].eval(&at).unwrap();
/// assert!((dq - 9.81 * 0.3f64.sin() / 0.7).abs() < 1e-12);
/// let minv = d.dpdot_dtau[(0, 0)].eval(&at).unwrap();
/// assert!((minv - 1.0 / (1.5 * 0.49)).abs() < 1e-12);
/// assert!(d.dpdot_dp[(0, 0)].is_zero());
/// ```
pub fn forward_dynamics_derivatives(sys: &MultibodySystem) -> Result<DynamicsDerivatives, MultibodyError> {
    refuse_uncovered(sys, "articulated-body forward dynamics")?;
    let kin = SystemKinematics::new(sys)?;
    let plain = forward_dynamics(sys)?;
    let mut taken = poincare_cas::free_symbols_all(&plain.p_dot);
    taken.extend(kin.q.iter().chain(&kin.p).copied());
    let tau = fresh_symbols(&kin.p, "tau_", "", &taken);
    let mut with_tau = sys.clone();
    for (j, off) in &kin.joint_offset {
        let k = kin.joints[j].h.cols();
        if k > 0 {
            with_tau.forces.push(Force::Joint { joint: *j, values: tau[*off..off + k].to_vec() });
        }
    }
    let fd = forward_dynamics(&with_tau)?;
    Ok(DynamicsDerivatives {
        dpdot_dq: jacobian(&fd.p_dot, &fd.q),
        dpdot_dp: jacobian(&fd.p_dot, &fd.p),
        dpdot_dtau: jacobian(&fd.p_dot, &tau),
        v: kin.v_mat(),
        q: fd.q,
        p: fd.p,
        tau,
        p_dot: fd.p_dot,
    })
}

/// The recursive Newton–Euler inverse dynamics of `sys` ([`inverse_dynamics`]) with
/// `∂τ/∂q`, `∂τ/∂p` and `∂τ/∂a = M`, as shared DAGs (see the module docs).
///
/// # Errors
/// Those of [`inverse_dynamics`].
///
/// # Example
/// ```
/// use poincare_cas::Expr;
/// use poincare_multibody::{Body, Joint, MultibodySystem, inverse_dynamics_derivatives};
///
/// let (m, l) = (Expr::symbol("m"), Expr::symbol("l"));
/// let joint = Joint::revolute(1, [0, 0, 1].map(Expr::int), "a", "w").unwrap();
/// let body = Body::rigid(1).mass(m).com([l, 0.into(), 0.into()]).build().unwrap();
/// let sys = MultibodySystem::builder().joint(joint).body(body).chain(&[(1, 1)]).build().unwrap();
/// let d = inverse_dynamics_derivatives(&sys).unwrap();
/// assert_eq!(d.dtau_da[(0, 0)], m * l.powi(2));
/// ```
pub fn inverse_dynamics_derivatives(
    sys: &MultibodySystem,
) -> Result<InverseDynamicsDerivatives, MultibodyError> {
    let id = inverse_dynamics(sys)?;
    let kin = SystemKinematics::new(sys)?;
    Ok(InverseDynamicsDerivatives {
        dtau_dq: jacobian(&id.tau, &id.q),
        dtau_dp: jacobian(&id.tau, &id.p),
        dtau_da: jacobian(&id.tau, &id.a),
        v: kin.v_mat(),
        id,
    })
}

/// The factors of `∂p'/∂x = −M⁻¹ ∂τ/∂x` at `a = p'` (`x` = q, p; Carpentier and Mansard's
/// identity), for compiling the derivatives with the products formed in numbers
/// ([`CompiledDerivatives::from_factors`](crate::CompiledDerivatives::from_factors)): on the
/// robots of example-robot-data these tapes have 0.58–0.72 times the operations of the plain
/// derivative's, before the `2n³` multiply-adds of the products (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct DerivativeFactors {
    /// Configuration coordinates (`n_q`).
    pub q: Vec<Expr>,
    /// Quasi-velocities (`n`).
    pub p: Vec<Expr>,
    /// The symbols of the generalized forces `τ`, as in [`DynamicsDerivatives::tau`].
    pub tau: Vec<Expr>,
    /// `V(q)` of `q' = V(q) p` (`n_q × n`).
    pub v: Matrix,
    /// `p'` (`n`), the articulated-body forward dynamics with `τ` added.
    pub p_dot: Vec<Expr>,
    /// `M⁻¹ = ∂p'/∂τ` (`n × n`).
    pub minv: Matrix,
    /// `∂τ/∂q` of the inverse dynamics at `a = p'` (`n × n_q`).
    pub dtau_dq: Matrix,
    /// `∂τ/∂p` of the inverse dynamics at `a = p'` (`n × n`).
    pub dtau_dp: Matrix,
}

impl DerivativeFactors {
    /// `∂τ/∂q · V(q)` at `a = p'` (`n × n`), the tangent-space form.
    pub fn dtau_dq_tangent(&self) -> Matrix {
        let (n, nq) = (self.p.len(), self.q.len());
        Matrix::from_fn(n, n, |r, c| Expr::add_all((0..nq).map(|k| self.dtau_dq[(r, k)] * self.v[(k, c)])))
    }
}

/// The forward dynamics of `sys` with generalized forces `τ` added, `M⁻¹ = ∂p'/∂τ`, and the
/// derivatives `∂τ/∂q`, `∂τ/∂p` of the recursive Newton–Euler inverse dynamics at `a = p'`, as
/// shared DAGs: the factors of `∂p'/∂x = −M⁻¹ ∂τ/∂x`.
///
/// # Errors
/// Those of [`forward_dynamics`] and [`inverse_dynamics`].
///
/// # Example
/// ```
/// use poincare_cas::Expr;
/// use poincare_multibody::{Body, Joint, MultibodySystem, derivative_factors, forward_dynamics_derivatives};
///
/// let (m, l, g) = (Expr::symbol("m"), Expr::symbol("l"), Expr::symbol("g"));
/// let joint = Joint::revolute(1, [0, 0, 1].map(Expr::int), "a", "w").unwrap();
/// let body = Body::rigid(1).mass(m).com([l, 0.into(), 0.into()]).build().unwrap();
/// let sys = MultibodySystem::builder()
///     .joint(joint)
///     .body(body)
///     .chain(&[(1, 1)])
///     .gravity([0.into(), -g, 0.into()])
///     .build()
///     .unwrap();
/// let (f, d) = (derivative_factors(&sys).unwrap(), forward_dynamics_derivatives(&sys).unwrap());
/// let at = [(Expr::symbol("a"), 0.3), (m, 1.5), (l, 0.7), (g, 9.81)];
/// let product = -(f.minv[(0, 0)] * f.dtau_dq[(0, 0)]);
/// assert!((product.eval(&at).unwrap() - d.dpdot_dq[(0, 0)].eval(&at).unwrap()).abs() < 1e-12);
/// ```
pub fn derivative_factors(sys: &MultibodySystem) -> Result<DerivativeFactors, MultibodyError> {
    refuse_uncovered(sys, "articulated-body forward dynamics")?;
    let kin = SystemKinematics::new(sys)?;
    let plain = forward_dynamics(sys)?;
    let mut taken = poincare_cas::free_symbols_all(&plain.p_dot);
    taken.extend(kin.q.iter().chain(&kin.p).copied());
    let tau = fresh_symbols(&kin.p, "tau_", "", &taken);
    let mut with_tau = sys.clone();
    for (j, off) in &kin.joint_offset {
        let k = kin.joints[j].h.cols();
        if k > 0 {
            with_tau.forces.push(Force::Joint { joint: *j, values: tau[*off..off + k].to_vec() });
        }
    }
    let fd = forward_dynamics(&with_tau)?;
    let id = inverse_dynamics(sys)?;
    let at: Vec<(Expr, Expr)> = id.a.iter().copied().zip(fd.p_dot.iter().copied()).collect();
    let at_pdot = |m: Matrix| -> Matrix {
        let entries = poincare_cas::subs_all(m.as_slice(), &at);
        Matrix::from_fn(m.rows(), m.cols(), |r, c| entries[r * m.cols() + c])
    };
    Ok(DerivativeFactors {
        minv: jacobian(&fd.p_dot, &tau),
        dtau_dq: at_pdot(jacobian(&id.tau, &id.q)),
        dtau_dp: at_pdot(jacobian(&id.tau, &id.p)),
        v: kin.v_mat(),
        q: fd.q,
        p: fd.p,
        tau,
        p_dot: fd.p_dot,
    })
}
