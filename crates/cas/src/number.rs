//! Exact rationals (machine-sized fast path, arbitrary precision on overflow) and `f64` floats.

use std::cmp::Ordering;
use std::fmt;
use std::hash::{Hash, Hasher};
use std::sync::Arc;

use num_bigint::BigInt;
use num_integer::Integer;
use num_rational::BigRational;
use num_traits::{Signed, ToPrimitive};

/// A number in an expression: an exact rational or an inexact `f64`.
///
/// Rationals are kept in lowest terms with a positive denominator. Small values live inline as
/// `i64` pairs; arithmetic that would overflow moves to [`BigRational`] transparently, and big
/// results that fit are moved back, so equal values always have equal representations (which
/// hash-consing relies on). Any operation with a float gives a float.
#[derive(Clone, Debug)]
pub enum Number {
    /// `num / den` in lowest terms, `den > 0`.
    Small(i64, i64),
    /// A rational that does not fit the small form.
    Big(Arc<BigRational>),
    /// An inexact value.
    Float(f64),
}

/// A float sum within this many units of roundoff (relative to the larger operand) of zero is
/// taken as zero; see `Number::add`.
pub(crate) const CANCELLATION_ULPS: f64 = 16.0;

impl Number {
    /// The integer `n`.
    pub const fn int(n: i64) -> Self {
        Number::Small(n, 1)
    }

    /// Zero.
    pub const ZERO: Number = Number::Small(0, 1);
    /// One.
    pub const ONE: Number = Number::Small(1, 1);
    /// Minus one.
    pub const MINUS_ONE: Number = Number::Small(-1, 1);

    /// The rational `num/den`; `None` when `den == 0`.
    pub fn rational(num: i64, den: i64) -> Option<Self> {
        if den == 0 {
            return None;
        }
        Some(Self::from_big(BigRational::new(BigInt::from(num), BigInt::from(den))))
    }

    /// Normalizes a big rational, moving it to the small form when it fits.
    pub fn from_big(r: BigRational) -> Self {
        match (r.numer().to_i64(), r.denom().to_i64()) {
            (Some(n), Some(d)) => Number::Small(n, d),
            _ => Number::Big(Arc::new(r)),
        }
    }

    /// A big integer.
    pub fn from_bigint(n: BigInt) -> Self {
        Self::from_big(BigRational::from_integer(n))
    }

    /// As a big rational; `None` for floats.
    pub fn to_big(&self) -> Option<BigRational> {
        match self {
            Number::Small(n, d) => Some(BigRational::new_raw(BigInt::from(*n), BigInt::from(*d))),
            Number::Big(r) => Some((**r).clone()),
            Number::Float(_) => None,
        }
    }

    /// Bits of the larger of numerator and denominator (0 for floats).
    pub fn bits(&self) -> u64 {
        match self {
            Number::Small(n, d) => u64::from(64 - n.unsigned_abs().max(d.unsigned_abs()).leading_zeros()),
            Number::Big(r) => r.numer().bits().max(r.denom().bits()),
            Number::Float(_) => 0,
        }
    }

    /// Whether the number is exact.
    pub fn is_exact(&self) -> bool {
        !matches!(self, Number::Float(_))
    }

    /// Whether the number is exactly zero (a float `0.0` counts).
    pub fn is_zero(&self) -> bool {
        match self {
            Number::Small(n, _) => *n == 0,
            Number::Big(_) => false,
            Number::Float(f) => *f == 0.0,
        }
    }

    /// Whether the number is exactly the rational one (a float `1.0` is not: construction makes
    /// it exact where it acts as a coefficient, exponent or base; see `Expr`'s float rule).
    pub fn is_one(&self) -> bool {
        matches!(self, Number::Small(1, 1))
    }

    /// Whether the number is the rational minus one.
    pub fn is_minus_one(&self) -> bool {
        matches!(self, Number::Small(-1, 1))
    }

    /// Whether the number is an exact integer.
    pub fn is_integer(&self) -> bool {
        match self {
            Number::Small(_, d) => *d == 1,
            Number::Big(r) => r.is_integer(),
            Number::Float(_) => false,
        }
    }

    /// The value as `i64` if it is an exact integer that fits.
    pub fn as_i64(&self) -> Option<i64> {
        match self {
            Number::Small(n, 1) => Some(*n),
            _ => None,
        }
    }

    /// Whether the value is negative.
    pub fn is_negative(&self) -> bool {
        match self {
            Number::Small(n, _) => *n < 0,
            Number::Big(r) => r.is_negative(),
            Number::Float(f) => *f < 0.0,
        }
    }

    /// The nearest `f64`.
    pub fn to_f64(&self) -> f64 {
        match self {
            Number::Small(n, d) => *n as f64 / *d as f64,
            Number::Big(r) => r.to_f64().unwrap_or(f64::NAN),
            Number::Float(f) => *f,
        }
    }

    /// Numerator and denominator of an exact number.
    pub fn numer_denom(&self) -> Option<(BigInt, BigInt)> {
        self.to_big().map(|r| (r.numer().clone(), r.denom().clone()))
    }

    /// `self + other`. Exact numbers add exactly; a sum involving a float is the float sum,
    /// except that one which cancels to within 16 (`CANCELLATION_ULPS`) units of roundoff of the
    /// larger operand is `0.0` (the result of such a sum is rounding noise, not data).
    pub fn add(&self, other: &Number) -> Number {
        match (self, other) {
            (Number::Small(a, b), Number::Small(c, d)) => {
                if *b == 1
                    && *d == 1
                    && let Some(s) = a.checked_add(*c)
                {
                    return Number::Small(s, 1);
                }
                let g = b.gcd(d);
                let l = (b / g).checked_mul(*d);
                let n1 = l.and_then(|l| a.checked_mul(l / b));
                let n2 = l.and_then(|l| c.checked_mul(l / d));
                if let (Some(l), Some(n1), Some(n2)) = (l, n1, n2)
                    && let Some(n) = n1.checked_add(n2)
                {
                    return Self::small_normalized(n, l);
                }
                self.big_op(other, |x, y| x + y, |x, y| x + y)
            }
            _ if self.is_exact() && other.is_exact() => self.big_op(other, |x, y| x + y, |x, y| x + y),
            _ => {
                let (a, b) = (self.to_f64(), other.to_f64());
                let sum = a + b;
                // A float sum that cancels to within its own rounding error is zero: what is
                // left is noise (rotations that are orthogonal only to rounding leave terms of
                // 1e-17 that exact data would cancel, and each keeps a term alive).
                if sum != 0.0 && sum.abs() <= CANCELLATION_ULPS * f64::EPSILON * a.abs().max(b.abs()) {
                    Number::Float(0.0)
                } else {
                    Number::Float(sum)
                }
            }
        }
    }

    /// `self * other`. An exact zero times any finite number (a float included) is the exact
    /// zero; times NaN or an infinity it is NaN, so those are never folded away.
    pub fn mul(&self, other: &Number) -> Number {
        if (self.is_exact() && self.is_zero()) || (other.is_exact() && other.is_zero()) {
            let non_finite = |n: &Number| matches!(n, Number::Float(x) if !x.is_finite());
            return if non_finite(self) || non_finite(other) {
                Number::Float(f64::NAN)
            } else {
                Number::ZERO
            };
        }
        match (self, other) {
            (Number::Small(a, b), Number::Small(c, d)) => {
                let g1 = a.gcd(d).max(1);
                let g2 = c.gcd(b).max(1);
                let n = (a / g1).checked_mul(c / g2);
                let m = (b / g2).checked_mul(d / g1);
                match (n, m) {
                    (Some(n), Some(m)) => Number::Small(n, m),
                    _ => self.big_op(other, |x, y| x * y, |x, y| x * y),
                }
            }
            _ if self.is_exact() && other.is_exact() => self.big_op(other, |x, y| x * y, |x, y| x * y),
            _ => Number::Float(self.to_f64() * other.to_f64()),
        }
    }

    /// `-self`.
    pub fn neg(&self) -> Number {
        match self {
            Number::Small(n, d) => match n.checked_neg() {
                Some(m) => Number::Small(m, *d),
                None => Self::from_big(-self.to_big().unwrap_or_default()),
            },
            Number::Big(r) => Self::from_big(-(**r).clone()),
            Number::Float(f) => Number::Float(-f),
        }
    }

    /// `self - other`.
    pub fn sub(&self, other: &Number) -> Number {
        self.add(&other.neg())
    }

    /// `1/self`; `None` for an exact zero.
    pub fn recip(&self) -> Option<Number> {
        match self {
            Number::Float(f) => Some(Number::Float(1.0 / f)),
            _ if self.is_zero() => None,
            Number::Small(n, d) => {
                if *n < 0 {
                    match (d.checked_neg(), n.checked_neg()) {
                        (Some(a), Some(b)) => Some(Number::Small(a, b)),
                        _ => Some(Self::from_big(self.to_big()?.recip())),
                    }
                } else {
                    Some(Number::Small(*d, *n))
                }
            }
            Number::Big(r) => Some(Self::from_big(r.recip())),
        }
    }

    /// `self / other`; `None` for exact division by zero.
    pub fn div(&self, other: &Number) -> Option<Number> {
        Some(self.mul(&other.recip()?))
    }

    /// `self^k` for an integer `k`; `None` for `0^k` with `k < 0`.
    pub fn powi(&self, k: i64) -> Option<Number> {
        if let Number::Float(f) = self {
            return Some(Number::Float(f.powf(k as f64)));
        }
        if k < 0 {
            return self.recip()?.powi(k.checked_neg()?);
        }
        let mut base = self.clone();
        let mut acc = Number::ONE;
        let mut e = k as u64;
        while e > 0 {
            if e & 1 == 1 {
                acc = acc.mul(&base);
            }
            e >>= 1;
            if e > 0 {
                base = base.mul(&base);
            }
        }
        Some(acc)
    }

    /// Exact `k`-th root of a nonnegative rational when it exists.
    pub fn exact_root(&self, k: u32) -> Option<Number> {
        let (n, d) = self.numer_denom()?;
        if n.is_negative() {
            return None;
        }
        let rn = n.nth_root(k);
        let rd = d.nth_root(k);
        if rn.pow(k) == n && rd.pow(k) == d { Some(Self::from_big(BigRational::new(rn, rd))) } else { None }
    }

    /// Total order used for comparison of values (floats compared numerically, NaN last).
    pub fn cmp_value(&self, other: &Number) -> Ordering {
        match (self.to_big(), other.to_big()) {
            (Some(a), Some(b)) => a.cmp(&b),
            _ => self.to_f64().total_cmp(&other.to_f64()),
        }
    }

    fn small_normalized(n: i64, d: i64) -> Number {
        let g = n.gcd(&d).max(1);
        let (mut n, mut d) = (n / g, d / g);
        if d < 0 {
            n = -n;
            d = -d;
        }
        Number::Small(n, d)
    }

    /// An exact integer as a big integer; `None` for other numbers.
    fn to_bigint(&self) -> Option<BigInt> {
        match self {
            Number::Small(n, 1) => Some(BigInt::from(*n)),
            Number::Big(r) if r.is_integer() => Some(r.numer().clone()),
            _ => None,
        }
    }

    /// `int` on two integers, `rat` on other exact numbers: a rational result is reduced by a
    /// gcd, which for large integers costs far more than the operation itself, and sums and
    /// products of integers need no reduction.
    fn big_op(
        &self,
        other: &Number,
        int: impl Fn(BigInt, BigInt) -> BigInt,
        f: impl Fn(BigRational, BigRational) -> BigRational,
    ) -> Number {
        if let (Some(a), Some(b)) = (self.to_bigint(), other.to_bigint()) {
            return Self::from_bigint(int(a, b));
        }
        match (self.to_big(), other.to_big()) {
            (Some(a), Some(b)) => Self::from_big(f(a, b)),
            _ => Number::Float(f64::NAN),
        }
    }
}

impl PartialEq for Number {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Number::Small(a, b), Number::Small(c, d)) => a == c && b == d,
            (Number::Big(a), Number::Big(b)) => a == b,
            // Bitwise, so that hash-consing is consistent (NaN == NaN, 0.0 != -0.0).
            (Number::Float(a), Number::Float(b)) => a.to_bits() == b.to_bits(),
            _ => false,
        }
    }
}

impl Eq for Number {}

impl Hash for Number {
    fn hash<H: Hasher>(&self, state: &mut H) {
        match self {
            Number::Small(n, d) => {
                0u8.hash(state);
                n.hash(state);
                d.hash(state);
            }
            Number::Big(r) => {
                1u8.hash(state);
                r.hash(state);
            }
            Number::Float(f) => {
                2u8.hash(state);
                f.to_bits().hash(state);
            }
        }
    }
}

impl fmt::Display for Number {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Number::Small(n, 1) => write!(f, "{n}"),
            Number::Small(n, d) => write!(f, "{n}/{d}"),
            Number::Big(r) => {
                if r.is_integer() {
                    write!(f, "{}", r.numer())
                } else {
                    write!(f, "{}/{}", r.numer(), r.denom())
                }
            }
            Number::Float(x) => write_float(f, *x),
        }
    }
}

/// Writes a float so that it reads back as a float with the same bits (always with `.` or `e`).
pub(crate) fn write_float(f: &mut impl fmt::Write, x: f64) -> fmt::Result {
    if x.is_nan() {
        write!(f, "nan")
    } else if x.is_infinite() {
        write!(f, "{}inf", if x < 0.0 { "-" } else { "" })
    } else {
        let s = format!("{x:?}");
        write!(f, "{s}")
    }
}

impl From<i64> for Number {
    fn from(n: i64) -> Self {
        Number::int(n)
    }
}

impl From<f64> for Number {
    fn from(x: f64) -> Self {
        Number::Float(x)
    }
}

impl Default for Number {
    fn default() -> Self {
        Number::ZERO
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_arithmetic_is_exact_and_normalized() {
        let a = Number::rational(1, 3).unwrap();
        let b = Number::rational(1, 6).unwrap();
        assert_eq!(a.add(&b), Number::rational(1, 2).unwrap());
        assert_eq!(a.mul(&b), Number::rational(1, 18).unwrap());
        assert_eq!(a.div(&b).unwrap(), Number::int(2));
        assert_eq!(Number::rational(2, -4).unwrap(), Number::rational(-1, 2).unwrap());
        assert!(Number::ZERO.recip().is_none());
    }

    #[test]
    fn overflow_moves_to_big_and_back() {
        let big = Number::int(i64::MAX).add(&Number::ONE);
        assert!(matches!(big, Number::Big(_)));
        assert_eq!(big.sub(&Number::ONE), Number::int(i64::MAX));
        let p = Number::int(3).powi(100).unwrap();
        assert_eq!(p.to_string(), BigInt::from(3).pow(100u32).to_string());
        assert_eq!(Number::int(i64::MIN).neg().add(&Number::MINUS_ONE), Number::int(i64::MAX));
    }

    #[test]
    fn roots_and_floats() {
        assert_eq!(Number::rational(4, 9).unwrap().exact_root(2), Number::rational(2, 3));
        assert_eq!(Number::int(2).exact_root(2), None);
        assert_eq!(Number::int(2).add(&Number::Float(0.5)), Number::Float(2.5));
        assert_eq!(Number::Float(1.0).to_string(), "1.0");
    }
}
