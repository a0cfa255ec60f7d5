//! The derivatives of the dynamics compiled by a [`Backend`] (the tape interpreter, or native
//! code with `poincare_jit::Jit`) and evaluated at numbers, with their input checked and their
//! output refused when it is not finite.

use poincare_cas::{Expr, Matrix};
use poincare_model::{Backend, Evaluate};

use crate::derivatives::{DerivativeFactors, DynamicsDerivatives, InverseDynamicsDerivatives};
use crate::error::MultibodyError;
use crate::inverse_dynamics::InverseDynamics;

/// The numbers of the forward dynamics' derivatives at one state; the matrices are
/// column-major (the layout of NumPy's Fortran order, Eigen and MATLAB): entry `(r, c)` of an
/// `n`-row matrix is at `r + n c`.
#[derive(Clone, Debug, PartialEq)]
pub struct DerivativeValues {
    /// `p'` (`n`).
    pub p_dot: Vec<f64>,
    /// `∂p'/∂q` (`n × n_q`, or `n × n` in the tangent space).
    pub dpdot_dq: Vec<f64>,
    /// `∂p'/∂p` (`n × n`).
    pub dpdot_dp: Vec<f64>,
    /// `∂p'/∂τ = M⁻¹` (`n × n`).
    pub dpdot_dtau: Vec<f64>,
}

/// Symbols of `exprs` that are none of `known`, sorted by name.
fn other_symbols(exprs: &[Expr], known: &[Expr]) -> Vec<Expr> {
    let mut out: Vec<Expr> =
        poincare_cas::free_symbols_all(exprs).into_iter().filter(|s| !known.contains(s)).collect();
    out.sort_by_key(|s| s.to_string());
    out
}

/// Column-major entries of `m`.
fn columns(m: &Matrix) -> impl Iterator<Item = Expr> + '_ {
    (0..m.cols()).flat_map(move |c| (0..m.rows()).map(move |r| m[(r, c)]))
}

/// Checks the length and finiteness of `values` (called `what`).
fn check(what: &str, values: &[f64], expected: usize) -> Result<(), MultibodyError> {
    if values.len() != expected {
        return Err(MultibodyError::ValueLength { what: what.into(), expected, got: values.len() });
    }
    if let Some((index, value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(MultibodyError::NonFiniteValue { what: what.into(), index, value: *value });
    }
    Ok(())
}

/// The first entry of a column-major `rows`-row block that is not finite, as `(row, col)`.
fn non_finite(block: &[f64], rows: usize) -> Option<(usize, usize)> {
    block.iter().position(|v| !v.is_finite()).map(|i| (i % rows.max(1), i / rows.max(1)))
}

/// [`DynamicsDerivatives`] compiled once by the backend `B`: `p'`, `∂p'/∂q`, `∂p'/∂p` and
/// `∂p'/∂τ` at `(q, p, τ)` and the values of the model's other symbols
/// ([`parameters`](Self::parameters): inputs and parameters).
#[derive(Clone, Debug)]
pub struct CompiledDerivatives<B: Backend> {
    n: usize,
    nq: usize,
    dq_cols: usize,
    parameters: Vec<Expr>,
    eval: B::Evaluator,
    args: Vec<f64>,
    out: Vec<f64>,
    /// Compiled from [`DerivativeFactors`]: the tape gives `p'`, `M⁻¹`, `∂τ/∂q` and `∂τ/∂p`,
    /// and the products are formed in numbers.
    factors: bool,
    /// `∂p'/∂q` and `∂p'/∂p` as the products write them.
    products: Vec<f64>,
}

impl<B: Backend> CompiledDerivatives<B> {
    /// Compiles the factors `f` of `∂p'/∂x = −M⁻¹ ∂τ/∂x`: `p'`, `M⁻¹` and the inverse
    /// dynamics' `∂τ/∂q` (with `tangent`, `∂τ/∂q · V(q)`) and `∂τ/∂p` as one function, and
    /// the two products formed in numbers at each [`eval`](Self::eval). The same results as
    /// [`new`](Self::new) up to rounding, from a smaller function (see
    /// [`DerivativeFactors`]).
    ///
    /// # Errors
    /// The backend's compilation errors.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// # use poincare_model::Interpreter;
    /// # use poincare_multibody::{Body, CompiledDerivatives, Joint, MultibodySystem, derivative_factors};
    /// let joint = Joint::revolute(1, [0, 0, 1].map(Expr::int), "a", "w").unwrap();
    /// let body = Body::rigid(1).mass(Expr::int(2)).com([Expr::int(1), 0.into(), 0.into()]).build().unwrap();
    /// let g = [0.into(), Expr::float(-9.81), 0.into()];
    /// let sys = MultibodySystem::builder().joint(joint).body(body).chain(&[(1, 1)]).gravity(g).build().unwrap();
    /// let mut f = CompiledDerivatives::<Interpreter>::from_factors(&derivative_factors(&sys).unwrap(), false).unwrap();
    /// let mut out = f.values();
    /// f.eval(&[0.1], &[0.5], &[4.0], &[], &mut out).unwrap();
    /// // p' = (τ − 2 g cos a) / 2, ∂p'/∂a = g sin a
    /// assert!((out.dpdot_dq[0] - 9.81 * 0.1f64.sin()).abs() < 1e-14);
    /// assert_eq!(out.dpdot_dtau, vec![0.5]);
    /// ```
    pub fn from_factors(f: &DerivativeFactors, tangent: bool) -> Result<Self, B::Error> {
        let n = f.p.len();
        let dq = if tangent { f.dtau_dq_tangent() } else { f.dtau_dq.clone() };
        let mut outputs = f.p_dot.clone();
        outputs.extend(columns(&dq));
        outputs.extend(columns(&f.dtau_dp));
        outputs.extend(columns(&f.minv));
        let known: Vec<Expr> = f.q.iter().chain(&f.p).chain(&f.tau).copied().collect();
        let parameters = other_symbols(&outputs, &known);
        let layout: Vec<Expr> = known.iter().chain(&parameters).copied().collect();
        let eval = B::compile(&outputs, &layout)?;
        Ok(CompiledDerivatives {
            n,
            nq: f.q.len(),
            dq_cols: dq.cols(),
            args: vec![0.0; layout.len()],
            parameters,
            eval,
            out: vec![0.0; outputs.len()],
            factors: true,
            products: vec![0.0; n * (dq.cols() + n)],
        })
    }

    /// Compiles `d`; with `tangent`, `∂p'/∂q` is the tangent-space `∂p'/∂q · V(q)`
    /// ([`DynamicsDerivatives::dpdot_dq_tangent`], `n × n`) instead of the coordinates'
    /// (`n × n_q`).
    ///
    /// # Errors
    /// The backend's compilation errors.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// # use poincare_model::Interpreter;
    /// # use poincare_multibody::{Body, CompiledDerivatives, DerivativeValues, Joint, MultibodySystem, forward_dynamics_derivatives};
    /// let joint = Joint::revolute(1, [0, 0, 1].map(Expr::int), "a", "w").unwrap();
    /// let body = Body::rigid(1).mass(Expr::int(2)).com([Expr::int(1), 0.into(), 0.into()]).build().unwrap();
    /// let sys = MultibodySystem::builder().joint(joint).body(body).chain(&[(1, 1)]).build().unwrap();
    /// let d = forward_dynamics_derivatives(&sys).unwrap();
    /// let mut f = CompiledDerivatives::<Interpreter>::new(&d, false).unwrap();
    /// let mut out = f.values();
    /// f.eval(&[0.1], &[0.5], &[4.0], &[], &mut out).unwrap();
    /// assert_eq!(out.p_dot, vec![2.0]);
    /// assert_eq!(out.dpdot_dtau, vec![0.5]);
    /// assert!(f.eval(&[f64::NAN], &[0.5], &[4.0], &[], &mut out).is_err());
    /// ```
    pub fn new(d: &DynamicsDerivatives, tangent: bool) -> Result<Self, B::Error> {
        let (n, nq) = (d.p.len(), d.q.len());
        let dq = if tangent { d.dpdot_dq_tangent() } else { d.dpdot_dq.clone() };
        let mut outputs = d.p_dot.clone();
        outputs.extend(columns(&dq));
        outputs.extend(columns(&d.dpdot_dp));
        outputs.extend(columns(&d.dpdot_dtau));
        let known: Vec<Expr> = d.q.iter().chain(&d.p).chain(&d.tau).copied().collect();
        let parameters = other_symbols(&outputs, &known);
        let layout: Vec<Expr> = known.iter().chain(&parameters).copied().collect();
        let eval = B::compile(&outputs, &layout)?;
        let len = outputs.len();
        Ok(CompiledDerivatives {
            n,
            nq,
            dq_cols: dq.cols(),
            args: vec![0.0; layout.len()],
            parameters,
            eval,
            out: vec![0.0; len],
            factors: false,
            products: Vec::new(),
        })
    }

    /// The symbols besides `q`, `p` and `τ` whose values [`eval`](Self::eval) takes, in its
    /// order (sorted by name): the model's inputs and parameters.
    pub fn parameters(&self) -> &[Expr] {
        &self.parameters
    }

    /// Buffers of the right sizes for [`eval`](Self::eval).
    pub fn values(&self) -> DerivativeValues {
        let n = self.n;
        DerivativeValues {
            p_dot: vec![0.0; n],
            dpdot_dq: vec![0.0; n * self.dq_cols],
            dpdot_dp: vec![0.0; n * n],
            dpdot_dtau: vec![0.0; n * n],
        }
    }

    /// Evaluates at `(q, p, τ)` with `parameters` (in the order of
    /// [`parameters`](Self::parameters)) into `out` (from [`values`](Self::values)).
    ///
    /// # Errors
    /// [`MultibodyError::ValueLength`] for a vector of the wrong length,
    /// [`MultibodyError::NonFiniteValue`] for a NaN or infinite value,
    /// [`MultibodyError::SingularMass`] when `p'` or `M⁻¹` is not finite (a singular inertia
    /// matrix), [`MultibodyError::NonFiniteResult`] for a derivative that is not finite.
    pub fn eval(
        &mut self,
        q: &[f64],
        p: &[f64],
        tau: &[f64],
        parameters: &[f64],
        out: &mut DerivativeValues,
    ) -> Result<(), MultibodyError> {
        let (n, nq) = (self.n, self.nq);
        check("q", q, nq)?;
        check("p", p, n)?;
        check("tau", tau, n)?;
        check("parameters", parameters, self.parameters.len())?;
        for (dst, src) in self.args.iter_mut().zip(q.iter().chain(p).chain(tau).chain(parameters)) {
            *dst = *src;
        }
        self.eval.eval(&self.args, &mut self.out)?;
        let (pd, rest) = self.out.split_at(n);
        let (mut dq, rest) = rest.split_at(n * self.dq_cols);
        let (mut dp, dtau) = rest.split_at(n * n);
        if non_finite(pd, n).is_some() || non_finite(dtau, n).is_some() {
            return Err(MultibodyError::SingularMass);
        }
        if self.factors {
            // −M⁻¹ [∂τ/∂q ∂τ/∂p], column by column (both column-major and adjacent).
            let b = &self.out[n..n + n * (self.dq_cols + n)];
            for (col, dst) in b.chunks_exact(n).zip(self.products.chunks_exact_mut(n)) {
                dst.fill(0.0);
                for (k, &bk) in col.iter().enumerate() {
                    if bk != 0.0 {
                        for (d, m) in dst.iter_mut().zip(&dtau[k * n..(k + 1) * n]) {
                            *d -= m * bk;
                        }
                    }
                }
            }
            (dq, dp) = self.products.split_at(n * self.dq_cols);
        }
        for (what, block) in [("∂p'/∂q", dq), ("∂p'/∂p", dp)] {
            if let Some((row, col)) = non_finite(block, n) {
                return Err(MultibodyError::NonFiniteResult { what: what.into(), row, col });
            }
        }
        let sizes = [
            (out.p_dot.len(), n, "p_dot"),
            (out.dpdot_dq.len(), dq.len(), "dpdot_dq"),
            (out.dpdot_dp.len(), n * n, "dpdot_dp"),
            (out.dpdot_dtau.len(), n * n, "dpdot_dtau"),
        ];
        if let Some((got, expected, what)) = sizes.into_iter().find(|(g, e, _)| g != e) {
            return Err(MultibodyError::ValueLength { what: what.into(), expected, got });
        }
        out.p_dot.copy_from_slice(pd);
        out.dpdot_dq.copy_from_slice(dq);
        out.dpdot_dp.copy_from_slice(dp);
        out.dpdot_dtau.copy_from_slice(dtau);
        Ok(())
    }
}

/// [`InverseDynamics`] compiled once by the backend `B`: `τ` at `(q, p, a)` and the values of
/// the model's other symbols.
#[derive(Clone, Debug)]
pub struct CompiledInverseDynamics<B: Backend> {
    n: usize,
    nq: usize,
    parameters: Vec<Expr>,
    eval: B::Evaluator,
    args: Vec<f64>,
}

impl<B: Backend> CompiledInverseDynamics<B> {
    /// Compiles `id`.
    ///
    /// # Errors
    /// The backend's compilation errors.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// # use poincare_model::Interpreter;
    /// # use poincare_multibody::{Body, CompiledInverseDynamics, Joint, MultibodySystem, inverse_dynamics};
    /// let joint = Joint::revolute(1, [0, 0, 1].map(Expr::int), "a", "w").unwrap();
    /// let body = Body::rigid(1).mass(Expr::int(2)).com([Expr::int(1), 0.into(), 0.into()]).build().unwrap();
    /// let sys = MultibodySystem::builder().joint(joint).body(body).chain(&[(1, 1)]).build().unwrap();
    /// let mut f = CompiledInverseDynamics::<Interpreter>::new(&inverse_dynamics(&sys).unwrap()).unwrap();
    /// let mut tau = [0.0];
    /// f.eval(&[0.1], &[0.5], &[3.0], &[], &mut tau).unwrap();
    /// assert_eq!(tau, [6.0]);
    /// ```
    pub fn new(id: &InverseDynamics) -> Result<Self, B::Error> {
        let known: Vec<Expr> = id.q.iter().chain(&id.p).chain(&id.a).copied().collect();
        let parameters = other_symbols(&id.tau, &known);
        let layout: Vec<Expr> = known.iter().chain(&parameters).copied().collect();
        let eval = B::compile(&id.tau, &layout)?;
        Ok(CompiledInverseDynamics {
            n: id.p.len(),
            nq: id.q.len(),
            args: vec![0.0; layout.len()],
            parameters,
            eval,
        })
    }

    /// The symbols besides `q`, `p` and `a` whose values [`eval`](Self::eval) takes, sorted by
    /// name.
    pub fn parameters(&self) -> &[Expr] {
        &self.parameters
    }

    /// `τ` at `(q, p, a)` with `parameters` into `tau`.
    ///
    /// # Errors
    /// [`MultibodyError::ValueLength`] for a vector of the wrong length,
    /// [`MultibodyError::NonFiniteValue`] for a NaN or infinite value,
    /// [`MultibodyError::NonFiniteResult`] when `τ` is not finite.
    pub fn eval(
        &mut self,
        q: &[f64],
        p: &[f64],
        a: &[f64],
        parameters: &[f64],
        tau: &mut [f64],
    ) -> Result<(), MultibodyError> {
        check("q", q, self.nq)?;
        check("p", p, self.n)?;
        check("a", a, self.n)?;
        check("parameters", parameters, self.parameters.len())?;
        if tau.len() != self.n {
            return Err(MultibodyError::ValueLength { what: "tau".into(), expected: self.n, got: tau.len() });
        }
        for (dst, src) in self.args.iter_mut().zip(q.iter().chain(p).chain(a).chain(parameters)) {
            *dst = *src;
        }
        self.eval.eval(&self.args, tau)?;
        if let Some((row, _)) = non_finite(tau, self.n) {
            return Err(MultibodyError::NonFiniteResult { what: "τ".into(), row, col: 0 });
        }
        Ok(())
    }
}

/// The numbers of the inverse dynamics' derivatives at one state, column-major as
/// [`DerivativeValues`].
#[derive(Clone, Debug, PartialEq)]
pub struct InverseDerivativeValues {
    /// `τ` (`n`).
    pub tau: Vec<f64>,
    /// `∂τ/∂q` (`n × n_q`, or `n × n` in the tangent space).
    pub dtau_dq: Vec<f64>,
    /// `∂τ/∂p` (`n × n`).
    pub dtau_dp: Vec<f64>,
    /// `∂τ/∂a = M` (`n × n`).
    pub dtau_da: Vec<f64>,
}

/// [`InverseDynamicsDerivatives`] compiled once by the backend `B`: `τ`, `∂τ/∂q`, `∂τ/∂p` and
/// `∂τ/∂a = M` at `(q, p, a)` and the values of the model's other symbols.
#[derive(Clone, Debug)]
pub struct CompiledInverseDerivatives<B: Backend> {
    n: usize,
    nq: usize,
    dq_cols: usize,
    parameters: Vec<Expr>,
    eval: B::Evaluator,
    args: Vec<f64>,
    out: Vec<f64>,
}

impl<B: Backend> CompiledInverseDerivatives<B> {
    /// Compiles `d`; with `tangent`, `∂τ/∂q` is the tangent-space `∂τ/∂q · V(q)`
    /// ([`InverseDynamicsDerivatives::dtau_dq_tangent`], `n × n`).
    ///
    /// # Errors
    /// The backend's compilation errors.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// # use poincare_model::Interpreter;
    /// # use poincare_multibody::{Body, CompiledInverseDerivatives, Joint, MultibodySystem, inverse_dynamics_derivatives};
    /// let joint = Joint::revolute(1, [0, 0, 1].map(Expr::int), "a", "w").unwrap();
    /// let body = Body::rigid(1).mass(Expr::int(2)).com([Expr::int(1), 0.into(), 0.into()]).build().unwrap();
    /// let sys = MultibodySystem::builder().joint(joint).body(body).chain(&[(1, 1)]).build().unwrap();
    /// let d = inverse_dynamics_derivatives(&sys).unwrap();
    /// let mut f = CompiledInverseDerivatives::<Interpreter>::new(&d, false).unwrap();
    /// let mut out = f.values();
    /// f.eval(&[0.1], &[0.5], &[3.0], &[], &mut out).unwrap();
    /// assert_eq!((out.tau[0], out.dtau_da[0]), (6.0, 2.0));
    /// ```
    pub fn new(d: &InverseDynamicsDerivatives, tangent: bool) -> Result<Self, B::Error> {
        let id = &d.id;
        let dq = if tangent { d.dtau_dq_tangent() } else { d.dtau_dq.clone() };
        let mut outputs = id.tau.clone();
        outputs.extend(columns(&dq));
        outputs.extend(columns(&d.dtau_dp));
        outputs.extend(columns(&d.dtau_da));
        let known: Vec<Expr> = id.q.iter().chain(&id.p).chain(&id.a).copied().collect();
        let parameters = other_symbols(&outputs, &known);
        let layout: Vec<Expr> = known.iter().chain(&parameters).copied().collect();
        let eval = B::compile(&outputs, &layout)?;
        Ok(CompiledInverseDerivatives {
            n: id.p.len(),
            nq: id.q.len(),
            dq_cols: dq.cols(),
            args: vec![0.0; layout.len()],
            parameters,
            eval,
            out: vec![0.0; outputs.len()],
        })
    }

    /// The symbols besides `q`, `p` and `a` whose values [`eval`](Self::eval) takes, sorted by
    /// name.
    pub fn parameters(&self) -> &[Expr] {
        &self.parameters
    }

    /// Buffers of the right sizes for [`eval`](Self::eval).
    pub fn values(&self) -> InverseDerivativeValues {
        let n = self.n;
        InverseDerivativeValues {
            tau: vec![0.0; n],
            dtau_dq: vec![0.0; n * self.dq_cols],
            dtau_dp: vec![0.0; n * n],
            dtau_da: vec![0.0; n * n],
        }
    }

    /// Evaluates at `(q, p, a)` with `parameters` into `out` (from [`values`](Self::values)).
    ///
    /// # Errors
    /// [`MultibodyError::ValueLength`] for a vector of the wrong length,
    /// [`MultibodyError::NonFiniteValue`] for a NaN or infinite value,
    /// [`MultibodyError::NonFiniteResult`] for a result that is not finite.
    pub fn eval(
        &mut self,
        q: &[f64],
        p: &[f64],
        a: &[f64],
        parameters: &[f64],
        out: &mut InverseDerivativeValues,
    ) -> Result<(), MultibodyError> {
        let n = self.n;
        check("q", q, self.nq)?;
        check("p", p, n)?;
        check("a", a, n)?;
        check("parameters", parameters, self.parameters.len())?;
        for (dst, src) in self.args.iter_mut().zip(q.iter().chain(p).chain(a).chain(parameters)) {
            *dst = *src;
        }
        self.eval.eval(&self.args, &mut self.out)?;
        let (tau, rest) = self.out.split_at(n);
        let (dq, rest) = rest.split_at(n * self.dq_cols);
        let (dp, da) = rest.split_at(n * n);
        for (what, block) in [("τ", tau), ("∂τ/∂q", dq), ("∂τ/∂p", dp), ("∂τ/∂a", da)] {
            if let Some((row, col)) = non_finite(block, n) {
                return Err(MultibodyError::NonFiniteResult { what: what.into(), row, col });
            }
        }
        let sizes = [
            (out.tau.len(), n, "tau"),
            (out.dtau_dq.len(), dq.len(), "dtau_dq"),
            (out.dtau_dp.len(), n * n, "dtau_dp"),
            (out.dtau_da.len(), n * n, "dtau_da"),
        ];
        if let Some((got, expected, what)) = sizes.into_iter().find(|(g, e, _)| g != e) {
            return Err(MultibodyError::ValueLength { what: what.into(), expected, got });
        }
        out.tau.copy_from_slice(tau);
        out.dtau_dq.copy_from_slice(dq);
        out.dtau_dp.copy_from_slice(dp);
        out.dtau_da.copy_from_slice(da);
        Ok(())
    }
}
