//! # poincare-codegen-c
//!
//! Will hold C99 code generation (right-hand sides, an adaptive Runge–Kutta driver, FMUs) and
//! the compile-run-read-back loop.
//!
//! Nothing is implemented yet: this crate is a placeholder in the workspace layout.
