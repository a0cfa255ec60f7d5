//! # poincare-nlcontrol
//!
//! Will hold the `System` type for `x' = f(x;θ) + g(x;θ) u`, `y = h(x)`, geometric tools (Lie
//! derivatives and brackets, distributions, relative degrees), inversion and adaptive designs,
//! and linear tools.
//!
//! Nothing is implemented yet: this crate is a placeholder in the workspace layout.
