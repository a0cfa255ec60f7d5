//! Floating-point evaluation at a random point, for expressions outside the exact class.
//!
//! Besides each value it tracks a magnitude: a first-order bound on the rounding error of the
//! value in units of the machine epsilon (sums of absolute values of the terms, products of
//! magnitudes, slopes times argument magnitudes for functions), so that "zero up to rounding"
//! can be told apart from "small": `sin(x)² + cos(x)² − 1` evaluates to about `1e-16` with
//! magnitude about 3, so it is at rounding level.

use rand::Rng;
use rustc_hash::FxHashMap;

use crate::eval::pow_f64;
use crate::store::{Expr, Node};

/// Relative size below which a value counts as zero (value ≤ `ZERO_TOL` × magnitude).
pub(crate) const ZERO_TOL: f64 = 1e-9;

/// Symbol ranges tried in turn: positive values first (the domain of `sqrt`, `log`), then
/// both signs, then wider ranges.
pub(crate) const RANGES: [(f64, f64); 16] = [
    (0.1, 1.0),
    (0.1, 1.0),
    (0.1, 1.0),
    (0.1, 1.0),
    (-1.0, 1.0),
    (-1.0, 1.0),
    (-1.0, 1.0),
    (-1.0, 1.0),
    (0.1, 10.0),
    (0.1, 10.0),
    (0.1, 10.0),
    (0.1, 10.0),
    (-10.0, 10.0),
    (-10.0, 10.0),
    (-10.0, 10.0),
    (-10.0, 10.0),
];

/// A value and its cancellation-free magnitude.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sample {
    /// The value.
    pub value: f64,
    /// A first-order bound on its rounding error, in units of the machine epsilon.
    pub magnitude: f64,
}

impl Sample {
    /// Whether the value is zero up to the rounding of its terms.
    pub(crate) fn is_negligible(self) -> bool {
        self.value.abs() <= ZERO_TOL * self.magnitude
    }

    /// Whether both value and magnitude are finite numbers.
    pub(crate) fn is_finite(self) -> bool {
        self.value.is_finite() && self.magnitude.is_finite()
    }
}

/// Values of `roots` at a random point with symbols uniform in `range`; undefined functions get
/// a random value per distinct application.
pub(crate) fn sample_float(roots: &[Expr], range: (f64, f64), rng: &mut impl Rng) -> Vec<Sample> {
    let mut memo: FxHashMap<Expr, Sample> = FxHashMap::default();
    let mut undefined: FxHashMap<(&str, &[u32], Vec<u32>), f64> = FxHashMap::default();
    for n in Expr::postorder(roots) {
        let get = |e: &Expr| memo.get(e).copied().unwrap_or(Sample { value: f64::NAN, magnitude: f64::NAN });
        let s = match n.node() {
            Node::Num(x) => exact(x.to_f64()),
            Node::Const(c) => exact(c.value()),
            Node::Sym(_) => exact(rng.random_range(range.0..range.1)),
            Node::Add(c, terms) => terms.iter().fold(exact(c.to_f64()), |acc, (k, t)| {
                let (k, t) = (k.to_f64(), get(t));
                Sample { value: acc.value + k * t.value, magnitude: acc.magnitude + k.abs() * t.magnitude }
            }),
            Node::Mul(c, fs) => fs.iter().fold(exact(c.to_f64()), |acc, f| {
                let f = get(f);
                Sample { value: acc.value * f.value, magnitude: acc.magnitude * f.magnitude }
            }),
            Node::Pow(b, e) => {
                let literal_exponent = e.is_number();
                let (b, e) = (get(b), get(e));
                let value = pow_f64(b.value, e.value);
                // First order: ∂/∂b = e·v/b, ∂/∂e = v·ln|b| (a literal exponent carries no error).
                let from_base =
                    if b.value == 0.0 { 0.0 } else { (e.value * value / b.value).abs() * b.magnitude };
                let from_exp =
                    if literal_exponent { 0.0 } else { (value * b.value.abs().ln()).abs() * e.magnitude };
                Sample { value, magnitude: value.abs() + from_base + from_exp }
            }
            Node::Func(id, args) => {
                let a: Vec<Sample> = args.iter().map(get).collect();
                let vals: Vec<f64> = a.iter().map(|s| s.value).collect();
                let f = id.get().eval;
                let value = f(&vals);
                // Rounding in an argument carries over scaled by the function's slope.
                let magnitude = a
                    .iter()
                    .enumerate()
                    .fold(value.abs(), |acc, (i, s)| acc + slope(f, &vals, i).unwrap_or(1.0) * s.magnitude);
                Sample { value, magnitude }
            }
            Node::Undef(name, args) | Node::Deriv(name, args, _) => {
                let orders: &[u32] = match n.node() {
                    Node::Deriv(_, _, o) => o,
                    _ => &[],
                };
                // Arguments equal up to rounding are the same application.
                let key: Vec<u32> = args.iter().map(|a| (get(a).value as f32).to_bits()).collect();
                exact(
                    *undefined
                        .entry((name, orders, key))
                        .or_insert_with(|| rng.random_range(range.0..range.1)),
                )
            }
        };
        memo.insert(n, s);
    }
    roots.iter().map(|r| memo[r]).collect()
}

/// `|∂f/∂aᵢ|` by a difference quotient (central, or one-sided at the edge of the domain).
fn slope(f: fn(&[f64]) -> f64, args: &[f64], i: usize) -> Option<f64> {
    let h = 1e-7 * (1.0 + args[i].abs());
    let at = |d: f64| {
        let mut a = args.to_vec();
        a[i] += d;
        f(&a)
    };
    let (lo, mid, hi) = (at(-h), at(0.0), at(h));
    [(hi - lo) / (2.0 * h), (hi - mid) / h, (mid - lo) / h].into_iter().find(|s| s.is_finite()).map(f64::abs)
}

fn exact(v: f64) -> Sample {
    Sample { value: v, magnitude: v.abs() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::StdRng;

    fn one(e: Expr) -> Sample {
        sample_float(&[e], (0.1, 1.0), &mut StdRng::seed_from_u64(3))[0]
    }

    #[test]
    fn rounding_level_cancellation_is_negligible() {
        let x = Expr::symbol("x");
        assert!(one(x.sin().powi(2) + x.cos().powi(2) - 1).is_negligible());
        assert!(one(x.exp() * (-x).exp() - 1).is_negligible());
        assert!(!one(x.exp() - 1).is_negligible());
        assert!(!one(x - 1.000001 * x).is_negligible());
        assert!(!one((-x).sqrt()).is_finite());
        // A large argument of a flat function does not make its value look like rounding.
        assert!(!one(Expr::int(152_587_890_625).atan2(x) - 1).is_negligible());
        assert!(one(x.exp().log() - x).is_negligible());
    }
}
