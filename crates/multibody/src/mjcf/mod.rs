//! MJCF import (documented in `docs/model-format.md`, "MJCF import"): a MuJoCo model file
//! becomes a [`MultibodySystem`](crate::MultibodySystem) through the crate's builders, with the
//! URDF importer's records ([`UrdfModel`]).
//!
//! - Every MJCF body with joints is a body; its joints, in order, are one compound joint
//!   (MuJoCo applies them one after the other in the frame the earlier ones left). Bodies
//!   without joints are merged into the body they hang from, or fixed to the base, with a
//!   terminal node at their frame.
//! - Coordinates are MuJoCo's: a hinge or slide `J` has `q_J` = `qpos` (its `ref` is the
//!   coordinate of the drawn configuration) and `p_J` = `qvel`. A `ball` joint has zyx Euler
//!   angles `q_J_yaw`, `q_J_pitch`, `q_J_roll` (the rotation Rz·Ry·Rx of MuJoCo's quaternion)
//!   and the body's angular velocity in its own axes `p_J_wz`, `p_J_wy`, `p_J_wx` (MuJoCo's
//!   `qvel` in the order z, y, x). A `free` joint adds the body origin's world position
//!   `q_J_x`, `q_J_y`, `q_J_z` (MuJoCo's `qpos[0:3]`) and its velocity in the body's axes
//!   `p_J_vx`, `p_J_vy`, `p_J_vz` (MuJoCo's `qvel[0:3]` is the same velocity in world axes).
//! - Mass from `<inertial>`, or from the geoms (`inertiafromgeom`), scaled by `settotalmass`;
//!   `armature` on M's diagonal; `damping` and `stiffness` (about `springref`) in Q; each
//!   actuator `A` on a joint has the input `u_A` (MuJoCo's `ctrl`, not clamped) and adds
//!   `gear · (gain · u_A + bias)` to Q (`motor`, `position`, `velocity`, `general`).
//! - `<equality>` `connect` and `weld` are loop closures (exact: MuJoCo's are soft) whose
//!   frames coincide in the file's configuration.
//! - Contacts, joint limits, friction loss, sites, tendons without stiffness or damping and
//!   the sections without dynamics are read past ([`UrdfOptions::strict`] refuses them);
//!   everything else that changes the dynamics and is not imported is an error naming the
//!   element, its file and line.

mod assemble;
mod frames;
mod inertia;
mod read;
mod xml;

use std::path::Path;

use crate::error::MultibodyError;
use crate::urdf::{UrdfModel, UrdfOptions};

/// Reads an MJCF file with its `<include>`s (relative to the including file).
///
/// # Errors
/// [`MultibodyError::Io`] for a file that cannot be read, and the errors of [`parse_mjcf`].
///
/// # Example
/// ```no_run
/// use poincare_multibody::{UrdfOptions, load_mjcf};
/// let hopper = load_mjcf("hopper.xml".as_ref(), &UrdfOptions::default()).unwrap();
/// println!("{} coordinates", hopper.system.q().len());
/// ```
pub fn load_mjcf(path: &Path, options: &UrdfOptions) -> Result<UrdfModel, MultibodyError> {
    let root = xml::read_file(path)?;
    from_root(&root, options)
}

/// Parses MJCF text; `path` names it in messages and is where `<include>`s are found from.
///
/// # Errors
/// [`MultibodyError::MjcfXml`] for text that is not XML (or has a DTD), and
/// [`MultibodyError::Mjcf`] naming the file, line and element for what is not imported,
/// malformed values, an `<include>` that is missing or includes itself, and, with
/// [`UrdfOptions::strict`], what would be read past.
///
/// # Example
/// ```
/// use poincare_multibody::{UrdfOptions, parse_mjcf};
/// let text = r#"<mujoco model="pendulum">
///   <worldbody>
///     <body name="rod" pos="0 0 1">
///       <joint name="hinge" type="hinge" axis="0 1 0"/>
///       <geom type="capsule" fromto="0 0 0 0 0 -1" size="0.05" mass="2"/>
///     </body>
///   </worldbody>
///   <actuator><motor joint="hinge" gear="3"/></actuator>
/// </mujoco>"#;
/// let robot = parse_mjcf(text, "pendulum.xml".as_ref(), &UrdfOptions::default()).unwrap();
/// assert_eq!(robot.system.q()[0].to_string(), "q_hinge");
/// assert_eq!(robot.inputs[0].to_string(), "u_actuator0");
/// ```
pub fn parse_mjcf(text: &str, path: &Path, options: &UrdfOptions) -> Result<UrdfModel, MultibodyError> {
    let root = xml::parse_text(text, path, &mut vec![xml::canonical(path)])?;
    from_root(&root, options)
}

/// Whether `path` is an MJCF file by its extension (`.xml`, in any case).
pub fn is_mjcf_file(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("xml"))
}

fn from_root(root: &xml::El, options: &UrdfOptions) -> Result<UrdfModel, MultibodyError> {
    if options.floating_base {
        return Err(root.err(
            "the floating-base option does not apply to MJCF, which states its free joints (<freejoint/>)",
        ));
    }
    let model = read::read_model(root)?;
    if options.strict && !model.ignored.is_empty() {
        let list: Vec<String> = model
            .ignored
            .iter()
            .map(|(what, (n, first))| format!("{what} ({n}, first at {first})"))
            .collect();
        return Err(root.err(format!("strict: these are read past: {}", list.join("; "))));
    }
    let defaults = xml::Defaults::of(root)?;
    assemble::assemble(&model, &defaults)
}
