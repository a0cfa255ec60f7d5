//! A model file that uses the plugin's `helical` kind, loaded through poincare-multibody.

use helical_joint as _;
use poincare_cas::Expr;
use poincare_multibody::{SystemKinematics, create_model_sim, load_model};

fn sym(s: &str) -> Expr {
    Expr::symbol(s)
}

#[test]
fn screw_press_from_a_model_file() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/screw_press.toml");
    let (sys, params) = load_model(&path).unwrap();
    assert_eq!(params.len(), 5);
    assert_eq!(sys.joint(1).unwrap().kind(), "helical");
    let eq = create_model_sim(&sys).unwrap();
    let (h, m, j, g, phi) = (sym("h"), sym("m"), sym("J"), sym("g"), sym("phi"));
    // The nut turns by phi and rises by h·phi: kinetic energy ½ (J + m h²) w².
    assert_eq!(eq.m[(0, 0)], j + m * h.powi(2));
    // Lifting against gravity: F = m g h.
    assert_eq!(eq.f[0], g * h * m);
    assert_eq!(eq.cp[0], Expr::zero());
    assert_eq!(eq.q_forces[0], sym("tau"));
    let kin = SystemKinematics::new(&sys).unwrap();
    let x = kin.body_configuration(1).unwrap();
    assert_eq!(x[(2, 3)], h * phi);
    assert_eq!(x[(0, 0)], phi.cos());
}

#[test]
fn unknown_kind_error_lists_helical() {
    let text = "[[joints]]\nnumber = 1\nkind = \"screw\"\nq = [\"a\"]\np = [\"w\"]\n[[bodies]]\nnumber = 1\n[tree]\nchains = [[[1, 1]]]\n";
    let e = poincare_multibody::parse_model(text).unwrap_err();
    assert!(e.to_string().contains("helical"), "{e}");
    assert_eq!(e.line(), Some(1));
}
