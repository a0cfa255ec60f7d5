//! # poincare-codegen-c
//!
//! Native code for [`poincare_model::OdeModel`]s and closed loops outside Rust: a self-contained C99 file
//! (right-hand side, Numerical Recipes wrapper, adaptive Dormand–Prince driver writing CSV),
//! the compile-run-read-back loop, a MATLAB MEX gateway, Fortran 90, and FMI 2.0 Model
//! Exchange FMUs.
//!
//! Closed loops ([`poincare_model::ClosedLoopSpec`]: a plant under `u = D⁺(v − c)` with
//! parameter estimates) get the same treatment: [`emit_closed_loop_c`] writes one C99 file with
//! `int closed_loop_rhs(t, z, params, dz)` on `z = [x; θ̂]` (law pieces from one tape, a Cholesky
//! least-norm solve that returns a status naming a rank loss instead of NaNs, then plant and
//! update law with `u` known), an accessor for the last `u` and the same driver;
//! [`simulate_closed_loop_c`] compiles and runs it; [`build_closed_loop_fmu`] packages it as an
//! FMU whose outputs are the inputs `u`; [`emit_closed_loop_mex`] wraps it in a MEX gateway
//! (`[dz, u] = closed_loop_mex(t, z, p)`), and [`emit_closed_loop_fortran`] writes the same
//! law, least-norm solve and rank test in Fortran 90 with its driver
//! ([`simulate_closed_loop_fortran`]).
//!
//! File names, MEX and Simulink function names and FMU identifiers are made valid for the tool
//! that reads them by one [`NameMap`] (shared with `poincare-codegen-matlab`): a model named
//! `2link` is written as `v_2link.c`, `v_2link_mex.c` and `v_2link.fmu`, and each file says so
//! in a comment.
//!
//! Every expression is printed from the common-subexpression-eliminated tape of
//! `poincare-cas` (one statement per operation, integer powers as products, large tapes
//! split into several functions), so generated code computes exactly what the tape
//! interpreter computes.
//!
//! ```
//! use poincare_cas::Expr;
//! use poincare_codegen_c::{CodegenOptions, simulate_c};
//! use poincare_model::OdeModel;
//!
//! let (t, q, p) = (Expr::symbol("t"), Expr::symbol("q"), Expr::symbol("p"));
//! let model = OdeModel::builder(t).name("oscillator").state(q, p).state(p, -q).build().unwrap();
//! let tr = simulate_c(&model, &[1.0, 0.0], &[], 1.0, &CodegenOptions::new()).unwrap();
//! assert!((tr.last().unwrap().1[0] - 1f64.cos()).abs() < 1e-7);
//! ```
#![allow(non_snake_case)]

mod c_source;
mod c_tape;
mod closed_loop;
mod closed_loop_f90;
mod closed_loop_fmu;
mod error;
mod f90_source;
mod f90_tape;
mod fmu;
mod lower;
mod mex;
mod names;
mod options;
mod prepare;
mod run;
mod simulate;

pub use c_source::{CSource, emit_c};
pub use closed_loop::{emit_closed_loop_c, simulate_closed_loop_c};
pub use closed_loop_f90::{emit_closed_loop_fortran, fortran_input, simulate_closed_loop_fortran};
pub use closed_loop_fmu::{build_closed_loop_fmu, emit_closed_loop_fmu_sources};
pub use error::CodegenError;
pub use f90_source::{FortranSource, emit_fortran, fortran_available, simulate_fortran};
pub use fmu::{FmuSources, build_fmu, emit_fmu_sources};
pub use mex::{emit_closed_loop_mex, emit_mex};
pub use names::NameMap;
pub use options::CodegenOptions;
pub use run::read_trajectory;
pub use simulate::simulate_c;
