//! System files: the vehicle file gives the same system as `models::vehicle`; the report of
//! `analyze` is stored on the system; the exact zero test is selectable and reported.

use poincare_cas::{Expr, eval_all};
use poincare_nlcontrol::models::{vanderpol, vehicle};
use poincare_nlcontrol::{Analysis, Exact, Generic, SystemFile, analyze};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rustc_hash::FxHashMap;

fn file(name: &str) -> SystemFile {
    let path = format!("{}/examples/systems/{name}", env!("CARGO_MANIFEST_DIR"));
    SystemFile::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn vehicle_file_matches_the_model() {
    let from_file = file("vehicle.toml").system().unwrap();
    let model = vehicle::system(true).unwrap();
    assert_eq!(from_file.x(), model.x());
    assert_eq!(from_file.u(), model.u());
    let mut rng = StdRng::seed_from_u64(5);
    let syms: Vec<Expr> = model.x().iter().chain(model.u()).chain(model.constants()).copied().collect();
    for _ in 0..5 {
        let vals: FxHashMap<Expr, f64> = syms.iter().map(|&s| (s, rng.random_range(0.3..1.5))).collect();
        let a = eval_all(&from_file.rhs(), &vals).unwrap();
        let b = eval_all(&model.rhs(), &vals).unwrap();
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() <= 1e-12 * (1.0 + y.abs()), "{a:?} vs {b:?}");
        }
        let ha = eval_all(from_file.h(), &vals).unwrap();
        assert_eq!(ha, eval_all(model.h(), &vals).unwrap());
    }
}

#[test]
fn analyze_stores_its_results() {
    let f = file("vehicle.toml");
    let mut sys = f.system().unwrap();
    let report = analyze(&mut sys, &f.design_options(None).unwrap(), &Generic::default());
    assert_eq!(report.relative_degrees.degrees, vec![Some(1), Some(1)]);
    assert_eq!(report.decoupling_rank, Some(2));
    assert_eq!(report.zero_dynamics.as_ref().map(|z| z.eta.len()), Some(3));
    assert!(matches!(sys.get_results("vector_relative_degree"), Ok(Analysis::VectorRelativeDegree(_))));
    assert!(matches!(sys.get_results("decoupling"), Ok(Analysis::Decoupling(d)) if d.rank == 2));
    assert!(report.summary().contains("zero dynamics: 3 states (eta = delta, wdel, vy)"));
}

#[test]
fn exact_zero_test_is_reported() {
    let sys = vanderpol::system().unwrap();
    let rd = sys.vector_relative_degree(&Exact);
    assert_eq!((rd.degrees, rd.zero_test.as_str()), (vec![Some(2)], "exact"));
    let s = sys.structure(&Exact);
    assert!(s.controllable && s.feedback_linearizable);
    assert_eq!(s.zero_test, "exact");
    let f = file("vanderpol.toml").system().unwrap();
    assert_eq!(f.f(), sys.f());
}

#[test]
fn eta_entries_are_expressions_of_the_states() {
    let src = |eta: &str| {
        format!(
            "states = [\"x1\", \"x2\"]\ninputs = [\"u\"]\nf = [\"x2\", \"-x1\"]\ng = [[\"0\"], [\"1\"]]\nh = [\"x1\"]\neta = [{eta}]\n"
        )
    };
    let ok = SystemFile::from_toml(&src("\"x2 + x1^2\"")).unwrap().design_options(None).unwrap();
    let (x1, x2) = (Expr::symbol("x1"), Expr::symbol("x2"));
    assert_eq!(ok.eta, vec![x2 + x1.powi(2)]);
    let err = SystemFile::from_toml(&src("\"x2 + q\"")).unwrap().design_options(None).unwrap_err();
    assert!(err.to_string().contains('q') && err.to_string().contains("eta[0]"), "{err}");
}

#[test]
fn point_values_are_numbers_or_expressions() {
    let src = |point: &str| {
        format!(
            "states = [\"x1\", \"x2\", \"x3\"]\ninputs = [\"u\"]\nconstants = [\"a\"]\nf = [\"x2\", \"-x1\", \"0\"]\n\
             g = [[\"0\"], [\"1\"], [\"0\"]]\nh = [\"x1\"]\n{point}\n"
        )
    };
    let (x1, x2, x3) = (Expr::symbol("x1"), Expr::symbol("x2"), Expr::symbol("x3"));
    for table in [
        "[point]\nx1 = 0.25\nx2 = -3\nx3 = \"a/2\"",
        "[design]\npoint = { x1 = 0.25, x2 = -3, x3 = \"a/2\" }",
    ] {
        let opts = SystemFile::from_toml(&src(table)).unwrap().design_options(None).unwrap();
        let mut point = opts.point.clone();
        point.sort_by_key(|p| p.0.to_string());
        assert_eq!(
            point,
            vec![(x1, Expr::float(0.25)), (x2, Expr::int(-3)), (x3, Expr::symbol("a") / 2)],
            "{table}"
        );
    }
    // Anything else is an error naming the table's entry.
    let e = SystemFile::from_toml(&src("[point]\nx1 = [1, 2]")).unwrap_err();
    assert!(e.to_string().contains("point value `x1` is a array"), "{e}");
}
