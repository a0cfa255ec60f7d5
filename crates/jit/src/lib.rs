//! # poincare-jit
//!
//! Will hold the Cranelift JIT of `poincare-cas` tapes, numeric pseudoinverse solves and ODE
//! simulation.
//!
//! Nothing is implemented yet: this crate is a placeholder in the workspace layout.
