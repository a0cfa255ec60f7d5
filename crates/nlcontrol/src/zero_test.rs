//! Pluggable zero tests: deciding whether an expression vanishes identically, and the rank of a
//! matrix of expressions, either exactly (canonical form) or generically (random evaluation).
//!
//! Exact tests are conclusive when they say "zero" but can miss identities the canonical form
//! does not see (`sin(x)^2 + cos(x)^2 - 1`); generic tests see every identity of analytic
//! functions but are probabilistic. Every result that depends on the choice records its name.

use nalgebra::DMatrix;
use poincare_cas::{Expr, Matrix, Node, free_symbols_all};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rustc_hash::FxHashMap;

/// A way of deciding whether expressions vanish identically.
pub trait ZeroTest: Send + Sync + std::fmt::Debug {
    /// The name recorded in results (`"exact"`, `"generic"`).
    fn name(&self) -> &'static str;
    /// Whether `e` is identically zero.
    fn is_zero(&self, e: Expr) -> bool;
    /// The rank of `m`.
    fn rank(&self, m: &Matrix) -> usize;
    /// A boxed copy (so that `Box<dyn ZeroTest>` is `Clone`).
    fn clone_box(&self) -> Box<dyn ZeroTest>;
}

impl Clone for Box<dyn ZeroTest> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// Exact test: simplify (rational and trigonometric normalization of the CAS), then compare
/// with zero; pivots of the rank computation are decided the same way.
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// # use poincare_nlcontrol::{Exact, ZeroTest};
/// let x = Expr::symbol("x");
/// assert!(Exact.is_zero((x + 1).powi(2) - x.powi(2) - 2 * x - 1));
/// ```
#[derive(Clone, Copy, Debug, Default)]
pub struct Exact;

impl ZeroTest for Exact {
    fn name(&self) -> &'static str {
        "exact"
    }

    fn is_zero(&self, e: Expr) -> bool {
        e.is_zero() || e.simplify().is_zero()
    }

    fn rank(&self, m: &Matrix) -> usize {
        exact_rank(self, m)
    }

    fn clone_box(&self) -> Box<dyn ZeroTest> {
        Box::new(*self)
    }
}

/// Fraction-free Gaussian elimination with the exact test deciding pivots.
fn exact_rank(zt: &Exact, m: &Matrix) -> usize {
    let mut m = m.expand();
    let (rows, cols) = m.shape();
    let mut rank = 0;
    for c in 0..cols {
        let Some(p) = (rank..rows).find(|&i| !zt.is_zero(m[(i, c)])) else { continue };
        if m.swap_rows(rank, p).is_err() {
            break;
        }
        let pivot = m[(rank, c)];
        for i in rank + 1..rows {
            let k = m[(i, c)];
            if zt.is_zero(k) {
                continue;
            }
            for j in c..cols {
                m[(i, j)] = (pivot * m[(i, j)] - k * m[(rank, j)]).expand();
            }
        }
        rank += 1;
    }
    rank
}

/// Generic test: the CAS's `is_zero_generic` and `rank_generic` (exact evaluation at random
/// rational points where the expressions allow it, floating point otherwise), driven by a
/// seeded generator so results are reproducible. When the CAS finds no point in the domain of
/// a matrix, the rank falls back to sampling the box `[0.4, 1.6]^k` here (positive values keep
/// square roots and logarithms of parameters real), with rows scaled before the SVD.
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// # use poincare_nlcontrol::{Generic, ZeroTest};
/// let x = Expr::symbol("x");
/// assert!(Generic::default().is_zero(x.sin().powi(2) + x.cos().powi(2) - 1));
/// assert!(!Generic::default().is_zero(x.sin() - x));
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Generic {
    /// Number of random points.
    pub points: usize,
    /// Seed of the point generator (results are reproducible).
    pub seed: u64,
    /// Relative tolerance.
    pub tol: f64,
}

impl Default for Generic {
    fn default() -> Self {
        Generic { points: 4, seed: 0x5eed_c0de, tol: 1e-9 }
    }
}

/// A pseudo-random point giving every symbol of `exprs` a value.
pub(crate) fn random_point(exprs: &[Expr], rng: &mut StdRng) -> FxHashMap<Expr, f64> {
    free_symbols_all(exprs).into_iter().map(|s| (s, rng.random_range(0.4..1.6))).collect()
}

/// `e` at `point`, with a magnitude scale: the sum of the absolute values of the top-level terms,
/// so that cancellation to round-off counts as zero.
fn value_and_scale(e: Expr, point: &FxHashMap<Expr, f64>) -> Option<(f64, f64)> {
    let v = poincare_cas::eval_all(&[e], point).ok()?[0];
    let scale = match e.node() {
        Node::Add(c, terms) => {
            let ts: Vec<Expr> = terms.iter().map(|(_, t)| *t).collect();
            let vals = poincare_cas::eval_all(&ts, point).ok()?;
            c.to_f64().abs() + terms.iter().zip(vals).map(|((k, _), x)| (k.to_f64() * x).abs()).sum::<f64>()
        }
        _ => v.abs(),
    };
    Some((v, scale))
}

impl Generic {
    /// The numeric matrix at one random point, or `None` if it is not finite there.
    fn sample(m: &Matrix, rng: &mut StdRng) -> Option<DMatrix<f64>> {
        let point = random_point(m.as_slice(), rng);
        let vals = poincare_cas::eval_all(m.as_slice(), &point).ok()?;
        if vals.iter().any(|v| !v.is_finite()) {
            return None;
        }
        Some(DMatrix::from_row_slice(m.rows(), m.cols(), &vals))
    }
}

impl ZeroTest for Generic {
    fn name(&self) -> &'static str {
        "generic"
    }

    fn is_zero(&self, e: Expr) -> bool {
        if e.is_zero() {
            return true;
        }
        if e.is_number() {
            return false;
        }
        e.is_zero_generic_with(&mut StdRng::seed_from_u64(self.seed))
    }

    fn rank(&self, m: &Matrix) -> usize {
        match m.rank_generic_with(&mut StdRng::seed_from_u64(self.seed)) {
            Ok(report) => report.rank,
            Err(_) => self.sampled_rank(m),
        }
    }

    fn clone_box(&self) -> Box<dyn ZeroTest> {
        Box::new(*self)
    }
}

impl Generic {
    /// Whether `e` vanishes at the sampled points of the box (the fallback sampler).
    pub fn is_zero_sampled(&self, e: Expr) -> bool {
        if e.is_zero() {
            return true;
        }
        let mut rng = StdRng::seed_from_u64(self.seed);
        let mut seen = 0;
        for _ in 0..self.points * 4 {
            let point = random_point(&[e], &mut rng);
            let Some((v, scale)) = value_and_scale(e, &point) else { continue };
            if !v.is_finite() {
                continue;
            }
            if v.abs() > self.tol * scale.max(f64::MIN_POSITIVE) && v != 0.0 {
                return false;
            }
            seen += 1;
            if seen == self.points {
                return true;
            }
        }
        // Never finite at the sampled points: not decidable here, so treat as nonzero.
        false
    }

    /// The maximum numeric rank over the sampled points of the box (the fallback sampler).
    pub fn sampled_rank(&self, m: &Matrix) -> usize {
        let mut rng = StdRng::seed_from_u64(self.seed);
        let mut best = 0;
        let mut seen = 0;
        for _ in 0..self.points * 4 {
            let Some(values) = Self::sample(m, &mut rng) else { continue };
            best = best.max(numeric_rank(&values, self.tol));
            seen += 1;
            if seen == self.points {
                break;
            }
        }
        best
    }
}

/// Numeric rank by singular values, after scaling every row to unit maximum so that rows of very
/// different physical units do not hide each other.
pub fn numeric_rank(m: &DMatrix<f64>, tol: f64) -> usize {
    if m.nrows() == 0 || m.ncols() == 0 {
        return 0;
    }
    let mut s = m.clone();
    for mut row in s.row_iter_mut() {
        let mx = row.amax();
        if mx > 0.0 {
            row /= mx;
        }
    }
    let sv = s.singular_values();
    let smax = sv.max();
    if smax == 0.0 {
        return 0;
    }
    let cutoff = tol.max(f64::EPSILON * 10.0) * smax * m.nrows().max(m.ncols()) as f64;
    sv.iter().filter(|&&x| x > cutoff).count()
}
