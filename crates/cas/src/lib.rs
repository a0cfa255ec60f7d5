#![doc = include_str!("../README.md")]

mod build;
mod coeff;
mod diff;
mod elementary;
mod error;
mod eval;
mod expand;
mod function;
mod matrix;
mod number;
mod ops;
mod parse;
mod print;
mod registry;
mod series;
mod shared;
mod simplify;
mod store;
mod subs;
mod tape;

pub use diff::{Differentiator, diff_all};
pub use error::CasError;
pub use eval::{eval_all, pow_f64};
pub use function::{FuncId, Function, FunctionRegistration, known_functions};
pub use number::Number;
pub use parse::{ParseOptions, parse, parse_with};
pub use print::to_plain;
pub use print::{C_PRELUDE, to_c, to_latex, to_matlab};
pub use registry::{Entry, Registry, RegistryError, Site};
pub use series::MAX_SERIES_ORDER;
pub use store::{Constant, Expr, Node};
pub use subs::{free_symbols_all, subs_all};
mod serde_impl;
pub use serde_impl::{from_shared_json, to_shared_json, to_shared_json_pretty};
pub use shared::Shared;
// Expansion, coefficients, series and simplification are methods of `Expr`.
pub use matrix::{Matrix, NUMERIC_RANK_TOL, RankMethod, RankReport, fixed, matrix_rows};
pub use tape::{Instr, Tape, TapeEvaluator, powi_f64};

#[doc(hidden)]
pub use inventory;

/// The names most programs need.
pub mod prelude {
    pub use crate::{CasError, Expr, Number};
}
