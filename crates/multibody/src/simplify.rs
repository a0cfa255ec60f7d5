//! The simplification the derivations use, and probabilistic identity tests.
//!
//! [`simplify`] is the CAS's size-limited trigonometric normal form
//! ([`Expr::trig_normal`]: polynomials in `sin`/`cos` reduced modulo `sin² + cos² − 1`) with
//! the limit of the final entries; inside the recursive derivations [`simplify_small`] uses a
//! much lower limit, so that it normalizes only entries of a few dozen nodes (joint-level
//! quantities, the frames of the first links). Expanding larger entries, such as products of
//! many rotations, would trade a shared recursive DAG for an exponential number of monomials.

use poincare_cas::{Expr, Matrix};
use rand::{Rng, SeedableRng};
use rustc_hash::FxHashMap;

/// Above this many DAG nodes an expression is left as it is.
const SIZE_LIMIT: usize = 400;

/// The limit of [`simplify_small`].
const SMALL_LIMIT: usize = 40;

/// Trigonometric normal form of `e` as the derivations use it ([`Expr::trig_normal`] with
/// a limit of 400 DAG nodes); `e` itself when that is not cheap.
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// let t = Expr::symbol("t");
/// assert_eq!(poincare_multibody::simplify(t.sin().powi(2) + t.cos().powi(2)), Expr::one());
/// ```
pub fn simplify(e: Expr) -> Expr {
    e.trig_normal(SIZE_LIMIT)
}

/// [`simplify`] restricted to expressions of at most [`SMALL_LIMIT`] nodes, for the
/// intermediate quantities of the recursive derivations.
pub(crate) fn simplify_small(e: Expr) -> Expr {
    e.trig_normal(SMALL_LIMIT)
}

/// The value of `m` at a point, `None` when some entry does not evaluate to a finite number.
pub(crate) fn eval_finite(m: &Matrix, point: &FxHashMap<Expr, f64>) -> Option<nalgebra::DMatrix<f64>> {
    let values: Vec<(Expr, f64)> = point.iter().map(|(s, v)| (*s, *v)).collect();
    m.eval_nalgebra(&values).ok().filter(|a| a.iter().all(|v| v.is_finite()))
}

/// Random points for the identity tests: every free symbol of `exprs` gets a value in
/// `[0.3, 1.3)` (away from the usual singular points 0 and ±π/2), fixed seed so that results
/// are reproducible.
pub(crate) fn random_points(exprs: &[Expr], count: usize) -> Vec<FxHashMap<Expr, f64>> {
    let syms = poincare_cas::free_symbols_all(exprs);
    let mut rng = rand::rngs::StdRng::seed_from_u64(0x5eed_d1ce);
    (0..count).map(|_| syms.iter().map(|s| (*s, rng.random_range(0.3..1.3))).collect()).collect()
}

/// Whether `e` vanishes identically: the CAS's generic zero test (exact evaluation at random
/// points; see `Expr::is_zero_generic`).
pub(crate) fn is_identically_zero(e: Expr) -> bool {
    e.is_zero() || e.is_zero_generic()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pythagoras_and_rotation_products() {
        let t = Expr::symbol("t");
        assert_eq!(simplify(t.sin().powi(2) + t.cos().powi(2)), Expr::one());
        let (c, s) = (t.cos(), t.sin());
        // The (0,0) entry of Rz(t)ᵀ Rz(t).
        assert_eq!(simplify(c * c + s * s), Expr::one());
        assert_eq!(simplify(c * (c * 3) + 3 * s.powi(2) - 3), Expr::zero());
    }

    #[test]
    fn identity_test_tells_zero_from_nonzero() {
        let s = Expr::symbol("s");
        let n2 = s.powi(2) / (1 + s.powi(2)) + 1 / (1 + s.powi(2));
        assert!(is_identically_zero(n2 - 1));
        assert!(!is_identically_zero(n2 - 2));
    }
}
