//! Control systems derived from multibody equations (`system_from_dynamics`): the paper's
//! steering vehicle built from `crates/multibody/models/steering_vehicle.toml` has vector
//! relative degree (1, 1), three-dimensional zero dynamics whose linearization equals the
//! paper's matrix and the one of the hand-written model, and for a = b the eigenvalues
//! −2κ/(m1 Vd) and ±√(aκ/Izz); the right-hand sides agree with the hand-written model at random
//! points; the errors name what is wrong.

use std::path::PathBuf;

use approx::assert_relative_eq;
use poincare_cas::{Expr, eval_all};
use poincare_multibody::{Body, Joint, MultibodySystem, create_model_sim};
use poincare_nlcontrol::models::vehicle;
use poincare_nlcontrol::{
    DynamicsSpec, Generic, NlError, System, SystemFile, eigenvalues, local_zero_dynamics,
    system_from_dynamics, system_from_model_file,
};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rustc_hash::FxHashMap;

use crate::vehicle_support;
use vehicle_support::{options, params, sym};

fn model_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../multibody/models/steering_vehicle.toml")
}

fn derived() -> System {
    system_from_model_file(&model_path(), &vehicle::dynamics_spec(true)).unwrap()
}

#[test]
fn derived_vehicle_has_the_hand_written_states_and_right_hand_side() {
    let sys = derived();
    let hand = vehicle::system(true).unwrap();
    assert_eq!(sys.x(), hand.x());
    assert_eq!(sys.u(), hand.u());
    let mut rng = StdRng::seed_from_u64(7);
    for _ in 0..5 {
        let mut vals: FxHashMap<Expr, f64> =
            params(rng.random_range(0.5..2.0), rng.random_range(0.5..2.0)).into_iter().collect();
        for name in ["T", "F", "g", "R", "Jxx", "Jyy", "Ixx", "Iyy"] {
            vals.insert(sym(name), rng.random_range(0.5..2.0));
        }
        for name in ["delta", "wth", "vy", "wdel"] {
            vals.insert(sym(name), rng.random_range(-0.3..0.3));
        }
        vals.insert(sym("vx"), rng.random_range(2.0..4.0));
        let ours = eval_all(&sys.rhs(), &vals).unwrap();
        let theirs = eval_all(&hand.rhs(), &vals).unwrap();
        for (i, (a, b)) in ours.iter().zip(&theirs).enumerate() {
            assert_relative_eq!(*a, *b, epsilon = 1e-9, max_relative = 1e-9);
            assert!(a.is_finite(), "row {i}");
        }
    }
}

#[test]
fn derived_vehicle_relative_degree_and_zero_dynamics_dimension() {
    let g = Generic::default();
    let sys = derived();
    assert_eq!(sys.vector_relative_degree(&g).degrees, vec![Some(1), Some(1)]);
    let curved = system_from_model_file(&model_path(), &vehicle::dynamics_spec(false)).unwrap();
    assert_eq!(curved.vector_relative_degree(&g).degrees, vec![Some(1), Some(1)]);
    let lz = local_zero_dynamics(&sys, &options(1), &g).unwrap();
    assert_eq!(lz.w.len(), 3);
}

#[test]
fn derived_linear_zero_dynamics_equal_the_paper_and_the_hand_written_model() {
    let g = Generic::default();
    let ours = local_zero_dynamics(&derived(), &options(1), &g).unwrap();
    let hand = local_zero_dynamics(&vehicle::system(true).unwrap(), &options(1), &g).unwrap();
    for (a, b) in [(1.2, 1.5), (1.4, 1.1)] {
        let vals = params(a, b);
        let lin = ours.linear.eval_nalgebra(&vals).unwrap();
        let lin_hand = hand.linear.eval_nalgebra(&vals).unwrap();
        let (k, m1, izz, vd) = (4.0e4, 1200.0, 0.8, 20.0);
        let paper = [
            [0.0, 1.0, 0.0],
            [k * a / izz, 0.0, k * (b - a) / (izz * vd)],
            [k / m1, 0.0, -2.0 * k / (m1 * vd)],
        ];
        for i in 0..3 {
            for j in 0..3 {
                assert_relative_eq!(lin[(i, j)], paper[i][j], epsilon = 1e-9, max_relative = 1e-9);
                assert_relative_eq!(lin[(i, j)], lin_hand[(i, j)], epsilon = 1e-9, max_relative = 1e-9);
            }
        }
    }
}

#[test]
fn derived_eigenvalues_for_equal_axle_distances() {
    let lz = local_zero_dynamics(&derived(), &options(1), &Generic::default()).unwrap();
    let a = 1.3;
    let lin = lz.linear.eval_nalgebra(&params(a, a)).unwrap();
    let ev = eigenvalues(&lin);
    let (k, m1, izz, vd) = (4.0e4, 1200.0, 0.8, 20.0);
    let mut expected = [-(a * k / izz).sqrt(), -2.0 * k / (m1 * vd), (a * k / izz).sqrt()];
    expected.sort_by(f64::total_cmp);
    // `eigenvalues` sorts by real part.
    for (e, x) in ev.iter().zip(expected) {
        assert_relative_eq!(e.re, x, max_relative = 1e-9);
        assert!(e.im.abs() < 1e-9);
    }
}

#[test]
fn system_file_pointing_at_a_dynamics_model() {
    let dir = std::env::temp_dir().join(format!("poincare-from-dynamics-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(model_path(), dir.join("vehicle.toml")).unwrap();
    let text = r#"
dynamics = "vehicle.toml"
inputs = ["T", "F"]
outputs = ["speed", "yaw"]
h = ["vx^2 + vy^2 - Vd^2", "wth"]
ignore = ["theta", "x", "y"]
eta = ["delta", "wdel", "vy"]
[substitutions]
m2 = 0
s = "0"
[point]
vx = "Vd"
"#;
    let path = dir.join("system.toml");
    std::fs::write(&path, text).unwrap();
    let file = SystemFile::load(&path).unwrap();
    let sys = file.system().unwrap();
    assert_eq!(sys.y(), ["speed", "yaw"]);
    assert_eq!(sys.x(), vehicle::system(true).unwrap().x());
    assert_eq!(sys.vector_relative_degree(&Generic::default()).degrees, vec![Some(1), Some(1)]);
    let opts = file.design_options(Some(1)).unwrap();
    assert_eq!(opts.point, vec![(sym("vx"), sym("Vd"))]);
    assert_eq!(opts.eta, [sym("delta"), sym("wdel"), sym("vy")]);
    let missing = SystemFile::from_toml(&text.replace("vehicle.toml", "nowhere.toml")).unwrap();
    assert!(
        matches!(missing.system(), Err(NlError::DynamicsModel { path, .. }) if path.ends_with("nowhere.toml"))
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

fn pendulum(extra: &str) -> poincare_multibody::Equations {
    let (m, l, g) = (sym("m"), sym("l"), sym("g"));
    let joint = Joint::revolute(1, [0, 0, 1].map(Expr::int), "a", "w").unwrap();
    let body = Body::rigid(1).mass(m).com([l, 0.into(), 0.into()]).build().unwrap();
    let tau = poincare_cas::parse(extra).unwrap();
    let mb = MultibodySystem::builder()
        .joint(joint)
        .body(body)
        .chain(&[(1, 1)])
        .gravity([0.into(), -g, 0.into()])
        .force(poincare_multibody::Force::Joint { joint: 1, values: vec![tau] })
        .build()
        .unwrap();
    create_model_sim(&mb).unwrap()
}

#[test]
fn pendulum_matches_the_closed_form() {
    let spec = DynamicsSpec { outputs: vec![sym("a")], inputs: vec![sym("u")], ..Default::default() };
    let sys = system_from_dynamics(&pendulum("u"), &spec).unwrap();
    let mut rng = StdRng::seed_from_u64(3);
    for _ in 0..10 {
        let (a, w, m, l, g, u) = (
            rng.random_range(-3.0..3.0),
            rng.random_range(-2.0..2.0),
            rng.random_range(0.5..2.0),
            rng.random_range(0.5..2.0),
            rng.random_range(1.0..10.0),
            rng.random_range(-1.0..1.0),
        );
        let vals: FxHashMap<Expr, f64> = FxHashMap::from_iter([
            (sym("a"), a),
            (sym("w"), w),
            (sym("m"), m),
            (sym("l"), l),
            (sym("g"), g),
            (sym("u"), u),
        ]);
        let rhs = eval_all(&sys.rhs(), &vals).unwrap();
        // m l² a'' = u − m g l cos a (gravity along −y, com along the rotating x axis).
        assert_relative_eq!(rhs[0], w, max_relative = 1e-12);
        assert_relative_eq!(
            rhs[1],
            (u - m * g * l * a.cos()) / (m * l * l),
            epsilon = 1e-12,
            max_relative = 1e-12
        );
    }
}

#[test]
fn errors_name_the_problem() {
    let spec = DynamicsSpec { outputs: vec![sym("a")], inputs: vec![sym("u")], ..Default::default() };
    match system_from_dynamics(&pendulum("u^2"), &spec) {
        Err(NlError::NotAffine { input, term, .. }) => {
            assert_eq!(input, "u");
            assert!(term.contains('u'), "{term}");
        }
        other => panic!("expected NotAffine, got {other:?}"),
    }
    let ignore_used = DynamicsSpec { ignore: vec![sym("a")], ..spec.clone() };
    assert!(matches!(
        system_from_dynamics(&pendulum("u"), &ignore_used),
        Err(NlError::NotApplicable { reason, .. }) if reason.contains("`a`")
    ));
    let not_a_coordinate = DynamicsSpec { ignore: vec![sym("w")], ..spec };
    assert!(matches!(
        system_from_dynamics(&pendulum("u"), &not_a_coordinate),
        Err(NlError::NotApplicable { reason, .. }) if reason.contains("not a configuration coordinate")
    ));
}

#[test]
fn large_models_are_refused() {
    let eq = create_model_sim(&poincare_multibody::models::pendulum_chain(5).unwrap()).unwrap();
    let spec = DynamicsSpec { outputs: vec![sym("q1")], ..Default::default() };
    assert!(matches!(
        system_from_dynamics(&eq, &spec),
        Err(NlError::NotApplicable { reason, .. }) if reason.contains("too large for a symbolic inverse")
    ));
}
