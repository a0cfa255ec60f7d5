//! # poincare-model
//!
//! What is simulated or emitted, independent of how it is compiled:
//!
//! - [`OdeModel`]: an ODE `x' = f(t, x, u, θ)` (optionally with a mass-matrix block) in
//!   symbolic form, validated once; [`ClosedLoopSpec`]: a plant under a decoupling law with a
//!   numeric pseudoinverse and an update law; [`OdeFile`]: an ODE model file (`[[state]]`
//!   tables, `docs/simulate-format.md`) read into an `OdeModel`, as `poincare simulate` and
//!   Python's `load_model` read it.
//! - [`Backend`]: how expressions become numeric functions. The tape [`Interpreter`] is here
//!   (`poincare-jit` adds native code); [`CompiledModel`] and [`ClosedLoop`] compile with any
//!   backend and implement [`OdeSystem`], the right-hand side the solvers integrate.
//! - [`LeastNorm`] (`u = D⁺ b`), [`Lu`] and [`SparseLtl`]: allocation-free numeric solves.
//! - [`simulate`]: Dormand–Prince 5(4) with dense output, the stiff Rosenbrock 2(3) pair and,
//!   with the `stiff` feature, diffsol's BDF and ESDIRK3(4); stopping on NaN, blow-up or step
//!   collapse with the partial [`Trajectory`], or at the located zero crossing of a
//!   [`StopWhen`] condition (written with parameters and outputs by name through
//!   [`StopWhen::resolve`]); CSV and JSON output, and PNG and SVG plots with the `plot` feature.
//!
//! ```
//! use poincare_cas::Expr;
//! use poincare_model::{InterpretedModel, Method, OdeModel, SolverOptions, simulate};
//!
//! let (t, q, p) = (Expr::symbol("t"), Expr::symbol("q"), Expr::symbol("p"));
//! let model = OdeModel::builder(t).state(q, p).state(p, -q).build().unwrap();
//! let mut sys = InterpretedModel::new(&model, false).unwrap().bind(&[], &[]).unwrap();
//! let opts = SolverOptions { rtol: 1e-10, atol: 1e-12, ..SolverOptions::default() };
//! let tr = simulate(&mut sys, Method::Dopri5, 0.0, &[1.0, 0.0], 1.0, &opts, None).unwrap();
//! let (_, x) = tr.last().unwrap();
//! assert!((x[0] - 1f64.cos()).abs() < 1e-9);
//! ```
#![allow(non_snake_case)]

mod backend;
mod closed_loop;
mod compiled;
mod constrained;
mod error;
mod io_error;
mod mass_solve;
mod model;
mod named_values;
mod numeric;
mod ode_file;
mod output;
#[cfg(feature = "plot")]
mod plot;
mod shared_error;
mod solve;
mod system;
mod trajectory;

pub use backend::{Backend, Evaluate, Interpreter};
pub use closed_loop::{ClosedLoop, ClosedLoopSpec, InterpretedClosedLoop};
pub use compiled::{CompiledModel, InterpretedModel, ModelSystem};
pub use error::ModelError;
pub use io_error::IoError;
pub use model::{ConstraintRows, Invariant, MassBlock, OdeModel, OdeModelBuilder};
pub use named_values::{NamedValue, ResolvedValues, ValueError, ValueSource, resolve_values};
pub use numeric::{LeastNorm, Lu, SparseLtl};
pub use ode_file::{OdeFile, OdeFileError, position_prefix, toml_position};
pub use shared_error::{ExternalError, Shared};
pub use solve::{
    Crossing, Method, OutputTimes, Progress, SolverOptions, StopError, StopNames, StopWhen, simulate,
};
pub use system::{OdeSystem, with_outputs};
pub use trajectory::{SolverStats, StopEvent, Trajectory};
