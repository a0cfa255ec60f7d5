//! # poincare-jit
//!
//! Native code for `poincare-cas` expressions and the numeric runtime around it.
//!
//! - [`OdeModel`]: an ODE `x' = f(t, x, u, θ)` (optionally with a mass-matrix block) in
//!   symbolic form, validated once.
//! - [`JitFunction`]: a `poincare_cas::Tape` compiled to native code with Cranelift, giving
//!   the interpreter's numbers bit for bit.
#![allow(non_snake_case)]

mod closed_loop;
mod error;
mod jit;
mod model;
mod numeric;
mod output;
mod solve;
mod sweep;
mod system;
mod trajectory;

pub use closed_loop::{ClosedLoop, ClosedLoopSpec};
pub use error::JitError;
pub use jit::{JitEvaluator, JitFunction, JitOptions, RawFn, poincare_sign};
pub use model::{MassBlock, OdeModel, OdeModelBuilder};
pub use numeric::{LeastNorm, Lu};
pub use solve::{Method, OutputTimes, Progress, SolverOptions, simulate};
pub use sweep::{SweepCase, sweep};
pub use system::{CompiledModel, ModelSystem, OdeSystem};
pub use trajectory::{SolverStats, Trajectory};
