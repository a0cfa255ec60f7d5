//! Dense LU factorization with partial pivoting on a preallocated buffer.

use crate::error::ModelError;

/// An `n × n` LU solver that keeps its buffers: [`Lu::factor`] and [`Lu::solve`] do not
/// allocate.
///
/// # Example
/// ```
/// # use poincare_model::Lu;
/// let mut lu = Lu::new(2);
/// lu.factor(&[2.0, 1.0, 1.0, 3.0], "example", f64::NAN).unwrap(); // row-major
/// let mut b = [3.0, 5.0];
/// lu.solve(&mut b);
/// assert!((b[0] - 0.8).abs() < 1e-15 && (b[1] - 1.4).abs() < 1e-15);
/// ```
#[derive(Clone, Debug)]
pub struct Lu {
    n: usize,
    a: Vec<f64>,
    piv: Vec<usize>,
}

impl Lu {
    /// A solver for `n × n` systems.
    pub fn new(n: usize) -> Lu {
        Lu { n, a: vec![0.0; n * n], piv: vec![0; n] }
    }

    /// The size `n`.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Factors the row-major matrix `m` (`n²` entries).
    ///
    /// # Errors
    /// [`ModelError::Dimension`] for a wrong length; [`ModelError::Singular`] (with `op` and
    /// `time`) when a pivot is zero or not finite.
    pub fn factor(&mut self, m: &[f64], op: &'static str, time: f64) -> Result<(), ModelError> {
        let n = self.n;
        if m.len() != n * n {
            return Err(ModelError::Dimension {
                what: format!("{op} matrix entries"),
                expected: n * n,
                got: m.len(),
            });
        }
        self.a.copy_from_slice(m);
        let a = &mut self.a;
        for k in 0..n {
            let (mut p, mut best) = (k, a[k * n + k].abs());
            for i in k + 1..n {
                let v = a[i * n + k].abs();
                if v > best {
                    (p, best) = (i, v);
                }
            }
            if best == 0.0 || !best.is_finite() {
                return Err(ModelError::Singular { op, time });
            }
            self.piv[k] = p;
            if p != k {
                for j in 0..n {
                    a.swap(k * n + j, p * n + j);
                }
            }
            let d = a[k * n + k];
            for i in k + 1..n {
                let l = a[i * n + k] / d;
                a[i * n + k] = l;
                if l != 0.0 {
                    for j in k + 1..n {
                        a[i * n + j] -= l * a[k * n + j];
                    }
                }
            }
        }
        Ok(())
    }

    /// The `i`-th pivot of the last factorization (the diagonal of `U`).
    pub fn pivot(&self, i: usize) -> f64 {
        self.a[i * self.n + i]
    }

    /// Solves `A x = b` in place with the last factorization (`b` has `n` entries; extra
    /// entries are ignored).
    pub fn solve(&self, b: &mut [f64]) {
        let n = self.n;
        let a = &self.a;
        for k in 0..n {
            b.swap(k, self.piv[k]);
        }
        for i in 0..n {
            let mut s = b[i];
            for j in 0..i {
                s -= a[i * n + j] * b[j];
            }
            b[i] = s;
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for j in i + 1..n {
                s -= a[i * n + j] * b[j];
            }
            b[i] = s / a[i * n + i];
        }
    }
}
