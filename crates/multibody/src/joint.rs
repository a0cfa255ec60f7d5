//! Joints in the paper's terms: `{r, H, q, p}`, a sequence of simple joints with constant
//! 6×rⱼ joint maps (columns are `(ω; v)` twists in the outboard frame).

use poincare_cas::{Expr, Matrix};

use crate::error::MultibodyError;
use crate::simplify::{eval_finite, random_points};

/// A joint: `k` simple joints in series, `n = r₁ + … + r_k` degrees of freedom, coordinate
/// names `q` and quasi-velocity names `p`.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    pub(crate) number: u32,
    pub(crate) kind: String,
    pub(crate) r: Vec<usize>,
    pub(crate) h: Matrix,
    pub(crate) q: Vec<Expr>,
    pub(crate) p: Vec<Expr>,
    /// Rotor inertia reflected through the joint, one per quasi-velocity (zero when empty):
    /// it adds `½ Σ aᵢ pᵢ²` to the kinetic energy, `aᵢ` to the diagonal of M (MuJoCo's
    /// joint `armature`).
    pub(crate) armature: Vec<Expr>,
}

impl Joint {
    /// A joint from the paper's data `{r, H, q, p}` (kind `custom`).
    ///
    /// # Errors
    /// [`MultibodyError::JointMapRows`], [`MultibodyError::JointDimensions`],
    /// [`MultibodyError::JointMapRank`] or [`MultibodyError::BadName`].
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// # use poincare_multibody::Joint;
    /// let h = Matrix::column(&[0, 0, 1, 0, 0, 0].map(Expr::int));
    /// let j = Joint::new(2, vec![1], h, vec![Expr::symbol("delta")], vec![Expr::symbol("wdel")]).unwrap();
    /// assert_eq!(j.dof(), 1);
    /// ```
    pub fn new(
        number: u32,
        r: Vec<usize>,
        h: Matrix,
        q: Vec<Expr>,
        p: Vec<Expr>,
    ) -> Result<Joint, MultibodyError> {
        JointBuilder::new(number).r(r).h(h).q(q).p(p).build()
    }

    /// A builder for joint `number`.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// # use poincare_multibody::Joint;
    /// let rz = Matrix::column(&[0, 0, 1, 0, 0, 0].map(Expr::int));
    /// let ry = Matrix::column(&[0, 1, 0, 0, 0, 0].map(Expr::int));
    /// let j = Joint::builder(7).simple(rz).simple(ry).q_names(&["a", "b"]).p_names(&["wa", "wb"]).build().unwrap();
    /// assert_eq!(j.r(), &[1, 1]);
    /// ```
    pub fn builder(number: u32) -> JointBuilder {
        JointBuilder::new(number)
    }

    /// The joint number.
    pub fn number(&self) -> u32 {
        self.number
    }

    /// The kind that built it (`custom` for raw `H`).
    pub fn kind(&self) -> &str {
        &self.kind
    }

    /// Degrees of freedom of each simple joint.
    pub fn r(&self) -> &[usize] {
        &self.r
    }

    /// Total degrees of freedom.
    pub fn dof(&self) -> usize {
        self.q.len()
    }

    /// The joint with rotor inertias (armature) `a`, one per quasi-velocity: they add
    /// `½ Σ aᵢ pᵢ²` to the kinetic energy and `aᵢ` to the diagonal of the inertia matrix, as a
    /// motor's rotor seen through its gear does (MuJoCo's joint `armature`).
    ///
    /// # Errors
    /// [`MultibodyError::JointDimensions`] when `a` does not have one entry per quasi-velocity.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// # use poincare_multibody::Joint;
    /// let j = Joint::revolute(1, [0, 0, 1].map(Expr::int), "a", "w").unwrap();
    /// let j = j.with_armature(vec![Expr::float(0.01)]).unwrap();
    /// assert_eq!(j.armature(), [Expr::float(0.01)]);
    /// ```
    pub fn with_armature(mut self, a: Vec<Expr>) -> Result<Joint, MultibodyError> {
        if a.len() != self.dof() {
            return Err(MultibodyError::JointDimensions {
                joint: self.number,
                detail: format!("armature has {} entries for {} quasi-velocities", a.len(), self.dof()),
            });
        }
        self.armature = if a.iter().all(|e| e.is_zero()) { Vec::new() } else { a };
        Ok(self)
    }

    /// The rotor inertias, one per quasi-velocity (empty: none).
    pub fn armature(&self) -> &[Expr] {
        &self.armature
    }

    /// `H = [H₁ … H_k]`, 6 × n.
    pub fn h(&self) -> Matrix {
        self.h.clone()
    }

    /// Coordinate names.
    pub fn q(&self) -> &[Expr] {
        &self.q
    }

    /// Quasi-velocity names.
    pub fn p(&self) -> &[Expr] {
        &self.p
    }

    /// Column offsets of the simple joints: simple joint `j` owns columns `offsets[j]..offsets[j+1]`.
    pub(crate) fn offsets(&self) -> Vec<usize> {
        let mut o = vec![0];
        for r in &self.r {
            o.push(o[o.len() - 1] + r);
        }
        o
    }
}

/// Builds a [`Joint`]; `build()` checks shapes, ranks and names.
#[derive(Clone, Debug)]
#[must_use]
pub struct JointBuilder {
    number: u32,
    kind: String,
    r: Option<Vec<usize>>,
    blocks: Vec<Matrix>,
    h: Option<Matrix>,
    q: Vec<Expr>,
    p: Vec<Expr>,
}

impl JointBuilder {
    /// A builder for joint `number`, kind `custom`.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// # use poincare_multibody::JointBuilder;
    /// let h = Matrix::column(&[0, 0, 0, 1, 0, 0].map(Expr::int));
    /// let j = JointBuilder::new(1).simple(h).q_names(&["x"]).p_names(&["vx"]).build().unwrap();
    /// assert_eq!(j.kind(), "custom");
    /// ```
    pub fn new(number: u32) -> JointBuilder {
        JointBuilder {
            number,
            kind: "custom".into(),
            r: None,
            blocks: Vec::new(),
            h: None,
            q: Vec::new(),
            p: Vec::new(),
        }
    }

    /// The kind name recorded on the joint.
    pub fn kind(mut self, kind: &str) -> Self {
        self.kind = kind.into();
        self
    }

    /// Appends a simple joint with constant map `h` (6 × rⱼ).
    pub fn simple(mut self, h: Matrix) -> Self {
        self.blocks.push(h);
        self
    }

    /// The paper's `r` (used with [`JointBuilder::h`]).
    pub fn r(mut self, r: Vec<usize>) -> Self {
        self.r = Some(r);
        self
    }

    /// The paper's `H = [H₁ … H_k]` (used with [`JointBuilder::r`]).
    pub fn h(mut self, h: Matrix) -> Self {
        self.h = Some(h);
        self
    }

    /// Coordinates.
    pub fn q(mut self, q: Vec<Expr>) -> Self {
        self.q = q;
        self
    }

    /// Quasi-velocities.
    pub fn p(mut self, p: Vec<Expr>) -> Self {
        self.p = p;
        self
    }

    /// Coordinates by name.
    pub fn q_names(self, names: &[&str]) -> Self {
        let q = names.iter().map(|n| Expr::symbol(n)).collect();
        self.q(q)
    }

    /// Quasi-velocities by name.
    pub fn p_names(self, names: &[&str]) -> Self {
        let p = names.iter().map(|n| Expr::symbol(n)).collect();
        self.p(p)
    }

    /// Validates and builds.
    ///
    /// # Errors
    /// See [`Joint::new`].
    pub fn build(self) -> Result<Joint, MultibodyError> {
        let joint = self.number;
        let dims = |detail: String| MultibodyError::JointDimensions { joint, detail };
        let (r, h) = match (self.r, self.h) {
            (Some(r), Some(h)) => {
                if !self.blocks.is_empty() {
                    return Err(dims("give either r and H or simple joints, not both".into()));
                }
                (r, h)
            }
            (None, None) => {
                let r: Vec<usize> = self.blocks.iter().map(Matrix::cols).collect();
                if let Some(b) = self.blocks.iter().find(|b| b.rows() != 6) {
                    return Err(MultibodyError::JointMapRows { joint, rows: b.rows() });
                }
                let h = self.blocks.iter().try_fold(Matrix::zeros(6, 0), |acc, b| acc.hstack(b))?;
                (r, h)
            }
            _ => return Err(dims("r and H must be given together".into())),
        };
        if h.rows() != 6 {
            return Err(MultibodyError::JointMapRows { joint, rows: h.rows() });
        }
        let n: usize = r.iter().sum();
        if r.is_empty() || r.contains(&0) {
            return Err(dims(format!("r = {r:?} must list at least one simple joint, each with r >= 1")));
        }
        if n != h.cols() {
            return Err(dims(format!("r sums to {n} but H has {} columns", h.cols())));
        }
        if self.q.len() != n {
            return Err(dims(format!(
                "q has {} names but the joint has {n} degrees of freedom",
                self.q.len()
            )));
        }
        if self.p.len() != n {
            return Err(dims(format!(
                "p has {} names but the joint has {n} degrees of freedom",
                self.p.len()
            )));
        }
        check_names(&format!("joint {joint}"), &[&self.q, &self.p])?;
        let jt = Joint { number: joint, kind: self.kind, r, h, q: self.q, p: self.p, armature: Vec::new() };
        let offs = jt.offsets();
        for (k, w) in offs.windows(2).enumerate() {
            let block = jt.h.columns(w[0], w[1] - w[0])?;
            let rank = generic_rank(&block);
            if rank != block.cols() {
                return Err(MultibodyError::JointMapRank {
                    joint,
                    simple: k + 1,
                    rank,
                    expected: block.cols(),
                });
            }
        }
        Ok(jt)
    }
}

/// Every entry must be a symbol, and no symbol may repeat across the lists.
pub(crate) fn check_names(owner: &str, lists: &[&[Expr]]) -> Result<(), MultibodyError> {
    let mut seen = std::collections::BTreeSet::new();
    for e in lists.iter().flat_map(|l| l.iter()) {
        let bad =
            |why: &str| MultibodyError::BadName { owner: owner.into(), name: e.to_string(), why: why.into() };
        let Some(name) = e.as_symbol() else { return Err(bad("not a plain symbol")) };
        if !seen.insert(name) {
            return Err(bad("used twice"));
        }
    }
    Ok(())
}

/// Generic rank: the largest numeric rank at two random points (entries that do not evaluate
/// count as making the block rank deficient there).
pub(crate) fn generic_rank(m: &Matrix) -> usize {
    random_points(m.as_slice(), 2)
        .iter()
        .filter_map(|pt| eval_finite(m, pt))
        .map(|a| if a.nrows() == 0 || a.ncols() == 0 { 0 } else { a.rank(1e-9 * (1.0 + a.amax())) })
        .max()
        .unwrap_or(0)
}
