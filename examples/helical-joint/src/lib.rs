//! A helical (screw) joint for `poincare-multibody`, written the way a third-party crate adds a
//! joint kind: implement [`JointKind`] and register it with
//! [`poincare_multibody::register_joint_kind!`] (the name is [`JointKind::name`], written once).
//!
//! Model files then use it by name:
//!
//! ```toml
//! [[joints]]
//! number = 1
//! kind = "helical"
//! axis = [0, 0, 1]      # optional, default z
//! pitch = "h"           # advance per radian
//! q = ["phi"]
//! p = ["wphi"]
//! ```
//!
//! The final program must reference this crate (`use helical_joint as _;`) or the linker may
//! drop the registration.
//!
//! ```
//! use helical_joint as _;
//! assert!(poincare_multibody::known_joint_kinds().contains(&"helical"));
//! ```

use poincare_cas::{Expr, Matrix};
use poincare_multibody::{Joint, JointBuilder, JointKind, JointParams, MultibodyError};

/// Rotation about `axis` coupled with translation `pitch` per radian along it: the single
/// H column is `(axis; pitch·axis)`.
pub struct Helical;

impl JointKind for Helical {
    fn name(&self) -> &'static str {
        "helical"
    }

    fn build(&self, p: &JointParams) -> Result<Joint, MultibodyError> {
        p.only(self.name(), &["axis", "pitch"])?;
        let axis = p.vector_or(self.name(), "axis", &[Expr::zero(), Expr::zero(), Expr::one()])?;
        let pitch = p.scalar(self.name(), "pitch")?;
        let col: Vec<Expr> = axis.iter().copied().chain(axis.iter().map(|a| *a * pitch)).collect();
        JointBuilder::new(p.number)
            .kind(self.name())
            .simple(Matrix::column(&col))
            .q(p.q.clone())
            .p(p.p.clone())
            .build()
    }
}

poincare_multibody::register_joint_kind!(Helical);

/// A helical joint for Rust users.
///
/// # Errors
/// Bad names (the axis and pitch are taken as given).
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// let j = helical_joint::helical(1, [0, 0, 1].map(Expr::int), Expr::symbol("h"), "phi", "w").unwrap();
/// assert_eq!(j.kind(), "helical");
/// ```
pub fn helical(number: u32, axis: [Expr; 3], pitch: Expr, q: &str, p: &str) -> Result<Joint, MultibodyError> {
    Helical
        .build(&JointParams::new(number, &[q], &[p]).with_vector("axis", &axis).with_scalar("pitch", pitch))
}
