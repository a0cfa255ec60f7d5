//! Worked example systems: the paper's steering vehicle, the 13-DOF tracked vehicle of the
//! benchmark, an n-link spatial pendulum chain (for scaling), a chain with rotated placements and float
//! data (the swell workload) and a two-mode flexible beam.

mod flexible_beam;
mod pendulum_chain;
mod rotated_chain;
mod steering_vehicle;
mod tracked_vehicle;

pub use flexible_beam::flexible_beam;
pub use pendulum_chain::pendulum_chain;
pub use rotated_chain::rotated_chain;
pub use steering_vehicle::{STEERING_VEHICLE_VALUES, steering_vehicle};
pub use tracked_vehicle::{TRACKED_VEHICLE_VALUES, tracked_vehicle};
