//! # poincare-jit
//!
//! Native code for `poincare-cas` expressions and the numeric runtime around it.
//!
//! - [`OdeModel`]: an ODE `x' = f(t, x, u, θ)` (optionally with a mass-matrix block) in
//!   symbolic form, validated once.
#![allow(non_snake_case)]

mod error;
mod model;

pub use error::JitError;
pub use model::{MassBlock, OdeModel, OdeModelBuilder};
