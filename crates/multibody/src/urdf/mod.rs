//! URDF import: a robot description file becomes a [`MultibodySystem`] through the same
//! builders as TOML model files (documented in `docs/model-format.md`, "URDF import").
//!
//! - Links become rigid bodies whose frame is the link frame; `<inertial>` gives the mass, the
//!   com (`origin xyz`) and the inertia about it, turned into link axes (`I = R I₀ Rᵀ` with R
//!   from `origin rpy`). A link without `<inertial>` has zero mass.
//! - `revolute` and `continuous` joints become `revolute` joints about the `<axis>` (URDF's
//!   default axis is x), `prismatic` joints `prismatic` ones; the joint `<origin>` is the
//!   joint's placement (`location`, and `orientation` R = Rz(yaw)·Ry(pitch)·Rx(roll)) on the
//!   parent body. A `fixed` joint merges its child link's mass properties into the parent
//!   body; links hanging from a merged link are placed through the composed transform, and a
//!   merged link's frame is a terminal node of the body.
//! - With [`UrdfOptions::floating_base`] the root link hangs from the base by a `free` joint
//!   (Euler sequence `zyx`, see [`FLOATING_BASE_Q`] and [`FLOATING_BASE_P`]); otherwise the
//!   root link is the base.
//! - A joint `J` gets the coordinate `q_J`, the quasi-velocity `p_J` (the rate about or along
//!   the unit axis) and the actuator input `tau_J` in Q; characters of `J` other than ASCII
//!   letters, digits and `_` become `_`, and names that then clash get `_2`, `_3`, … in file
//!   order.
//! - Numbers are float literals; rotations are computed in `f64`. Limits, damping, friction
//!   and mimic relations are kept in [`UrdfJointInfo`]; visuals, collisions, materials,
//!   transmissions and `<gazebo>` tags are ignored.
//!
//! ```
//! use poincare_multibody::{UrdfOptions, create_model_sim, parse_urdf};
//! let text = r#"<robot name="pendulum">
//!   <link name="world"/>
//!   <link name="rod">
//!     <inertial><origin xyz="0 0 -0.5"/><mass value="2"/>
//!       <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.01"/></inertial>
//!   </link>
//!   <joint name="hinge" type="continuous">
//!     <parent link="world"/><child link="rod"/><axis xyz="0 1 0"/>
//!   </joint>
//! </robot>"#;
//! let (sys, params) = parse_urdf(text, &UrdfOptions::default()).unwrap();
//! assert!(params.is_empty());
//! assert_eq!(sys.q()[0].to_string(), "q_hinge");
//! let eq = create_model_sim(&sys).unwrap();
//! assert_eq!(eq.q_forces[0].to_string(), "tau_hinge");
//! ```

mod assemble;
mod errors;
mod info;
pub(crate) mod names;
mod sdf;
pub(crate) mod spatial;
mod tree;
mod xml;

use std::path::Path;

pub use errors::UrdfErrorKind;
pub use info::{UrdfJointInfo, UrdfJointKind, UrdfLimits, UrdfLinkInfo, UrdfMimic, UrdfModel, UrdfOptions};
pub use names::{FLOATING_BASE_P, FLOATING_BASE_Q};
pub use sdf::{load_sdf_model, parse_sdf_model};

use crate::error::MultibodyError;
use crate::model_file::LoadedModel;
use crate::system::MultibodySystem;

/// Reads a URDF file: the system and its parameter symbols (none: URDF data are numbers), as
/// [`load_model`](crate::load_model) returns them. [`load_urdf_model`] keeps the joint and link
/// records too.
///
/// # Errors
/// [`MultibodyError::Io`], or any error of [`parse_urdf`].
pub fn load_urdf(path: &Path, options: &UrdfOptions) -> Result<LoadedModel, MultibodyError> {
    load_urdf_model(path, options).map(Into::into)
}

/// Parses URDF text into the system and its (empty) parameter list.
///
/// # Errors
/// [`MultibodyError::Urdf`] with a [`UrdfErrorKind`], the line and the link or joint; the
/// builders' validation errors located at the joint's or link's line
/// ([`MultibodyError::At`]).
pub fn parse_urdf(text: &str, options: &UrdfOptions) -> Result<LoadedModel, MultibodyError> {
    parse_urdf_model(text, options).map(Into::into)
}

/// Reads a URDF file with its joint and link records.
///
/// # Errors
/// As [`load_urdf`].
pub fn load_urdf_model(path: &Path, options: &UrdfOptions) -> Result<UrdfModel, MultibodyError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| MultibodyError::Io { path: path.to_path_buf(), source: e.into() })?;
    parse_urdf_model(&text, options)
}

/// Parses URDF text with its joint and link records.
///
/// # Errors
/// As [`parse_urdf`].
pub fn parse_urdf_model(text: &str, options: &UrdfOptions) -> Result<UrdfModel, MultibodyError> {
    let robot = xml::read_robot(text, options)?;
    let tree = tree::tree(&robot)?;
    assemble::assemble(&robot, &tree, options)
}

/// Whether `path` names a robot description that [`load_robot`] reads: a `.urdf`, `.sdf` or
/// (MJCF) `.xml` file (by its extension, in any case).
pub fn is_robot_file(path: &Path) -> bool {
    path.extension().is_some_and(|e| ["urdf", "sdf", "xml"].iter().any(|x| e.eq_ignore_ascii_case(x)))
}

/// Reads a robot description, URDF, SDF or MJCF by the file's extension ([`load_urdf_model`],
/// [`load_sdf_model`], [`load_mjcf`](crate::load_mjcf) for `.xml`), with the loop closures of a
/// loops file when `loops` is given ([`UrdfModel::close_loops`]; for MJCF its ends name bodies).
///
/// # Errors
/// The reader's errors; a loops file that cannot be read is [`MultibodyError::Io`], and one
/// that does not fit is [`MultibodyError::LoopsFile`] naming it, with the error at its line.
pub fn load_robot(
    path: &Path,
    options: &UrdfOptions,
    loops: Option<&Path>,
) -> Result<UrdfModel, MultibodyError> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let robot = match ext.as_deref() {
        Some("sdf") => load_sdf_model(path, options)?,
        Some("xml") => crate::mjcf::load_mjcf(path, options)?,
        _ => load_urdf_model(path, options)?,
    };
    let Some(file) = loops else { return Ok(robot) };
    let text = std::fs::read_to_string(file)
        .map_err(|e| MultibodyError::Io { path: file.to_path_buf(), source: e.into() })?;
    robot
        .close_loops(&text)
        .map_err(|e| MultibodyError::LoopsFile { path: file.to_path_buf(), source: Box::new(e) })
}

impl UrdfModel {
    /// The system and parameters, as [`load_model`](crate::load_model) returns them.
    pub fn into_loaded(self) -> (MultibodySystem, Vec<poincare_cas::Expr>) {
        self.into()
    }
}

impl UrdfModel {
    /// The robot with the loop closures of a loops file: TOML with `[[loops]]` tables as in a
    /// model file, whose ends name links instead of bodies,
    /// `a = { link = "rocker", location = [0.8, 0, 0] }` (the location and orientation in the
    /// link frame; see "Loops" in `docs/model-format.md`). This is how a URDF robot, which
    /// cannot state a closed loop, gets one (Cassie's rods, a four-bar knee).
    ///
    /// # Errors
    /// The loops file's syntax and schema errors, a link that does not exist, and the loops'
    /// validation errors, each at its line of the loops file.
    ///
    /// # Example
    /// ```
    /// use poincare_multibody::{UrdfOptions, parse_urdf_model};
    /// let urdf = r#"<robot name="two">
    ///   <link name="world"/>
    ///   <link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
    ///   <joint name="j" type="continuous"><parent link="world"/><child link="a"/><axis xyz="0 0 1"/></joint>
    /// </robot>"#;
    /// let robot = parse_urdf_model(urdf, &UrdfOptions::default()).unwrap();
    /// let loops = r#"
    /// [[loops]]
    /// name = "pin"
    /// kind = "planar"
    /// a = { link = "world", location = [1, 0, 0] }
    /// b = { link = "a", location = [1, 0, 0] }
    /// "#;
    /// let closed = robot.close_loops(loops).unwrap();
    /// assert_eq!(closed.system.loops().count(), 1);
    /// ```
    pub fn close_loops(mut self, text: &str) -> Result<UrdfModel, MultibodyError> {
        let links = |name: &str| {
            self.link(name).map(|l| crate::model_file::LinkFrame {
                body: l.body,
                position: l.position.map(poincare_cas::Expr::float),
                rotation: l.rotation.map(|row| row.map(poincare_cas::Expr::float)),
            })
        };
        let loops = crate::model_file::parse_loops(text, &links)?;
        for (l, line) in loops {
            self.system = self
                .system
                .with_constraints(vec![crate::system::Constraint::Loop(l)])
                .map_err(|e| MultibodyError::At { line, source: Box::new(e) })?;
        }
        Ok(self)
    }
}
