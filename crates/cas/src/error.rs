//! The error type of the CAS.

use thiserror::Error;

/// Everything that can go wrong in `poincare-cas`. User mistakes are values, never panics.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CasError {
    /// The parser met something it cannot read.
    #[error("parse error at column {column}: {message}")]
    Parse {
        /// 1-based column of the offending character.
        column: usize,
        /// What was wrong.
        message: String,
    },
    /// A call to a function that is neither registered nor declared undefined.
    #[error("unknown function `{name}` (known: {known})")]
    UnknownFunction {
        /// The name used.
        name: String,
        /// Sorted list of registered names.
        known: String,
    },
    /// Two plugins registered the same function name.
    #[error("function `{name}` is registered twice: by {} and by {}", registrants[0], registrants[1])]
    DuplicateFunction {
        /// The name registered twice.
        name: String,
        /// The two registrants, in the registry's order (boxed to keep the error small).
        registrants: Box<[crate::registry::Site; 2]>,
    },
    /// A function called with the wrong number of arguments.
    #[error("function `{name}` takes {expected} argument(s), got {got}")]
    Arity {
        /// Function name.
        name: String,
        /// Declared arity.
        expected: usize,
        /// Number given.
        got: usize,
    },
    /// An exact division by zero (`1/0`, `0^-1`).
    #[error("division by zero{}", column.map(|c| format!(" at column {c}")).unwrap_or_default())]
    DivisionByZero {
        /// Column in the parsed text, when known.
        column: Option<usize>,
    },
    /// Evaluation met a symbol with no value.
    #[error("symbol `{name}` has no value")]
    UnboundSymbol {
        /// The symbol.
        name: String,
    },
    /// Evaluation met an undefined function, which has no numeric value.
    #[error("undefined function `{name}` cannot be evaluated numerically")]
    UndefinedFunction {
        /// The function.
        name: String,
    },
    /// Two sizes that must agree do not.
    #[error("dimension mismatch in {op}: {detail}")]
    Dimension {
        /// The operation.
        op: &'static str,
        /// Which sizes.
        detail: String,
    },
    /// A matrix that must be invertible is singular.
    #[error("matrix is singular in {op}")]
    Singular {
        /// The operation.
        op: &'static str,
    },
    /// An expression that must be a symbol is not.
    #[error("`{expr}` is not a symbol")]
    NotASymbol {
        /// The expression, printed.
        expr: String,
    },
    /// An operation refused because its result would be too large.
    #[error("{op}: {detail}")]
    TooLarge {
        /// The operation.
        op: &'static str,
        /// Why.
        detail: String,
    },
    /// A Taylor expansion about a point where the expression is not smooth (a singular
    /// function or power, a kink, a branch cut) or that is not finite.
    #[error("{op}: {what} at {point}")]
    NotSmooth {
        /// The operation.
        op: &'static str,
        /// What fails there, e.g. "`abs(x)` is not smooth".
        what: String,
        /// The point, printed `x = 0, y = 0`.
        point: String,
    },
    /// A registered function the numeric tape cannot call (tapes call functions of one or two
    /// arguments).
    #[error("function `{name}` of {arity} argument(s) cannot be compiled to a tape")]
    NotCompilable {
        /// The function.
        name: String,
        /// Its number of arguments.
        arity: usize,
    },
    /// An expression that a printer's target language cannot express (an undefined function,
    /// a derivative node, a name that is not an identifier there).
    #[error("cannot print {what} as {target}")]
    Unprintable {
        /// The target language.
        target: &'static str,
        /// What could not be printed, e.g. "undefined function `u`".
        what: String,
    },
    /// Evaluation at random points (generic rank, generic zero test) found no point where every
    /// entry is defined and finite.
    #[error("{op}: no point in the domain of every entry found in {attempts} random attempts")]
    NoGenericPoint {
        /// The operation.
        op: &'static str,
        /// How many random points were tried.
        attempts: usize,
    },
    /// An expression that must be affine in some variables is not.
    #[error("not affine in `{var}`: term `{term}`")]
    NotAffine {
        /// The variable, printed.
        var: String,
        /// The offending term, printed.
        term: String,
    },
}
