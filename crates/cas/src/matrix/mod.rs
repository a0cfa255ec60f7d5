//! Dense matrices of expressions: construction, indexing and printing here; arithmetic in
//! `ops`, sub-matrices and block diagonals in `blocks`, Jacobians in `calculus`, determinants
//! and inverses in `det` (block-wise in `block_inverse`), 3-vectors and 3×3 helpers in `fixed`,
//! generic rank in `rank`,
//! evaluation into `nalgebra`/`faer` in `numeric`, and the list-of-rows serde form in
//! `matrix_rows`.
//!
//! Fallible operations (anything with a shape condition) are methods returning
//! `Result<_, CasError>`; only the operations that cannot fail (negation) are operators.

mod block_inverse;
mod blocks;
mod calculus;
mod det;
mod exact_point;
pub mod fixed;
mod float_point;
pub mod matrix_rows;
mod numeric;
mod ops;
mod rank;

use std::fmt;
use std::ops::{Index, IndexMut};

use serde::{Deserialize, Serialize};

use crate::error::CasError;
use crate::store::Expr;

pub use rank::{NUMERIC_RANK_TOL, RankMethod, RankReport};

/// A dense `rows × cols` matrix of expressions, stored row-major.
///
/// Serialized as `{ "rows": r, "cols": c, "entries": ["x + 1", …] }` (entries in plain
/// syntax, row-major); deserialization checks that the number of entries matches the shape.
///
/// # Example
/// ```
/// # use poincare_cas::{Expr, Matrix};
/// let x = Expr::symbol("x");
/// let m = Matrix::from_rows(vec![vec![x, Expr::one()], vec![Expr::zero(), x]]).unwrap();
/// assert_eq!(m[(0, 1)], Expr::one());
/// assert_eq!(m.to_string(), "[x, 1]\n[0, x]");
/// ```
#[derive(Clone, PartialEq, Eq, Hash, Debug, Serialize, Deserialize)]
#[serde(try_from = "MatrixRepr")]
pub struct Matrix {
    rows: usize,
    cols: usize,
    #[serde(rename = "entries")]
    data: Vec<Expr>,
}

/// The serialized form, validated on the way in.
#[derive(Deserialize)]
struct MatrixRepr {
    rows: usize,
    cols: usize,
    entries: Vec<Expr>,
}

impl TryFrom<MatrixRepr> for Matrix {
    type Error = CasError;
    fn try_from(r: MatrixRepr) -> Result<Matrix, CasError> {
        Matrix::new(r.rows, r.cols, r.entries)
    }
}

pub(crate) fn shape(rows: usize, cols: usize) -> String {
    format!("{rows}x{cols}")
}

impl Matrix {
    /// A matrix from its entries in row-major order.
    ///
    /// # Errors
    /// [`CasError::Dimension`] when `data.len() != rows * cols`.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let m = Matrix::new(1, 2, vec![Expr::int(1), Expr::int(2)]).unwrap();
    /// assert_eq!(m.cols(), 2);
    /// assert!(Matrix::new(2, 2, vec![Expr::int(1)]).is_err());
    /// ```
    pub fn new(rows: usize, cols: usize, data: Vec<Expr>) -> Result<Matrix, CasError> {
        if rows.checked_mul(cols) != Some(data.len()) {
            return Err(CasError::Dimension {
                op: "Matrix::new",
                detail: format!("{} entries given for a {} matrix", data.len(), shape(rows, cols)),
            });
        }
        Ok(Matrix { rows, cols, data })
    }

    /// Builds from an entry function `f(i, j)`.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let hilbert = Matrix::from_fn(2, 2, |i, j| Expr::int(1) / Expr::int((i + j + 1) as i64));
    /// assert_eq!(hilbert[(1, 1)], Expr::rational(1, 3).unwrap());
    /// ```
    pub fn from_fn(rows: usize, cols: usize, mut f: impl FnMut(usize, usize) -> Expr) -> Matrix {
        let data = (0..rows).flat_map(|i| (0..cols).map(move |j| (i, j))).map(|(i, j)| f(i, j)).collect();
        Matrix { rows, cols, data }
    }

    /// A matrix from a list of rows. An empty list gives the `0x0` matrix.
    ///
    /// # Errors
    /// [`CasError::Dimension`] when the rows do not all have the same length.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let one = Expr::one();
    /// assert!(Matrix::from_rows(vec![vec![one, one], vec![one]]).is_err());
    /// ```
    pub fn from_rows(rows: Vec<Vec<Expr>>) -> Result<Matrix, CasError> {
        let cols = rows.first().map_or(0, Vec::len);
        if let Some((i, r)) = rows.iter().enumerate().find(|(_, r)| r.len() != cols) {
            return Err(CasError::Dimension {
                op: "Matrix::from_rows",
                detail: format!("row 0 has {cols} entries but row {i} has {}", r.len()),
            });
        }
        let n = rows.len();
        Ok(Matrix { rows: n, cols, data: rows.into_iter().flatten().collect() })
    }

    /// The `rows × cols` zero matrix.
    ///
    /// # Panics
    /// When `rows * cols` overflows `usize` (as `vec!` does for an impossible allocation).
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Matrix;
    /// assert!(Matrix::zeros(2, 3).as_slice().iter().all(|e| e.is_zero()));
    /// ```
    pub fn zeros(rows: usize, cols: usize) -> Matrix {
        let len =
            rows.checked_mul(cols).unwrap_or_else(|| panic!("capacity overflow: {}", shape(rows, cols)));
        Matrix { rows, cols, data: vec![Expr::zero(); len] }
    }

    /// The `n × n` identity.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// assert_eq!(Matrix::identity(2)[(1, 1)], Expr::one());
    /// ```
    pub fn identity(n: usize) -> Matrix {
        Self::from_fn(n, n, |i, j| if i == j { Expr::one() } else { Expr::zero() })
    }

    /// A column vector (`n × 1`).
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let v = Matrix::column(&Expr::symbols("x", 3));
    /// assert_eq!((v.rows(), v.cols()), (3, 1));
    /// ```
    pub fn column(entries: &[Expr]) -> Matrix {
        Matrix { rows: entries.len(), cols: 1, data: entries.to_vec() }
    }

    /// A row vector (`1 × n`).
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let v = Matrix::row(&Expr::symbols("x", 3));
    /// assert_eq!((v.rows(), v.cols()), (1, 3));
    /// ```
    pub fn row(entries: &[Expr]) -> Matrix {
        Matrix { rows: 1, cols: entries.len(), data: entries.to_vec() }
    }

    /// The square matrix with `entries` on the diagonal and zeros elsewhere.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let x = Expr::symbol("x");
    /// let d = Matrix::diagonal(&[x, 2 * x]);
    /// assert_eq!(d[(1, 1)], 2 * x);
    /// assert!(d[(0, 1)].is_zero());
    /// ```
    pub fn diagonal(entries: &[Expr]) -> Matrix {
        let n = entries.len();
        Self::from_fn(n, n, |i, j| if i == j { entries[i] } else { Expr::zero() })
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// `(rows, cols)`.
    pub fn shape(&self) -> (usize, usize) {
        (self.rows, self.cols)
    }

    /// Whether the matrix is square.
    pub fn is_square(&self) -> bool {
        self.rows == self.cols
    }

    /// The entry at row `i`, column `j` (0-based), or `None` out of range.
    pub fn get(&self, i: usize, j: usize) -> Option<Expr> {
        (i < self.rows && j < self.cols).then(|| self.data[i * self.cols + j])
    }

    /// All entries, row-major.
    pub fn as_slice(&self) -> &[Expr] {
        &self.data
    }

    /// The entries, row-major, by value.
    pub fn into_vec(self) -> Vec<Expr> {
        self.data
    }

    /// Row `i` as a slice, or `None` out of range.
    pub fn row_vec(&self, i: usize) -> Option<&[Expr]> {
        (i < self.rows).then(|| &self.data[i * self.cols..(i + 1) * self.cols])
    }

    /// Column `j` as a vector, or `None` out of range.
    pub fn col_vec(&self, j: usize) -> Option<Vec<Expr>> {
        (j < self.cols).then(|| (0..self.rows).map(|i| self.data[i * self.cols + j]).collect())
    }

    /// Entry access inside the crate, for indices already checked against the shape.
    pub(crate) fn at(&self, i: usize, j: usize) -> Expr {
        self.data[i * self.cols + j]
    }
}

/// `m[(i, j)]`: the entry at row `i`, column `j`.
///
/// Like slice indexing, this **panics** when `i >= rows` or `j >= cols`; use
/// [`Matrix::get`] where indices come from user input.
impl Index<(usize, usize)> for Matrix {
    type Output = Expr;
    fn index(&self, (i, j): (usize, usize)) -> &Expr {
        assert!(i < self.rows && j < self.cols, "index ({i}, {j}) out of range for a {}", self.shape_str());
        &self.data[i * self.cols + j]
    }
}

/// `m[(i, j)] = e`: replaces the entry at row `i`, column `j`.
///
/// Like slice indexing, this **panics** out of range; use [`Matrix::set`] where indices come
/// from user input.
impl IndexMut<(usize, usize)> for Matrix {
    fn index_mut(&mut self, (i, j): (usize, usize)) -> &mut Expr {
        assert!(i < self.rows && j < self.cols, "index ({i}, {j}) out of range for a {}", self.shape_str());
        &mut self.data[i * self.cols + j]
    }
}

impl Matrix {
    fn shape_str(&self) -> String {
        shape(self.rows, self.cols)
    }
}

/// One row per line, `[a, b, c]`, entries in plain syntax.
impl fmt::Display for Matrix {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for i in 0..self.rows {
            if i > 0 {
                f.write_str("\n")?;
            }
            f.write_str("[")?;
            for j in 0..self.cols {
                if j > 0 {
                    f.write_str(", ")?;
                }
                write!(f, "{}", self.at(i, j))?;
            }
            f.write_str("]")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constructors_and_access() {
        let x = Expr::symbol("x");
        let m = Matrix::from_rows(vec![vec![x, x + 1, x * 2], vec![Expr::one(), Expr::zero(), x]]).unwrap();
        assert_eq!(m.shape(), (2, 3));
        assert_eq!(m.get(0, 1), Some(x + 1));
        assert_eq!(m.get(2, 0), None);
        assert_eq!(m.get(0, 3), None);
        assert_eq!(m.row_vec(1), Some(&[Expr::one(), Expr::zero(), x][..]));
        assert_eq!(m.row_vec(2), None);
        assert_eq!(m.col_vec(2), Some(vec![x * 2, x]));
        assert_eq!(m.col_vec(3), None);
        assert_eq!(Matrix::from_rows(vec![]).unwrap().shape(), (0, 0));
        assert_eq!(Matrix::from_rows(vec![vec![], vec![]]).unwrap().shape(), (2, 0));
        assert_eq!(Matrix::new(0, 5, vec![]).unwrap().shape(), (0, 5));
        assert!(matches!(Matrix::new(usize::MAX, 2, vec![]), Err(CasError::Dimension { .. })));
    }

    #[test]
    fn ragged_rows_name_both_lengths() {
        let e = Matrix::from_rows(vec![vec![Expr::one(); 2], vec![Expr::one(); 3]]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "dimension mismatch in Matrix::from_rows: row 0 has 2 entries but row 1 has 3"
        );
    }

    #[test]
    #[should_panic(expected = "out of range")]
    fn indexing_out_of_range_panics() {
        let _ = Matrix::identity(2)[(0, 2)];
    }

    #[test]
    fn display_and_serde_round_trip() {
        let x = Expr::symbol("x");
        let m = Matrix::from_rows(vec![vec![x.sin().powi(2), Expr::rational(1, 2).unwrap()]]).unwrap();
        assert_eq!(m.to_string(), "[sin(x)^2, 1/2]");
        let json = serde_json::to_string(&m).unwrap();
        assert_eq!(json, r#"{"rows":1,"cols":2,"entries":["sin(x)^2","1/2"]}"#);
        let back: Matrix = serde_json::from_str(&json).unwrap();
        assert_eq!(back, m);
        let bad = r#"{"rows":2,"cols":2,"entries":["1"]}"#;
        assert!(serde_json::from_str::<Matrix>(bad).is_err());
    }
}
