//! The error type of the crate.

use poincare_cas::{CasError, Expr};
use thiserror::Error;

/// Everything that can go wrong in `poincare-nlcontrol`. User mistakes are values, never panics.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum NlError {
    /// An error of the expression engine.
    #[error(transparent)]
    Cas(#[from] CasError),
    /// Two sizes that must agree do not.
    #[error("dimension mismatch: {what} has {got} entries, expected {expected}")]
    Dimension {
        /// Which object.
        what: String,
        /// The size required.
        expected: usize,
        /// The size given.
        got: usize,
    },
    /// A symbol that is neither a state, an input, a parameter nor a declared constant.
    #[error("unknown symbol `{symbol}` in {location} (not a state, input, parameter or declared constant)")]
    UnknownSymbol {
        /// The symbol.
        symbol: String,
        /// Where it was found, e.g. `f[2]`.
        location: String,
    },
    /// A name declared twice (a state that is also an input, a repeated parameter, …).
    #[error("symbol `{symbol}` is declared twice ({first} and {second})")]
    DuplicateSymbol {
        /// The symbol.
        symbol: String,
        /// Its first role.
        first: String,
        /// Its second role.
        second: String,
    },
    /// A state, input or parameter entry that is not a plain symbol.
    #[error("`{expr}` in {role} is not a symbol")]
    NotASymbol {
        /// The entry as printed.
        expr: String,
        /// Which list.
        role: String,
    },
    /// The full right-hand side is not affine in an input.
    #[error("f(x, u) is not affine in input `{input}` (row {row}: term `{term}`)")]
    NotAffine {
        /// The input.
        input: String,
        /// 0-based row of f.
        row: usize,
        /// The offending part, printed.
        term: String,
    },
    /// A system description lacks something it needs.
    #[error("incomplete system: {what}")]
    Incomplete {
        /// What is missing.
        what: String,
    },
    /// The decoupling matrix is singular, so the chosen design does not apply.
    #[error(
        "decoupling matrix is singular (rank {rank} < {outputs} outputs); dependent rows belong to outputs {involved:?}; \
         try the `singh` design or `dynamic_extension`"
    )]
    SingularDecoupling {
        /// Generic rank found.
        rank: usize,
        /// Number of outputs.
        outputs: usize,
        /// Names of the outputs whose rows are linearly dependent on the others.
        involved: Vec<String>,
    },
    /// The decoupling matrix has full rank somewhere but loses it on the whole zero-output
    /// manifold `{ξ(x) = 0}`, so `u* = −D⁻¹ c` divides by zero there and the zero dynamics are
    /// not defined.
    #[error(
        "zero dynamics are not defined: the decoupling matrix has rank {rank} < {outputs} outputs on the \
         zero-output manifold {{{manifold}}} (at {point}); the rows of outputs {involved:?} vanish or are \
         dependent there"
    )]
    SingularOnManifold {
        /// The constraints `ξ_k = 0` of the manifold, printed and joined by commas.
        manifold: String,
        /// A point of the manifold where the rank drops (states, then parameters and constants).
        point: String,
        /// The largest rank found on the manifold.
        rank: usize,
        /// Number of outputs.
        outputs: usize,
        /// Names of the outputs whose rows vanish or depend on the others there.
        involved: Vec<String>,
    },
    /// The decoupling matrix loses rank at the operating point of a local expansion (local zero
    /// dynamics), so the expansion would divide by zero there.
    #[error(
        "local zero dynamics are not defined at the operating point {point}: the decoupling matrix has rank \
         {rank} < {outputs} outputs there; the rows of outputs {involved:?} vanish or are dependent"
    )]
    SingularAtPoint {
        /// The operating point, printed (`x1 = 0, x2 = 0`).
        point: String,
        /// The rank at the point.
        rank: usize,
        /// Number of outputs.
        outputs: usize,
        /// Names of the outputs whose rows vanish or depend on the others there.
        involved: Vec<String>,
    },
    /// An output whose relative degree is not finite (no input reaches it within `n` derivatives).
    #[error("output `{output}` has no finite relative degree (L_g L_f^k h vanishes for k < {bound})")]
    NoRelativeDegree {
        /// The output.
        output: String,
        /// The search bound (the state dimension).
        bound: usize,
    },
    /// A result asked for by name was never stored.
    #[error("no results named `{name}` (stored: {stored})")]
    NotFound {
        /// The name asked for.
        name: String,
        /// Comma-separated stored names, sorted.
        stored: String,
    },
    /// A design plugin name that is not registered.
    #[error("unknown design method `{name}` (known: {known})")]
    UnknownDesign {
        /// The name used.
        name: String,
        /// Sorted list of registered names.
        known: String,
    },
    /// Two design plugins registered under one name.
    #[error("design method `{name}` is registered twice: by {} and by {}", registrants[0], registrants[1])]
    DuplicateDesign {
        /// The name.
        name: String,
        /// The two registrants, in the registry's order (boxed to keep the error small).
        registrants: Box<[poincare_cas::Site; 2]>,
    },
    /// A key of the `[design]` table that the design does not read.
    #[error("unknown field `{option}` in [design]{} for {method}, expected one of {known}", at_line(*.line))]
    UnknownOption {
        /// The key as written.
        option: String,
        /// Its line in the system file, when it came from one.
        line: Option<usize>,
        /// The design method.
        method: String,
        /// The keys allowed, quoted and comma separated.
        known: String,
    },
    /// A design that does not apply to this system, with the reason.
    #[error("{method} does not apply: {reason}")]
    NotApplicable {
        /// The design method.
        method: String,
        /// Why.
        reason: String,
    },
    /// A numerical computation failed (singular matrix, no convergence, non-finite values).
    #[error("numerical failure in {op}: {detail}")]
    Numeric {
        /// The operation.
        op: String,
        /// What happened.
        detail: String,
    },
    /// A model file that cannot be read: a rule of the file format that it breaks.
    #[error("model file: {detail}")]
    ModelFile {
        /// What is wrong, with the key or line.
        detail: String,
    },
    /// An expression of a system file that does not parse.
    #[error("model file: {key}: {source}")]
    Expression {
        /// The key of the file that holds it, e.g. `h[0]` or `design.point.x1`.
        key: String,
        /// The parser's error.
        source: CasError,
    },
    /// JSON that cannot be written or read: a result, a system, a report, or a `[design]` value
    /// of a system file.
    #[error("JSON of {what}: {source}")]
    Json {
        /// What was being written or read, e.g. `the analysis` or `design.gain`.
        what: String,
        /// The JSON reader's or writer's error.
        source: JsonError,
    },
    /// A system file that cannot be read from disk.
    #[error("model file: {}: {source}", path.display())]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The system's error.
        source: poincare_multibody::IoError,
    },
    /// A system file that is not valid TOML or does not have the fields of a system.
    #[error("system file: {}{}", poincare_model::position_prefix(*position), one_line(&source.message()))]
    Toml {
        /// The line and column (from 1) where the reader stopped, when it says.
        position: Option<(usize, usize)>,
        /// The TOML reader's error.
        source: toml::de::Error,
    },
    /// A multibody model file, named by a system file's `dynamics`, that does not read or derive.
    #[error("model file: dynamics model {}: {source}", path.display())]
    DynamicsModel {
        /// The multibody model file.
        path: std::path::PathBuf,
        /// The multibody error.
        source: poincare_multibody::MultibodyError,
    },
    /// Equations that cannot be derived from a multibody system.
    #[error("model file: {0}")]
    Multibody(#[from] poincare_multibody::MultibodyError),
    /// A design option that the method needs and that has no default.
    #[error("{method} needs the option `{option}`: {what}")]
    MissingOption {
        /// The design method.
        method: String,
        /// The option's name (as in the options structure and, with dashes, on the command line).
        option: String,
        /// What the option holds.
        what: String,
    },
    /// A design option whose value cannot be read, and why in the design's words (an error
    /// of a library behind it has its own variant: [`NlError::InvalidOwnOptions`],
    /// [`NlError::NonNumericPoint`]).
    #[error("option `{option}`: cannot read `{value}`: {reason}")]
    InvalidOption {
        /// The option's name.
        option: String,
        /// The value as given.
        value: String,
        /// Why it is wrong.
        reason: String,
    },
    /// The design's own options ([`crate::DesignOptions::own`]) that do not deserialize into
    /// its options structure ([`crate::DesignOptions::own_options`]).
    #[error("option `[design] of {method}`: cannot read `{value}`: {source}")]
    InvalidOwnOptions {
        /// The design method.
        method: String,
        /// The own options as JSON.
        value: String,
        /// The JSON reader's error (a missing field, a value of the wrong type).
        source: JsonError,
    },
    /// A value of the operating point that does not evaluate to a number, for a design that
    /// compares at numbers.
    #[error(
        "option `point.{symbol}`: cannot read `{value}`: {method} needs a numeric operating point ({source})"
    )]
    NonNumericPoint {
        /// The design method.
        method: String,
        /// The state the value is given for.
        symbol: Expr,
        /// The value given.
        value: Expr,
        /// The evaluation's error.
        source: CasError,
    },
}

/// A JSON (de)serialization error, shared so that [`NlError`] stays `Clone`
/// ([`poincare_model::Shared`]; [`Shared::get`](poincare_model::Shared::get) gives the
/// `serde_json::Error`).
///
/// # Example
/// ```
/// use poincare_nlcontrol::JsonError;
///
/// let e = JsonError::from(serde_json::from_str::<f64>("").unwrap_err());
/// assert!(e.get().is_eof(), "{e}");
/// assert_eq!(e.clone(), e);
/// ```
pub type JsonError = poincare_model::Shared<serde_json::Error>;

impl NlError {
    /// Wraps a JSON error with what was being written or read.
    pub(crate) fn json(what: impl Into<String>) -> impl FnOnce(serde_json::Error) -> NlError {
        let what = what.into();
        move |e| NlError::Json { what, source: e.into() }
    }
}

/// A multi-line message (the TOML reader's points at the line) on one line.
fn one_line(e: &impl std::fmt::Display) -> String {
    e.to_string().trim().replace('\n', " ")
}

/// ` (line 11)` for a known line, nothing otherwise.
fn at_line(line: Option<usize>) -> String {
    line.map(|l| format!(" (line {l})")).unwrap_or_default()
}
