//! Direct numeric evaluation (for checks and one-off values; use [`crate::Tape`] in loops).

use rustc_hash::FxHashMap;

use crate::error::CasError;
use crate::store::{Expr, Node};

impl Expr {
    /// Evaluates with the given symbol values.
    ///
    /// # Errors
    /// [`CasError::UnboundSymbol`] for a symbol without a value, [`CasError::UndefinedFunction`]
    /// for an undefined function.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// let x = Expr::symbol("x");
    /// assert_eq!((x * x + 1).eval(&[(x, 3.0)]).unwrap(), 10.0);
    /// ```
    pub fn eval(self, values: &[(Expr, f64)]) -> Result<f64, CasError> {
        let map: FxHashMap<Expr, f64> = values.iter().copied().collect();
        Ok(eval_all(&[self], &map)?[0])
    }
}

/// Evaluates several expressions sharing their common nodes.
///
/// # Errors
/// As [`Expr::eval`].
pub fn eval_all(exprs: &[Expr], values: &FxHashMap<Expr, f64>) -> Result<Vec<f64>, CasError> {
    let mut memo: FxHashMap<Expr, f64> = FxHashMap::default();
    for n in Expr::postorder(exprs) {
        let v = if let Some(v) = values.get(&n) { *v } else { eval_node(n, &memo)? };
        memo.insert(n, v);
    }
    Ok(exprs.iter().map(|e| memo[e]).collect())
}

fn eval_node(n: Expr, memo: &FxHashMap<Expr, f64>) -> Result<f64, CasError> {
    let v = |e: &Expr| memo[e];
    Ok(match n.node() {
        Node::Num(x) => x.to_f64(),
        Node::Const(c) => c.value(),
        Node::Sym(s) => return Err(CasError::UnboundSymbol { name: s.to_string() }),
        Node::Add(c, terms) => terms.iter().fold(c.to_f64(), |acc, (k, t)| acc + k.to_f64() * v(t)),
        Node::Mul(c, fs) => fs.iter().fold(c.to_f64(), |acc, f| acc * v(f)),
        Node::Pow(b, e) => pow_f64(v(b), v(e)),
        Node::Func(id, args) => {
            let a: Vec<f64> = args.iter().map(v).collect();
            (id.get().eval)(&a)
        }
        Node::Undef(name, _) | Node::Deriv(name, _, _) => {
            return Err(CasError::UndefinedFunction { name: name.to_string() });
        }
    })
}

/// `b^e` as every back end computes it: integer exponents up to 64 in magnitude by binary
/// powering ([`crate::powi_f64`], the tape's `Powi`), `1/2` by `sqrt`, others by `powf`.
pub fn pow_f64(b: f64, e: f64) -> f64 {
    if e == e.trunc() && e.abs() <= 64.0 {
        return crate::powi_f64(b, e as i32);
    }
    if e == 0.5 {
        return b.sqrt();
    }
    b.powf(e)
}
