//! Rewriting derived equations as a whole: symbolic substitution of parameters
//! ([`Equations::substituted`], the paper's special cases such as `m2 = 0, s = 0`) and
//! simplification over the shared DAG ([`Equations::simplified`]).
//!
//! Every expression of the equations (V and its blocks, X, H, M, C, C p, F, Q and the
//! energies) is rewritten in one pass over one DAG, so that a subexpression shared between
//! entries is rewritten once and stays shared.

use poincare_cas::{Expr, Matrix, subs_all};

use crate::equations::Equations;

impl Equations {
    /// The equations with `pairs` substituted (`(m2, 0)`, `(s, 0)`; values or expressions)
    /// in every part. The coordinates and quasi-velocities are not substituted: a pair for one
    /// of them is refused by the caller, as the equations would no longer be in them.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// # use poincare_multibody::{Body, Joint, MultibodySystem, create_model_sim};
    /// let (m, l, g) = (Expr::symbol("m"), Expr::symbol("l"), Expr::symbol("g"));
    /// let j = Joint::revolute(1, [0, 0, 1].map(Expr::int), "a", "w").unwrap();
    /// let b = Body::rigid(1).mass(m).com([l, 0.into(), 0.into()]).build().unwrap();
    /// let sys = MultibodySystem::builder().joint(j).body(b).chain(&[(1, 1)]).gravity([0.into(), -g, 0.into()]).build().unwrap();
    /// let eq = create_model_sim(&sys).unwrap().substituted(&[(l, Expr::int(2))]);
    /// assert_eq!(eq.m[(0, 0)], 4 * m);
    /// ```
    pub fn substituted(&self, pairs: &[(Expr, Expr)]) -> Equations {
        self.rewritten(|all| subs_all(all, pairs))
    }

    /// The equations with every shared intermediate and every entry simplified once, bottom up
    /// ([`Expr::simplify_shared`]): rational functions in lowest terms with sin² + cos² = 1,
    /// each step size-limited and never larger than its input.
    pub fn simplified(&self) -> Equations {
        self.rewritten(Expr::simplify_shared)
    }

    /// Every expression of the equations through `f` at once (in a fixed order), put back.
    fn rewritten(&self, f: impl FnOnce(&[Expr]) -> Vec<Expr>) -> Equations {
        let matrices: Vec<&Matrix> = std::iter::once(&self.v)
            .chain(&self.v_blocks)
            .chain(self.x.values())
            .chain(self.h.values())
            .chain([&self.m, &self.c])
            .collect();
        let mut all: Vec<Expr> = matrices.iter().flat_map(|m| m.as_slice().iter().copied()).collect();
        all.extend(self.cp.iter().chain(&self.f).chain(&self.q_forces));
        all.extend([self.kinetic_energy, self.potential_energy, self.dissipation]);
        let out = f(&all);
        let mut next = out.into_iter();
        let mut take =
            |m: &Matrix| Matrix::from_fn(m.rows(), m.cols(), |_, _| next.next().expect("one per entry"));
        let v = take(&self.v);
        let v_blocks = self.v_blocks.iter().map(&mut take).collect();
        let x = self.x.iter().map(|(k, m)| (*k, take(m))).collect();
        let h = self.h.iter().map(|(k, m)| (*k, take(m))).collect();
        let (m, c) = (take(&self.m), take(&self.c));
        let mut vector =
            |n: usize| -> Vec<Expr> { (0..n).map(|_| next.next().expect("one per entry")).collect() };
        let cp = vector(self.cp.len());
        let f_terms = vector(self.f.len());
        let q_forces = vector(self.q_forces.len());
        let energies = vector(3);
        Equations {
            q: self.q.clone(),
            p: self.p.clone(),
            v_blocks,
            v,
            x,
            h,
            m,
            c,
            cp,
            f: f_terms,
            q_forces,
            kinetic_energy: energies[0],
            potential_energy: energies[1],
            dissipation: energies[2],
        }
    }
}
