//! The options of the import and what it reports besides the system: every URDF joint and link
//! with the coordinates, body and metadata it became.

use poincare_cas::Expr;

use crate::model_file::LoadedModel;
use crate::system::MultibodySystem;

/// How a URDF file is imported.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfOptions {
    /// Give the root link a `free` joint from the base (Pinocchio's free-flyer root joint);
    /// otherwise the root link is the base (body 0) and does not move.
    pub floating_base: bool,
    /// Import `<mimic>` joints as independent joints, as Pinocchio's `buildModelFromUrdf` does by
    /// default (`mimic=False`); otherwise a mimic joint is an error
    /// ([`UrdfErrorKind::Mimic`](super::UrdfErrorKind::Mimic)). The mimic relation is kept in
    /// [`UrdfJointInfo::mimic`] either way.
    pub mimic_as_independent: bool,
    /// Gravity in the base frame (URDF does not give it): default `(0, 0, -9.81)`. MJCF
    /// states its own (`<option gravity>`), which is used instead.
    pub gravity: [f64; 3],
    /// MJCF: refuse a file that has elements read past (contacts, joint limits, sites,
    /// tendon limits, control ranges, …), listing them, instead of importing its dynamics
    /// without them.
    pub strict: bool,
}

impl Default for UrdfOptions {
    /// A fixed base, mimic joints refused, gravity `(0, 0, -9.81)`, not strict.
    fn default() -> Self {
        UrdfOptions {
            floating_base: false,
            mimic_as_independent: false,
            gravity: [0.0, 0.0, -9.81],
            strict: false,
        }
    }
}

/// The type of a URDF joint as imported.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum UrdfJointKind {
    /// `revolute`: a `revolute` joint about the axis.
    Revolute,
    /// `continuous`: a `revolute` joint about the axis (the angle is not wrapped).
    Continuous,
    /// `prismatic`: a `prismatic` joint along the axis.
    Prismatic,
    /// `fixed`: the child link is merged into the parent body.
    Fixed,
    /// The `free` joint of [`UrdfOptions::floating_base`], from the base to the root link.
    FloatingBase,
    /// MJCF `ball`: three rotations about the joint's point (zyx Euler angles as q, the body's
    /// angular velocity as p).
    Ball,
    /// MJCF `free` (or `<freejoint>`): six degrees of freedom of the body in the world.
    Free,
}

/// A joint's `<limit>`: each attribute as given (URDF's defaults are not filled in).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UrdfLimits {
    /// `lower` (rad or m).
    pub lower: Option<f64>,
    /// `upper` (rad or m).
    pub upper: Option<f64>,
    /// `effort` (N·m or N).
    pub effort: Option<f64>,
    /// `velocity` (rad/s or m/s).
    pub velocity: Option<f64>,
}

/// A joint's `<mimic>`: `q = multiplier · q_joint + offset` in the file.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfMimic {
    /// The joint it follows.
    pub joint: String,
    /// `multiplier` (default 1).
    pub multiplier: f64,
    /// `offset` (default 0).
    pub offset: f64,
}

/// One URDF joint (or the floating base) and what it became.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfJointInfo {
    /// The URDF name (`floating_base` for the floating base's joint).
    pub name: String,
    /// Its type.
    pub kind: UrdfJointKind,
    /// The parent link (`None` for the floating base, which hangs from the world).
    pub parent: Option<String>,
    /// The child link.
    pub child: String,
    /// The joint (and child body) number in the system; `None` for a fixed joint.
    pub number: Option<u32>,
    /// Its coordinates (empty for a fixed joint).
    pub q: Vec<Expr>,
    /// Its quasi-velocities.
    pub p: Vec<Expr>,
    /// The symbol of its actuator force or torque in Q (`None` for fixed joints and the
    /// floating base, which is not actuated).
    pub input: Option<Expr>,
    /// `<limit>`, if given.
    pub limits: Option<UrdfLimits>,
    /// `<dynamics damping>`, if given (not part of the equations); MJCF's `damping`, which
    /// is (`−damping · p` in Q).
    pub damping: Option<f64>,
    /// `<dynamics friction>` or MJCF's `frictionloss`, if given (not part of the equations).
    pub friction: Option<f64>,
    /// `<mimic>`, if given (only with [`UrdfOptions::mimic_as_independent`]).
    pub mimic: Option<UrdfMimic>,
    /// The line of the `<joint>` element (0 for the floating base).
    pub line: usize,
}

/// One URDF link and where it went.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfLinkInfo {
    /// The URDF name.
    pub name: String,
    /// The body carrying it (0: the base, for links fixed to a fixed-base root).
    pub body: u32,
    /// For a link merged through fixed joints, the terminal node at its frame on `body`
    /// (its position, velocity and Jacobian are then available from the kinematics).
    pub node: Option<u32>,
    /// Its frame's origin in the body frame.
    pub position: [f64; 3],
    /// Its frame's axes in the body frame (as columns).
    pub rotation: [[f64; 3]; 3],
    /// The line of the `<link>` element.
    pub line: usize,
}

/// A URDF robot as imported: the system and its joint and link records.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfModel {
    /// The `<robot name>`.
    pub name: String,
    /// The multibody system.
    pub system: MultibodySystem,
    /// Parameter symbols: none, URDF data are numbers (kept for the shape of [`LoadedModel`]).
    pub parameters: Vec<Expr>,
    /// Every URDF joint in file order, the floating base first when there is one.
    pub joints: Vec<UrdfJointInfo>,
    /// Every URDF link in file order.
    pub links: Vec<UrdfLinkInfo>,
    /// The actuator inputs of Q: for URDF and SDF in the order of p (one per revolute,
    /// continuous or prismatic joint), for MJCF one per actuator in the file's order (MuJoCo's
    /// `ctrl`).
    pub inputs: Vec<Expr>,
    /// The coordinates' values in the file's reference configuration where they are not zero
    /// (MJCF's `qpos0`: a joint's `ref`, a free body's placement); empty for URDF and SDF,
    /// whose reference configuration is q = 0.
    pub initial: Vec<(Expr, f64)>,
}

impl UrdfModel {
    /// The record of the joint called `name`.
    pub fn joint(&self, name: &str) -> Option<&UrdfJointInfo> {
        self.joints.iter().find(|j| j.name == name)
    }

    /// The record of the link called `name`.
    pub fn link(&self, name: &str) -> Option<&UrdfLinkInfo> {
        self.links.iter().find(|l| l.name == name)
    }
}

impl From<UrdfModel> for LoadedModel {
    fn from(m: UrdfModel) -> LoadedModel {
        (m.system, m.parameters)
    }
}
