//! Bodies in the paper's terms. A rigid body is `{com, outboard joints, m, inertia about com}`;
//! a flexible body is `{Ccom, outboard C matrices, m, {M(x), B, K}, x, v}` with the com and the
//! outboard frames affine in the deformation coordinates x. Quantities are in the body frame,
//! whose origin is the inboard joint.

use poincare_cas::fixed::{Mat3, Vec3};
use poincare_cas::{Expr, Matrix};

use crate::error::MultibodyError;
use crate::joint::check_names;
use crate::simplify::{is_identically_zero, simplify};

/// An outboard joint or terminal node of a body: its number, and where its frame sits.
///
/// The location is `C_loc · [1; x]` and the frame's orientation is `R₀ (I + θ̂)` with the small
/// rotation `θ = C_rot · [1; x]` (zero on rigid bodies), as the paper's affine joint frames.
#[derive(Clone, Debug, PartialEq)]
pub struct Outboard {
    pub(crate) number: u32,
    pub(crate) loc: Matrix,
    pub(crate) rot: Matrix,
    pub(crate) orientation: Option<Mat3>,
}

impl Outboard {
    /// The joint or node number.
    pub fn number(&self) -> u32 {
        self.number
    }

    /// `C_loc`, 3 × (1+n): location = `C_loc · [1; x]` (a 3×1 column on rigid bodies).
    pub fn location(&self) -> Matrix {
        self.loc.clone()
    }

    /// `C_rot`, 3 × (1+n): small rotation θ = `C_rot · [1; x]` (zero on rigid bodies).
    pub fn small_rotation(&self) -> Matrix {
        self.rot.clone()
    }

    /// The constant orientation `R₀`, if given.
    pub fn orientation(&self) -> Option<[[Expr; 3]; 3]> {
        self.orientation
    }
}

/// What differs between rigid and flexible bodies.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum BodyKind {
    Rigid { com: Vec3, inertia: Mat3 },
    Flexible { c_com: Matrix, m: Matrix, b: Matrix, k: Matrix, x: Vec<Expr>, v: Vec<Expr> },
}

/// A rigid or flexible body.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    pub(crate) number: u32,
    pub(crate) mass: Expr,
    pub(crate) outboard: Vec<Outboard>,
    pub(crate) kind: BodyKind,
}

impl Body {
    /// A builder for rigid body `number`.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// # use poincare_multibody::Body;
    /// let a = Expr::symbol("a");
    /// let b = Body::rigid(1).mass(Expr::symbol("m1")).outboard(2, [a, 0.into(), 0.into()]).build().unwrap();
    /// assert_eq!(b.number(), 1);
    /// ```
    pub fn rigid(number: u32) -> RigidBodyBuilder {
        RigidBodyBuilder {
            number,
            com: [Expr::zero(); 3],
            mass: Expr::zero(),
            inertia: [[Expr::zero(); 3]; 3],
            outboard: Vec::new(),
        }
    }

    /// A builder for flexible body `number` with deformation coordinates `x` and their rates `v`.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// # use poincare_multibody::Body;
    /// let k = Matrix::diagonal(&[Expr::symbol("k1")]);
    /// let b = Body::flexible(1, &["x1"], &["v1"]).mass(Expr::symbol("m")).stiffness(k).build().unwrap();
    /// assert_eq!(b.deformation_dof(), 1);
    /// ```
    pub fn flexible(number: u32, x: &[&str], v: &[&str]) -> FlexibleBodyBuilder {
        let n = x.len();
        FlexibleBodyBuilder {
            number,
            x: x.iter().map(|s| Expr::symbol(s)).collect(),
            v: v.iter().map(|s| Expr::symbol(s)).collect(),
            mass: Expr::zero(),
            c_com: Matrix::zeros(3, n + 1),
            m: Matrix::zeros(6 + n, 6 + n),
            b: Matrix::zeros(n, n),
            k: Matrix::zeros(n, n),
            outboard: Vec::new(),
        }
    }

    /// The body number.
    pub fn number(&self) -> u32 {
        self.number
    }

    /// The mass.
    pub fn mass(&self) -> Expr {
        self.mass
    }

    /// Centre of mass and inertia about it, for a rigid body.
    pub fn rigid_data(&self) -> Option<([Expr; 3], [[Expr; 3]; 3])> {
        match &self.kind {
            BodyKind::Rigid { com, inertia } => Some((*com, *inertia)),
            BodyKind::Flexible { .. } => None,
        }
    }

    /// `(Ccom, M(x), B, K)` for a flexible body.
    pub fn flexible_data(&self) -> Option<(Matrix, Matrix, Matrix, Matrix)> {
        match &self.kind {
            BodyKind::Rigid { .. } => None,
            BodyKind::Flexible { c_com, m, b, k, .. } => {
                Some((c_com.clone(), m.clone(), b.clone(), k.clone()))
            }
        }
    }

    /// Outboard joints and terminal nodes.
    pub fn outboard(&self) -> &[Outboard] {
        &self.outboard
    }

    /// Number of deformation coordinates (0 for a rigid body).
    pub fn deformation_dof(&self) -> usize {
        match &self.kind {
            BodyKind::Rigid { .. } => 0,
            BodyKind::Flexible { x, .. } => x.len(),
        }
    }

    /// Deformation coordinates and rates (empty for a rigid body).
    pub fn deformation(&self) -> (&[Expr], &[Expr]) {
        match &self.kind {
            BodyKind::Rigid { .. } => (&[], &[]),
            BodyKind::Flexible { x, v, .. } => (x, v),
        }
    }

    /// The outboard entry with this number.
    pub(crate) fn find_outboard(&self, number: u32) -> Option<&Outboard> {
        self.outboard.iter().find(|o| o.number == number)
    }

    /// `[1; x]`, the affine argument of the C matrices.
    pub(crate) fn affine_arg(&self) -> Vec<Expr> {
        std::iter::once(Expr::one()).chain(self.deformation().0.iter().copied()).collect()
    }

    /// The com in the body frame as a function of x.
    pub(crate) fn com(&self) -> Vec3 {
        match &self.kind {
            BodyKind::Rigid { com, .. } => *com,
            BodyKind::Flexible { c_com, .. } => {
                // Ccom is 3 × (1+n), checked when the body was built.
                let arg = self.affine_arg();
                std::array::from_fn(|i| {
                    let row = c_com.row_vec(i).unwrap_or_default();
                    Expr::add_all(row.iter().zip(&arg).map(|(c, a)| *c * *a))
                })
            }
        }
    }
}

fn check_symmetric(body: u32, what: &'static str, m: &Matrix) -> Result<(), MultibodyError> {
    for i in 0..m.rows() {
        for j in i + 1..m.cols() {
            let d = simplify(m[(i, j)] - m[(j, i)]);
            if !d.is_zero() && !is_identically_zero(d) {
                return Err(MultibodyError::NotSymmetric { body, what, i, j });
            }
        }
    }
    Ok(())
}

fn check_shape(body: u32, what: &str, m: &Matrix, rows: usize, cols: usize) -> Result<(), MultibodyError> {
    if m.shape() == (rows, cols) {
        Ok(())
    } else {
        Err(MultibodyError::BodyData {
            body,
            detail: format!("{what} must be {rows}x{cols}, it is {}x{}", m.rows(), m.cols()),
        })
    }
}

fn check_unique_outboard(body: u32, out: &[Outboard]) -> Result<(), MultibodyError> {
    let mut seen = std::collections::BTreeSet::new();
    match out.iter().find(|o| !seen.insert(o.number)) {
        Some(o) => Err(MultibodyError::BodyData {
            body,
            detail: format!("outboard entry {} is listed twice", o.number),
        }),
        None => Ok(()),
    }
}

/// Builds a rigid [`Body`]; `build()` checks that the inertia is symmetric.
#[derive(Clone, Debug)]
#[must_use]
pub struct RigidBodyBuilder {
    number: u32,
    com: Vec3,
    mass: Expr,
    inertia: Mat3,
    outboard: Vec<Outboard>,
}

impl RigidBodyBuilder {
    /// Centre of mass in the body frame.
    pub fn com(mut self, com: [Expr; 3]) -> Self {
        self.com = com;
        self
    }

    /// Mass.
    pub fn mass(mut self, m: Expr) -> Self {
        self.mass = m;
        self
    }

    /// Inertia tensor about the com, in body axes.
    pub fn inertia(mut self, i: [[Expr; 3]; 3]) -> Self {
        self.inertia = i;
        self
    }

    /// Diagonal inertia about the com.
    pub fn inertia_diag(self, d: [Expr; 3]) -> Self {
        let z = Expr::zero();
        self.inertia([[d[0], z, z], [z, d[1], z], [z, z, d[2]]])
    }

    /// An outboard joint (or terminal node) at `location`, axes parallel to the body's.
    pub fn outboard(self, number: u32, location: [Expr; 3]) -> Self {
        self.outboard_oriented(number, location, None)
    }

    /// An outboard joint (or terminal node) at `location` with rotation `orientation`
    /// (columns are the joint frame's axes in body coordinates).
    pub fn outboard_oriented(
        mut self,
        number: u32,
        location: [Expr; 3],
        orientation: Option<[[Expr; 3]; 3]>,
    ) -> Self {
        self.outboard.push(Outboard {
            number,
            loc: Matrix::column(&location),
            rot: Matrix::zeros(3, 1),
            orientation,
        });
        self
    }

    /// Validates and builds.
    ///
    /// # Errors
    /// [`MultibodyError::NotSymmetric`] or a repeated outboard number.
    pub fn build(self) -> Result<Body, MultibodyError> {
        let i = Matrix::from_fn(3, 3, |r, c| self.inertia[r][c]);
        check_symmetric(self.number, "inertia", &i)?;
        check_unique_outboard(self.number, &self.outboard)?;
        Ok(Body {
            number: self.number,
            mass: self.mass,
            outboard: self.outboard,
            kind: BodyKind::Rigid { com: self.com, inertia: self.inertia },
        })
    }
}

/// Builds a flexible [`Body`]; `build()` checks shapes and symmetry.
#[derive(Clone, Debug)]
#[must_use]
pub struct FlexibleBodyBuilder {
    number: u32,
    x: Vec<Expr>,
    v: Vec<Expr>,
    mass: Expr,
    c_com: Matrix,
    m: Matrix,
    b: Matrix,
    k: Matrix,
    outboard: Vec<(u32, Matrix, Option<Mat3>)>,
}

impl FlexibleBodyBuilder {
    /// Mass (used for the gravitational potential).
    pub fn mass(mut self, m: Expr) -> Self {
        self.mass = m;
        self
    }

    /// `Ccom`, 3 × (1+n): com = Ccom · [1; x].
    pub fn c_com(mut self, c: Matrix) -> Self {
        self.c_com = c;
        self
    }

    /// `M(x)`, (6+n) × (6+n): kinetic energy ½ uᵀ M(x) u with u = (ω; v; x'), ω and v the
    /// body frame's twist.
    pub fn mass_matrix(mut self, m: Matrix) -> Self {
        self.m = m;
        self
    }

    /// `B`, n × n: dissipation ½ x'ᵀ B x'.
    pub fn damping(mut self, b: Matrix) -> Self {
        self.b = b;
        self
    }

    /// `K`, n × n: strain energy ½ xᵀ K x.
    pub fn stiffness(mut self, k: Matrix) -> Self {
        self.k = k;
        self
    }

    /// An outboard joint (or terminal node) with `C`, 6 × (1+n): rows 1–3 the small rotation θ,
    /// rows 4–6 the location, both `C · [1; x]`.
    pub fn outboard(self, number: u32, c: Matrix) -> Self {
        self.outboard_oriented(number, c, None)
    }

    /// As [`FlexibleBodyBuilder::outboard`] with a constant orientation `R₀` before the small rotation.
    pub fn outboard_oriented(mut self, number: u32, c: Matrix, orientation: Option<[[Expr; 3]; 3]>) -> Self {
        self.outboard.push((number, c, orientation));
        self
    }

    /// Validates and builds.
    ///
    /// # Errors
    /// [`MultibodyError::BodyData`] for shapes and names, [`MultibodyError::NotSymmetric`].
    pub fn build(self) -> Result<Body, MultibodyError> {
        let (body, n) = (self.number, self.x.len());
        if self.v.len() != n {
            return Err(MultibodyError::BodyData {
                body,
                detail: format!("x has {n} names but v has {}", self.v.len()),
            });
        }
        check_names(&format!("body {body}"), &[&self.x, &self.v])?;
        check_shape(body, "Ccom", &self.c_com, 3, n + 1)?;
        check_shape(body, "M", &self.m, 6 + n, 6 + n)?;
        check_shape(body, "B", &self.b, n, n)?;
        check_shape(body, "K", &self.k, n, n)?;
        let (m, b, k) = (self.m, self.b, self.k);
        check_symmetric(body, "M", &m)?;
        check_symmetric(body, "B", &b)?;
        check_symmetric(body, "K", &k)?;
        let mut outboard = Vec::new();
        for (number, c, orientation) in self.outboard {
            check_shape(body, &format!("C of outboard entry {number}"), &c, 6, n + 1)?;
            outboard.push(Outboard {
                number,
                rot: Matrix::from_fn(3, n + 1, |i, j| c[(i, j)]),
                loc: Matrix::from_fn(3, n + 1, |i, j| c[(i + 3, j)]),
                orientation,
            });
        }
        check_unique_outboard(body, &outboard)?;
        Ok(Body {
            number: body,
            mass: self.mass,
            outboard,
            kind: BodyKind::Flexible { c_com: self.c_com, m, b, k, x: self.x, v: self.v },
        })
    }
}
