//! # poincare-jit
//!
//! Native code for `poincare-cas` expressions and the numeric runtime around it.
//!
//! - [`OdeModel`]: an ODE `x' = f(t, x, u, θ)` (optionally with a mass-matrix block) in
//!   symbolic form, validated once; [`CompiledModel`] compiles it and binds values into an
//!   [`OdeSystem`].
//! - [`JitFunction`]: a `poincare_cas::Tape` compiled to native code with Cranelift, giving
//!   the interpreter's numbers bit for bit; large tapes become chunk functions compiled in
//!   parallel.
//! - [`LeastNorm`] (`u = D⁺ b`) and [`Lu`]: allocation-free numeric solves; [`ClosedLoop`]:
//!   a plant under a decoupling law with a numeric pseudoinverse and an update law.
//! - [`simulate`]: Dormand–Prince 5(4) with dense output and the stiff Rosenbrock 2(3) pair,
//!   stopping on NaN, blow-up or step collapse with the partial [`Trajectory`]; CSV, JSON,
//!   PNG and SVG output; parallel [`sweep`]s.
//!
//! ```
//! use poincare_cas::Expr;
//! use poincare_jit::{CompiledModel, Method, OdeModel, SolverOptions, simulate};
//!
//! let (t, q, p) = (Expr::symbol("t"), Expr::symbol("q"), Expr::symbol("p"));
//! let model = OdeModel::builder(t).state(q, p).state(p, -q).build().unwrap();
//! let mut sys = CompiledModel::new(&model, false).unwrap().bind(&[], &[]).unwrap();
//! let opts = SolverOptions { rtol: 1e-10, atol: 1e-12, ..SolverOptions::default() };
//! let tr = simulate(&mut sys, Method::Dopri5, 0.0, &[1.0, 0.0], 1.0, &opts, None).unwrap();
//! let (_, x) = tr.last().unwrap();
//! assert!((x[0] - 1f64.cos()).abs() < 1e-9);
//! ```
#![allow(non_snake_case)]

mod closed_loop;
mod error;
mod jit;
mod model;
mod numeric;
mod output;
mod plot;
mod solve;
mod sweep;
mod system;
mod trajectory;

pub use closed_loop::{ClosedLoop, ClosedLoopSpec};
pub use error::JitError;
pub use jit::{JitEvaluator, JitFunction, JitOptions, RawFn, poincare_sign};
pub use model::{MassBlock, OdeModel, OdeModelBuilder};
pub use numeric::{LeastNorm, Lu, SparseLtl};
pub use solve::{Method, OutputTimes, Progress, SolverOptions, simulate};
pub use sweep::{SweepCase, sweep};
pub use system::{CompiledModel, ModelSystem, OdeSystem};
pub use trajectory::{SolverStats, Trajectory};
