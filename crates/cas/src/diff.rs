//! Differentiation, memoized over the DAG so that its cost is linear in the number of unique
//! nodes, and shared across several expressions (Jacobians reuse one memo per variable).

use rustc_hash::FxHashMap;

use crate::store::{Expr, Node};

impl Expr {
    /// `∂self/∂x`. `x` is normally a symbol; any other expression is treated as an atom that
    /// matches only itself (as in `D[f, x1[t]]`).
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// let x = Expr::symbol("x");
    /// assert_eq!((x.powi(3) + x.sin()).diff(x), 3 * x.powi(2) + x.cos());
    /// ```
    pub fn diff(self, x: Expr) -> Expr {
        diff_all(&[self], x)[0]
    }

    /// The `n`-th derivative.
    pub fn diff_n(self, x: Expr, n: usize) -> Expr {
        (0..n).fold(self, |e, _| e.diff(x))
    }
}

/// Differentiates several expressions with respect to `x`, sharing one memo.
pub fn diff_all(exprs: &[Expr], x: Expr) -> Vec<Expr> {
    let mut d = Differentiator::new(x);
    exprs.iter().map(|e| d.diff(*e)).collect()
}

/// A reusable differentiator with respect to one variable.
pub struct Differentiator {
    x: Expr,
    memo: FxHashMap<Expr, Expr>,
}

impl Differentiator {
    /// Differentiator with respect to `x`.
    pub fn new(x: Expr) -> Self {
        Differentiator { x, memo: FxHashMap::default() }
    }

    /// `∂e/∂x`, reusing everything computed before.
    pub fn diff(&mut self, e: Expr) -> Expr {
        if let Some(d) = self.memo.get(&e) {
            return *d;
        }
        for n in Expr::postorder_unknown(&[e], |c| self.memo.contains_key(&c)) {
            let d = self.node_rule(n);
            self.memo.insert(n, d);
        }
        self.memo[&e]
    }

    fn d(&self, e: Expr) -> Expr {
        self.memo[&e]
    }

    fn node_rule(&self, e: Expr) -> Expr {
        if e == self.x {
            return Expr::one();
        }
        match e.node() {
            Node::Num(_) | Node::Const(_) | Node::Sym(_) => Expr::zero(),
            Node::Add(_, terms) => {
                Expr::linear_combination(terms.iter().map(|(k, t)| (k.clone(), self.d(*t))))
            }
            Node::Mul(c, fs) => {
                let mut parts = Vec::new();
                for (i, f) in fs.iter().enumerate() {
                    let df = self.d(*f);
                    if df.is_zero() {
                        continue;
                    }
                    let others = fs.iter().enumerate().filter(|(j, _)| *j != i).map(|(_, g)| *g);
                    parts.push(Expr::mul_all(std::iter::once(df).chain(others)));
                }
                Expr::add_all(parts).scale(c)
            }
            Node::Pow(b, p) => {
                let (db, dp) = (self.d(*b), self.d(*p));
                let mut parts = Vec::new();
                if !db.is_zero() {
                    parts.push(*p * b.pow(*p - 1) * db);
                }
                if !dp.is_zero() {
                    parts.push(e * b.log() * dp);
                }
                Expr::add_all(parts)
            }
            Node::Func(id, args) => {
                let def = id.get();
                let parts = args.iter().enumerate().filter_map(|(i, a)| {
                    let da = self.d(*a);
                    (!da.is_zero()).then(|| (def.derivative)(args, i) * da)
                });
                Expr::add_all(parts.collect::<Vec<_>>())
            }
            Node::Undef(name, args) => self.chain_undefined(name, args, &vec![0; args.len()]),
            Node::Deriv(name, args, orders) => self.chain_undefined(name, args, orders),
        }
    }

    fn chain_undefined(&self, name: &str, args: &[Expr], orders: &[u32]) -> Expr {
        let mut parts = Vec::new();
        for (i, a) in args.iter().enumerate() {
            let da = self.d(*a);
            if da.is_zero() {
                continue;
            }
            let mut o = orders.to_vec();
            o[i] += 1;
            parts.push(Expr::derivative_node(name, args, &o) * da);
        }
        Expr::add_all(parts)
    }
}
