//! How a mass block is solved at every call, allocation-free: `M` by sparse `Lᵀ L` over its
//! structural pattern when it is symmetric (no fill for the inertia matrix of a tree), by LU
//! where that fails or `M` is not symmetric; with constraint rows, the multipliers by the
//! Schur complement `S = A M⁻¹ Aᵀ` (one solve with the factor of `M` per row, then a small
//! dense `L D Lᵀ`), never forming or inverting the full KKT matrix `[M Aᵀ; A 0]`.

use crate::error::ModelError;
use crate::model::MassBlock;
use crate::numeric::{Lu, SparseLtl};

/// Below this ratio of a pivot of the `L D Lᵀ` factor of `S = A M⁻¹ Aᵀ` (the squared length of
/// the part of a row not spanned by the rows before it, in the metric of `M⁻¹`) to the largest
/// diagonal entry of `S` the constraint rows count as dependent: the configuration is singular
/// (a linkage at a change point), or within about 1e-5 of one, where the multipliers are no
/// longer meaningful.
pub(crate) const CONSTRAINT_PIVOT_RTOL: f64 = 1e-10;

/// The solver of one mass block and its workspace.
#[derive(Clone, Debug)]
pub(crate) struct MassSolve {
    pub range: std::ops::Range<usize>,
    ltl: Option<SparseLtl>,
    /// Whether the last factorization is the sparse one.
    by_ltl: bool,
    lu: Lu,
    /// The mass evaluator's output: `M` (row-major), then `A` (row-major), then `b`.
    pub buf: Vec<f64>,
    kkt: Option<Kkt>,
}

/// The multiplier part: Schur complement workspace and the last multipliers.
#[derive(Clone, Debug)]
struct Kkt {
    k: usize,
    names: Vec<String>,
    /// `M⁻¹ aᵢ` for every row `aᵢ` of `A`, one after the other.
    ycols: Vec<f64>,
    /// `S = A M⁻¹ Aᵀ`, then its `L D Lᵀ` factor in place.
    s: Vec<f64>,
    lambda: Vec<f64>,
    rhs: Vec<f64>,
    /// A velocity correction.
    dy: Vec<f64>,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl MassSolve {
    pub fn new(block: &MassBlock) -> MassSolve {
        let matrix = block.matrix();
        let n = matrix.rows();
        let at = |i: usize, j: usize| matrix.get(i, j).unwrap_or_default();
        let symmetric = (0..n).all(|i| (0..i).all(|j| at(i, j) == at(j, i)));
        let ltl = symmetric.then(|| SparseLtl::new(n, |i, j| !at(i, j).is_zero()));
        let kkt = block.constraints().map(|c| {
            let k = c.len();
            Kkt {
                k,
                names: c.names().to_vec(),
                ycols: vec![0.0; k * n],
                s: vec![0.0; k * k],
                lambda: vec![0.0; k],
                rhs: vec![0.0; k],
                dy: vec![0.0; n],
            }
        });
        let k = kkt.as_ref().map_or(0, |c| c.k);
        MassSolve {
            range: block.range(),
            ltl,
            by_ltl: false,
            lu: Lu::new(n),
            buf: vec![0.0; n * n + k * n + k],
            kkt,
        }
    }

    fn n(&self) -> usize {
        self.range.len()
    }

    /// The number of constraint rows.
    pub fn rows(&self) -> usize {
        self.kkt.as_ref().map_or(0, |c| c.k)
    }

    /// The rows' names.
    pub fn row_names(&self) -> &[String] {
        self.kkt.as_ref().map_or(&[], |c| &c.names)
    }

    /// The multipliers of the last [`MassSolve::solve`].
    pub fn multipliers(&self) -> &[f64] {
        self.kkt.as_ref().map_or(&[], |c| &c.lambda)
    }

    /// `A` of the last evaluation, row-major.
    pub fn a(&self) -> &[f64] {
        let n = self.n();
        &self.buf[n * n..n * n + self.rows() * n]
    }

    /// Factors `M` from the buffer.
    fn factor(&mut self, t: f64) -> Result<(), ModelError> {
        let n = self.n();
        let m = &self.buf[..n * n];
        self.by_ltl = self.ltl.as_mut().is_some_and(|l| l.factor(m));
        if !self.by_ltl {
            self.lu.factor(m, "mass matrix", t)?;
        }
        Ok(())
    }

    fn solve_m(by_ltl: bool, ltl: &Option<SparseLtl>, lu: &Lu, b: &mut [f64]) {
        match ltl {
            Some(l) if by_ltl => l.solve(b),
            _ => lu.solve(b),
        }
    }

    /// Overwrites `dx[range]` with the block's derivatives for the values in the buffer:
    /// `M⁻¹ dx[range]`, or with constraint rows the solution of `M y' = f + Aᵀ λ`, `A y' = b`
    /// (the multipliers kept for [`MassSolve::multipliers`]).
    pub fn solve(&mut self, dx: &mut [f64], t: f64) -> Result<(), ModelError> {
        self.factor(t)?;
        let y = &mut dx[self.range.clone()];
        Self::solve_m(self.by_ltl, &self.ltl, &self.lu, y);
        if self.kkt.is_some() {
            let n = self.n();
            let k = self.rows();
            let (a, b) = self.buf[n * n..].split_at(k * n);
            let kkt = self.kkt.as_mut().expect("checked above");
            for i in 0..k {
                kkt.rhs[i] = b[i] - dot(&a[i * n..(i + 1) * n], y);
            }
            self.multiplier_step(y, t)?;
        }
        Ok(())
    }

    /// With `M` factored and `kkt.rhs = b − A y` for `y = M⁻¹ f`: the multipliers of
    /// `S λ = rhs` and `y += M⁻¹ Aᵀ λ`.
    fn multiplier_step(&mut self, y: &mut [f64], t: f64) -> Result<(), ModelError> {
        let n = self.n();
        let (by_ltl, ltl, lu) = (self.by_ltl, &self.ltl, &self.lu);
        let a = &self.buf[n * n..];
        let Some(kkt) = self.kkt.as_mut() else { return Ok(()) };
        let k = kkt.k;
        for i in 0..k {
            let col = &mut kkt.ycols[i * n..(i + 1) * n];
            col.copy_from_slice(&a[i * n..(i + 1) * n]);
            Self::solve_m(by_ltl, ltl, lu, col);
        }
        for i in 0..k {
            for j in 0..k {
                kkt.s[i * k + j] = dot(&a[i * n..(i + 1) * n], &kkt.ycols[j * n..(j + 1) * n]);
            }
        }
        if !ldl_factor(&mut kkt.s, k) {
            let rows = dependent_rows(&a[..k * n], k, n, DEPENDENT_RTOL)
                .into_iter()
                .map(|i| kkt.names[i].clone())
                .collect();
            return Err(ModelError::ConstraintRank { time: t, rows });
        }
        kkt.lambda.copy_from_slice(&kkt.rhs);
        ldl_solve(&kkt.s, k, &mut kkt.lambda);
        for (j, l) in kkt.lambda.iter().enumerate() {
            for (yi, ci) in y.iter_mut().zip(&kkt.ycols[j * n..(j + 1) * n]) {
                *yi += l * ci;
            }
        }
        Ok(())
    }

    /// The velocity part of a projection, for `M` and `A` in the buffer: the `M`-orthogonal
    /// correction of `y` onto `A y = 0`, `y −= M⁻¹ Aᵀ S⁻¹ A y` (the smallest change in kinetic
    /// energy). Returns whether `y` changed: not when `|A y|` is already at rounding level.
    pub fn project_velocity(&mut self, y: &mut [f64], t: f64) -> Result<bool, ModelError> {
        let n = self.n();
        let k = self.rows();
        if k == 0 {
            return Ok(false);
        }
        let scale = y.iter().fold(1.0f64, |s, v| s.max(v.abs()));
        let a = &self.buf[n * n..n * n + k * n];
        let kkt = self.kkt.as_mut().expect("rows exist");
        let mut worst = 0.0f64;
        for i in 0..k {
            kkt.rhs[i] = -dot(&a[i * n..(i + 1) * n], y);
            worst = worst.max(kkt.rhs[i].abs());
        }
        if worst <= VELOCITY_RTOL * scale {
            return Ok(false);
        }
        self.factor(t)?;
        let mut dy = std::mem::take(kkt_dy(&mut self.kkt));
        dy.fill(0.0);
        let done = self.multiplier_step(&mut dy, t);
        for (yi, d) in y.iter_mut().zip(&dy) {
            *yi += d;
        }
        *kkt_dy(&mut self.kkt) = dy;
        done.map(|()| true)
    }
}

/// `S = L D Lᵀ` in place (row-major `k × k`, lower triangle: `L` below the diagonal, `D` on
/// it), without pivoting: `S` is symmetric positive semidefinite. `false` when a pivot is not
/// above [`CONSTRAINT_PIVOT_RTOL`] times the largest diagonal entry: a row nearly in the span
/// of the rows before it, or nearly zero.
fn ldl_factor(s: &mut [f64], k: usize) -> bool {
    let scale = (0..k).fold(0.0f64, |m, i| m.max(s[i * k + i]));
    for j in 0..k {
        let mut d = s[j * k + j];
        for p in 0..j {
            d -= s[j * k + p] * s[j * k + p] * s[p * k + p];
        }
        if d.is_nan() || d <= CONSTRAINT_PIVOT_RTOL * scale || !d.is_finite() {
            return false;
        }
        s[j * k + j] = d;
        for i in j + 1..k {
            let mut v = s[i * k + j];
            for p in 0..j {
                v -= s[i * k + p] * s[j * k + p] * s[p * k + p];
            }
            s[i * k + j] = v / d;
        }
    }
    true
}

/// Solves `L D Lᵀ x = b` in place with the factor of [`ldl_factor`].
fn ldl_solve(s: &[f64], k: usize, b: &mut [f64]) {
    for i in 0..k {
        for p in 0..i {
            b[i] -= s[i * k + p] * b[p];
        }
    }
    for i in 0..k {
        b[i] /= s[i * k + i];
    }
    for i in (0..k).rev() {
        for p in i + 1..k {
            b[i] -= s[p * k + i] * b[p];
        }
    }
}

fn kkt_dy(kkt: &mut Option<Kkt>) -> &mut Vec<f64> {
    &mut kkt.as_mut().expect("rows exist").dy
}

/// `|A y|` at most this times `max(1, |y|∞)` counts as satisfied.
const VELOCITY_RTOL: f64 = 1e-13;

/// The rows of the row-major `k × n` matrix `a` that depend on the rows before them: taken
/// in order, each row is reduced by the independent rows kept so far (Gram–Schmidt), and it
/// depends on them when what is left is at most `rtol` times the longest row (a row that is
/// nearly zero depends on the others too).
pub(crate) fn dependent_rows(a: &[f64], k: usize, n: usize, rtol: f64) -> Vec<usize> {
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let longest = (0..k).fold(0.0f64, |m, i| m.max(norm(&a[i * n..(i + 1) * n])));
    let mut basis: Vec<Vec<f64>> = Vec::new();
    let mut dependent = Vec::new();
    for i in 0..k {
        let row = &a[i * n..(i + 1) * n];
        let mut r = row.to_vec();
        for b in &basis {
            let f: f64 = r.iter().zip(b).map(|(x, y)| x * y).sum();
            for (x, y) in r.iter_mut().zip(b) {
                *x -= f * y;
            }
        }
        let left = norm(&r);
        if left.is_nan() || left <= rtol * longest {
            dependent.push(i);
        } else {
            r.iter_mut().for_each(|x| *x /= left);
            basis.push(r);
        }
    }
    dependent
}

/// Rows whose part outside the span of the others is at most this fraction of their length
/// depend on them: the square root of [`CONSTRAINT_PIVOT_RTOL`], the same measure on lengths
/// rather than squared lengths (rounding level is 1e-16).
pub(crate) const DEPENDENT_RTOL: f64 = 1e-5;
