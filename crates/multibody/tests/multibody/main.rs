//! The integration tests of `multibody` in one binary: one link instead of one per file.

mod articulated;
mod articulated_pinocchio;
mod common;
mod constraints;
mod derivatives_pinocchio;
mod equations_size;
mod flexible_beam;
mod inverse_dynamics;
mod kinematics;
mod loops;
mod mjcf_loops;
mod mjcf_mujoco;
mod model_errors;
mod multibody_ode;
mod newton_euler;
mod pinocchio;
mod pinocchio_loops;
mod rewrite;
// The tracked vehicle's run, shared with the example of the same name.
#[path = "../../examples/tracked_vehicle_run.rs"]
mod run;
mod sdf;
mod steering_vehicle;
mod sympy_mechanics;
mod tracked_vehicle_run;
mod tracked_vehicle_toml;
mod urdf;
