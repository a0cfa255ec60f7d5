//! The conical magnetic bearing of `docs/benchmarks/magbear.md` under the adaptive tracking
//! law of [`poincare_nlcontrol::adaptive`]: the design (poles all −1000, adaptation gain 1e4,
//! `θ = (p, p²)`), the closed-loop run of the benchmark, its assessment, the paper's Figs. 10
//! and 11 (gap deviations; parameter estimate) at the spins of [`FIGURE_SPINS`] from gaps up to
//! [`FIGURE_GAP`], the sweep of the spin `p`, and the identification experiment of
//! [`simulate_identification`] (an exciting whirl reference and a series–parallel identifier,
//! under which the estimate of `p` converges; regulation alone cannot identify `p`).
#![allow(non_snake_case)]

mod design;
mod error;
mod identify;
mod run;

pub use design::{ADAPTATION_GAIN, Design, POLE, design, law_outputs};
pub use error::MagbearError;
pub use identify::{
    ESTIMATE, Identification, IdentifyOptions, assess_identification, identification_spec, identifier_gain,
    reference, regressor, regressor_power, simulate_identification, write_identification_figure,
};
pub use run::{
    CONVERGED_AFTER, FIGURE_GAP, FIGURE_SPINS, OUTPUT_BOUND, RunOptions, SWEEP, Verdict, assess, closed_loop,
    closed_loop_spec, initial_state, simulate_bearing, sweep, write_figures,
};
