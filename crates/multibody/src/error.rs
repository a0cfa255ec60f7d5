//! The error type of the multibody crate: every user mistake in joints, bodies, trees and model
//! files is one of these values, naming the joint or body (and, from a file, the line).

use thiserror::Error;

/// Everything that can go wrong while building or deriving a multibody model.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MultibodyError {
    /// An error of the expression engine.
    #[error(transparent)]
    Cas(#[from] poincare_cas::CasError),
    /// The lengths of `r`, `q`, `p` and the columns of `H` of a joint disagree.
    #[error("joint {joint}: {detail}")]
    JointDimensions {
        /// Joint number.
        joint: u32,
        /// Which lengths disagree.
        detail: String,
    },
    /// A joint map matrix with the wrong number of rows.
    #[error("joint {joint}: H must have 6 rows (omega; v), it has {rows}")]
    JointMapRows {
        /// Joint number.
        joint: u32,
        /// Rows given.
        rows: usize,
    },
    /// A block of `H` whose columns are not independent.
    #[error("joint {joint}: simple joint {simple} has H of rank {rank}, expected {expected}")]
    JointMapRank {
        /// Joint number.
        joint: u32,
        /// 1-based index of the simple joint inside the compound joint.
        simple: usize,
        /// Generic rank found (by evaluation at random points).
        rank: usize,
        /// Number of columns of the block.
        expected: usize,
    },
    /// A simple joint whose body twist leaves the span of its constant `H`, so it is not a
    /// simple joint: it must be written as a compound joint.
    #[error(
        "joint {joint}: simple joint {simple} moves outside the span of its H; write it as a compound joint"
    )]
    NotSimple {
        /// Joint number.
        joint: u32,
        /// 1-based index of the simple joint.
        simple: usize,
    },
    /// The velocity transformation of a joint is singular everywhere.
    #[error("joint {joint}: the velocity transformation W = H⁺J is singular")]
    SingularJoint {
        /// Joint number.
        joint: u32,
    },
    /// A coordinate or velocity name that is not a plain symbol, or used twice.
    #[error("{owner}: bad name `{name}`: {why}")]
    BadName {
        /// Which joint or body.
        owner: String,
        /// The name.
        name: String,
        /// Why it is refused.
        why: String,
    },
    /// A model file names a joint kind that is not registered.
    #[error("joint {joint}: unknown joint kind `{kind}` (known: {known})")]
    UnknownJointKind {
        /// Joint number.
        joint: u32,
        /// The kind asked for.
        kind: String,
        /// Sorted list of registered kinds.
        known: String,
    },
    /// Two plugins registered the same joint kind name.
    #[error("joint kind `{name}` is registered twice: by {} and by {}", registrants[0], registrants[1])]
    DuplicateJointKind {
        /// The name.
        name: String,
        /// The two registrants, in the registry's order (boxed to keep the error small).
        registrants: Box<[poincare_cas::Site; 2]>,
    },
    /// A joint kind's parameter is missing or malformed.
    #[error("joint {joint} ({kind}): parameter `{param}`: {why}")]
    JointParameter {
        /// Joint number.
        joint: u32,
        /// The joint kind.
        kind: String,
        /// The parameter.
        param: String,
        /// What is wrong.
        why: String,
    },
    /// A body's data is malformed (shape of com, inertia, C matrices, …).
    #[error("body {body}: {detail}")]
    BodyData {
        /// Body number.
        body: u32,
        /// What is wrong.
        detail: String,
    },
    /// An inertia (or stiffness, damping, mass) matrix that should be symmetric is not.
    #[error("body {body}: {what} is not symmetric (entry ({i}, {j}) differs from ({j}, {i}))")]
    NotSymmetric {
        /// Body number.
        body: u32,
        /// Which matrix.
        what: &'static str,
        /// Row.
        i: usize,
        /// Column.
        j: usize,
    },
    /// The tree names a body that is not defined (or body 0, the base, inside a chain).
    #[error("tree: unknown body {body}")]
    UnknownBody {
        /// Body number.
        body: u32,
    },
    /// The tree (or a force) names a joint that is not defined.
    #[error("tree: unknown joint {joint}")]
    UnknownJoint {
        /// Joint number.
        joint: u32,
    },
    /// Two chains disagree about how a body is attached, or a body or joint repeats.
    #[error("tree: body {body}: {detail}")]
    TreeConflict {
        /// Body number.
        body: u32,
        /// The conflict.
        detail: String,
    },
    /// The chains close a loop (a body is its own ancestor).
    #[error("tree: cycle through body {body}")]
    Cycle {
        /// A body on the cycle.
        body: u32,
    },
    /// A defined body that no chain reaches from the base.
    #[error("tree: body {body} is not connected to the base")]
    Disconnected {
        /// Body number.
        body: u32,
    },
    /// A joint used in the tree is not among the outboard joints of its inboard body.
    #[error("tree: joint {joint} is not an outboard joint of body {body}")]
    JointNotOnBody {
        /// Joint number.
        joint: u32,
        /// The inboard body.
        body: u32,
    },
    /// A terminal node (an outboard entry no body hangs from) that is not defined.
    #[error("unknown node {node} (not an outboard entry of any body)")]
    UnknownNode {
        /// Node number.
        node: u32,
    },
    /// A force or potential is malformed.
    #[error("force {index}: {detail}")]
    Force {
        /// 1-based index of the force.
        index: usize,
        /// What is wrong.
        detail: String,
    },
    /// A loop closure that does not fit the system.
    #[error("loop `{name}`: {detail}")]
    Loop {
        /// The loop's name.
        name: String,
        /// What is wrong.
        detail: String,
    },
    /// A constraint is malformed or redundant.
    #[error("constraint: {detail}")]
    Constraint {
        /// What is wrong.
        detail: String,
    },
    /// A model file could not be read as TOML or does not match the schema.
    #[error("line {line}: {message}")]
    Syntax {
        /// 1-based line.
        line: usize,
        /// The parser's message.
        message: String,
    },
    /// A model file that is not TOML.
    #[error("line {line}: {}", source.message())]
    Toml {
        /// 1-based line of the mistake.
        line: usize,
        /// The TOML parser's error (its message is printed; its own `Display` quotes the
        /// offending text over several lines), boxed to keep the error small.
        source: Box<toml::de::Error>,
    },
    /// An expression in a model file does not parse.
    #[error("line {line}: `{text}`: {source}")]
    Expression {
        /// 1-based line.
        line: usize,
        /// The text.
        text: String,
        /// The parser's error.
        source: poincare_cas::CasError,
    },
    /// Any other error, located at a line of a model file.
    #[error("line {line}: {source}")]
    At {
        /// 1-based line.
        line: usize,
        /// The error.
        source: Box<MultibodyError>,
    },
    /// A URDF file that cannot be imported: what is wrong, where, and the link or joint.
    #[error("line {line}: {subject}: {detail}")]
    Urdf {
        /// 1-based line of the element.
        line: usize,
        /// The kind of mistake.
        kind: crate::urdf::UrdfErrorKind,
        /// The link or joint (`joint \`elbow\``, `link \`base\``) or `robot`.
        subject: String,
        /// What is wrong.
        detail: String,
    },
    /// A URDF file that is not well-formed XML.
    #[error("line {line}: robot: not XML: {source}")]
    UrdfXml {
        /// 1-based line where the parser stopped.
        line: usize,
        /// The XML parser's error.
        source: roxmltree::Error,
    },
    /// An MJCF file that cannot be imported: the file (an included one, where the element
    /// is), the line, the element and what is wrong.
    #[error("{}:{line}: <{element}>: {detail}", file.display())]
    Mjcf {
        /// The file the element is in.
        file: std::path::PathBuf,
        /// 1-based line of the element.
        line: usize,
        /// The element's tag.
        element: String,
        /// What is wrong.
        detail: String,
    },
    /// An MJCF file that is not well-formed XML (DTDs and entities are refused too).
    #[error("{}:{line}: not XML: {source}", file.display())]
    MjcfXml {
        /// The file.
        file: std::path::PathBuf,
        /// 1-based line where the parser stopped.
        line: usize,
        /// The XML parser's error.
        source: roxmltree::Error,
    },
    /// Numeric evaluation needs a value for these symbols.
    #[error("no value for {}", names.join(", "))]
    MissingValues {
        /// The symbols without a value, sorted.
        names: Vec<String>,
    },
    /// A state that is not on the constraints, where constrained dynamics are asked for.
    #[error("the state is not on the constraints: {what} of row `{row}` is {residual:e}")]
    OffConstraint {
        /// The row.
        row: String,
        /// `|φ|` or `|A p|`.
        what: &'static str,
        /// Its value.
        residual: f64,
    },
    /// The inertia matrix is singular (or not finite) at the state, so `p'` is undefined.
    #[error("the inertia matrix is singular at this state: the forward dynamics are undefined")]
    SingularMass,
    /// A vector of values of the wrong length, where numbers are asked for.
    #[error("{what}: expected {expected} values, got {got}")]
    ValueLength {
        /// What the values are (`q`, `p`, `tau`, …).
        what: String,
        /// The length expected.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A value that is NaN or infinite, where numbers are asked for.
    #[error("{what}[{index}] is {value}: the values must be finite")]
    NonFiniteValue {
        /// What the values are (`q`, `p`, `tau`, …).
        what: String,
        /// The 0-based index of the value.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A result that is NaN or infinite at a state where the inertia matrix is not singular
    /// (an overflow, or a coordinate singularity of the derivative asked for).
    #[error("{what} is not finite at this state (row {row}, column {col})")]
    NonFiniteResult {
        /// The result (`∂p'/∂q`, …).
        what: String,
        /// Its 0-based row.
        row: usize,
        /// Its 0-based column.
        col: usize,
    },
    /// A compiled evaluation failed.
    #[error(transparent)]
    Numeric(#[from] poincare_model::ModelError),
    /// A loops file (the loop closures of a robot description) that does not fit the robot.
    #[error("{}: {source}", path.display())]
    LoopsFile {
        /// The loops file.
        path: std::path::PathBuf,
        /// What is wrong, at its line.
        source: Box<MultibodyError>,
    },
    /// A model file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The system's error.
        source: crate::IoError,
    },
}

impl MultibodyError {
    /// The error without its file location, for matching in code.
    pub fn innermost(&self) -> &MultibodyError {
        match self {
            MultibodyError::At { source, .. } => source.innermost(),
            e => e,
        }
    }

    /// The 1-based line of the model file, when the error came from one.
    pub fn line(&self) -> Option<usize> {
        match self {
            MultibodyError::At { line, .. }
            | MultibodyError::Syntax { line, .. }
            | MultibodyError::Toml { line, .. }
            | MultibodyError::UrdfXml { line, .. }
            | MultibodyError::Expression { line, .. }
            | MultibodyError::Urdf { line, .. }
            | MultibodyError::Mjcf { line, .. }
            | MultibodyError::MjcfXml { line, .. } => Some(*line),
            _ => None,
        }
    }
}
