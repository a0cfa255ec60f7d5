//! Sparse `Lᵀ L` factorization of a symmetric positive-definite matrix with a fixed
//! structural pattern, for mass matrices.
//!
//! Eliminating from the last row up (Featherstone's LTL) fills in nothing for the inertia
//! matrix of a kinematic tree whose coordinates are numbered parents first: row k only touches
//! the coordinates of k's ancestors. The fill of any other pattern is found once, from the
//! structural zeros, so the numeric work per call is that of the nonzeros: a few thousand
//! operations for a 50-coordinate humanoid where a dense LU takes n³/3 ≈ 40 000.

/// An `n × n` symmetric positive-definite solver over a structural pattern; [`SparseLtl::factor`]
/// and [`SparseLtl::solve`] do not allocate.
///
/// # Example
/// ```
/// # use poincare_model::SparseLtl;
/// // A chain-like pattern: 0 couples with 1 and 2, which do not couple with each other.
/// let m = [4.0, 1.0, 2.0, 1.0, 3.0, 0.0, 2.0, 0.0, 5.0];
/// let mut ltl = SparseLtl::new(3, |i, j| m[i * 3 + j] != 0.0);
/// assert!(ltl.factor(&m));
/// let mut b = [7.0, 4.0, 7.0];
/// ltl.solve(&mut b);
/// assert!(b.iter().all(|x| (x - 1.0).abs() < 1e-14));
/// ```
#[derive(Clone, Debug)]
pub struct SparseLtl {
    n: usize,
    /// Per row k, the columns i < k of its pattern after fill, in decreasing order.
    below: Vec<Vec<usize>>,
    /// The factor, dense row-major (only pattern entries are read or written).
    l: Vec<f64>,
}

impl SparseLtl {
    /// The solver for matrices whose entry (i, j) may be nonzero where `nonzero(i, j)` (read
    /// for i > j; the diagonal is always taken as nonzero).
    pub fn new(n: usize, nonzero: impl Fn(usize, usize) -> bool) -> SparseLtl {
        let mut pattern: Vec<Vec<bool>> = (0..n).map(|i| (0..i).map(|j| nonzero(i, j)).collect()).collect();
        let mut below = vec![Vec::new(); n];
        for k in (0..n).rev() {
            let cols: Vec<usize> = (0..k).rev().filter(|&i| pattern[k][i]).collect();
            // Eliminating row k couples every pair of its columns.
            for (a, &i) in cols.iter().enumerate() {
                for &j in &cols[a + 1..] {
                    pattern[i][j] = true;
                }
            }
            below[k] = cols;
        }
        SparseLtl { n, below, l: vec![0.0; n * n] }
    }

    /// The size `n`.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Per row k, the columns i < k of the factor's pattern (after fill), in decreasing order:
    /// what generated code loops over.
    pub fn pattern(&self) -> &[Vec<usize>] {
        &self.below
    }

    /// The number of off-diagonal entries of the factor (after fill).
    pub fn nonzeros(&self) -> usize {
        self.below.iter().map(Vec::len).sum()
    }

    /// Factors the row-major symmetric matrix `m` (`n²` entries, lower triangle read). `false`
    /// when it is not positive definite (a pivot is not a positive finite number): solve by
    /// LU then.
    pub fn factor(&mut self, m: &[f64]) -> bool {
        let n = self.n;
        if m.len() != n * n {
            return false;
        }
        let l = &mut self.l;
        for (k, cols) in self.below.iter().enumerate() {
            l[k * n + k] = m[k * n + k];
            for &i in cols {
                l[k * n + i] = m[k * n + i];
            }
        }
        for k in (0..n).rev() {
            let d = l[k * n + k];
            if !(d > 0.0 && d.is_finite()) {
                return false;
            }
            let d = d.sqrt();
            l[k * n + k] = d;
            let cols = &self.below[k];
            for &i in cols {
                l[k * n + i] /= d;
            }
            for (a, &i) in cols.iter().enumerate() {
                let lki = l[k * n + i];
                l[i * n + i] -= lki * lki;
                for &j in &cols[a + 1..] {
                    l[i * n + j] -= lki * l[k * n + j];
                }
            }
        }
        true
    }

    /// Solves `M x = b` in place with the last successful factorization.
    pub fn solve(&self, b: &mut [f64]) {
        let (n, l) = (self.n, &self.l);
        // Lᵀ y = b, from the last row up.
        for k in (0..n).rev() {
            let y = b[k] / l[k * n + k];
            b[k] = y;
            for &i in &self.below[k] {
                b[i] -= l[k * n + i] * y;
            }
        }
        // L x = y, from the first row down.
        for k in 0..n {
            let mut s = b[k];
            for &i in &self.below[k] {
                s -= l[k * n + i] * b[i];
            }
            b[k] = s / l[k * n + k];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A random SPD matrix `A Aᵀ + n I` with the given pattern of zeros kept by construction
    /// (block-diagonal plus a dense first row and column, as a floating base couples with all).
    fn spd(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        let mut r = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let block = |i: usize| if i == 0 { 0 } else { 1 + (i - 1) % 3 };
        let mut m = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..=i {
                if i == j || block(i) == block(j) || j == 0 {
                    let v = if i == j { n as f64 + r() } else { r() };
                    m[i * n + j] = v;
                    m[j * n + i] = v;
                }
            }
        }
        m
    }

    #[test]
    fn solves_like_lu_with_and_without_fill() {
        for n in [1, 2, 5, 12] {
            for seed in 0..4 {
                let m = spd(n, seed);
                let b: Vec<f64> = (0..n).map(|i| (i as f64).sin() + 1.0).collect();
                let mut lu = crate::Lu::new(n);
                lu.factor(&m, "test", 0.0).unwrap();
                let mut want = b.clone();
                lu.solve(&mut want);
                // Pattern from the matrix itself, and the reversed numbering (which fills in).
                let mut ltl = SparseLtl::new(n, |i, j| m[i * n + j] != 0.0);
                assert!(ltl.factor(&m));
                let mut got = b.clone();
                ltl.solve(&mut got);
                for (g, w) in got.iter().zip(&want) {
                    assert!((g - w).abs() < 1e-12 * (1.0 + w.abs()), "n = {n}: {got:?} vs {want:?}");
                }
                let rev: Vec<f64> = (0..n * n).map(|k| m[(n - 1 - k / n) * n + (n - 1 - k % n)]).collect();
                let mut ltl = SparseLtl::new(n, |i, j| rev[i * n + j] != 0.0);
                assert!(ltl.factor(&rev));
                let mut got: Vec<f64> = b.iter().rev().copied().collect();
                ltl.solve(&mut got);
                for (g, w) in got.iter().rev().zip(&want) {
                    assert!((g - w).abs() < 1e-12 * (1.0 + w.abs()), "reversed n = {n}");
                }
            }
        }
    }

    #[test]
    fn refuses_matrices_that_are_not_positive_definite() {
        let mut ltl = SparseLtl::new(2, |_, _| true);
        assert!(!ltl.factor(&[1.0, 2.0, 2.0, 1.0]));
        assert!(!ltl.factor(&[f64::NAN, 0.0, 0.0, 1.0]));
        assert!(!ltl.factor(&[1.0, 0.0]));
        assert!(ltl.factor(&[2.0, 1.0, 1.0, 2.0]));
    }
}
