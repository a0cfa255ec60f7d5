//! The kinds of URDF import errors, carried by [`MultibodyError::Urdf`] with the line and the
//! link or joint they concern.

use crate::error::MultibodyError;

/// What is wrong with a URDF file (see [`MultibodyError::Urdf`]; text that is not XML is
/// [`MultibodyError::UrdfXml`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum UrdfErrorKind {
    /// The XML is not a URDF robot, or an element lacks a required attribute or child, or a
    /// name is used twice.
    Malformed,
    /// A number that does not parse, or is NaN or infinite.
    Number,
    /// No link is without a parent joint.
    NoRoot,
    /// More than one link is without a parent joint.
    SeveralRoots,
    /// The joints form a loop.
    Cycle,
    /// A joint names a parent or child link that is not defined.
    MissingLink,
    /// A link is the child of two joints.
    SeveralParents,
    /// A negative or non-finite mass, or an inertia that is not positive semi-definite.
    Inertia,
    /// A revolute, continuous or prismatic joint whose axis is zero.
    ZeroAxis,
    /// A mimic joint (refused unless [`UrdfOptions::mimic_as_independent`](super::UrdfOptions)).
    Mimic,
    /// A joint type that is not imported (`floating`, `planar`, unknown types).
    UnsupportedJoint,
}

/// The subject of an error: `joint \`name\``, `link \`name\``, or the robot.
#[derive(Clone, Copy, Debug)]
pub(super) enum Subject<'a> {
    Joint(&'a str),
    Link(&'a str),
    Robot,
}

impl std::fmt::Display for Subject<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Subject::Joint(n) => write!(f, "joint `{n}`"),
            Subject::Link(n) => write!(f, "link `{n}`"),
            Subject::Robot => write!(f, "robot"),
        }
    }
}

/// The error of `kind` at `line` about `subject`.
pub(super) fn urdf_error(
    kind: UrdfErrorKind,
    line: usize,
    subject: Subject<'_>,
    detail: impl Into<String>,
) -> MultibodyError {
    MultibodyError::Urdf { line, kind, subject: subject.to_string(), detail: detail.into() }
}
