//! Generic rank and generic zero tests, by evaluation at random points.
//!
//! # Method and error probability
//!
//! The rank of a matrix of expressions at one point of its domain is at most its generic rank
//! (a minor that vanishes identically vanishes everywhere), and equals it outside the zero set
//! of one nonzero minor. The **exact route** evaluates every entry exactly at a random point
//! (see `exact_point`: symbols uniform among the `|S| = 2³²` integers in `[−2³¹, 2³¹)`, trig
//! functions through random rational points on the unit circle, parametrized by an integer of
//! the same set) and eliminates over the rationals, so the rank found is never too high. It is
//! too low only when the point is a root of the numerator of a maximal nonvanishing minor.
//! By the Schwartz–Zippel lemma a nonzero polynomial of total degree `d` vanishes at a
//! uniform random point of `Sⁿ` with probability at most `d/|S|`; a circle parameter enters
//! with degree at most `2d`. So each point fails with probability at most `2d/2³²`, and the
//! maximum over two independent points with probability at most `(2d/2³²)²` — about `10⁻¹⁵`
//! for a minor of degree 100.
//!
//! Entries outside the exact class (floats, `exp`, `log`, inexact roots, …) take the
//! **numeric route**: `f64` evaluation at three random points, entries at rounding level set
//! to zero, rows and columns scaled to unit maximum (rank is invariant under that), and the
//! singular values above [`NUMERIC_RANK_TOL`] times the largest counted. That answer depends on
//! the tolerance and is reported as [`RankMethod::Numeric`].

use rand::Rng;

use crate::error::CasError;
use crate::matrix::Matrix;
use crate::matrix::exact_point::{ExactPoint, Miss};
use crate::matrix::float_point::{RANGES, Sample, sample_float};
use crate::number::Number;
use crate::store::Expr;

/// Relative tolerance of the numeric route: after scaling rows and columns to unit maximum,
/// singular values `σ > NUMERIC_RANK_TOL · σ_max` count.
pub const NUMERIC_RANK_TOL: f64 = 1e-9;

/// Independent points of the exact route (the maximum rank over them is taken).
const EXACT_POINTS: usize = 2;
/// Independent points of the numeric route.
const NUMERIC_POINTS: usize = 3;
/// Random points tried in all before giving up because of poles.
const ATTEMPTS: usize = RANGES.len();

/// How a generic rank was obtained.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RankMethod {
    /// Exact elimination over the rationals at random rational points: never too high, too low
    /// with the probability stated in [`Matrix::rank_generic`].
    Exact,
    /// Singular values of `f64` evaluations at random points, counted above `tol` times the
    /// largest, after scaling rows and columns to unit maximum.
    Numeric {
        /// The relative tolerance used.
        tol: f64,
    },
}

/// The result of [`Matrix::rank_generic`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RankReport {
    /// The rank found (the maximum over the points).
    pub rank: usize,
    /// Exact or numeric.
    pub method: RankMethod,
    /// How many points were evaluated.
    pub points: usize,
}

impl Matrix {
    /// The generic rank: the rank at a generic point of the symbols, by evaluation at random
    /// points.
    ///
    /// See the module documentation for the method. With the exact route (rational functions
    /// of the symbols and of `sin`, `cos`, `tan` of rational-linear combinations of symbols,
    /// plus undefined functions treated as generic), the rank is never overestimated, and is
    /// underestimated with probability at most `(2d/2³²)²`, where `d` is the total degree of
    /// the numerator of a maximal nonvanishing minor (as a polynomial in the symbols and the
    /// circle parameters). Otherwise the numeric route is used, with relative tolerance
    /// [`NUMERIC_RANK_TOL`].
    ///
    /// # Errors
    /// [`CasError::NoGenericPoint`] when no random point is in the domain of every entry.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix, RankMethod};
    /// let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
    /// let one = x.sin().powi(2) + x.cos().powi(2);
    /// let m = Matrix::from_rows(vec![vec![one, Expr::one()], vec![2 * y, 2 * y]]).unwrap();
    /// let r = m.rank_generic().unwrap();
    /// assert_eq!((r.rank, r.method), (1, RankMethod::Exact));
    /// ```
    pub fn rank_generic(&self) -> Result<RankReport, CasError> {
        self.rank_generic_with(&mut rand::rng())
    }

    /// [`Matrix::rank_generic`] with a given random number generator (for reproducible runs).
    ///
    /// # Errors
    /// As [`Matrix::rank_generic`].
    pub fn rank_generic_with(&self, rng: &mut impl Rng) -> Result<RankReport, CasError> {
        let full = self.rows.min(self.cols);
        if full == 0 {
            return Ok(RankReport { rank: 0, method: RankMethod::Exact, points: 0 });
        }
        if let Some(plan) = ExactPoint::new(&self.data)
            && let Some(report) = self.exact_rank(&plan, full, rng)
        {
            return Ok(report);
        }
        self.numeric_rank(full, rng)
    }

    /// `None` when the exact route does not apply or every point tried was a pole.
    fn exact_rank(&self, plan: &ExactPoint, full: usize, rng: &mut impl Rng) -> Option<RankReport> {
        let (mut best, mut points) = (0, 0);
        for _ in 0..ATTEMPTS {
            match plan.sample(&self.data, rng) {
                Ok(values) => {
                    best = best.max(exact_rank_of(values, self.rows, self.cols));
                    points += 1;
                    // Rank at a point never exceeds the generic rank: full rank is final.
                    if points == EXACT_POINTS || best == full {
                        break;
                    }
                }
                Err(Miss::Pole) => {}
                Err(Miss::NotExact) => return None,
            }
        }
        (points > 0).then_some(RankReport { rank: best, method: RankMethod::Exact, points })
    }

    fn numeric_rank(&self, full: usize, rng: &mut impl Rng) -> Result<RankReport, CasError> {
        let (mut best, mut points) = (0, 0);
        for range in RANGES {
            let samples = sample_float(&self.data, range, rng);
            if !samples.iter().all(|s| s.is_finite()) {
                continue;
            }
            best = best.max(numeric_rank_of(&samples, self.rows, self.cols));
            points += 1;
            if points == NUMERIC_POINTS || best == full {
                break;
            }
        }
        if points == 0 {
            return Err(CasError::NoGenericPoint { op: "Matrix::rank_generic", attempts: ATTEMPTS });
        }
        Ok(RankReport { rank: best, method: RankMethod::Numeric { tol: NUMERIC_RANK_TOL }, points })
    }

    /// Whether every entry is generically zero, by evaluation at random points (see
    /// [`Expr::is_zero_generic`]).
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// let x = Expr::symbol("x");
    /// assert!(Matrix::row(&[(2 * x).sin() - 2 * x.sin() * x.cos(), Expr::zero()]).is_zero_generic());
    /// ```
    pub fn is_zero_generic(&self) -> bool {
        self.is_zero_generic_with(&mut rand::rng())
    }

    /// [`Matrix::is_zero_generic`] with a given random number generator.
    pub fn is_zero_generic_with(&self, rng: &mut impl Rng) -> bool {
        let data: Vec<Expr> = self.data.iter().copied().filter(|e| !e.is_zero()).collect();
        if data.is_empty() {
            return true;
        }
        if let Some(plan) = ExactPoint::new(&data) {
            let mut points = 0;
            for _ in 0..ATTEMPTS {
                match plan.sample(&data, rng) {
                    // An exact nonzero value is a proof.
                    Ok(values) if values.iter().any(|v| !v.is_zero()) => return false,
                    Ok(_) => points += 1,
                    Err(Miss::Pole) => continue,
                    Err(Miss::NotExact) => break,
                }
                if points == EXACT_POINTS {
                    return true;
                }
            }
        }
        let mut points = 0;
        for range in RANGES {
            let samples = sample_float(&data, range, rng);
            if !samples.iter().all(|s| s.is_finite()) {
                continue;
            }
            if !samples.iter().all(|s| s.is_negligible()) {
                return false;
            }
            points += 1;
            if points == NUMERIC_POINTS {
                break;
            }
        }
        // Nowhere defined is not shown to be zero.
        points > 0
    }
}

impl Expr {
    /// Whether the expression is zero at a generic point: a pluggable zero test for algorithms
    /// that must decide whether a coefficient vanishes (relative degrees, pivots).
    ///
    /// Exact zero is recognized at once. Otherwise the expression is evaluated exactly at two
    /// random rational points when it is in the exact class of [`Matrix::rank_generic`]: a
    /// nonzero value there proves it nonzero, and a nonzero expression passes as zero with
    /// probability at most `(2d/2³²)²` (`d` the degree of its numerator). Outside that class it
    /// is evaluated in `f64` at three random points and counts as zero when every value is at
    /// rounding level relative to the size of the terms it was computed from (relative
    /// tolerance `1e-9`). An expression that is nowhere finite counts as nonzero.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
    /// assert!(((x + y).cos() - x.cos() * y.cos() + x.sin() * y.sin()).is_zero_generic());
    /// assert!((x.exp() * (-x).exp() - 1).is_zero_generic());
    /// assert!(!(x.sin() - x).is_zero_generic());
    /// ```
    pub fn is_zero_generic(self) -> bool {
        self.is_zero_generic_with(&mut rand::rng())
    }

    /// [`Expr::is_zero_generic`] with a given random number generator (for reproducible runs).
    pub fn is_zero_generic_with(self, rng: &mut impl Rng) -> bool {
        self.is_zero() || Matrix::column(&[self]).is_zero_generic_with(rng)
    }
}

/// Rank by Gaussian elimination over the rationals (row-major `rows × cols` values).
fn exact_rank_of(mut a: Vec<Number>, rows: usize, cols: usize) -> usize {
    let mut rank = 0;
    for c in 0..cols {
        if rank == rows {
            break;
        }
        let Some(p) = (rank..rows).find(|&r| !a[r * cols + c].is_zero()) else { continue };
        for k in 0..cols {
            a.swap(p * cols + k, rank * cols + k);
        }
        let Some(inv) = a[rank * cols + c].recip() else { continue };
        for r in rank + 1..rows {
            let f = a[r * cols + c].mul(&inv);
            if f.is_zero() {
                continue;
            }
            for k in c..cols {
                let v = a[r * cols + k].sub(&f.mul(&a[rank * cols + k]));
                a[r * cols + k] = v;
            }
        }
        rank += 1;
    }
    rank
}

/// Numeric rank of `f64` samples: rounding-level entries zeroed, rows and columns scaled to
/// unit maximum, singular values counted against [`NUMERIC_RANK_TOL`].
fn numeric_rank_of(samples: &[Sample], rows: usize, cols: usize) -> usize {
    let vals: Vec<f64> = samples.iter().map(|s| if s.is_negligible() { 0.0 } else { s.value }).collect();
    let mut m = nalgebra::DMatrix::from_row_slice(rows, cols, &vals);
    for mut row in m.row_iter_mut() {
        let max = row.amax();
        if max > 0.0 {
            row /= max;
        }
    }
    for mut col in m.column_iter_mut() {
        let max = col.amax();
        if max > 0.0 {
            col /= max;
        }
    }
    let sv = m.singular_values();
    let top = sv.max();
    if top <= 0.0 {
        return 0;
    }
    sv.iter().filter(|s| **s > NUMERIC_RANK_TOL * top).count()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::StdRng;

    fn rank(m: &Matrix) -> RankReport {
        m.rank_generic_with(&mut StdRng::seed_from_u64(11)).unwrap()
    }

    #[test]
    fn exact_elimination_ranks() {
        let n = |k: i64| Number::int(k);
        assert_eq!(exact_rank_of(vec![n(1), n(2), n(2), n(4)], 2, 2), 1);
        assert_eq!(exact_rank_of(vec![n(0), n(1), n(1), n(0)], 2, 2), 2);
        assert_eq!(exact_rank_of(vec![n(0); 6], 2, 3), 0);
        assert_eq!(exact_rank_of(vec![n(1), n(2), n(3), n(2), n(4), n(7)], 2, 3), 2);
    }

    #[test]
    fn numeric_route_with_exp_and_floats() {
        let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
        let m = Matrix::from_rows(vec![vec![x.exp(), y.exp()], vec![2.5 * x.exp(), 2.5 * y.exp()]]).unwrap();
        let r = rank(&m);
        assert_eq!(r.rank, 1);
        assert_eq!(r.method, RankMethod::Numeric { tol: NUMERIC_RANK_TOL });
        assert_eq!(r.points, 3);
        let m = Matrix::from_rows(vec![vec![x.exp(), y], vec![x, y.exp()]]).unwrap();
        assert_eq!(rank(&m).rank, 2);
        // Widely different row scales do not hide a rank.
        let m =
            Matrix::from_rows(vec![vec![1e-8 * x.exp(), 1e-8 * y], vec![1e8 * x, 1e8 * y.exp()]]).unwrap();
        assert_eq!(rank(&m).rank, 2);
    }

    #[test]
    fn nowhere_defined_is_an_error() {
        let x = Expr::symbol("x");
        let m = Matrix::column(&[(-(x.powi(2)) - 1).log()]);
        assert!(matches!(m.rank_generic(), Err(CasError::NoGenericPoint { .. })));
        assert!(!(-(x.powi(2)) - 1).log().is_zero_generic());
    }

    #[test]
    fn zero_test_with_poles_and_undefined_functions() {
        let (x, t) = (Expr::symbol("x"), Expr::symbol("t"));
        assert!(((x.powi(2) - 1) / (x - 1) - x - 1).is_zero_generic());
        let yd = Expr::undefined_function("yd", &[t]);
        assert!(!yd.diff(t).is_zero_generic());
        // Exact route: applications with equal arguments share their value.
        let f = |a: Expr| Expr::undefined_function("f", &[a]);
        assert!((f((x + 1).powi(2)) - f(x.powi(2) + 2 * x + 1)).is_zero_generic());
        assert!(!(f((x + 1).powi(2)) - f(x.powi(2) + 1)).is_zero_generic());
        // Numeric route (trig of a non-symbol): rounding-level values count as zero.
        assert!((yd.sin().powi(2) + yd.cos().powi(2) - 1).is_zero_generic());
        assert!(!(1 / (x - 1)).is_zero_generic());
    }
}
