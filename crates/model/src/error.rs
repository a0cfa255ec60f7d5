//! The error type of `poincare-model`.

use poincare_cas::CasError;
use thiserror::Error;

use crate::io_error::IoError;
use crate::shared_error::ExternalError;
use crate::trajectory::Trajectory;

/// Everything that can go wrong in `poincare-model`: model validation, tape compilation,
/// evaluation, numeric solves, simulation and output. User mistakes are values, never panics.
/// (Native compilation has its own error type in `poincare-jit`, which wraps this one.)
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ModelError {
    /// An error of the symbolic core (parsing, tape compilation, …).
    #[error(transparent)]
    Cas(#[from] CasError),
    /// A model expression contains a symbol that is not time, a state, an input or a parameter.
    #[error("symbol `{name}` in {context} is not the time, a state, an input or a parameter")]
    UnknownSymbol {
        /// The symbol.
        name: String,
        /// Where it occurs (for example `rhs of x2`).
        context: String,
    },
    /// A model expression calls an undefined function (such as `f(t)`), which has no value.
    #[error("undefined function `{name}` in {context} has no numeric value")]
    UndefinedFunction {
        /// The function name.
        name: String,
        /// Where it occurs.
        context: String,
    },
    /// A symbol plays two roles in a model (or appears twice in one role).
    #[error("symbol `{name}` is declared twice (as {first} and as {second})")]
    DuplicateSymbol {
        /// The symbol.
        name: String,
        /// Its first role.
        first: &'static str,
        /// Its second role.
        second: &'static str,
    },
    /// A model variable is not a plain symbol.
    #[error("{role} `{expr}` is not a symbol")]
    NotASymbol {
        /// The role (`state`, `input`, `parameter`, `time`).
        role: &'static str,
        /// The expression, printed.
        expr: String,
    },
    /// A value is given for a name the model does not declare.
    #[error("`{name}` is not a {role} of the model")]
    NotDeclared {
        /// The name.
        name: String,
        /// The role it was given for.
        role: &'static str,
    },
    /// Two sizes that must agree do not.
    #[error("dimension mismatch in {what}: expected {expected}, got {got}")]
    Dimension {
        /// What was measured.
        what: String,
        /// The size required.
        expected: usize,
        /// The size given.
        got: usize,
    },
    /// A parameter or initial value is needed but none was given.
    #[error("no value for {role} `{name}`")]
    MissingValue {
        /// The name.
        name: String,
        /// `parameter`, `initial state`, `input`.
        role: &'static str,
    },
    /// A numeric matrix lost rank where full rank is required.
    #[error("{op}: matrix has numerical rank {rank} < {required} (singular values {singular_values:?})")]
    RankDeficient {
        /// The operation.
        op: &'static str,
        /// Numerical rank found.
        rank: usize,
        /// Rank required.
        required: usize,
        /// All singular values, descending.
        singular_values: Vec<f64>,
    },
    /// A square matrix that must be invertible is numerically singular.
    #[error("{op}: matrix is singular at t = {time}")]
    Singular {
        /// The operation.
        op: &'static str,
        /// Simulation time (NaN outside simulation).
        time: f64,
    },
    /// Constraint rows that lost rank: a singular configuration of a closed loop (a linkage at
    /// a dead point), or constraints that are not independent there.
    #[error("the constraints lose rank at t = {time}: {} (a singular configuration)", depend(rows))]
    ConstraintRank {
        /// Simulation time (NaN outside simulation).
        time: f64,
        /// The rows that depend on the others.
        rows: Vec<String>,
    },
    /// Newton steps from the given state do not reach the constraints (a loop that cannot
    /// close there).
    #[error("constraint `{constraint}` does not close: residual {residual:e} after {steps} Newton steps")]
    NotAssembled {
        /// The constraint with the largest residual.
        constraint: String,
        /// Its residual.
        residual: f64,
        /// Newton steps taken.
        steps: usize,
    },
    /// A stop condition that is NaN or infinite where its sign must be told (at the start, or
    /// from some point of a step on, without a crossing before it).
    #[error(
        "the stop condition `{condition}` is not finite at t = {time} ({value}): its crossings cannot be told there"
    )]
    StopNotFinite {
        /// The condition.
        condition: String,
        /// The time from which it is not finite.
        time: f64,
        /// Its value there.
        value: f64,
    },
    /// Invalid solver settings.
    #[error("invalid solver option {name}: {detail}")]
    InvalidOption {
        /// The option.
        name: &'static str,
        /// What is wrong.
        detail: String,
    },
    /// A trajectory or plot file that the system refuses to write (a missing directory, no
    /// permission, a full disk).
    #[error("cannot write {what}: {source}")]
    Output {
        /// The file being written.
        what: String,
        /// The system's error.
        source: IoError,
    },
    /// A plot that the drawing backend fails to draw or save (feature `plot`).
    #[error("cannot write {what}: {source}")]
    Plot {
        /// The plot file.
        what: String,
        /// The backend's error.
        source: ExternalError,
    },
    /// Output refused before anything is written: a file extension the writer does not know,
    /// an empty trajectory to plot, a plot font that does not load.
    #[error("cannot write {what}: {reason}")]
    OutputRefused {
        /// What was to be written.
        what: String,
        /// Why it is refused.
        reason: &'static str,
    },
    /// Integration met a NaN or infinity that shrinking the step does not cure.
    #[error("non-finite value in the derivative of `{state}` at t = {time}")]
    NonFinite {
        /// Time of the last accepted step.
        time: f64,
        /// The state whose derivative (or trial value) is not finite.
        state: String,
        /// The trajectory up to `time`.
        partial: Box<Trajectory>,
    },
    /// A state exceeded the blow-up bound.
    #[error("state `{state}` = {value:e} exceeds the blow-up bound at t = {time}")]
    BlowUp {
        /// Time of the step.
        time: f64,
        /// The state.
        state: String,
        /// Its value.
        value: f64,
        /// The trajectory up to and including the offending step.
        partial: Box<Trajectory>,
    },
    /// The step size fell below the floor the arithmetic allows.
    #[error("step size {step:e} too small at t = {time} (largest error in `{state}`)")]
    StepSizeTooSmall {
        /// Time of the last accepted step.
        time: f64,
        /// The rejected step size.
        step: f64,
        /// The state with the largest scaled error in the last rejected step.
        state: String,
        /// The trajectory up to `time`.
        partial: Box<Trajectory>,
    },
    /// The system's right-hand side failed during integration (for instance the decoupling
    /// matrix of a closed loop lost rank): the time and state of the last accepted step, the
    /// cause, and the trajectory so far.
    #[error("the right-hand side failed after t = {time}: {source}")]
    RhsFailed {
        /// Time of the last accepted step.
        time: f64,
        /// The state there.
        state: Vec<f64>,
        /// What failed.
        source: Box<ModelError>,
        /// The trajectory up to `time`.
        partial: Box<Trajectory>,
    },
    /// An implicit method of diffsol gave up (repeated Newton or error-test failures, a step
    /// size below its floor): the method, the time reached, diffsol's reason and the
    /// trajectory so far.
    #[error("the {method} solver failed at t = {time}: {source}")]
    SolverFailed {
        /// The method (`bdf`, `sdirk`).
        method: &'static str,
        /// Time of the last accepted step.
        time: f64,
        /// diffsol's error.
        source: ExternalError,
        /// The trajectory up to `time`.
        partial: Box<Trajectory>,
    },
    /// The step budget is exhausted.
    #[error("{steps} steps taken without reaching the end time (at t = {time})")]
    TooManySteps {
        /// Time reached.
        time: f64,
        /// Steps taken.
        steps: usize,
        /// The trajectory up to `time`.
        partial: Box<Trajectory>,
    },
    /// The run was stopped from outside before it finished (a cancellation check such as
    /// Ctrl-C, for example in a sweep of `poincare-jit`); `time` is the time reached, the
    /// start time for a run that never began.
    #[error("interrupted at t = {time}")]
    Interrupted {
        /// The time reached (the last accepted step, or the start time).
        time: f64,
    },
}

/// `rows X, Y depend on the others` (or `row X depends …`).
fn depend(rows: &[String]) -> String {
    match rows {
        [] => "their rows depend on each other".to_string(),
        [one] => format!("row {one} depends on the others"),
        many => format!("rows {} depend on the others", many.join(", ")),
    }
}
