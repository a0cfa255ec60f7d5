//! Independent checks on generated polynomial/trigonometric systems: Lie derivatives, brackets
//! and relative degrees against a numeric computation written here (forward-mode dual numbers
//! for first derivatives, central differences on top of them for higher ones), and the
//! input–output linearizing law against `y^(r) = v` along the numerically evaluated closed loop.

use poincare_cas::{Expr, eval_all};
use poincare_nlcontrol::{Generic, io_linearize, lie_bracket, lie_derivative, make_system};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rustc_hash::FxHashMap;

/// A test-side expression tree, evaluated without the CAS.
#[derive(Clone, Debug)]
enum T {
    X(usize),
    C(i64),
    Add(Box<T>, Box<T>),
    Mul(Box<T>, Box<T>),
    Sin(Box<T>),
    Cos(Box<T>),
}

#[derive(Clone, Copy, Debug)]
struct Dual {
    v: f64,
    d: f64,
}

impl T {
    fn expr(&self, x: &[Expr]) -> Expr {
        match self {
            T::X(i) => x[*i],
            T::C(k) => Expr::int(*k),
            T::Add(a, b) => a.expr(x) + b.expr(x),
            T::Mul(a, b) => a.expr(x) * b.expr(x),
            T::Sin(a) => a.expr(x).sin(),
            T::Cos(a) => a.expr(x).cos(),
        }
    }

    fn dual(&self, x: &[Dual]) -> Dual {
        match self {
            T::X(i) => x[*i],
            T::C(k) => Dual { v: *k as f64, d: 0.0 },
            T::Add(a, b) => {
                let (a, b) = (a.dual(x), b.dual(x));
                Dual { v: a.v + b.v, d: a.d + b.d }
            }
            T::Mul(a, b) => {
                let (a, b) = (a.dual(x), b.dual(x));
                Dual { v: a.v * b.v, d: a.d * b.v + a.v * b.d }
            }
            T::Sin(a) => {
                let a = a.dual(x);
                Dual { v: a.v.sin(), d: a.v.cos() * a.d }
            }
            T::Cos(a) => {
                let a = a.dual(x);
                Dual { v: a.v.cos(), d: -a.v.sin() * a.d }
            }
        }
    }

    fn value(&self, x: &[f64]) -> f64 {
        let xd: Vec<Dual> = x.iter().map(|&v| Dual { v, d: 0.0 }).collect();
        self.dual(&xd).v
    }
}

fn random_tree(rng: &mut StdRng, n: usize, depth: usize) -> T {
    if depth == 0 || rng.random_range(0..4) == 0 {
        return if rng.random_bool(0.7) {
            T::X(rng.random_range(0..n))
        } else {
            T::C(rng.random_range(-3..=3))
        };
    }
    match rng.random_range(0..5) {
        0 | 1 => T::Add(Box::new(random_tree(rng, n, depth - 1)), Box::new(random_tree(rng, n, depth - 1))),
        2 | 3 => T::Mul(Box::new(random_tree(rng, n, depth - 1)), Box::new(random_tree(rng, n, depth - 1))),
        _ if rng.random_bool(0.5) => T::Sin(Box::new(random_tree(rng, n, depth - 1))),
        _ => T::Cos(Box::new(random_tree(rng, n, depth - 1))),
    }
}

/// Directional derivative `Dφ(x)·dir` by dual numbers.
fn directional(phi: &T, x: &[f64], dir: &[f64]) -> f64 {
    let xd: Vec<Dual> = x.iter().zip(dir).map(|(&v, &d)| Dual { v, d }).collect();
    phi.dual(&xd).d
}

fn field(ts: &[T], x: &[f64]) -> Vec<f64> {
    ts.iter().map(|t| t.value(x)).collect()
}

/// `L_F^k h(x)` for a numeric field `F`: the last step by duals along a central difference
/// of the previous ones.
fn lie_numeric(fld: &dyn Fn(&[f64]) -> Vec<f64>, h: &dyn Fn(&[f64]) -> f64, x: &[f64], k: usize) -> f64 {
    if k == 0 {
        return h(x);
    }
    let dir = fld(x);
    let step = 1e-3;
    let at = |s: f64| -> Vec<f64> { x.iter().zip(&dir).map(|(xi, di)| xi + s * di).collect() };
    // Fourth-order central difference of L^{k-1} along the field direction.
    let l = |s: f64| lie_numeric(fld, h, &at(s), k - 1);
    (-l(2.0 * step) + 8.0 * l(step) - 8.0 * l(-step) + l(-2.0 * step)) / (12.0 * step)
}

fn vals(x: &[Expr], p: &[f64]) -> FxHashMap<Expr, f64> {
    x.iter().copied().zip(p.iter().copied()).collect()
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn lie_derivatives_and_brackets_match_dual_numbers() {
    let n = 3;
    let x = Expr::symbols("x", n);
    for seed in 0..6u64 {
        let mut rng = StdRng::seed_from_u64(seed);
        let f: Vec<T> = (0..n).map(|_| random_tree(&mut rng, n, 3)).collect();
        let g: Vec<T> = (0..n).map(|_| random_tree(&mut rng, n, 3)).collect();
        let h = random_tree(&mut rng, n, 3);
        let fe: Vec<Expr> = f.iter().map(|t| t.expr(&x)).collect();
        let ge: Vec<Expr> = g.iter().map(|t| t.expr(&x)).collect();
        let he = h.expr(&x);
        let l1 = lie_derivative(&fe, he, &x, 1);
        let l2 = lie_derivative(&fe, he, &x, 2);
        let br = lie_bracket(&fe, &ge, &x).unwrap();
        for _ in 0..4 {
            let p: Vec<f64> = (0..n).map(|_| rng.random_range(-1.5..1.5)).collect();
            let v = vals(&x, &p);
            let fp = field(&f, &p);
            let gp = field(&g, &p);
            // L_f h exactly by duals.
            let l1_num = directional(&h, &p, &fp);
            assert!(close(eval_all(&[l1], &v).unwrap()[0], l1_num, 1e-10), "seed {seed}: L_f h");
            let ff = |q: &[f64]| field(&f, q);
            let hh = |q: &[f64]| h.value(q);
            let l2_num = lie_numeric(&ff, &hh, &p, 2);
            assert!(close(eval_all(&[l2], &v).unwrap()[0], l2_num, 1e-6), "seed {seed}: L_f^2 h");
            // [f, g] = Dg f − Df g, both Jacobian-vector products by duals.
            let sym = eval_all(&br, &v).unwrap();
            for i in 0..n {
                let num = directional(&g[i], &p, &fp) - directional(&f[i], &p, &gp);
                assert!(close(sym[i], num, 1e-10), "seed {seed}: bracket[{i}]");
            }
        }
    }
}

/// A generated chain-form system `x1' = x2 + t1(x1)`, `x2' = x3 + t2(x1, x2)`,
/// `x3' = t3(x) + (2 + sin t4(x)) u`, so that `h = x1, x2, x3` have relative degree 3, 2, 1.
struct Chain {
    f: Vec<T>,
    g: Vec<T>,
}

fn chain(rng: &mut StdRng) -> Chain {
    let t1 = random_tree(rng, 1, 2);
    let t2 = random_tree(rng, 2, 2);
    let t3 = random_tree(rng, 3, 3);
    let t4 = random_tree(rng, 3, 2);
    Chain {
        f: vec![T::Add(Box::new(T::X(1)), Box::new(t1)), T::Add(Box::new(T::X(2)), Box::new(t2)), t3],
        g: vec![T::C(0), T::C(0), T::Add(Box::new(T::C(2)), Box::new(T::Sin(Box::new(t4))))],
    }
}

#[test]
fn relative_degrees_match_the_numeric_lie_derivatives() {
    let x = Expr::symbols("x", 3);
    let u = Expr::symbol("u");
    for seed in 10..16u64 {
        let mut rng = StdRng::seed_from_u64(seed);
        let c = chain(&mut rng);
        for (out, expected) in [(0usize, 3usize), (1, 2), (2, 1)] {
            let sys = make_system()
                .states(&x)
                .inputs(&[u])
                .f(&c.f.iter().map(|t| t.expr(&x)).collect::<Vec<_>>())
                .g(poincare_cas::Matrix::column(&c.g.iter().map(|t| t.expr(&x)).collect::<Vec<_>>()))
                .h(&[x[out]])
                .build()
                .unwrap();
            let r = sys.relative_degree(0, &Generic::default()).unwrap();
            assert_eq!(r, Some(expected), "seed {seed}, output x{}", out + 1);
            // Numerically: L_g L_f^k h vanishes for k < r − 1 and not at k = r − 1.
            let p: Vec<f64> = (0..3).map(|_| rng.random_range(-1.0..1.0)).collect();
            let ff = |q: &[f64]| field(&c.f, q);
            let gg = |q: &[f64]| field(&c.g, q);
            for k in 0..expected {
                let hh = |q: &[f64]| q[out];
                let lf_k = |q: &[f64]| lie_numeric(&ff, &hh, q, k);
                let lg = lie_numeric(&gg, &lf_k, &p, 1);
                if k + 1 < expected {
                    assert!(lg.abs() < 1e-6, "seed {seed}: L_g L_f^{k} x{} = {lg}", out + 1);
                } else {
                    assert!(lg.abs() > 1e-3, "seed {seed}: L_g L_f^{k} x{} = {lg}", out + 1);
                }
            }
        }
    }
}

#[test]
fn linearizing_law_gives_y_r_equal_v_along_the_closed_loop() {
    let x = Expr::symbols("x", 3);
    let u = Expr::symbol("u");
    for seed in 20..26u64 {
        let mut rng = StdRng::seed_from_u64(seed);
        let c = chain(&mut rng);
        for (out, r) in [(0usize, 3usize), (1, 2)] {
            let sys = make_system()
                .states(&x)
                .inputs(&[u])
                .f(&c.f.iter().map(|t| t.expr(&x)).collect::<Vec<_>>())
                .g(poincare_cas::Matrix::column(&c.g.iter().map(|t| t.expr(&x)).collect::<Vec<_>>()))
                .h(&[x[out]])
                .build()
                .unwrap();
            let io = io_linearize(&sys, &Generic::default()).unwrap();
            let law = io.law.clone().unwrap()[0];
            let vsym = io.v[0];
            let v = rng.random_range(-2.0..2.0);
            // The closed loop F(x) = f(x) + g(x) u(x, v), with only the law evaluated by the CAS.
            let closed = |q: &[f64]| -> Vec<f64> {
                let mut m = vals(&x, q);
                m.insert(vsym, v);
                let uu = eval_all(&[law], &m).unwrap()[0];
                field(&c.f, q).iter().zip(field(&c.g, q)).map(|(a, b)| a + b * uu).collect()
            };
            for _ in 0..3 {
                let p: Vec<f64> = (0..3).map(|_| rng.random_range(-0.8..0.8)).collect();
                let hh = |q: &[f64]| q[out];
                let yr = lie_numeric(&closed, &hh, &p, r);
                assert!(close(yr, v, 1e-5), "seed {seed}: y^({r}) = {yr}, v = {v}");
            }
        }
    }
}
