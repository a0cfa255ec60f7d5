//! A serde adaptor that writes a [`Matrix`] as a list of rows, for fields whose serialized form
//! is a list of rows (`#[serde(with = "poincare_cas::matrix_rows")]`), where the default form
//! is `{rows, cols, entries}`.
//!
//! # Example
//! ```
//! # use poincare_cas::{Expr, Matrix};
//! #[derive(serde::Serialize, serde::Deserialize, PartialEq, Debug)]
//! struct Gains {
//!     #[serde(with = "poincare_cas::matrix_rows")]
//!     k: Matrix,
//! }
//! let x = Expr::symbol("x");
//! let g = Gains { k: Matrix::from_rows(vec![vec![x, Expr::one()], vec![Expr::zero(), x]]).unwrap() };
//! let json = serde_json::to_string(&g).unwrap();
//! assert_eq!(json, r#"{"k":[["x","1"],["0","x"]]}"#);
//! assert_eq!(serde_json::from_str::<Gains>(&json).unwrap(), g);
//! assert!(serde_json::from_str::<Gains>(r#"{"k":[["x"],[]]}"#).is_err());
//! ```

use serde::{Deserialize, Deserializer, Serializer};

use crate::matrix::Matrix;
use crate::store::Expr;

/// Writes the rows in order, each a list of its entries.
///
/// # Errors
/// Those of the serializer.
pub fn serialize<S: Serializer>(m: &Matrix, s: S) -> Result<S::Ok, S::Error> {
    s.collect_seq((0..m.rows()).map(|i| m.row_vec(i).unwrap_or_default()))
}

/// Reads a list of rows of equal length; an empty list is the `0x0` matrix, a list of empty
/// rows an `n x 0` one.
///
/// # Errors
/// Those of the deserializer, and rows of different lengths.
pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Matrix, D::Error> {
    let rows = Vec::<Vec<Expr>>::deserialize(d)?;
    Matrix::from_rows(rows).map_err(serde::de::Error::custom)
}
