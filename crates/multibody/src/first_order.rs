//! The equations as a first-order system in plain expressions, for numeric integrators:
//! `q' = V(q) p`, `M(q) p' = Q − C(q,p) p − F(q,p)`, and the replacement of an undefined
//! function of one argument (such as a terrain profile) by a concrete expression.

use poincare_cas::{Expr, Matrix, Node};

use crate::equations::Equations;
use crate::error::MultibodyError;

/// `q' = V p` rows, the mass matrix `M` and the right-hand side `Q − C p − F`.
#[derive(Clone, Debug, PartialEq)]
pub struct FirstOrder {
    /// Configuration coordinates.
    pub q: Vec<Expr>,
    /// Quasi-velocities.
    pub p: Vec<Expr>,
    /// `q'` as functions of `q` and `p` (the rows of `V p`).
    pub q_dot: Vec<Expr>,
    /// The inertia matrix `M(q)` multiplying `p'`.
    pub m: Matrix,
    /// `Q − C p − F`, the right-hand side of the momentum equations.
    pub rhs: Vec<Expr>,
}

impl FirstOrder {
    /// Collects the first-order form of `eq`.
    ///
    /// # Example
    /// ```
    /// use poincare_multibody::{FirstOrder, create_model_sim, models};
    /// let eq = create_model_sim(&models::pendulum_chain(2).unwrap()).unwrap();
    /// let fo = FirstOrder::new(&eq);
    /// assert_eq!(fo.q_dot.len(), 2);
    /// assert_eq!(fo.rhs.len(), 2);
    /// ```
    pub fn new(eq: &Equations) -> FirstOrder {
        let n = eq.p.len();
        let q_dot = (0..eq.q.len()).map(|r| Expr::add_all((0..n).map(|c| eq.v[(r, c)] * eq.p[c]))).collect();
        let rhs = (0..n).map(|i| eq.q_forces[i] - eq.cp[i] - eq.f[i]).collect();
        FirstOrder { q: eq.q.clone(), p: eq.p.clone(), q_dot, m: eq.m.clone(), rhs }
    }

    /// Replaces the undefined function `name` of one argument, and its first derivative, in
    /// every expression: `name(a)` becomes `value(a)` and `name'(a)` becomes `derivative(a)`.
    ///
    /// # Errors
    /// [`MultibodyError::Cas`] when a rebuilt power divides by an exact zero. Derivatives of
    /// order two or more are left in place.
    pub fn replace_function(
        &self,
        name: &str,
        value: impl Fn(Expr) -> Expr,
        derivative: impl Fn(Expr) -> Expr,
    ) -> Result<FirstOrder, MultibodyError> {
        let mut all = self.q_dot.clone();
        all.extend(self.m.as_slice());
        all.extend(&self.rhs);
        let out = replace_function_all(&all, name, value, derivative)?;
        let (nq, nm) = (self.q_dot.len(), self.m.as_slice().len());
        let m = Matrix::new(self.m.rows(), self.m.cols(), out[nq..nq + nm].to_vec())?;
        Ok(FirstOrder {
            q: self.q.clone(),
            p: self.p.clone(),
            q_dot: out[..nq].to_vec(),
            m,
            rhs: out[nq + nm..].to_vec(),
        })
    }
}

/// Replaces the undefined function `name` of one argument and its first derivative in
/// `exprs` (memoized over the shared DAG); see [`FirstOrder::replace_function`].
///
/// # Errors
/// [`MultibodyError::Cas`] when a rebuilt power divides by an exact zero.
///
/// # Example
/// ```
/// use poincare_cas::Expr;
/// use poincare_multibody::replace_function_all;
/// let (t, x) = (Expr::symbol("t"), Expr::symbol("x"));
/// let e = Expr::undefined_function("h", &[x * t]).diff(t);
/// let r = replace_function_all(&[e], "h", |a| a.sin(), |a| a.cos()).unwrap();
/// assert_eq!(r[0], x * (x * t).cos());
/// ```
pub fn replace_function_all(
    exprs: &[Expr],
    name: &str,
    value: impl Fn(Expr) -> Expr,
    derivative: impl Fn(Expr) -> Expr,
) -> Result<Vec<Expr>, MultibodyError> {
    let mut done: rustc_hash::FxHashMap<Expr, Expr> = rustc_hash::FxHashMap::default();
    for e in Expr::postorder(exprs) {
        let rebuilt = e.map_children(|c| done[&c])?;
        let new = match rebuilt.node() {
            Node::Undef(n, args) if &**n == name && args.len() == 1 => value(args[0]),
            Node::Deriv(n, args, orders) if &**n == name && args.len() == 1 && orders[..] == [1] => {
                derivative(args[0])
            }
            _ => rebuilt,
        };
        done.insert(e, new);
    }
    Ok(exprs.iter().map(|e| done[e]).collect())
}
