//! [`CompiledModel`]: an [`OdeModel`] compiled by a [`Backend`], and [`ModelSystem`], the same
//! with its parameter and input values bound, an [`OdeSystem`].

use poincare_cas::{Expr, Matrix};

use crate::numeric::LeastNorm;

use crate::backend::{Backend, Evaluate, Interpreter};
use crate::error::ModelError;
use crate::mass_solve::MassSolve;
use crate::model::OdeModel;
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
    invariants: Option<B::Evaluator>,
    jacobian: Option<B::Evaluator>,
}

impl<B: Backend> CompiledModel<B> {
    /// Compiles the right-hand side and the mass matrix (with its constraint rows, and the
    /// invariants with their Jacobian `∂φ/∂x` for the projections); with `jacobian`, also
    /// `∂rhs/∂x` and `∂rhs/∂t` (used by the stiff solver for models without a mass block).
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
            Some(b) => {
                let mut out = b.matrix().as_slice().to_vec();
                if let Some(c) = b.constraints() {
                    out.extend_from_slice(c.a().as_slice());
                    out.extend_from_slice(c.b());
                }
                Some(B::compile(&out, &layout)?)
            }
            None => None,
        };
        let invariants = if model.invariants().is_empty() {
            None
        } else {
            let phi: Vec<Expr> = model.invariants().iter().map(|i| i.expr).collect();
            let mut out = phi.clone();
            out.extend(Matrix::jacobian(&phi, model.states()).into_vec());
            Some(B::compile(&out, &layout)?)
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
        Ok(CompiledModel { model: model.clone(), rhs, mass, invariants, jacobian })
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
        let block = m.mass().map(MassSolve::new);
        let h = m.invariants().len();
        Ok(ModelSystem {
            names: m.states().iter().map(|s| s.to_string()).collect(),
            rhs: self.rhs.clone(),
            mass: self.mass.clone(),
            invariants: self.invariants.clone().map(|e| Invariants {
                eval: e,
                names: m.invariants().iter().map(|i| i.name.clone()).collect(),
                buf: vec![0.0; h + h * n],
                solver: LeastNorm::new(h, n),
                step: vec![0.0; n],
            }),
            jacobian: self.jacobian.clone(),
            jac_buf: vec![0.0; if self.jacobian.is_some() { n * n + n } else { 0 }],
            block,
            args,
            n,
            n_u: m.n_inputs(),
        })
    }
}

/// A [`CompiledModel`] with values for its inputs and parameters: an [`OdeSystem`].
/// The mass block, if any, is solved at every call (sparse `Lᵀ L` or LU, and the multipliers
/// of its constraint rows by a Schur complement); a model with constraints is projected back
/// onto them after every accepted step ([`OdeSystem::project`]) and reports its multipliers
/// and constraint residuals as [`OdeSystem::outputs`].
#[derive(Clone, Debug)]
pub struct ModelSystem<B: Backend> {
    pub(crate) names: Vec<String>,
    rhs: B::Evaluator,
    pub(crate) mass: Option<B::Evaluator>,
    pub(crate) invariants: Option<Invariants<B::Evaluator>>,
    jacobian: Option<B::Evaluator>,
    jac_buf: Vec<f64>,
    pub(crate) block: Option<MassSolve>,
    pub(crate) args: Vec<f64>,
    pub(crate) n: usize,
    n_u: usize,
}

/// The compiled invariants `φ` with their Jacobian, and the workspace of the Newton steps.
#[derive(Clone, Debug)]
pub(crate) struct Invariants<E> {
    pub eval: E,
    pub names: Vec<String>,
    /// `φ` (h), then `∂φ/∂x` (h × n, row-major).
    pub buf: Vec<f64>,
    pub solver: LeastNorm,
    pub step: Vec<f64>,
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

    pub(crate) fn load(&mut self, t: f64, x: &[f64]) -> Result<(), ModelError> {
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
            mass.eval(&self.args, &mut block.buf)?;
            block.solve(dx, t)?;
        }
        Ok(())
    }

    fn project(&mut self, t: f64, x: &mut [f64]) -> Result<bool, ModelError> {
        self.project_onto_constraints(t, x)
    }

    fn output_names(&self) -> Vec<String> {
        self.constraint_output_names()
    }

    fn outputs(&mut self, t: f64, x: &[f64], out: &mut [f64]) -> Result<(), ModelError> {
        self.constraint_outputs(t, x, out)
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
