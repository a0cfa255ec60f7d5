//! Small dense matrices of expressions used inside the derivations (3×3 rotations, 6×n twist
//! maps, n×n inertia matrices). Shapes are fixed by construction here, so the operations
//! assert them instead of returning errors; user-supplied shapes are checked before any `Mat`
//! is built. Results leave the crate as [`poincare_cas::Matrix`].

use poincare_cas::{Expr, Matrix};

use crate::simplify::simplify;

/// A dense row-major matrix of expressions.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub(crate) struct Mat {
    pub rows: usize,
    pub cols: usize,
    pub data: Vec<Expr>,
}

/// A 3-vector.
pub(crate) type V3 = [Expr; 3];
/// A 3×3 matrix, rows first.
pub(crate) type M3 = [[Expr; 3]; 3];

impl Mat {
    pub fn zeros(rows: usize, cols: usize) -> Mat {
        Mat { rows, cols, data: vec![Expr::zero(); rows * cols] }
    }

    pub fn identity(n: usize) -> Mat {
        Mat::from_fn(n, n, |i, j| if i == j { Expr::one() } else { Expr::zero() })
    }

    pub fn from_fn(rows: usize, cols: usize, mut f: impl FnMut(usize, usize) -> Expr) -> Mat {
        let mut data = Vec::with_capacity(rows * cols);
        for i in 0..rows {
            for j in 0..cols {
                data.push(f(i, j));
            }
        }
        Mat { rows, cols, data }
    }

    pub fn column(v: &[Expr]) -> Mat {
        Mat { rows: v.len(), cols: 1, data: v.to_vec() }
    }

    pub fn from_matrix(m: &Matrix) -> Mat {
        Mat { rows: m.rows(), cols: m.cols(), data: m.as_slice().to_vec() }
    }

    pub fn to_matrix(&self) -> Matrix {
        Matrix::from_fn(self.rows, self.cols, |i, j| self.at(i, j))
    }

    #[inline]
    pub fn at(&self, i: usize, j: usize) -> Expr {
        self.data[i * self.cols + j]
    }

    #[inline]
    pub fn set(&mut self, i: usize, j: usize, e: Expr) {
        self.data[i * self.cols + j] = e;
    }

    pub fn col(&self, j: usize) -> Vec<Expr> {
        (0..self.rows).map(|i| self.at(i, j)).collect()
    }

    pub fn transpose(&self) -> Mat {
        Mat::from_fn(self.cols, self.rows, |i, j| self.at(j, i))
    }

    pub fn mul(&self, o: &Mat) -> Mat {
        assert_eq!(self.cols, o.rows, "internal shape mismatch in Mat::mul");
        Mat::from_fn(self.rows, o.cols, |i, j| {
            Expr::add_all((0..self.cols).map(|k| self.at(i, k) * o.at(k, j)))
        })
    }

    pub fn mul_vec(&self, v: &[Expr]) -> Vec<Expr> {
        assert_eq!(self.cols, v.len(), "internal shape mismatch in Mat::mul_vec");
        (0..self.rows).map(|i| Expr::add_all((0..self.cols).map(|k| self.at(i, k) * v[k]))).collect()
    }

    pub fn add(&self, o: &Mat) -> Mat {
        assert_eq!((self.rows, self.cols), (o.rows, o.cols), "internal shape mismatch in Mat::add");
        Mat {
            rows: self.rows,
            cols: self.cols,
            data: self.data.iter().zip(&o.data).map(|(a, b)| *a + *b).collect(),
        }
    }

    pub fn map(&self, f: impl FnMut(&Expr) -> Expr) -> Mat {
        Mat { rows: self.rows, cols: self.cols, data: self.data.iter().map(f).collect() }
    }

    /// Columns `j0..j0+n`.
    pub fn columns(&self, j0: usize, n: usize) -> Mat {
        Mat::from_fn(self.rows, n, |i, j| self.at(i, j0 + j))
    }

    /// `[self, o]`.
    pub fn hstack(&self, o: &Mat) -> Mat {
        assert_eq!(self.rows, o.rows, "internal shape mismatch in Mat::hstack");
        Mat::from_fn(self.rows, self.cols + o.cols, |i, j| {
            if j < self.cols { self.at(i, j) } else { o.at(i, j - self.cols) }
        })
    }

    /// Block diagonal of square or rectangular blocks.
    pub fn block_diag(blocks: &[Mat]) -> Mat {
        let (r, c) = blocks.iter().fold((0, 0), |(r, c), b| (r + b.rows, c + b.cols));
        let mut out = Mat::zeros(r, c);
        let (mut r0, mut c0) = (0, 0);
        for b in blocks {
            for i in 0..b.rows {
                for j in 0..b.cols {
                    out.set(r0 + i, c0 + j, b.at(i, j));
                }
            }
            r0 += b.rows;
            c0 += b.cols;
        }
        out
    }

    /// Numeric value at a point, `None` when some entry does not evaluate to a finite number.
    pub fn eval(&self, point: &rustc_hash::FxHashMap<Expr, f64>) -> Option<nalgebra::DMatrix<f64>> {
        let vals = poincare_cas::eval_all(&self.data, point).ok()?;
        vals.iter()
            .all(|v| v.is_finite())
            .then(|| nalgebra::DMatrix::from_row_slice(self.rows, self.cols, &vals))
    }

    /// The inverse of a square matrix whose determinant does not vanish identically, computed
    /// block by block (the joint matrices are mostly block diagonal after permutation), each
    /// entry simplified. `None` when singular.
    pub fn inverse(&self) -> Option<Mat> {
        assert_eq!(self.rows, self.cols, "internal: inverse of a non-square matrix");
        let n = self.rows;
        let mut out = Mat::zeros(n, n);
        for (rows, cols) in self.square_blocks()? {
            let b = Mat::from_fn(rows.len(), cols.len(), |i, j| self.at(rows[i], cols[j]));
            let inv = b.inverse_dense()?;
            // (P A Q)⁻¹ = Qᵀ A⁻¹ Pᵀ: the block's columns become the inverse's rows.
            for (a, &cj) in cols.iter().enumerate() {
                for (c, &ri) in rows.iter().enumerate() {
                    out.set(cj, ri, inv.at(a, c));
                }
            }
        }
        Some(out)
    }

    /// Connected components of the bipartite row/column graph of nonzero entries; `None` when
    /// a component is not square (then the matrix is singular).
    fn square_blocks(&self) -> Option<Vec<(Vec<usize>, Vec<usize>)>> {
        let n = self.rows;
        let mut row_seen = vec![false; n];
        let mut col_seen = vec![false; n];
        let mut blocks = Vec::new();
        for start in 0..n {
            if row_seen[start] {
                continue;
            }
            let (mut rows, mut cols) = (vec![start], Vec::new());
            row_seen[start] = true;
            let mut k = 0;
            while k < rows.len() {
                let i = rows[k];
                for (j, cs) in col_seen.iter_mut().enumerate() {
                    if !*cs && !self.at(i, j).is_zero() {
                        *cs = true;
                        cols.push(j);
                        for (i2, rs) in row_seen.iter_mut().enumerate() {
                            if !*rs && !self.at(i2, j).is_zero() {
                                *rs = true;
                                rows.push(i2);
                            }
                        }
                    }
                }
                k += 1;
            }
            if rows.len() != cols.len() {
                return None;
            }
            rows.sort_unstable();
            cols.sort_unstable();
            blocks.push((rows, cols));
        }
        Some(blocks)
    }

    /// Adjugate over determinant, with the determinant and every cofactor simplified.
    fn inverse_dense(&self) -> Option<Mat> {
        let n = self.rows;
        let det = simplify(self.det());
        if det.is_zero() {
            return None;
        }
        if n == 1 {
            return Some(Mat::column(&[simplify(Expr::one().try_div(det).ok()?)]));
        }
        let mut out = Mat::zeros(n, n);
        for i in 0..n {
            for j in 0..n {
                let minor = self.minor(i, j);
                let cof = simplify(if (i + j) % 2 == 0 { minor.det() } else { -minor.det() });
                out.set(j, i, simplify(cof.try_div(det).ok()?));
            }
        }
        Some(out)
    }

    fn minor(&self, r: usize, c: usize) -> Mat {
        let n = self.rows;
        Mat::from_fn(n - 1, n - 1, |i, j| {
            self.at(if i < r { i } else { i + 1 }, if j < c { j } else { j + 1 })
        })
    }

    /// Determinant by cofactor expansion along the sparsest row (joint blocks have n ≤ 6).
    pub fn det(&self) -> Expr {
        let n = self.rows;
        match n {
            0 => Expr::one(),
            1 => self.at(0, 0),
            2 => self.at(0, 0) * self.at(1, 1) - self.at(0, 1) * self.at(1, 0),
            _ => {
                let row =
                    (0..n).max_by_key(|&i| (0..n).filter(|&j| self.at(i, j).is_zero()).count()).unwrap_or(0);
                Expr::add_all((0..n).filter(|&j| !self.at(row, j).is_zero()).map(|j| {
                    let t = self.at(row, j) * self.minor(row, j).det();
                    if (row + j) % 2 == 0 { t } else { -t }
                }))
            }
        }
    }
}

pub(crate) fn v3_zero() -> V3 {
    [Expr::zero(); 3]
}

pub(crate) fn m3_identity() -> M3 {
    let (o, z) = (Expr::one(), Expr::zero());
    [[o, z, z], [z, o, z], [z, z, o]]
}

pub(crate) fn cross(a: &V3, b: &V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

pub(crate) fn dot(a: &V3, b: &V3) -> Expr {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn add3(a: &V3, b: &V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub(crate) fn scale3(a: &V3, k: Expr) -> V3 {
    [a[0] * k, a[1] * k, a[2] * k]
}

pub(crate) fn skew(w: &V3) -> M3 {
    let z = Expr::zero();
    [[z, -w[2], w[1]], [w[2], z, -w[0]], [-w[1], w[0], z]]
}

pub(crate) fn m3_mul(a: &M3, b: &M3) -> M3 {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j])
    })
}

pub(crate) fn m3_vec(a: &M3, v: &V3) -> V3 {
    std::array::from_fn(|i| a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2])
}

pub(crate) fn m3_t(a: &M3) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[j][i]))
}

pub(crate) fn m3_add(a: &M3, b: &M3) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][j] + b[i][j]))
}

pub(crate) fn m3_scale(a: &M3, k: Expr) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][j] * k))
}
