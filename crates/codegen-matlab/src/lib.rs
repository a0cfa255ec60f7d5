//! # poincare-codegen-matlab
//!
//! Will hold MATLAB/Octave functions for `ode45`, runtime-pinv controllers and Simulink
//! S-functions.
//!
//! Nothing is implemented yet: this crate is a placeholder in the workspace layout.
