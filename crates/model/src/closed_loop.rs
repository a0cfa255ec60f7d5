//! [`ClosedLoopSpec`] and [`ClosedLoop`]: a plant under a decoupling control law whose pseudoinverse is numeric.
//!
//! The law is `u = D(x, θ̂)⁺ (v(t, x) − c(x, θ̂))` and the estimates follow `θ̂' = g(t, x, θ̂, u)`.
//! `D`, `c` and `v` stay symbolic and small; they are compiled together (sharing common
//! subexpressions) and the least-norm solve runs at every right-hand-side call on
//! preallocated buffers. This is how a law whose symbolic pseudoinverse would be megabytes
//! of text (the magnetic bearing's 5 × 8 `D`) is simulated.

use poincare_cas::{Expr, Matrix};

use crate::backend::{Backend, Evaluate, Interpreter};
use crate::error::ModelError;
use crate::numeric::LeastNorm;
use crate::system::OdeSystem;

/// A closed loop evaluated by the tape interpreter.
pub type InterpretedClosedLoop = ClosedLoop<Interpreter>;

/// The symbolic pieces of a closed loop (see the module docs). All expressions may use the
/// time, the plant states, the estimates, the inputs and the parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct ClosedLoopSpec {
    /// The time symbol.
    pub time: Expr,
    /// Plant states `x`.
    pub states: Vec<Expr>,
    /// Parameter estimates `θ̂` (empty for a non-adaptive law).
    pub estimates: Vec<Expr>,
    /// Plant inputs `u`.
    pub inputs: Vec<Expr>,
    /// Fixed parameters (plant constants, gains) with their values.
    pub parameters: Vec<(Expr, f64)>,
    /// Plant right-hand side `f(t, x, u)`, one per state.
    pub plant: Vec<Expr>,
    /// Decoupling matrix `D(x, θ̂)`: one row per controlled output, one column per input.
    pub decoupling: Matrix,
    /// Drift terms `c(x, θ̂)`, one per row of `D`.
    pub drift: Vec<Expr>,
    /// New inputs `v(t, x)` (reference dynamics), one per row of `D`.
    pub reference: Vec<Expr>,
    /// Update law `θ̂' = g(t, x, θ̂, u)`, one per estimate.
    pub update: Vec<Expr>,
}

/// A closed loop compiled by the backend `B`: an [`OdeSystem`] on `[x; θ̂]`.
#[derive(Clone, Debug)]
pub struct ClosedLoop<B: Backend> {
    names: Vec<String>,
    n_x: usize,
    n_th: usize,
    n_u: usize,
    m: usize,
    /// `(x', θ̂')` in one function.
    dynamics: B::Evaluator,
    law: B::Evaluator,
    solver: LeastNorm,
    args: Vec<f64>,
    law_buf: Vec<f64>,
    b: Vec<f64>,
    u: Vec<f64>,
}

impl<B: Backend> ClosedLoop<B> {
    /// Checks the dimensions and compiles the pieces.
    ///
    /// # Errors
    /// [`ModelError::Dimension`] for pieces of the wrong size; [`ModelError::Cas`] naming a
    /// symbol that is none of the declared ones; compilation errors of the backend.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// # use poincare_model::{ClosedLoopSpec, InterpretedClosedLoop, OdeSystem};
    /// // x' = u1 + u2 driven to 0 by v = -x: the least-norm law splits u evenly.
    /// let (t, x, u1, u2) = (Expr::symbol("t"), Expr::symbol("x"), Expr::symbol("u1"), Expr::symbol("u2"));
    /// let spec = ClosedLoopSpec {
    ///     time: t, states: vec![x], estimates: vec![], inputs: vec![u1, u2], parameters: vec![],
    ///     plant: vec![u1 + u2], decoupling: Matrix::row(&[Expr::one(), Expr::one()]),
    ///     drift: vec![Expr::zero()], reference: vec![-x], update: vec![],
    /// };
    /// let mut cl = InterpretedClosedLoop::new(&spec).unwrap();
    /// let mut dx = [0.0];
    /// cl.rhs(0.0, &[2.0], &mut dx).unwrap();
    /// assert!((dx[0] + 2.0).abs() < 1e-15);
    /// assert!(cl.last_input().iter().all(|u| (u + 1.0).abs() < 1e-15));
    /// ```
    pub fn new(spec: &ClosedLoopSpec) -> Result<ClosedLoop<B>, B::Error> {
        let (n_x, n_th, n_u) = (spec.states.len(), spec.estimates.len(), spec.inputs.len());
        let m = spec.decoupling.rows();
        let dim = |what: &str, expected, got| {
            if expected == got {
                Ok(())
            } else {
                Err(ModelError::Dimension { what: what.into(), expected, got })
            }
        };
        dim("plant right-hand sides", n_x, spec.plant.len())?;
        dim("decoupling matrix columns (inputs)", n_u, spec.decoupling.cols())?;
        dim("drift terms (rows of D)", m, spec.drift.len())?;
        dim("reference terms (rows of D)", m, spec.reference.len())?;
        dim("update laws (estimates)", n_th, spec.update.len())?;
        let mut layout = vec![spec.time];
        layout.extend_from_slice(&spec.states);
        layout.extend_from_slice(&spec.estimates);
        layout.extend_from_slice(&spec.inputs);
        layout.extend(spec.parameters.iter().map(|p| p.0));
        let mut law = spec.decoupling.as_slice().to_vec();
        law.extend_from_slice(&spec.drift);
        law.extend_from_slice(&spec.reference);
        // Plant and update laws are one function: both read (t, x, θ̂, u) and share their
        // subexpressions, and z' is written in one call.
        let mut dynamics = spec.plant.clone();
        dynamics.extend_from_slice(&spec.update);
        let dynamics = B::compile(&dynamics, &layout)?;
        let law = B::compile(&law, &layout)?;
        let mut args = vec![0.0; 1 + n_x + n_th + n_u];
        args.extend(spec.parameters.iter().map(|p| p.1));
        let names = spec.states.iter().chain(&spec.estimates).map(|s| s.to_string()).collect();
        Ok(ClosedLoop {
            names,
            n_x,
            n_th,
            n_u,
            m,
            dynamics,
            law,
            solver: LeastNorm::new(m, n_u),
            args,
            law_buf: vec![0.0; m * n_u + 2 * m],
            b: vec![0.0; m],
            u: vec![0.0; n_u],
        })
    }

    /// The input computed by the last [`OdeSystem::rhs`] call.
    pub fn last_input(&self) -> &[f64] {
        &self.u
    }

    /// Computes the control `u` at `(t, z)` (`z = [x; θ̂]`) into `u`.
    ///
    /// # Errors
    /// As [`OdeSystem::rhs`].
    pub fn control(&mut self, t: f64, z: &[f64], u: &mut [f64]) -> Result<(), ModelError> {
        self.compute_input(t, z)?;
        if u.len() != self.n_u {
            return Err(ModelError::Dimension {
                what: "control vector".into(),
                expected: self.n_u,
                got: u.len(),
            });
        }
        u.copy_from_slice(&self.u);
        Ok(())
    }

    fn compute_input(&mut self, t: f64, z: &[f64]) -> Result<(), ModelError> {
        let nz = self.n_x + self.n_th;
        if z.len() != nz {
            return Err(ModelError::Dimension {
                what: "closed-loop state".into(),
                expected: nz,
                got: z.len(),
            });
        }
        self.args[0] = t;
        self.args[1..1 + nz].copy_from_slice(z);
        self.law.eval(&self.args, &mut self.law_buf)?;
        let (dm, rest) = self.law_buf.split_at(self.m * self.n_u);
        let (c, v) = rest.split_at(self.m);
        for i in 0..self.m {
            self.b[i] = v[i] - c[i];
        }
        self.solver.solve(dm, &self.b, &mut self.u)?;
        self.args[1 + nz..1 + nz + self.n_u].copy_from_slice(&self.u);
        Ok(())
    }
}

impl<B: Backend> OdeSystem for ClosedLoop<B> {
    fn dim(&self) -> usize {
        self.n_x + self.n_th
    }

    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), ModelError> {
        self.compute_input(t, x)?;
        if dx.len() != self.dim() {
            return Err(ModelError::Dimension {
                what: "derivative vector".into(),
                expected: self.dim(),
                got: dx.len(),
            });
        }
        self.dynamics.eval(&self.args, dx)?;
        Ok(())
    }

    fn state_names(&self) -> Vec<String> {
        self.names.clone()
    }
}
