//! # poincare-jit
//!
//! Native code for `poincare-cas` expressions: the [`Jit`] backend of `poincare-model`.
//!
//! - [`JitFunction`]: a `poincare_cas::Tape` compiled to native code with Cranelift, giving
//!   the interpreter's numbers bit for bit; large tapes become chunk functions compiled in
//!   parallel.
//! - [`Jit`]: the [`poincare_model::Backend`] built on it; [`CompiledModel`], [`ModelSystem`]
//!   and [`ClosedLoop`] are the model crate's compiled models and closed loops with native
//!   code, integrated by `poincare_model::simulate`.
//! - [`sweep`]: parameter and initial-condition sweeps in parallel; [`sweep_with`] stops one
//!   early on a cancellation check (such as Ctrl-C), which [`Interruptible`] puts into any run.
//!
//! ```
//! use poincare_cas::Expr;
//! use poincare_jit::CompiledModel;
//! use poincare_model::{Method, OdeModel, SolverOptions, simulate};
//!
//! let (t, q, p) = (Expr::symbol("t"), Expr::symbol("q"), Expr::symbol("p"));
//! let model = OdeModel::builder(t).state(q, p).state(p, -q).build().unwrap();
//! let mut sys = CompiledModel::new(&model, false).unwrap().bind(&[], &[]).unwrap();
//! let opts = SolverOptions { rtol: 1e-10, atol: 1e-12, ..SolverOptions::default() };
//! let tr = simulate(&mut sys, Method::Dopri5, 0.0, &[1.0, 0.0], 1.0, &opts, None).unwrap();
//! let (_, x) = tr.last().unwrap();
//! assert!((x[0] - 1f64.cos()).abs() < 1e-9);
//! ```

mod backend;
mod error;
mod jit;
mod sweep;

pub use backend::{ClosedLoop, CompiledModel, Jit, ModelSystem};
pub use error::{CraneliftError, JitError};
pub use jit::{JitEvaluator, JitFunction, JitOptions, RawFn, poincare_sign};
pub use sweep::{Interruptible, SweepCase, sweep, sweep_with};
