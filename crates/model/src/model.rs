//! [`OdeModel`]: an explicit (or mass-matrix) ODE in symbolic form, validated once.
//!
//! A model is `x' = f(t, x, u, θ)`, optionally with one block of equations in mass-matrix
//! form `M(t, x, u, θ) x'[k..k+m] = f[k..k+m]`. Multibody equations come this way
//! (`q' = V p`, `M p' = Q − C p − F`): the mass matrix stays symbolic and small, and the
//! solve is numeric at run time.
//!
//! Compiled code evaluates every model expression with one input vector laid out as
//! [`OdeModel::input_layout`]: `[t, x..., u..., θ...]`.

use poincare_cas::{Expr, Matrix, Node};
use rustc_hash::FxHashMap;

use crate::error::ModelError;

/// One block of equations in mass-matrix form: `M x'[start..start+m] = rhs[start..start+m]`,
/// optionally with constraint rows and their multipliers (see [`ConstraintRows`]).
#[derive(Clone, Debug, PartialEq)]
pub struct MassBlock {
    start: usize,
    matrix: Matrix,
    constraints: Option<ConstraintRows>,
}

/// Constraint rows on the velocities `y = x[block]` of a mass block (closed loops, rolling):
/// the block's equations become
///
/// ```text
/// M y' = rhs[block] + Aᵀ λ,    A y' = b
/// ```
///
/// with one multiplier `λᵢ` per row, solved together with the mass matrix at every call (a
/// Schur complement of `M`, never a symbolic inverse). The rows keep `A y = 0` invariant when
/// `b` is the derivative `−Ȧ y` (plus stabilizing terms); [`ModelSystem`](crate::ModelSystem)
/// projects the velocities back onto `A y = 0` after every accepted step.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstraintRows {
    a: Matrix,
    b: Vec<Expr>,
    names: Vec<String>,
}

impl ConstraintRows {
    /// Rows `A y' = b` with one name per row (the multiplier's column is `lambda_<name>`).
    ///
    /// # Errors
    /// [`ModelError::Dimension`] when `b` or `names` does not have one entry per row of `a`.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// # use poincare_model::ConstraintRows;
    /// // y1' − y2' = 0: the two velocities stay equal.
    /// let rows = ConstraintRows::new(Matrix::row(&[Expr::one(), -Expr::one()]), vec![Expr::zero()], vec!["tie".into()]).unwrap();
    /// assert_eq!(rows.len(), 1);
    /// ```
    pub fn new(a: Matrix, b: Vec<Expr>, names: Vec<String>) -> Result<ConstraintRows, ModelError> {
        for (what, got) in [("constraint right-hand sides", b.len()), ("constraint row names", names.len())] {
            if got != a.rows() {
                return Err(ModelError::Dimension { what: what.into(), expected: a.rows(), got });
            }
        }
        Ok(ConstraintRows { a, b, names })
    }

    /// The number of rows (and multipliers).
    pub fn len(&self) -> usize {
        self.a.rows()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.a.rows() == 0
    }

    /// `A`, one row per constraint, one column per state of the block.
    pub fn a(&self) -> &Matrix {
        &self.a
    }

    /// `b` of `A y' = b`.
    pub fn b(&self) -> &[Expr] {
        &self.b
    }

    /// The rows' names.
    pub fn names(&self) -> &[String] {
        &self.names
    }
}

/// A position-level constraint `φ(t, x) = 0` that the model's flow keeps (a closed loop's
/// closure): [`ModelSystem`](crate::ModelSystem) assembles initial states onto it and projects
/// back onto it after every accepted step, by Newton steps of least norm.
#[derive(Clone, Debug, PartialEq)]
pub struct Invariant {
    /// A name for messages (`loop coupler x`).
    pub name: String,
    /// `φ(t, x)`.
    pub expr: Expr,
}

impl MassBlock {
    /// The block `M x'[start..start + M.rows()] = rhs[start..start + M.rows()]`.
    ///
    /// The matrix must be square; [`OdeModelBuilder::build`] checks it fits the states.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// # use poincare_model::MassBlock;
    /// let m = Expr::symbol("m");
    /// let block = MassBlock::new(1, Matrix::diagonal(&[m]));
    /// assert_eq!(block.range(), 1..2);
    /// ```
    pub fn new(start: usize, matrix: Matrix) -> MassBlock {
        MassBlock { start, matrix, constraints: None }
    }

    /// The block with constraint rows `A y' = b` and their multipliers (see [`ConstraintRows`]).
    #[must_use]
    pub fn with_constraints(mut self, rows: ConstraintRows) -> MassBlock {
        self.constraints = (!rows.is_empty()).then_some(rows);
        self
    }

    /// The constraint rows, if any.
    pub fn constraints(&self) -> Option<&ConstraintRows> {
        self.constraints.as_ref()
    }

    /// The matrix `[M Aᵀ; A 0]` of the block's equations with their multipliers (`M` itself
    /// without constraint rows), row-major over `(y', −λ)`: with the right-hand side
    /// `(rhs[block], b)` it is the linear system a generated program solves by LU.
    pub fn kkt_matrix(&self) -> Matrix {
        let Some(c) = &self.constraints else { return self.matrix.clone() };
        let (m, k) = (self.size(), c.len());
        Matrix::from_fn(m + k, m + k, |i, j| match (i < m, j < m) {
            (true, true) => self.matrix[(i, j)],
            (true, false) => c.a[(j - m, i)],
            (false, true) => c.a[(i - m, j)],
            (false, false) => Expr::zero(),
        })
    }

    /// Index of the first state of the block.
    pub fn start(&self) -> usize {
        self.start
    }

    /// Number of equations in the block (`M` is `size × size`).
    pub fn size(&self) -> usize {
        self.matrix.rows()
    }

    /// The state indices the block covers.
    pub fn range(&self) -> std::ops::Range<usize> {
        self.start..self.start + self.size()
    }

    /// The symbolic mass matrix `M(t, x, u, θ)`.
    pub fn matrix(&self) -> &Matrix {
        &self.matrix
    }
}

/// A validated ODE model: time symbol, states with optional initial values, inputs,
/// parameters with optional default values, right-hand sides and an optional mass block.
///
/// Build one with [`OdeModel::builder`]. Every free symbol of every expression is the time,
/// a state, an input or a parameter; all names are distinct.
#[derive(Clone, Debug, PartialEq)]
pub struct OdeModel {
    name: String,
    time: Expr,
    states: Vec<Expr>,
    initial: Vec<Option<f64>>,
    inputs: Vec<Expr>,
    parameters: Vec<Expr>,
    defaults: Vec<Option<f64>>,
    rhs: Vec<Expr>,
    mass: Option<MassBlock>,
    invariants: Vec<Invariant>,
}

impl OdeModel {
    /// Starts a model with time symbol `time` (named `model` until [`OdeModelBuilder::name`]).
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// # use poincare_model::OdeModel;
    /// let (t, q, p, g) = (Expr::symbol("t"), Expr::symbol("q"), Expr::symbol("p"), Expr::symbol("g"));
    /// let model = OdeModel::builder(t)
    ///     .name("pendulum")
    ///     .state(q, p)
    ///     .state(p, -g * q.sin())
    ///     .parameter(g, Some(9.81))
    ///     .initial(q, 0.1)
    ///     .build()
    ///     .unwrap();
    /// assert_eq!(model.n_states(), 2);
    /// assert_eq!(model.input_layout(), vec![t, q, p, g]);
    ///
    /// let y = Expr::symbol("y");
    /// let err = OdeModel::builder(t).state(q, y).build().unwrap_err();
    /// assert!(err.to_string().contains("`y`"));
    /// ```
    pub fn builder(time: Expr) -> OdeModelBuilder {
        OdeModelBuilder {
            name: "model".to_string(),
            time,
            states: Vec::new(),
            rhs: Vec::new(),
            initial: Vec::new(),
            inputs: Vec::new(),
            parameters: Vec::new(),
            mass: None,
            invariants: Vec::new(),
        }
    }

    /// The model's name (an identifier for generated code and files).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The time symbol.
    pub fn time(&self) -> Expr {
        self.time
    }

    /// The state symbols, in order.
    pub fn states(&self) -> &[Expr] {
        &self.states
    }

    /// The initial value of each state, where one was given.
    pub fn initial_values(&self) -> &[Option<f64>] {
        &self.initial
    }

    /// The input symbols, in order.
    pub fn inputs(&self) -> &[Expr] {
        &self.inputs
    }

    /// The parameter symbols, in order.
    pub fn parameters(&self) -> &[Expr] {
        &self.parameters
    }

    /// The default value of each parameter, where one was given.
    pub fn parameter_defaults(&self) -> &[Option<f64>] {
        &self.defaults
    }

    /// The right-hand sides, one per state. Outside the mass block `x_i' = rhs[i]`; inside it
    /// `M x'[block] = rhs[block]`.
    pub fn rhs(&self) -> &[Expr] {
        &self.rhs
    }

    /// The mass-matrix block, if any.
    pub fn mass(&self) -> Option<&MassBlock> {
        self.mass.as_ref()
    }

    /// The constraint rows of the mass block, if any.
    pub fn constraints(&self) -> Option<&ConstraintRows> {
        self.mass.as_ref().and_then(MassBlock::constraints)
    }

    /// The position-level constraints the flow keeps.
    pub fn invariants(&self) -> &[Invariant] {
        &self.invariants
    }

    /// Number of states.
    pub fn n_states(&self) -> usize {
        self.states.len()
    }

    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.inputs.len()
    }

    /// Number of parameters.
    pub fn n_parameters(&self) -> usize {
        self.parameters.len()
    }

    /// The argument vector of every compiled model function: `[t, x..., u..., θ...]`.
    pub fn input_layout(&self) -> Vec<Expr> {
        let mut v = Vec::with_capacity(1 + self.states.len() + self.inputs.len() + self.parameters.len());
        v.push(self.time);
        v.extend_from_slice(&self.states);
        v.extend_from_slice(&self.inputs);
        v.extend_from_slice(&self.parameters);
        v
    }

    /// The initial state, with `overrides` (by state name) taking precedence over the model's
    /// initial values.
    ///
    /// # Errors
    /// [`ModelError::NotDeclared`] for an override naming no state, [`ModelError::MissingValue`]
    /// for a state with no value.
    pub fn initial_state(&self, overrides: &[(&str, f64)]) -> Result<Vec<f64>, ModelError> {
        resolve_values(&self.states, &self.initial, overrides, "initial state")
    }

    /// The parameter vector, with `overrides` (by name) taking precedence over the defaults.
    ///
    /// # Errors
    /// [`ModelError::NotDeclared`] for an override naming no parameter,
    /// [`ModelError::MissingValue`] for a parameter with no value.
    pub fn parameter_values(&self, overrides: &[(&str, f64)]) -> Result<Vec<f64>, ModelError> {
        resolve_values(&self.parameters, &self.defaults, overrides, "parameter")
    }

    /// The same model under another name and with `x0` as its initial state (what generated
    /// drivers take as their defaults).
    ///
    /// # Errors
    /// [`ModelError::Dimension`] when `x0` does not have one value per state.
    pub fn with_initial_state(&self, name: &str, x0: &[f64]) -> Result<OdeModel, ModelError> {
        if x0.len() != self.states.len() {
            return Err(ModelError::Dimension {
                what: "initial state".into(),
                expected: self.states.len(),
                got: x0.len(),
            });
        }
        let mut m = self.clone();
        m.name = name.to_string();
        m.initial = x0.iter().map(|v| Some(*v)).collect();
        Ok(m)
    }

    /// The position of the state named `name`.
    pub fn state_index(&self, name: &str) -> Option<usize> {
        self.states.iter().position(|s| s.as_symbol() == Some(name))
    }
}

/// The values of `symbols`: `defaults` with `overrides` (by name) over them; errors name `role`.
pub(crate) fn resolve_values(
    symbols: &[Expr],
    defaults: &[Option<f64>],
    overrides: &[(&str, f64)],
    role: &'static str,
) -> Result<Vec<f64>, ModelError> {
    let mut values = defaults.to_vec();
    for &(name, v) in overrides {
        let i = symbols
            .iter()
            .position(|s| s.as_symbol() == Some(name))
            .ok_or_else(|| ModelError::NotDeclared { name: name.to_string(), role })?;
        values[i] = Some(v);
    }
    values
        .iter()
        .zip(symbols)
        .map(|(v, s)| v.ok_or_else(|| ModelError::MissingValue { name: s.to_string(), role }))
        .collect()
}

/// Builder of an [`OdeModel`] (see [`OdeModel::builder`]); [`OdeModelBuilder::build`]
/// validates.
#[derive(Clone, Debug)]
pub struct OdeModelBuilder {
    name: String,
    time: Expr,
    states: Vec<Expr>,
    rhs: Vec<Expr>,
    initial: Vec<(Expr, f64)>,
    inputs: Vec<Expr>,
    parameters: Vec<(Expr, Option<f64>)>,
    mass: Option<MassBlock>,
    invariants: Vec<Invariant>,
}

impl OdeModelBuilder {
    /// Sets the model's name.
    #[must_use]
    pub fn name(mut self, name: &str) -> Self {
        self.name = name.to_string();
        self
    }

    /// Adds a state and its right-hand side.
    #[must_use]
    pub fn state(mut self, symbol: Expr, rhs: Expr) -> Self {
        self.states.push(symbol);
        self.rhs.push(rhs);
        self
    }

    /// Adds states and their right-hand sides (pairs in order; extra entries of the longer
    /// slice are reported by [`OdeModelBuilder::build`]).
    #[must_use]
    pub fn states(mut self, symbols: &[Expr], rhs: &[Expr]) -> Self {
        self.states.extend_from_slice(symbols);
        self.rhs.extend_from_slice(rhs);
        self
    }

    /// Sets the initial value of a state (declared before or after).
    #[must_use]
    pub fn initial(mut self, state: Expr, value: f64) -> Self {
        self.initial.push((state, value));
        self
    }

    /// Adds an input.
    #[must_use]
    pub fn input(mut self, symbol: Expr) -> Self {
        self.inputs.push(symbol);
        self
    }

    /// Adds a parameter with an optional default value.
    #[must_use]
    pub fn parameter(mut self, symbol: Expr, default: Option<f64>) -> Self {
        self.parameters.push((symbol, default));
        self
    }

    /// Sets the mass-matrix block.
    #[must_use]
    pub fn mass_block(mut self, block: MassBlock) -> Self {
        self.mass = Some(block);
        self
    }

    /// Adds a position-level constraint `φ(t, x) = 0` that the flow keeps (see [`Invariant`]).
    #[must_use]
    pub fn invariant(mut self, name: &str, expr: Expr) -> Self {
        self.invariants.push(Invariant { name: name.to_string(), expr });
        self
    }

    /// Validates and returns the model.
    ///
    /// # Errors
    /// [`ModelError::NotASymbol`] for a variable that is not a symbol,
    /// [`ModelError::DuplicateSymbol`] for a name declared twice, [`ModelError::Dimension`] for
    /// mismatched state/rhs counts or a mass block that is not square or does not fit,
    /// [`ModelError::UnknownSymbol`] naming a free symbol of no role (and where it occurs),
    /// [`ModelError::UndefinedFunction`] for a call of an undefined function,
    /// [`ModelError::NotDeclared`] for an initial value of a non-state.
    pub fn build(self) -> Result<OdeModel, ModelError> {
        if self.states.len() != self.rhs.len() {
            return Err(ModelError::Dimension {
                what: "right-hand sides per state".into(),
                expected: self.states.len(),
                got: self.rhs.len(),
            });
        }
        let mut roles: FxHashMap<Expr, &'static str> = FxHashMap::default();
        let mut declare = |e: Expr, role: &'static str| -> Result<(), ModelError> {
            if e.as_symbol().is_none() {
                return Err(ModelError::NotASymbol { role, expr: e.to_string() });
            }
            if let Some(first) = roles.insert(e, role) {
                return Err(ModelError::DuplicateSymbol { name: e.to_string(), first, second: role });
            }
            Ok(())
        };
        declare(self.time, "time")?;
        for &s in &self.states {
            declare(s, "state")?;
        }
        for &u in &self.inputs {
            declare(u, "input")?;
        }
        for &(p, _) in &self.parameters {
            declare(p, "parameter")?;
        }
        for (s, e) in self.states.iter().zip(&self.rhs) {
            check_expr(*e, &roles, &format!("rhs of {s}"))?;
        }
        if let Some(block) = &self.mass {
            let (r, c) = block.matrix.shape();
            if r != c {
                return Err(ModelError::Dimension {
                    what: "mass matrix columns".into(),
                    expected: r,
                    got: c,
                });
            }
            if block.start + r > self.states.len() {
                return Err(ModelError::Dimension {
                    what: format!("states covered by the mass block starting at {}", block.start),
                    expected: self.states.len(),
                    got: block.start + r,
                });
            }
            for (k, e) in block.matrix.as_slice().iter().enumerate() {
                check_expr(*e, &roles, &format!("mass matrix entry ({}, {})", k / c, k % c))?;
            }
            if let Some(rows) = &block.constraints {
                if rows.a.cols() != r {
                    return Err(ModelError::Dimension {
                        what: "constraint matrix columns (the mass block's states)".into(),
                        expected: r,
                        got: rows.a.cols(),
                    });
                }
                for (i, name) in rows.names.iter().enumerate() {
                    let context = format!("constraint row `{name}`");
                    for e in rows.a.row_vec(i).unwrap_or_default().iter().chain([&rows.b[i]]) {
                        check_expr(*e, &roles, &context)?;
                    }
                }
            }
        }
        for inv in &self.invariants {
            check_expr(inv.expr, &roles, &format!("invariant `{}`", inv.name))?;
        }
        let mut initial = vec![None; self.states.len()];
        for (s, v) in self.initial {
            let i = self
                .states
                .iter()
                .position(|x| *x == s)
                .ok_or_else(|| ModelError::NotDeclared { name: s.to_string(), role: "state" })?;
            initial[i] = Some(v);
        }
        let (parameters, defaults) = self.parameters.into_iter().unzip();
        Ok(OdeModel {
            name: self.name,
            time: self.time,
            states: self.states,
            initial,
            inputs: self.inputs,
            parameters,
            defaults,
            rhs: self.rhs,
            mass: self.mass,
            invariants: self.invariants,
        })
    }
}

/// Checks that every symbol of `e` has a role and that no undefined function occurs.
fn check_expr(e: Expr, roles: &FxHashMap<Expr, &'static str>, context: &str) -> Result<(), ModelError> {
    for n in Expr::postorder(&[e]) {
        match n.node() {
            Node::Sym(_) if !roles.contains_key(&n) => {
                return Err(ModelError::UnknownSymbol { name: n.to_string(), context: context.to_string() });
            }
            Node::Undef(name, _) | Node::Deriv(name, _, _) => {
                return Err(ModelError::UndefinedFunction {
                    name: name.to_string(),
                    context: context.to_string(),
                });
            }
            _ => {}
        }
    }
    Ok(())
}
