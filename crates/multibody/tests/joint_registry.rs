//! The joint-kind registry with a name registered twice in this test binary: the name is
//! refused naming both registrants, the other kinds stay usable.

use poincare_cas::{Expr, Matrix};
use poincare_multibody::{
    Joint, JointBuilder, JointKind, JointParams, MultibodyError, joint_kind, known_joint_kinds,
    register_joint_kind,
};

/// A revolute joint about z under a name another registration also claims.
struct Twin(&'static str);

impl JointKind for Twin {
    fn name(&self) -> &'static str {
        self.0
    }
    fn build(&self, p: &JointParams) -> Result<Joint, MultibodyError> {
        let h = Matrix::column(&[0, 0, 1, 0, 0, 0].map(Expr::int));
        JointBuilder::new(p.number).kind(self.name()).simple(h).q(p.q.clone()).p(p.p.clone()).build()
    }
}

register_joint_kind!(Twin("twin"));
register_joint_kind!(Twin("twin"));

#[test]
fn a_duplicate_kind_names_both_registrants() {
    let Err(MultibodyError::DuplicateJointKind { name, registrants }) = joint_kind("twin", 1) else {
        panic!("expected a duplicate error");
    };
    let [first, second] = *registrants;
    assert_eq!(name, "twin");
    assert_eq!((first.module, second.module), ("joint_registry", "joint_registry"));
    assert!(first.file.ends_with("joint_registry.rs") && first.line < second.line, "{first} {second}");
    let text = MultibodyError::DuplicateJointKind { name, registrants }.to_string();
    assert!(text.contains(&format!("joint_registry.rs:{}", first.line)), "{text}");
}

#[test]
fn the_other_kinds_stay_usable_and_unknown_names_list_them() {
    let kind = joint_kind("revolute", 1).unwrap();
    let params = JointParams::new(1, &["a"], &["wa"]).with_vector("axis", &[0, 0, 1].map(Expr::int));
    assert_eq!(kind.build(&params).unwrap().kind(), "revolute");
    let Err(MultibodyError::UnknownJointKind { known, .. }) = joint_kind("nope", 3) else { panic!() };
    let listed: Vec<&str> = known.split(", ").collect();
    assert_eq!(listed, known_joint_kinds());
    assert!(listed.contains(&"twin") && listed.contains(&"revolute"), "{known}");
}
