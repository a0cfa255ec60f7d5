//! Simultaneous substitution, memoized over the DAG, and structural queries.

use rustc_hash::{FxHashMap, FxHashSet};

use crate::error::CasError;
use crate::function::FuncId;
use crate::store::{Expr, Node};

impl Expr {
    /// Replaces every occurrence of each key by its value, simultaneously (values are not
    /// substituted into again). Keys may be any expressions; they match whole nodes.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
    /// assert_eq!((x + 2 * y).subs(&[(x, y), (y, x)]), y + 2 * x);
    /// ```
    pub fn subs(self, pairs: &[(Expr, Expr)]) -> Expr {
        subs_all(&[self], pairs)[0]
    }

    /// Like [`Expr::subs`], failing when the substitution produces an exact division by zero.
    ///
    /// # Errors
    /// [`CasError::DivisionByZero`].
    pub fn try_subs(self, pairs: &[(Expr, Expr)]) -> Result<Expr, CasError> {
        let map: FxHashMap<Expr, Expr> = pairs.iter().copied().collect();
        Ok(Substituter { map, strict: true }.run(&[self])?[0])
    }

    /// Rebuilds this node with its children mapped by `f`, through the canonical constructors.
    ///
    /// # Errors
    /// [`CasError::DivisionByZero`] when a rebuilt power divides by an exact zero.
    pub fn map_children(self, mut f: impl FnMut(Expr) -> Expr) -> Result<Expr, CasError> {
        Ok(match self.node() {
            Node::Num(_) | Node::Const(_) | Node::Sym(_) => self,
            Node::Add(c, terms) => Expr::linear_combination(
                std::iter::once((c.clone(), Expr::one()))
                    .chain(terms.iter().map(|(k, t)| (k.clone(), f(*t)))),
            ),
            Node::Mul(c, fs) => {
                Expr::mul_all(std::iter::once(Expr::num(c.clone())).chain(fs.iter().map(|x| f(*x))))
            }
            Node::Pow(b, e) => {
                let (b, e) = (f(*b), f(*e));
                b.try_pow(e)?
            }
            Node::Func(id, args) => {
                let args: Vec<Expr> = args.iter().map(|a| f(*a)).collect();
                Expr::apply(*id, &args)?
            }
            Node::Undef(name, args) => {
                let args: Vec<Expr> = args.iter().map(|a| f(*a)).collect();
                Expr::undefined_function(name, &args)
            }
            Node::Deriv(name, args, orders) => {
                let args: Vec<Expr> = args.iter().map(|a| f(*a)).collect();
                Expr::derivative_node(name, &args, orders)
            }
        })
    }

    /// All symbols occurring in the expression, sorted by name.
    pub fn free_symbols(self) -> Vec<Expr> {
        free_symbols_all(&[self])
    }

    /// Whether `x` occurs in the expression.
    pub fn depends_on(self, x: Expr) -> bool {
        if self == x {
            return true;
        }
        if x.id() > self.id() {
            // Children have smaller ids than parents: a later node cannot occur inside.
            return false;
        }
        Expr::postorder(&[self]).binary_search(&x).is_ok()
    }

    /// Whether any of `xs` occurs in the expression.
    pub fn depends_on_any(self, xs: &[Expr]) -> bool {
        let set: FxHashSet<Expr> = xs.iter().copied().collect();
        Expr::postorder(&[self]).iter().any(|n| set.contains(n))
    }

    /// Registered functions and undefined-function names used in the expression.
    pub fn functions(self) -> Vec<String> {
        let mut names: Vec<String> = Expr::postorder(&[self])
            .into_iter()
            .filter_map(|n| match n.node() {
                Node::Func(id, _) => Some(FuncId::name(*id).to_string()),
                Node::Undef(name, _) | Node::Deriv(name, _, _) => Some(name.to_string()),
                _ => None,
            })
            .collect();
        names.sort();
        names.dedup();
        names
    }
}

/// Substitutes into several expressions with one shared memo.
pub fn subs_all(exprs: &[Expr], pairs: &[(Expr, Expr)]) -> Vec<Expr> {
    let map: FxHashMap<Expr, Expr> = pairs.iter().copied().collect();
    // Non-strict substitution cannot fail: a division by zero becomes NaN.
    Substituter { map, strict: false }.run(exprs).unwrap_or_else(|_| vec![Expr::nan(); exprs.len()])
}

/// Symbols of several expressions, sorted by name.
pub fn free_symbols_all(exprs: &[Expr]) -> Vec<Expr> {
    let mut syms: Vec<Expr> =
        Expr::postorder(exprs).into_iter().filter(|n| n.as_symbol().is_some()).collect();
    syms.sort_by(|a, b| a.as_symbol().cmp(&b.as_symbol()));
    syms
}

struct Substituter {
    map: FxHashMap<Expr, Expr>,
    strict: bool,
}

impl Substituter {
    fn run(mut self, exprs: &[Expr]) -> Result<Vec<Expr>, CasError> {
        if self.map.is_empty() {
            return Ok(exprs.to_vec());
        }
        let mut memo: FxHashMap<Expr, Expr> = FxHashMap::default();
        // Only nodes whose subtree contains a key change; keys stop the descent.
        for n in Expr::postorder(exprs) {
            let new = if let Some(r) = self.map.get(&n) {
                *r
            } else {
                let mut changed = false;
                n.node().for_each_child(|c| changed |= memo.get(&c).is_some_and(|m| *m != c));
                if changed {
                    let rebuilt = n.map_children(|c| memo.get(&c).copied().unwrap_or(c));
                    match rebuilt {
                        Ok(r) => r,
                        Err(e) if self.strict => return Err(e),
                        Err(_) => Expr::nan(),
                    }
                } else {
                    n
                }
            };
            memo.insert(n, new);
        }
        self.map.clear();
        Ok(exprs.iter().map(|e| memo[e]).collect())
    }
}
