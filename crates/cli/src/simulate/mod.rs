//! The machinery of `poincare simulate` (the command itself is `simulate_cmd`): one reader per
//! file kind, each producing a [`run::Plan`] that [`run::execute`] integrates.

pub(crate) mod dynamics_file;
mod law_options;
pub(crate) mod ode_file;
pub(crate) mod run;
pub(crate) mod settings;
pub(crate) mod system_file;
mod values;
