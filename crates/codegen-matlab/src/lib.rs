//! # poincare-codegen-matlab
//!
//! MATLAB/Octave output for models and controlled systems: a function `xdot = name(t, x, params)`
//! for `ode45`/`ode15s`, written from the CSE'd tape (numbered temporaries, split into
//! sub-functions and files when large, never one giant line), and a driver script that simulates
//! and plots; for laws too large to print (the paper's `MATLABSimulate`), a closed-loop function
//! that evaluates `D` and `c` and calls `pinv` at run time; and Simulink level-2 C S-functions
//! with a script that builds a model around each: one for a model ([`simulink_files`]), one for
//! a closed loop with the plant states and parameter estimates as continuous states and the
//! least-norm law in C ([`simulink_closed_loop_files`]).
//!
//! ```
//! use poincare_cas::Expr;
//! use poincare_codegen_matlab::{MatlabOptions, ode_function};
//! use poincare_model::OdeModel;
//!
//! let (t, q, p, g) = (Expr::symbol("t"), Expr::symbol("q"), Expr::symbol("p"), Expr::symbol("g"));
//! let model = OdeModel::builder(t).name("pendulum").state(q, p).state(p, -g * q.sin())
//!     .parameter(g, Some(9.81)).build().unwrap();
//! let files = ode_function(&model, &MatlabOptions::default()).unwrap();
//! assert_eq!(files.files()[0].name, "pendulum.m");
//! assert!(files.files()[0].contents.contains("function xdot = pendulum(t, x, params)"));
//! ```

mod driver;
mod error;
mod files;
mod names;
mod ode_function;
mod pinv_law;
mod simulink;
mod simulink_closed_loop;
mod statements;

pub use driver::{DriverSettings, driver_script, driver_script_with, mex_driver_script};
pub use error::MatlabError;
pub use files::{MatlabFile, MatlabFiles};
pub use ode_function::{MatlabOptions, ParameterMode, ode_function};
pub use pinv_law::{closed_loop_driver, closed_loop_function};
pub use poincare_codegen_c::NameMap;
pub use simulink::simulink_files;
pub use simulink_closed_loop::simulink_closed_loop_files;
