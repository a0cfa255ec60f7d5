//! [`CompiledModel`]: an [`OdeModel`] compiled by a [`Backend`], and [`ModelSystem`], the same
//! with its parameter and input values bound, an [`OdeSystem`].

use poincare_cas::{Expr, Matrix};

use crate::backend::{Backend, Evaluate, Interpreter};
use crate::error::ModelError;
use crate::model::OdeModel;
use crate::numeric::{Lu, SparseLtl};
use crate::system::OdeSystem;

/// An [`OdeModel`] evaluated by the tape interpreter.
pub type InterpretedModel = CompiledModel<Interpreter>;

/// An [`OdeModel`] compiled once: right-hand side, mass matrix and (on request) the Jacobian,
/// all taking the model's [`OdeModel::input_layout`], by the backend `B` (the
/// [`Interpreter`] here, native code in `poincare-jit`).
#[derive(Clone, Debug)]
pub struct CompiledModel<B: Backend> {
    model: OdeModel,
    rhs: B::Evaluator,
    mass: Option<B::Evaluator>,
    jacobian: Option<B::Evaluator>,
}

impl<B: Backend> CompiledModel<B> {
    /// Compiles the right-hand side and the mass matrix; with `jacobian`, also `∂rhs/∂x` and
    /// `∂rhs/∂t` (used by the stiff solver for models without a mass block).
    ///
    /// # Errors
    /// Compilation errors of the backend (a [`ModelError::Cas`] for a symbol the model does
    /// not declare).
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// # use poincare_model::{InterpretedModel, OdeModel};
    /// let (t, x, k) = (Expr::symbol("t"), Expr::symbol("x"), Expr::symbol("k"));
    /// let model = OdeModel::builder(t).state(x, -k * x).parameter(k, Some(2.0)).build().unwrap();
    /// let compiled = InterpretedModel::new(&model, true).unwrap();
    /// let mut sys = compiled.bind(&[], &[2.0]).unwrap();
    /// let mut dx = [0.0];
    /// poincare_model::OdeSystem::rhs(&mut sys, 0.0, &[3.0], &mut dx).unwrap();
    /// assert_eq!(dx[0], -6.0);
    /// ```
    pub fn new(model: &OdeModel, jacobian: bool) -> Result<CompiledModel<B>, B::Error> {
        let layout = model.input_layout();
        let rhs = B::compile(model.rhs(), &layout)?;
        let mass = match model.mass() {
            Some(b) => Some(B::compile(b.matrix().as_slice(), &layout)?),
            None => None,
        };
        let jacobian = if jacobian && model.mass().is_none() {
            let jx = Matrix::jacobian(model.rhs(), model.states());
            let jt: Vec<Expr> = model.rhs().iter().map(|f| f.diff(model.time())).collect();
            let mut all = jx.into_vec();
            all.extend(jt);
            Some(B::compile(&all, &layout)?)
        } else {
            None
        };
        Ok(CompiledModel { model: model.clone(), rhs, mass, jacobian })
    }

    /// The model.
    pub fn model(&self) -> &OdeModel {
        &self.model
    }

    /// The compiled right-hand side.
    pub fn rhs_evaluator(&self) -> &B::Evaluator {
        &self.rhs
    }

    /// Binds input and parameter values (in the model's order) into an [`OdeSystem`].
    ///
    /// # Errors
    /// [`ModelError::Dimension`] when a slice has the wrong length.
    pub fn bind(&self, inputs: &[f64], parameters: &[f64]) -> Result<ModelSystem<B>, ModelError> {
        let m = &self.model;
        let dim = |what: &str, expected, got| ModelError::Dimension { what: what.into(), expected, got };
        if inputs.len() != m.n_inputs() {
            return Err(dim("input values", m.n_inputs(), inputs.len()));
        }
        if parameters.len() != m.n_parameters() {
            return Err(dim("parameter values", m.n_parameters(), parameters.len()));
        }
        let n = m.n_states();
        let mut args = vec![0.0; 1 + n];
        args.extend_from_slice(inputs);
        args.extend_from_slice(parameters);
        let block = m.mass().map(|b| MassSolve::new(b.range(), b.matrix()));
        Ok(ModelSystem {
            names: m.states().iter().map(|s| s.to_string()).collect(),
            rhs: self.rhs.clone(),
            mass: self.mass.clone(),
            jacobian: self.jacobian.clone(),
            jac_buf: vec![0.0; if self.jacobian.is_some() { n * n + n } else { 0 }],
            block,
            args,
            n,
            n_u: m.n_inputs(),
        })
    }
}

/// How the mass block is solved at every call (allocation-free): a symmetric mass matrix by
/// sparse `Lᵀ L` over its structural pattern (no fill for the inertia matrix of a tree),
/// falling back to LU where it is not positive definite; any other by LU.
#[derive(Clone, Debug)]
struct MassSolve {
    range: std::ops::Range<usize>,
    ltl: Option<SparseLtl>,
    lu: Lu,
    m: Vec<f64>,
}

impl MassSolve {
    fn new(range: std::ops::Range<usize>, matrix: &Matrix) -> MassSolve {
        let n = matrix.rows();
        let at = |i: usize, j: usize| matrix.get(i, j).unwrap_or_default();
        let symmetric = (0..n).all(|i| (0..i).all(|j| at(i, j) == at(j, i)));
        let ltl = symmetric.then(|| SparseLtl::new(n, |i, j| !at(i, j).is_zero()));
        MassSolve { range, ltl, lu: Lu::new(n), m: vec![0.0; n * n] }
    }

    /// Overwrites `dx[range]` with `M⁻¹ dx[range]` for the values in `self.m`.
    fn solve(&mut self, dx: &mut [f64], t: f64) -> Result<(), ModelError> {
        let b = &mut dx[self.range.clone()];
        if let Some(ltl) = &mut self.ltl
            && ltl.factor(&self.m)
        {
            ltl.solve(b);
            return Ok(());
        }
        self.lu.factor(&self.m, "mass matrix", t)?;
        self.lu.solve(b);
        Ok(())
    }
}

/// A [`CompiledModel`] with values for its inputs and parameters: an [`OdeSystem`].
/// The mass block, if any, is solved at every call (see `MassSolve`).
#[derive(Clone, Debug)]
pub struct ModelSystem<B: Backend> {
    names: Vec<String>,
    rhs: B::Evaluator,
    mass: Option<B::Evaluator>,
    jacobian: Option<B::Evaluator>,
    jac_buf: Vec<f64>,
    block: Option<MassSolve>,
    args: Vec<f64>,
    n: usize,
    n_u: usize,
}

impl<B: Backend> ModelSystem<B> {
    /// Changes the input values (in the model's order), for example between simulation runs.
    ///
    /// # Errors
    /// [`ModelError::Dimension`] when `u` has the wrong length.
    pub fn set_inputs(&mut self, u: &[f64]) -> Result<(), ModelError> {
        if u.len() != self.n_u {
            return Err(ModelError::Dimension {
                what: "input values".into(),
                expected: self.n_u,
                got: u.len(),
            });
        }
        self.args[1 + self.n..1 + self.n + self.n_u].copy_from_slice(u);
        Ok(())
    }

    fn load(&mut self, t: f64, x: &[f64]) -> Result<(), ModelError> {
        if x.len() != self.n {
            return Err(ModelError::Dimension {
                what: "state vector".into(),
                expected: self.n,
                got: x.len(),
            });
        }
        self.args[0] = t;
        self.args[1..1 + self.n].copy_from_slice(x);
        Ok(())
    }
}

impl<B: Backend> OdeSystem for ModelSystem<B> {
    fn dim(&self) -> usize {
        self.n
    }

    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), ModelError> {
        self.load(t, x)?;
        self.rhs.eval(&self.args, dx)?;
        if let (Some(mass), Some(block)) = (&mut self.mass, &mut self.block) {
            mass.eval(&self.args, &mut block.m)?;
            block.solve(dx, t)?;
        }
        Ok(())
    }

    fn jacobian(
        &mut self,
        t: f64,
        x: &[f64],
        dfdx: &mut [f64],
        dfdt: &mut [f64],
    ) -> Result<bool, ModelError> {
        let Some(jac) = &mut self.jacobian else { return Ok(false) };
        self.args[0] = t;
        self.args[1..1 + self.n].copy_from_slice(x);
        jac.eval(&self.args, &mut self.jac_buf)?;
        let nn = self.n * self.n;
        dfdx.copy_from_slice(&self.jac_buf[..nn]);
        dfdt.copy_from_slice(&self.jac_buf[nn..]);
        Ok(true)
    }

    fn state_names(&self) -> Vec<String> {
        self.names.clone()
    }
}
