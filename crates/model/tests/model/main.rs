//! The integration tests of `model` in one binary: one link instead of one per file.

mod constraints;
mod events;
mod model;
mod numeric;
mod ode_file;
mod rank_loss;
mod simulate;
mod stiff;
