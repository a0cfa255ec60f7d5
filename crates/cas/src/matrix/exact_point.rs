//! Exact evaluation at a random rational point, for generic rank and zero tests.
//!
//! Each symbol `x` gets a random integer value, and independently a random rational point
//! `(c, s) = ((1−t²)/(1+t²), 2t/(1+t²))` on the unit circle standing for `(cos(x/D), sin(x/D))`,
//! where `D` is the least common denominator of the coefficients of `x` in the trigonometric
//! arguments. `sin`, `cos` and `tan` of a rational-linear combination of symbols (plus a
//! multiple of `π/2`) are then exact: the angle-addition formulas are complex multiplication
//! of the circle points. This preserves every polynomial identity in `x, sin x, cos x` because
//! `x` and `(cos x, sin x)` are algebraically independent, the only relation being
//! `cos² + sin² = 1`, which the circle points satisfy.
//!
//! Undefined functions (and their derivatives) get a random value per distinct application
//! (same name, same derivative orders, same argument values), as a generic function would.
//!
//! Everything else (floats, `π` or `e` outside trigonometric arguments, `exp`, `log`, roots that
//! are not exact, symbolic exponents) is not exact at a random point: [`Miss::NotExact`], and the
//! caller falls back to floating point.

use rand::Rng;
use rustc_hash::FxHashMap;

use crate::number::Number;
use crate::store::{Constant, Expr, Node};

/// Half-width of the range of random integers: values are uniform in `[−2³¹, 2³¹)`, a set of
/// `2³²` integers (the `|S|` of the Schwartz–Zippel bound).
pub(crate) const SAMPLE_BITS: u32 = 31;

/// Why an exact evaluation gave no value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Miss {
    /// The expression is outside the exactly evaluable class; no point will do.
    NotExact,
    /// The point hit a pole (or left the domain); another point may do.
    Pole,
}

/// `sin`, `cos` or `tan`.
#[derive(Clone, Copy)]
enum Trig {
    Sin,
    Cos,
    Tan,
}

fn trig_kind(name: &str) -> Option<Trig> {
    match name {
        "sin" => Some(Trig::Sin),
        "cos" => Some(Trig::Cos),
        "tan" => Some(Trig::Tan),
        _ => None,
    }
}

/// An angle `Σ kᵢ·xᵢ + p·π` with exact rational coefficients.
struct Angle {
    terms: Vec<(Expr, Number)>,
    pi: Number,
}

/// Reads a trigonometric argument as a rational-linear combination of symbols and `π`.
fn linear_angle(arg: Expr) -> Option<Angle> {
    let atom = |t: Expr, k: &Number, a: &mut Angle| -> Option<()> {
        if !k.is_exact() {
            return None;
        }
        match t.node() {
            Node::Sym(_) => a.terms.push((t, k.clone())),
            Node::Const(Constant::Pi) => a.pi = a.pi.add(k),
            _ => return None,
        }
        Some(())
    };
    let mut a = Angle { terms: Vec::new(), pi: Number::ZERO };
    match arg.node() {
        Node::Sym(_) | Node::Const(_) => atom(arg, &Number::ONE, &mut a)?,
        Node::Mul(c, fs) if fs.len() == 1 => atom(fs[0], c, &mut a)?,
        Node::Add(c0, terms) if c0.is_exact() && c0.is_zero() => {
            for (k, t) in terms.iter() {
                atom(*t, k, &mut a)?;
            }
        }
        _ => return None,
    }
    Some(a)
}

/// A complex number with exact rational parts.
#[derive(Clone)]
struct Complex {
    re: Number,
    im: Number,
}

impl Complex {
    fn one() -> Complex {
        Complex { re: Number::ONE, im: Number::ZERO }
    }

    fn mul(&self, o: &Complex) -> Complex {
        Complex {
            re: self.re.mul(&o.re).sub(&self.im.mul(&o.im)),
            im: self.re.mul(&o.im).add(&self.im.mul(&o.re)),
        }
    }

    /// `self^k` for a point on the unit circle (a negative power is the conjugate's).
    fn unit_pow(&self, k: i64) -> Complex {
        let mut base = if k < 0 { Complex { re: self.re.clone(), im: self.im.neg() } } else { self.clone() };
        let mut e = k.unsigned_abs();
        let mut acc = Complex::one();
        while e > 0 {
            if e & 1 == 1 {
                acc = acc.mul(&base);
            }
            e >>= 1;
            if e > 0 {
                base = base.mul(&base);
            }
        }
        acc
    }

    /// `i^q`.
    fn i_pow(q: i64) -> Complex {
        let (re, im) = match q.rem_euclid(4) {
            0 => (1, 0),
            1 => (0, 1),
            2 => (-1, 0),
            _ => (0, -1),
        };
        Complex { re: Number::int(re), im: Number::int(im) }
    }
}

fn lcm(a: i64, b: i64) -> Option<i64> {
    use num_integer::Integer;
    (a / a.gcd(&b)).checked_mul(b)
}

/// The exactly evaluable structure of a set of roots, computed once and sampled many times.
pub(crate) struct ExactPoint {
    order: Vec<Expr>,
    /// `D` per symbol: the circle point of `x` stands for the angle `x/D`.
    denominators: FxHashMap<Expr, i64>,
}

impl ExactPoint {
    /// Prepares the roots for sampling; `None` when they are outside the exact class.
    pub(crate) fn new(roots: &[Expr]) -> Option<ExactPoint> {
        let order = Expr::postorder(roots);
        let mut denominators: FxHashMap<Expr, i64> = FxHashMap::default();
        for n in &order {
            match n.node() {
                Node::Num(x) | Node::Mul(x, _) if !x.is_exact() => return None,
                Node::Add(c, terms) if !c.is_exact() || terms.iter().any(|(k, _)| !k.is_exact()) => {
                    return None;
                }
                Node::Func(id, args) if trig_kind(id.name()).is_some() => {
                    let angle = linear_angle(args[0])?;
                    for (x, k) in &angle.terms {
                        let (_, den) = k.numer_denom()?;
                        let den = i64::try_from(den).ok()?;
                        let d = denominators.entry(*x).or_insert(1);
                        *d = lcm(*d, den)?;
                    }
                }
                Node::Func(id, _) if !matches!(id.name(), "sqrt" | "abs" | "sign") => return None,
                Node::Pow(_, e) if !e.is_number() => return None,
                _ => {}
            }
        }
        Some(ExactPoint { order, denominators })
    }

    /// Values of `roots` (a subset of those given to [`ExactPoint::new`]) at a fresh random
    /// point.
    pub(crate) fn sample(&self, roots: &[Expr], rng: &mut impl Rng) -> Result<Vec<Number>, Miss> {
        Sampler::new(self, rng).run(roots)
    }
}

fn random_int(rng: &mut impl Rng) -> Number {
    Number::int(rng.random_range(-(1i64 << SAMPLE_BITS)..(1i64 << SAMPLE_BITS)))
}

/// One random point being evaluated.
struct Sampler<'a, R: Rng> {
    plan: &'a ExactPoint,
    rng: &'a mut R,
    symbols: FxHashMap<Expr, Number>,
    circles: FxHashMap<Expr, Complex>,
    undefined: FxHashMap<(&'static str, &'static [u32], Vec<Number>), Number>,
}

type Value = Result<Number, Miss>;

impl<'a, R: Rng> Sampler<'a, R> {
    fn new(plan: &'a ExactPoint, rng: &'a mut R) -> Self {
        Sampler {
            plan,
            rng,
            symbols: FxHashMap::default(),
            circles: FxHashMap::default(),
            undefined: FxHashMap::default(),
        }
    }

    fn run(mut self, roots: &[Expr]) -> Result<Vec<Number>, Miss> {
        let mut memo: FxHashMap<Expr, Value> = FxHashMap::default();
        for n in &self.plan.order {
            let v = self.node_value(*n, &memo);
            memo.insert(*n, v);
        }
        let values: Vec<Value> =
            roots.iter().map(|r| memo.get(r).cloned().unwrap_or(Err(Miss::NotExact))).collect();
        if values.contains(&Err(Miss::NotExact)) {
            return Err(Miss::NotExact);
        }
        values.into_iter().collect()
    }

    fn symbol(&mut self, x: Expr) -> Number {
        let rng = &mut *self.rng;
        self.symbols.entry(x).or_insert_with(|| random_int(rng)).clone()
    }

    /// The circle point `(cos(x/D), sin(x/D))` of symbol `x`.
    fn circle(&mut self, x: Expr) -> Complex {
        let rng = &mut *self.rng;
        self.circles
            .entry(x)
            .or_insert_with(|| {
                let t = random_int(rng);
                let t2 = t.mul(&t);
                // 1 + t² > 0 for an integer t.
                let inv = Number::ONE.add(&t2).recip().unwrap_or(Number::ZERO);
                Complex { re: Number::ONE.sub(&t2).mul(&inv), im: t.add(&t).mul(&inv) }
            })
            .clone()
    }

    fn trig(&mut self, kind: Trig, arg: Expr) -> Value {
        let angle = linear_angle(arg).ok_or(Miss::NotExact)?;
        let twice_pi = angle.pi.add(&angle.pi);
        let mut z = Complex::i_pow(twice_pi.as_i64().ok_or(Miss::NotExact)?);
        for (x, k) in &angle.terms {
            let d = self.plan.denominators.get(x).copied().unwrap_or(1);
            let m = k.mul(&Number::int(d)).as_i64().ok_or(Miss::NotExact)?;
            z = z.mul(&self.circle(*x).unit_pow(m));
        }
        match kind {
            Trig::Sin => Ok(z.im),
            Trig::Cos => Ok(z.re),
            Trig::Tan => z.im.div(&z.re).ok_or(Miss::Pole),
        }
    }

    fn undefined(&mut self, name: &'static str, orders: &'static [u32], args: Vec<Number>) -> Number {
        let rng = &mut *self.rng;
        self.undefined.entry((name, orders, args)).or_insert_with(|| random_int(rng)).clone()
    }

    fn node_value(&mut self, n: Expr, memo: &FxHashMap<Expr, Value>) -> Value {
        let v = |e: &Expr| memo.get(e).cloned().unwrap_or(Err(Miss::NotExact));
        let args_of = |args: &[Expr]| args.iter().map(v).collect::<Result<Vec<Number>, Miss>>();
        match n.node() {
            Node::Num(x) if x.is_exact() => Ok(x.clone()),
            Node::Num(_) | Node::Const(_) => Err(Miss::NotExact),
            Node::Sym(_) => Ok(self.symbol(n)),
            Node::Add(c, terms) => {
                terms.iter().try_fold(c.clone(), |acc, (k, t)| Ok(acc.add(&k.mul(&v(t)?))))
            }
            Node::Mul(c, fs) => fs.iter().try_fold(c.clone(), |acc, f| Ok(acc.mul(&v(f)?))),
            Node::Pow(b, e) => power(v(b)?, e.as_number().ok_or(Miss::NotExact)?),
            Node::Func(id, args) => match (id.name(), trig_kind(id.name())) {
                (_, Some(kind)) => self.trig(kind, args[0]),
                ("sqrt", _) => {
                    let x = v(&args[0])?;
                    if x.is_negative() {
                        return Err(Miss::Pole);
                    }
                    x.exact_root(2).ok_or(Miss::NotExact)
                }
                ("abs", _) => v(&args[0]).map(|x| if x.is_negative() { x.neg() } else { x }),
                ("sign", _) => v(&args[0]).map(|x| {
                    Number::int(if x.is_zero() {
                        0
                    } else if x.is_negative() {
                        -1
                    } else {
                        1
                    })
                }),
                _ => Err(Miss::NotExact),
            },
            Node::Undef(name, args) => Ok(self.undefined(name, &[], args_of(args)?)),
            Node::Deriv(name, args, orders) => Ok(self.undefined(name, orders, args_of(args)?)),
        }
    }
}

/// `b^e` for an exact exponent: integer powers, and rational ones when the root is exact.
fn power(b: Number, e: &Number) -> Value {
    if !e.is_exact() {
        return Err(Miss::NotExact);
    }
    if let Some(k) = e.as_i64() {
        return b.powi(k).ok_or(Miss::Pole);
    }
    let (p, q) = e.numer_denom().ok_or(Miss::NotExact)?;
    let (p, q) =
        (i64::try_from(p).map_err(|_| Miss::NotExact)?, u32::try_from(q).map_err(|_| Miss::NotExact)?);
    if b.is_negative() {
        return Err(Miss::Pole);
    }
    b.exact_root(q).ok_or(Miss::NotExact)?.powi(p).ok_or(Miss::Pole)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::StdRng;

    fn sample(e: Expr) -> Result<Number, Miss> {
        let plan = ExactPoint::new(&[e]).ok_or(Miss::NotExact)?;
        plan.sample(&[e], &mut StdRng::seed_from_u64(7)).map(|v| v[0].clone())
    }

    #[test]
    fn trig_identities_vanish_exactly() {
        let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
        let pyth = x.sin().powi(2) + x.cos().powi(2) - 1;
        assert_eq!(sample(pyth), Ok(Number::ZERO));
        let sum = (x + y).sin() - (x.sin() * y.cos() + x.cos() * y.sin());
        assert_eq!(sample(sum), Ok(Number::ZERO));
        let double = (2 * x).cos() - (x.cos().powi(2) - x.sin().powi(2));
        assert_eq!(sample(double), Ok(Number::ZERO));
        let half = x.sin() - 2 * (x / 2).sin() * (x / 2).cos();
        assert_eq!(sample(half), Ok(Number::ZERO));
        let shift = (x + Expr::pi() / 2).sin() - x.cos();
        assert_eq!(sample(shift), Ok(Number::ZERO));
        let tan = x.tan() * x.cos() - x.sin();
        assert_eq!(sample(tan), Ok(Number::ZERO));
    }

    #[test]
    fn nonzero_values_and_misses() {
        let x = Expr::symbol("x");
        assert!(sample(x.sin() - x.cos()).is_ok_and(|v| !v.is_zero()));
        assert_eq!(sample(x.exp()), Err(Miss::NotExact));
        assert_eq!(sample((x + 1).sin()), Err(Miss::NotExact));
        assert_eq!(sample(0.5 * x), Err(Miss::NotExact));
        assert_eq!(sample(x.powi(2).sqrt() - x.abs()), Ok(Number::ZERO));
        assert_eq!(sample((Expr::pi() / 3 + x).sin()), Err(Miss::NotExact));
    }

    #[test]
    fn undefined_functions_are_generic_but_consistent() {
        let x = Expr::symbol("x");
        let f = |a: Expr| Expr::undefined_function("f", &[a]);
        assert_eq!(sample(f(x.sin().powi(2) + x.cos().powi(2)) - f(Expr::one())), Ok(Number::ZERO));
        assert!(sample(f(x) - f(2 * x)).is_ok_and(|v| !v.is_zero()));
    }
}
