//! The built-in joint kinds: `revolute`, `prismatic`, `cylindrical`, `universal`, `planar`,
//! `spherical`, `free` and `custom` (the paper's raw `{r, H, q, p}`).
//!
//! Column order of `H` is the order of `q` and `p`. Axes are 3-vectors in the joint's inboard
//! frame at q = 0, normalized (so q is an angle or a length); a symbolic axis whose norm is
//! identically one (such as the paper's `(−s, 0, 1)/√(1+s²)`) is kept as given and gives plain
//! `sin`/`cos` rotations.

use poincare_cas::fixed::Vec3;
use poincare_cas::{Expr, Matrix};

use crate::error::MultibodyError;
use crate::joint::{Joint, JointBuilder};
use crate::joint_kind::{JointKind, JointParams};
use crate::simplify::{is_identically_zero, simplify};

fn unit(i: usize) -> Vec3 {
    std::array::from_fn(|k| if k == i { Expr::one() } else { Expr::zero() })
}

/// The map H of a simple joint that turns about the 3-vectors `rotations` and slides along
/// the 3-vectors `translations`: columns `(axis; 0)` for the rotations, then `(0; axis)` for the
/// translations.
fn motion_map<A: AsRef<[Expr]>>(rotations: &[A], translations: &[A]) -> Matrix {
    let r = rotations.len();
    Matrix::from_fn(6, r + translations.len(), |i, j| match (i < 3, j < r) {
        (true, true) => rotations[j].as_ref()[i],
        (false, false) => translations[j - r].as_ref()[i - 3],
        _ => Expr::zero(),
    })
}

/// `axis / |axis|` (unchanged when its norm is identically one); a zero axis is an error.
fn normalized(p: &JointParams, kind: &str, name: &str, axis: Vec<Expr>) -> Result<Vec<Expr>, MultibodyError> {
    let n2 = simplify(Expr::add_all(axis.iter().map(|a| a.powi(2))));
    if is_identically_zero(n2) {
        return Err(p.error(kind, name, "the axis is zero"));
    }
    if n2.is_one() || is_identically_zero(n2 - 1) {
        return Ok(axis);
    }
    let n = n2.sqrt();
    Ok(axis.iter().map(|a| *a / n).collect())
}

/// Refuses parallel axes `a`, `b` (named `na`, `nb`), whose joint would have one degree of
/// freedom fewer than its coordinates: a singular mass matrix everywhere.
fn independent(
    p: &JointParams,
    kind: &str,
    (na, a): (&str, &[Expr]),
    (nb, b): (&str, &[Expr]),
) -> Result<(), MultibodyError> {
    let cross = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    let n2 = simplify(Expr::add_all(cross.iter().map(|c| c.powi(2))));
    if is_identically_zero(n2) {
        return Err(p.error(kind, nb, format!("`{na}` and `{nb}` are parallel")));
    }
    Ok(())
}

fn builder(p: &JointParams, kind: &str) -> JointBuilder {
    JointBuilder::new(p.number).kind(kind).q(p.q.clone()).p(p.p.clone())
}

/// Rotation about `axis` (default z).
struct Revolute;
impl JointKind for Revolute {
    fn name(&self) -> &'static str {
        "revolute"
    }
    fn build(&self, p: &JointParams) -> Result<Joint, MultibodyError> {
        p.only(self.name(), &["axis"])?;
        let axis = normalized(p, self.name(), "axis", p.vector_or(self.name(), "axis", &unit(2))?)?;
        builder(p, self.name()).simple(motion_map(&[axis], &[])).build()
    }
}

/// Translation along `axis` (default x).
struct Prismatic;
impl JointKind for Prismatic {
    fn name(&self) -> &'static str {
        "prismatic"
    }
    fn build(&self, p: &JointParams) -> Result<Joint, MultibodyError> {
        p.only(self.name(), &["axis"])?;
        let axis = normalized(p, self.name(), "axis", p.vector_or(self.name(), "axis", &unit(0))?)?;
        builder(p, self.name()).simple(motion_map(&[], &[axis])).build()
    }
}

/// Rotation about and translation along one `axis` (default z); q = (angle, displacement).
struct Cylindrical;
impl JointKind for Cylindrical {
    fn name(&self) -> &'static str {
        "cylindrical"
    }
    fn build(&self, p: &JointParams) -> Result<Joint, MultibodyError> {
        p.only(self.name(), &["axis"])?;
        let axis = normalized(p, self.name(), "axis", p.vector_or(self.name(), "axis", &unit(2))?)?;
        builder(p, self.name()).simple(motion_map(&[&axis], &[&axis])).build()
    }
}

/// Two revolutes in series, about `axis1` (default x) then `axis2` (default y): a compound
/// joint, since the second axis turns with the first.
struct Universal;
impl JointKind for Universal {
    fn name(&self) -> &'static str {
        "universal"
    }
    fn build(&self, p: &JointParams) -> Result<Joint, MultibodyError> {
        p.only(self.name(), &["axis1", "axis2"])?;
        let a1 = normalized(p, self.name(), "axis1", p.vector_or(self.name(), "axis1", &unit(0))?)?;
        let a2 = normalized(p, self.name(), "axis2", p.vector_or(self.name(), "axis2", &unit(1))?)?;
        independent(p, self.name(), ("axis1", &a1), ("axis2", &a2))?;
        builder(p, self.name()).simple(motion_map(&[a1], &[])).simple(motion_map(&[a2], &[])).build()
    }
}

/// Rotation about `normal` (default z) and translations along `u`, `w` (default x, y): the
/// paper's vehicle joint, q = (angle, u, w), p = (ω, v_u, v_w) with v in the outboard frame.
struct Planar;
impl JointKind for Planar {
    fn name(&self) -> &'static str {
        "planar"
    }
    fn build(&self, p: &JointParams) -> Result<Joint, MultibodyError> {
        p.only(self.name(), &["normal", "u", "w"])?;
        let n = normalized(p, self.name(), "normal", p.vector_or(self.name(), "normal", &unit(2))?)?;
        let u = normalized(p, self.name(), "u", p.vector_or(self.name(), "u", &unit(0))?)?;
        let w = normalized(p, self.name(), "w", p.vector_or(self.name(), "w", &unit(1))?)?;
        independent(p, self.name(), ("u", &u), ("w", &w))?;
        builder(p, self.name()).simple(motion_map(&[n], &[u, w])).build()
    }
}

/// The three body axes of an Euler `sequence` word such as `"zyx"`.
fn euler_axes(p: &JointParams, kind: &str) -> Result<[Vec3; 3], MultibodyError> {
    let seq = p.word_or(kind, "sequence", "xyz")?;
    let axes: Option<Vec<usize>> = seq.chars().map(|c| "xyz".find(c.to_ascii_lowercase())).collect();
    match axes {
        Some(a) if a.len() == 3 && a[0] != a[1] && a[1] != a[2] => Ok([unit(a[0]), unit(a[1]), unit(a[2])]),
        _ => Err(p.error(
            kind,
            "sequence",
            format!("`{seq}` is not an Euler sequence of x, y, z (such as xyz or zxz)"),
        )),
    }
}

/// Euler angles (body-fixed `sequence`, default `xyz`) as q; the body angular velocity
/// components along the sequence's axes as p, so V(q) is the inverse Euler-rate matrix.
struct Spherical;
impl JointKind for Spherical {
    fn name(&self) -> &'static str {
        "spherical"
    }
    fn build(&self, p: &JointParams) -> Result<Joint, MultibodyError> {
        p.only(self.name(), &["sequence"])?;
        builder(p, self.name()).simple(motion_map(&euler_axes(p, self.name())?, &[])).build()
    }
}

/// Six degrees of freedom: q = (three Euler angles of `sequence`, x, y, z in the inboard
/// frame), p = (body angular velocity, body linear velocity).
struct Free;
impl JointKind for Free {
    fn name(&self) -> &'static str {
        "free"
    }
    fn build(&self, p: &JointParams) -> Result<Joint, MultibodyError> {
        p.only(self.name(), &["sequence"])?;
        let body_axes = [unit(0), unit(1), unit(2)];
        builder(p, self.name()).simple(motion_map(&euler_axes(p, self.name())?, &body_axes)).build()
    }
}

/// The paper's raw data: `r` (list of simple-joint sizes) and `H` (6 rows).
struct Custom;
impl JointKind for Custom {
    fn name(&self) -> &'static str {
        "custom"
    }
    fn build(&self, p: &JointParams) -> Result<Joint, MultibodyError> {
        p.only(self.name(), &["r", "H"])?;
        let h = p.matrix(self.name(), "H")?;
        let r = match p.values.get("r") {
            Some(_) => p
                .vector(self.name(), "r", vector_len(p, "r"))?
                .iter()
                .map(|e| e.as_number().and_then(|n| n.as_i64()).and_then(|k| usize::try_from(k).ok()))
                .collect::<Option<Vec<usize>>>()
                .ok_or_else(|| p.error(self.name(), "r", "expected a list of positive integers"))?,
            None => vec![h.cols()],
        };
        builder(p, self.name()).r(r).h(h).build()
    }
}

fn vector_len(p: &JointParams, name: &str) -> usize {
    match p.values.get(name) {
        Some(crate::joint_kind::ParamValue::Vector(v)) => v.len(),
        _ => 0,
    }
}

crate::register_joint_kind!(Revolute);
crate::register_joint_kind!(Prismatic);
crate::register_joint_kind!(Cylindrical);
crate::register_joint_kind!(Universal);
crate::register_joint_kind!(Planar);
crate::register_joint_kind!(Spherical);
crate::register_joint_kind!(Free);
crate::register_joint_kind!(Custom);

/// Convenience constructors for the built-in kinds, for Rust users.
impl Joint {
    /// A revolute joint about `axis`.
    ///
    /// # Errors
    /// Bad names or a zero axis.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// # use poincare_multibody::Joint;
    /// let j = Joint::revolute(2, [0, 0, 1].map(Expr::int), "delta", "wdel").unwrap();
    /// assert_eq!(j.kind(), "revolute");
    /// ```
    pub fn revolute(number: u32, axis: [Expr; 3], q: &str, p: &str) -> Result<Joint, MultibodyError> {
        Revolute.build(&JointParams::new(number, &[q], &[p]).with_vector("axis", &axis))
    }

    /// A prismatic joint along `axis`.
    ///
    /// # Errors
    /// Bad names or a zero axis.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// # use poincare_multibody::Joint;
    /// let j = Joint::prismatic(1, [0, 0, 1].map(Expr::int), "z", "vz").unwrap();
    /// assert_eq!(j.dof(), 1);
    /// ```
    pub fn prismatic(number: u32, axis: [Expr; 3], q: &str, p: &str) -> Result<Joint, MultibodyError> {
        Prismatic.build(&JointParams::new(number, &[q], &[p]).with_vector("axis", &axis))
    }

    /// A spherical joint with Euler angles of `sequence` (such as `"xyz"`).
    ///
    /// # Errors
    /// Bad names or sequence.
    ///
    /// # Example
    /// ```
    /// # use poincare_multibody::Joint;
    /// let j = Joint::spherical(1, "zyx", ["psi", "th", "phi"], ["wz", "wy", "wx"]).unwrap();
    /// assert_eq!(j.dof(), 3);
    /// ```
    pub fn spherical(
        number: u32,
        sequence: &str,
        q: [&str; 3],
        p: [&str; 3],
    ) -> Result<Joint, MultibodyError> {
        Spherical.build(&JointParams::new(number, &q, &p).with_word("sequence", sequence))
    }
}
