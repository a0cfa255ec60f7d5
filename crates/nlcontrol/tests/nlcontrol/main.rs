//! The integration tests of `nlcontrol` in one binary: one link instead of one per file.

mod adaptive_approximate;
mod adaptive_backstepping;
mod adaptive_plugins;
mod adaptive_regulation;
mod adaptive_support;
mod adaptive_tracking;
mod build_sub_rules;
mod closed_loop;
mod designs;
mod designs_dynamic_extension;
mod designs_state_linearize;
mod designs_zero_dynamics;
mod errors;
mod from_dynamics;
mod independent;
mod linear;
mod loop_from_file;
mod magbear;
mod model_file;
mod properties;
mod vanderpol;
mod vehicle;
mod vehicle_multibody;
mod vehicle_slope;
mod vehicle_support;
mod zero_dynamics_defined;
