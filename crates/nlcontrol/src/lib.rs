//! # poincare-nlcontrol
//!
//! Nonlinear control analysis and design on control-affine systems
//! `x' = f(x; θ) + g(x; θ) u`, `y = h(x)` (the paper's *Controls* package):
//!
//! - [`System`], made by [`make_system`], with stored results ([`System::get_results`]);
//! - geometric tools: [`lie_derivative`], [`lie_bracket`], [`ad`], distributions,
//!   [`controllable`], [`involutive`], [`feedback_linearizable`], relative degrees and the
//!   decoupling matrix, with a pluggable [`ZeroTest`] ([`Exact`], [`Generic`]);
//! - designs as [`Design`] plugins found by name ([`design_names`], [`design_by_name`]):
//!   input–output linearization, normal coordinates, (local) zero dynamics, exact state
//!   linearization, Hirschorn's and Singh's inversion, dynamic extension, and the adaptive
//!   designs of [`adaptive`] (adaptive tracking, approximate adaptive tracking, adaptive
//!   backstepping), whose parameters are [`DesignOptions::adaptive`] ([`apply_design`]);
//!   designs from other crates register with [`register_design!`], may return their own kind
//!   of result ([`PluginResult`]) and read their own `[design]` options
//!   ([`DesignOptions::own_options`]);
//! - linear tools: [`linearize`], controllability/observability matrices, [`eigenvalues`],
//!   [`characteristic_polynomial`], [`place`], [`lqr`];
//! - systems from multibody equations of motion ([`system_from_dynamics`]);
//! - closed loops under a control law ([`closed_loop`], [`ControlLaw`]), ready for the JIT and
//!   the code generators, and the runs of a system or a system file with values by name
//!   ([`system_loop`], [`loop_from_file`]);
//! - model files ([`SystemFile`]) and worked models ([`models`]).
//!
//! ```
//! use poincare_cas::Expr;
//! use poincare_nlcontrol::{Generic, make_system};
//!
//! let [x1, x2, u] = ["x1", "x2", "u"].map(Expr::symbol);
//! let sys = make_system().states(&[x1, x2]).inputs(&[u]).full_f(&[x2, -x1.sin() + u]).h(&[x1]).build().unwrap();
//! let rd = sys.vector_relative_degree(&Generic::default());
//! assert_eq!(rd.degrees, vec![Some(2)]);
//! ```
#![allow(non_snake_case)]

mod analysis;
mod closed_loop;
mod design;
mod error;
mod from_dynamics;
mod geometry;
mod linear;
mod loop_from_file;
mod loop_request;
mod model_file;
pub mod models;
mod relative_degree;
mod series;
mod system;
mod zero_test;

pub use analysis::Analysis;
pub use closed_loop::{ClosedLoopDesign, ControlLaw, closed_loop};
pub use design::{
    DEFAULT_ANSATZ_DEGREE, Design, DesignOptions, DesignRegistration, DesignResult, DynamicExtension,
    ExtensionRound, InversionResults, IoLinearization, LocalZeroDynamics, MAX_ANSATZ_TERMS,
    MAX_ZERO_DYNAMICS_ORDER, NormalCoordinates, PluginResult, PseudoInverse, SHARED_DESIGN_KEYS,
    SYMBOLIC_INVERSE_LIMIT, StateLinearization, ZeroDynamics, apply_design, design_by_name, design_names,
    dynamic_extension, hirschorn, io_linearize, local_zero_dynamics, normal_coordinates, read_result, singh,
    state_linearize, state_linearize_with_degree, zero_dynamics,
};
pub use error::{JsonError, NlError};
pub use from_dynamics::{
    DYNAMICS_INVERSE_LIMIT, DynamicsSpec, system_from_constrained, system_from_dynamics,
    system_from_model_file, system_from_multibody,
};
pub use geometry::{
    ad, controllability_distribution, controllability_rank, controllable, feedback_linearizable, gradient,
    involutive, lie_bracket, lie_derivative, lie_derivatives, observability_codistribution,
    observability_rank, observable,
};
pub use linear::{
    LinearModel, Lqr, NumericLinearModel, ackermann, care_residual, characteristic_polynomial,
    controllability_matrix, eigenvalues, linearize, lqr, observability_matrix, place, rank,
};
pub use loop_from_file::{FileLoop, assemble_state, loop_from_file, system_loop};
pub use loop_request::{ClosedLoopRun, LawOptions, LoopError, LoopRequest, OpenLoopRun, SystemLoop};
pub use model_file::{AnalysisReport, DesignTable, SystemFile, analyze};
pub use relative_degree::{Decoupling, RelativeDegrees, Structure, dependent_outputs};
pub use series::taylor;
pub use system::{System, SystemBuilder, make_system};
pub use zero_test::{Exact, Generic, ZeroTest, numeric_rank};

#[doc(hidden)]
pub use inventory;
#[doc(hidden)]
pub use poincare_cas::__registration_site;

/// The names most programs need.
pub mod prelude {
    pub use crate::{Analysis, Generic, NlError, System, ZeroTest, make_system};
}
pub mod adaptive;
