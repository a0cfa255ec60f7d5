//! `u = D⁺ b`: the least-norm (or least-squares) solution of `D u = b` for a full-rank `D`,
//! by Householder QR on preallocated buffers.
//!
//! The fast path is the generated C code's: Cholesky of the Gram matrix, `u = Dᵀ (D Dᵀ)⁻¹ b`
//! for `m ≤ p` (`(DᵀD)⁻¹ Dᵀ b` for `m > p`), a few hundred operations for the bearing's 5 × 8
//! decoupling matrix. When one of its pivots is small (a row within a relative 1e-6 of the span
//! of the ones before it, where squaring the condition number would cost accuracy), the solve
//! is redone by Householder QR: for `m ≤ p` (more inputs than equations, the usual decoupling
//! matrix) the QR of `Dᵀ` gives the least-norm solution; for `m > p` the QR of `D` gives the
//! least-squares one. Both equal the pseudoinverse solution when `D` has full rank. A small
//! diagonal of `R` triggers an SVD (this path allocates), which either confirms the rank loss —
//! a typed error carrying the singular values — or solves with the pseudoinverse.

use nalgebra::DMatrix;

use crate::error::ModelError;

/// Least-norm solver for `m × p` systems with its workspace (see the module docs).
///
/// # Example
/// ```
/// # use poincare_model::LeastNorm;
/// // x + y = 2: the least-norm solution is (1, 1).
/// let mut ln = LeastNorm::new(1, 2);
/// let mut u = [0.0; 2];
/// ln.solve(&[1.0, 1.0], &[2.0], &mut u).unwrap();
/// assert!((u[0] - 1.0).abs() < 1e-15 && (u[1] - 1.0).abs() < 1e-15);
/// ```
#[derive(Clone, Debug)]
pub struct LeastNorm {
    m: usize,
    p: usize,
    rcond: f64,
    /// The factored matrix (`r × c`, column-major): `Dᵀ` when `m ≤ p`, else `D`.
    a: Vec<f64>,
    tau: Vec<f64>,
    rdiag: Vec<f64>,
    y: Vec<f64>,
    /// The Gram matrix (`c × c`, row-major, lower triangle) and its right-hand side.
    g: Vec<f64>,
    w: Vec<f64>,
}

/// `Σ aᵢ bᵢ` over the shorter length.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// A Gram pivot at most this fraction of its row's squared length sends the solve to QR.
const GRAM_PIVOT_RTOL: f64 = 1e-12;

impl LeastNorm {
    /// A solver for `D` of `m` rows and `p` columns, with relative rank tolerance `1e-10`.
    pub fn new(m: usize, p: usize) -> LeastNorm {
        let (r, c) = (m.max(p), m.min(p));
        LeastNorm {
            m,
            p,
            rcond: 1e-10,
            a: vec![0.0; r * c],
            tau: vec![0.0; c],
            rdiag: vec![0.0; c],
            y: vec![0.0; r],
            g: vec![0.0; c * c],
            w: vec![0.0; c],
        }
    }

    /// Sets the relative tolerance: singular values below `rcond · σ_max` count as zero.
    #[must_use]
    pub fn rcond(mut self, rcond: f64) -> Self {
        self.rcond = rcond;
        self
    }

    /// Solves for `u` (`p` entries), `D` row-major (`m·p` entries), `b` of `m` entries.
    ///
    /// # Errors
    /// [`ModelError::Dimension`] for wrong lengths; [`ModelError::RankDeficient`] with the
    /// singular values when `D` has numerical rank below `min(m, p)`.
    pub fn solve(&mut self, D: &[f64], b: &[f64], u: &mut [f64]) -> Result<(), ModelError> {
        let (m, p) = (self.m, self.p);
        let dim = |what: &str, expected, got| ModelError::Dimension { what: what.into(), expected, got };
        if D.len() != m * p {
            return Err(dim("least-norm matrix entries", m * p, D.len()));
        }
        if b.len() != m {
            return Err(dim("least-norm right-hand side", m, b.len()));
        }
        if u.len() != p {
            return Err(dim("least-norm solution", p, u.len()));
        }
        if self.solve_gram(D, b, u) {
            return Ok(());
        }
        let wide = m <= p;
        let (r, c) = (m.max(p), m.min(p));
        // Column-major r × c: entry (i, j) at a[j * r + i].
        for i in 0..m {
            for j in 0..p {
                let (row, col) = if wide { (j, i) } else { (i, j) };
                self.a[col * r + row] = D[i * p + j];
            }
        }
        self.householder(r, c);
        let dmax = self.rdiag.iter().fold(0.0f64, |acc, d| acc.max(d.abs()));
        let tol = self.rcond * dmax;
        let suspicious =
            dmax.is_nan() || dmax == 0.0 || self.rdiag.iter().any(|d| d.is_nan() || d.abs() <= tol);
        if suspicious && c > 0 {
            return self.solve_svd(D, b, u);
        }
        if wide {
            // Dᵀ = QR, D u = b  ⇔  Rᵀ (Qᵀ u)[..m] = b; the least-norm u has (Qᵀ u)[m..] = 0.
            for (i, bi) in b.iter().enumerate() {
                let s: f64 = (0..i).map(|k| self.r_entry(r, k, i) * self.y[k]).sum();
                self.y[i] = (bi - s) / self.rdiag[i];
            }
            self.y[c..r].fill(0.0);
            for k in (0..c).rev() {
                self.apply_reflector(r, k);
            }
            u.copy_from_slice(&self.y[..p]);
        } else {
            // D = QR: u = R⁻¹ (Qᵀ b)[..p].
            self.y.copy_from_slice(b);
            for k in 0..c {
                self.apply_reflector(r, k);
            }
            for i in (0..c).rev() {
                let s: f64 = (i + 1..c).map(|k| self.r_entry(r, i, k) * u[k]).sum();
                u[i] = (self.y[i] - s) / self.rdiag[i];
            }
        }
        Ok(())
    }

    /// The Gram-Cholesky solve; `false` (nothing written to `u`) when a pivot fails the rank
    /// tests of the module docs, which sends the solve to QR.
    fn solve_gram(&mut self, d: &[f64], b: &[f64], u: &mut [f64]) -> bool {
        let (m, p) = (self.m, self.p);
        let (wide, n) = (m <= p, m.min(p));
        let (g, w) = (&mut self.g, &mut self.w);
        // G = D Dᵀ (wide) or Dᵀ D (tall), lower triangle; w = b (wide) or Dᵀ b (tall).
        for i in 0..n {
            for j in 0..=i {
                g[i * n + j] = if wide {
                    dot(&d[i * p..(i + 1) * p], &d[j * p..(j + 1) * p])
                } else {
                    (0..m).map(|k| d[k * p + i] * d[k * p + j]).sum()
                };
            }
            w[i] = if wide { b[i] } else { (0..m).map(|k| d[k * p + i] * b[k]).sum() };
        }
        let gmax = (0..n).fold(0.0f64, |acc, i| acc.max(g[i * n + i]));
        let row_tol = self.rcond * self.rcond * gmax;
        // G = L Lᵀ in place (lower triangle), row slices so that the dot products run unchecked.
        for i in 0..n {
            let (done, rest) = g.split_at_mut((i + 1) * n);
            let gi = &mut done[i * n..(i + 1) * n];
            let gii = gi[i];
            let dd = gii - dot(&gi[..i], &gi[..i]);
            if !dd.is_finite() || dd <= GRAM_PIVOT_RTOL * gii || dd <= row_tol {
                return false;
            }
            // The diagonal keeps 1/L_ii: one division per row instead of one per entry (the
            // divisions, not the products, bound the time of these small solves).
            let inv = 1.0 / dd.sqrt();
            gi[i] = inv;
            for gj in rest.chunks_exact_mut(n) {
                gj[i] = (gj[i] - dot(&gj[..i], &gi[..i])) * inv;
            }
        }
        for i in 0..n {
            let gi = &g[i * n..i * n + i + 1];
            w[i] = (w[i] - dot(&gi[..i], &w[..i])) * gi[i];
        }
        for i in (0..n).rev() {
            let s = w[i] - (i + 1..n).map(|k| g[k * n + i] * w[k]).sum::<f64>();
            w[i] = s * g[i * n + i];
        }
        if wide {
            for (j, uj) in u.iter_mut().enumerate() {
                *uj = (0..m).map(|i| d[i * p + j] * w[i]).sum();
            }
        } else {
            u.copy_from_slice(&w[..p]);
        }
        true
    }

    fn r_entry(&self, r: usize, i: usize, j: usize) -> f64 {
        self.a[j * r + i]
    }

    /// In-place Householder QR of the column-major `r × c` buffer: reflector vectors below and
    /// on the diagonal, `R` strictly above it and in `rdiag`.
    fn householder(&mut self, r: usize, c: usize) {
        let a = &mut self.a;
        for k in 0..c {
            let col = k * r;
            let norm = a[col + k..col + r].iter().map(|x| x * x).sum::<f64>().sqrt();
            if norm == 0.0 || !norm.is_finite() {
                self.tau[k] = 0.0;
                self.rdiag[k] = if norm.is_finite() { 0.0 } else { f64::NAN };
                continue;
            }
            let alpha = if a[col + k] > 0.0 { -norm } else { norm };
            a[col + k] -= alpha;
            let vnorm2: f64 = a[col + k..col + r].iter().map(|x| x * x).sum();
            let tau = 2.0 / vnorm2;
            self.tau[k] = tau;
            for j in k + 1..c {
                let cj = j * r;
                let s: f64 = (k..r).map(|i| a[col + i] * a[cj + i]).sum::<f64>() * tau;
                for i in k..r {
                    a[cj + i] -= s * a[col + i];
                }
            }
            self.rdiag[k] = alpha;
        }
    }

    /// `y ← H_k y` for the `k`-th reflector.
    fn apply_reflector(&mut self, r: usize, k: usize) {
        let tau = self.tau[k];
        if tau == 0.0 {
            return;
        }
        let v = &self.a[k * r + k..k * r + r];
        let s: f64 = v.iter().zip(&self.y[k..r]).map(|(a, b)| a * b).sum::<f64>() * tau;
        for (y, vi) in self.y[k..r].iter_mut().zip(v) {
            *y -= s * vi;
        }
    }

    /// The SVD path: reports a confirmed rank loss, or solves with the pseudoinverse.
    fn solve_svd(&mut self, D: &[f64], b: &[f64], u: &mut [f64]) -> Result<(), ModelError> {
        let (m, p) = (self.m, self.p);
        let d = DMatrix::from_row_slice(m, p, D);
        let svd = d.svd(true, true);
        let mut sv: Vec<f64> = svd.singular_values.iter().copied().collect();
        sv.sort_by(|a, b| b.total_cmp(a));
        let smax = sv.first().copied().unwrap_or(0.0);
        let rank = sv.iter().filter(|s| **s > self.rcond * smax).count();
        let required = m.min(p);
        if rank < required || !smax.is_finite() {
            return Err(ModelError::RankDeficient {
                op: "least-norm solve",
                rank,
                required,
                singular_values: sv,
            });
        }
        let bv = nalgebra::DVector::from_column_slice(b);
        let x = svd.solve(&bv, self.rcond * smax).map_err(|_| ModelError::RankDeficient {
            op: "least-norm solve",
            rank,
            required,
            singular_values: sv.clone(),
        })?;
        u.copy_from_slice(x.as_slice());
        Ok(())
    }
}
