//! Coordinate names from URDF joint names.
//!
//! A joint called `J` gets the coordinate `q_J`, the quasi-velocity `p_J` and the actuator
//! input `tau_J`, where every character of `J` other than an ASCII letter, digit or `_` is
//! replaced by `_` (so `arm/elbow-1` gives `q_arm_elbow_1`). Joints whose names become equal
//! that way are told apart by a suffix `_2`, `_3`, … in file order. The floating base has
//! the fixed names of [`FLOATING_BASE_Q`] and [`FLOATING_BASE_P`]; they cannot clash with
//! joint names, which all start with `q_`, `p_` or `tau_`.

use std::collections::BTreeSet;

/// Coordinates of the floating base: the `zyx` Euler angles (yaw, pitch, roll: the base's
/// rotation is Rz(yaw)·Ry(pitch)·Rx(roll), URDF's rpy convention) and the position of the
/// root link's origin in the base frame.
pub const FLOATING_BASE_Q: [&str; 6] = ["base_yaw", "base_pitch", "base_roll", "base_x", "base_y", "base_z"];

/// Quasi-velocities of the floating base: the root link's angular velocity in its own axes
/// (components about z, y, x, the order of the Euler sequence) and the velocity of its origin
/// in its own axes.
pub const FLOATING_BASE_P: [&str; 6] = ["base_wz", "base_wy", "base_wx", "base_vx", "base_vy", "base_vz"];

/// Hands out the sanitized, distinct stems of joint names.
#[derive(Default)]
pub(crate) struct Names {
    used: BTreeSet<String>,
}

impl Names {
    /// The stem for joint `name`: sanitized, and made distinct from every earlier stem.
    pub fn stem(&mut self, name: &str) -> String {
        let clean: String =
            name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect();
        let mut stem = clean.clone();
        let mut k = 2;
        while !self.used.insert(stem.clone()) {
            stem = format!("{clean}_{k}");
            k += 1;
        }
        stem
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_sanitized_and_distinct() {
        let mut n = Names::default();
        assert_eq!(n.stem("arm/elbow-1"), "arm_elbow_1");
        assert_eq!(n.stem("arm_elbow_1"), "arm_elbow_1_2");
        assert_eq!(n.stem("arm.elbow.1"), "arm_elbow_1_3");
        assert_eq!(n.stem("ü"), "_");
        for s in ["q_arm_elbow_1", "q__"] {
            assert!(poincare_cas::parse(s).unwrap().as_symbol().is_some(), "{s}");
        }
    }
}
