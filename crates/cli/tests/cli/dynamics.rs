//! `poincare dynamics …` end to end on the shipped steering vehicle and double pendulum models:
//! the shared JSON, text and LaTeX documents, and `--at` against a closed form.

use std::path::PathBuf;

use crate::common;

use common::{Resolved, poincare, repo};
use poincare_cas::{Expr, ParseOptions, free_symbols_all, from_shared_json, parse, parse_with, subs_all};
use serde::Deserialize;

fn vehicle() -> String {
    repo("crates/multibody/models/steering_vehicle.toml").display().to_string()
}

fn pendulum() -> String {
    repo("docs/examples/double_pendulum.toml").display().to_string()
}

/// A scratch file of this test process.
fn scratch(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("poincare-dynamics-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

impl Resolved {
    fn outputs(&self) -> Vec<Expr> {
        let m = self.V.iter().chain(&self.M).chain(&self.C).flatten();
        m.chain(&self.Cp).chain(&self.F).chain(&self.Q).copied().collect()
    }
}

const KEYS: [&str; 13] =
    ["intermediates", "parameters", "q", "p", "V", "V_blocks", "X", "H", "M", "C", "Cp", "F", "Q"];

#[test]
fn json_keeps_shared_subexpressions_as_named_intermediates() {
    let (code, out, err) = poincare(&["dynamics", &vehicle(), "--emit", "json"]);
    assert_eq!(code, 0, "{err}");
    // One compact object, intermediates first, then the fields in their documented order.
    assert!(!out.contains('\n'), "not compact");
    assert!(out.starts_with(r#"{"intermediates":[["_1",""#), "{}", &out[..200]);
    let positions: Vec<usize> = KEYS
        .iter()
        .map(|k| out.find(&format!("\"{k}\":")).unwrap_or_else(|| panic!("{k} missing from\n{out}")))
        .collect();
    assert!(positions.windows(2).all(|w| w[0] < w[1]), "{KEYS:?} at {positions:?}");
    assert!(out.contains(r#""q":["theta","x","y","delta"]"#), "{out}");
    assert!(out.contains(r#""p":["wth","vx","vy","wdel"]"#), "{out}");
    // Nodes are named where that is shorter: `sin(theta)` at its many uses, not `-_4`.
    assert!(out.contains(r#"["_4","sin(theta)"],["_5","cos(theta)"]"#), "{out}");
    assert!(out.contains(r#""V":[["1","0","0","0"],["0","_5","-_4","0"],"#), "{out}");
    assert!(out.contains(r#"["_2","1/sqrt(_1 + 1)"]"#), "{out}");

    // Every string (names included) is an expression the CAS parser reads on its own.
    let strings: Vec<&str> = out.split('"').skip(1).step_by(2).collect();
    let opts = ParseOptions { allow_undefined_functions: true };
    let mut values = 0;
    for s in strings.iter().filter(|s| !KEYS.contains(s)) {
        parse_with(s, &opts).unwrap_or_else(|e| panic!("`{s}`: {e}"));
        values += 1;
    }
    assert!(values > 200, "{values} strings");
    let m_field = &out[out.find("\"M\":").unwrap()..out.find("\"C\":").unwrap()];
    assert!(m_field.contains("\"_") || m_field.contains("*_"), "M refers to intermediates: {m_field}");

    // Resolved, the document is over the model's own symbols only.
    let doc: Resolved = from_shared_json(&out).expect("the document reads back");
    let known: Vec<Expr> = doc.q.iter().chain(&doc.p).chain(&doc.parameters).copied().collect();
    for s in free_symbols_all(&doc.outputs()) {
        assert!(known.contains(&s), "{s} is neither a coordinate, a quasi-velocity nor a parameter");
    }
    // With m2 = 0 and s = 0 it is the paper's printed M and C p (docs/model-format.md).
    let zero = [(Expr::symbol("m2"), Expr::zero()), (Expr::symbol("s"), Expr::zero())];
    let m: Vec<Expr> = subs_all(&doc.M.concat(), &zero);
    let paper_m =
        ["Izz + Jzz", "0", "0", "Izz", "0", "m1", "0", "0", "0", "0", "m1", "0", "Izz", "0", "0", "Izz"];
    assert_eq!(m, paper_m.map(|s| parse(s).unwrap()).to_vec());
    let cp = subs_all(&doc.Cp, &zero);
    assert_eq!(cp, ["0", "-m1*vy*wth", "m1*vx*wth", "0"].map(|s| parse(s).unwrap()).to_vec());
}

#[test]
fn a_model_without_shared_nodes_has_no_intermediates() {
    let path = scratch(
        "pendulum.toml",
        "parameters = [\"m\", \"l\", \"g\"]\ngravity = [0, \"-g\", 0]\n\
         [[joints]]\nnumber = 1\nkind = \"revolute\"\nq = [\"th\"]\np = [\"w\"]\n\
         [[bodies]]\nnumber = 1\nmass = \"m\"\ncom = [0, \"-l\", 0]\n\
         [tree]\nchains = [[[1, 1]]]\n",
    );
    let path = path.to_str().unwrap();
    let (code, out, err) = poincare(&["dynamics", path, "--emit", "json"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with(r#"{"intermediates":[],"parameters":["m","l","g"],"q":["th"]"#), "{out}");
    assert!(out.contains(r#""M":[["m*l^2"]]"#), "{out}");
    let (code, out, _) = poincare(&["dynamics", path]);
    assert_eq!(code, 0);
    assert!(out.starts_with("q = [th]\np = [w]\n"), "{out}");
}

#[test]
fn text_and_latex_list_the_same_intermediates() {
    let (code, json, _) = poincare(&["dynamics", &vehicle(), "--emit", "json"]);
    assert_eq!(code, 0);
    let (code, out, _) = poincare(&["dynamics", &vehicle()]);
    assert_eq!(code, 0);
    assert!(out.starts_with("where\n  _1 = s^2\n  _2 = 1/sqrt(_1 + 1)\n"), "{out}");
    let lines: Vec<&str> = out.lines().collect();
    let defs: Vec<&str> = lines[1..].iter().take_while(|l| l.starts_with("  _")).copied().collect();
    // The same pairs as the JSON, in the same order.
    for (k, line) in defs.iter().enumerate() {
        let (name, def) = line.trim().split_once(" = ").expect("name = definition");
        assert_eq!(usize::from_str_radix(name.trim_start_matches('_'), 36), Ok(k + 1), "{name}");
        assert!(json.contains(&format!("[\"{name}\",\"{def}\"]")), "{line}");
    }
    let next = defs.len() + 1;
    let next = format!(
        "_{}",
        char::from_digit((next % 36) as u32, 36).map_or(String::new(), |c| {
            // Base 36: at most two digits for this model.
            let high = next / 36;
            if high == 0 {
                c.to_string()
            } else {
                format!("{}{c}", char::from_digit(high as u32, 36).unwrap_or('?'))
            }
        })
    );
    assert!(!json.contains(&format!("[\"{next}\",\"")), "the text lists them all, {next} is not in the JSON");
    assert_eq!(lines[1 + defs.len()], "q = [theta, x, y, delta]");
    assert!(out.contains("\nM =\n  [") && out.contains("\nC p = [") && out.contains("\nQ = ["), "{out}");

    let (code, out, _) = poincare(&["dynamics", &vehicle(), "--emit", "latex"]);
    assert_eq!(code, 0);
    assert!(out.starts_with("\\begin{aligned}\n\\underline{s}_{1} &= "), "{out}");
    assert_eq!(out.matches(" &= ").count(), defs.len(), "one aligned row per intermediate");
    assert!(out.contains("\\end{aligned}") && out.contains("\\begin{bmatrix}"), "{out}");
}

#[test]
fn a_bad_model_is_one_line_with_the_line_number() {
    let path = scratch("bad.toml", "[[joints]]\nnumber = 1\nkind = \"hinge\"\nq = [\"a\"]\np = [\"w\"]\n");
    let (code, _, err) = poincare(&["dynamics", path.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("line 1") && err.contains("hinge") && err.contains("revolute"), "{err}");
    let (code, _, err) = poincare(&["dynamics", "/nonexistent/model.toml"]);
    assert_eq!(code, 2);
    assert!(err.contains("cannot read"), "{err}");
}

/// The double pendulum's values at one state.
const AT: &str = "theta1=0.7,theta2=-1.1,w1=0.4,w2=-1.3";
const SET: [&str; 5] = ["m1=1.3", "m2=0.6", "l1=0.9", "l2=1.2", "g=9.81"];

/// `poincare dynamics PENDULUM --at at --set …`, expecting exit code 2 and one line on
/// stderr, which it returns.
fn pendulum_at_err(at: &str, set: &[&str]) -> String {
    let model = pendulum();
    let mut args = vec!["dynamics", &model, "--at", at];
    for s in set {
        args.extend_from_slice(&["--set", s]);
    }
    let (code, out, err) = poincare(&args);
    assert_eq!(code, 2, "--at {at} {set:?} succeeded:\n{out}");
    assert_eq!(err.lines().count(), 1, "{err}");
    err
}

#[test]
fn at_names_what_is_missing_unknown_or_not_a_number() {
    let err = pendulum_at_err("theta1=0.1,w1=0", &SET);
    assert!(err.contains("--at") && err.contains("no value for theta2, w2"), "{err}");
    let err = pendulum_at_err(&format!("{AT},omega=1"), &SET);
    assert!(err.contains("`omega` is not a coordinate or quasi-velocity"), "{err}");
    assert!(err.contains("theta1, theta2, w1, w2"), "the known names: {err}");
    let err = pendulum_at_err("theta1=0.1,theta2=abc,w1=0,w2=0", &SET);
    assert!(err.contains("theta2=abc") && err.contains("not a number"), "{err}");
    let err = pendulum_at_err(AT, &[&SET[..], &["mu=2"]].concat());
    assert!(err.contains("--set mu=2") && err.contains("`mu` is not a symbol of the equations"), "{err}");
    let err = pendulum_at_err(AT, &[&SET[..], &["theta1=2"]].concat());
    assert!(err.contains("give states with --at"), "{err}");
    let err = pendulum_at_err(AT, &SET[..3]);
    assert!(err.contains("bad argument `--set`: no value for parameter g, l2"), "{err}");
    let (code, _, err) = poincare(&["dynamics", &pendulum(), "--set", "m1=1"]);
    assert_eq!(code, 2);
    assert!(err.contains("--set") && err.contains("--at"), "{err}");
}

/// `--at`'s numbers.
#[derive(Deserialize)]
#[allow(non_snake_case)]
struct AtPoint {
    M: Vec<Vec<f64>>,
    Cp: Vec<f64>,
    F: Vec<f64>,
    Q: Vec<f64>,
    pdot: Vec<f64>,
}

/// The double pendulum of point masses from its Lagrangian, derived by hand: with
/// r₁ = l₁(sin θ₁, −cos θ₁), r₂ = r₁ + l₂(sin(θ₁+θ₂), −cos(θ₁+θ₂)) and gravity −g along y,
/// M = [[m₁l₁² + m₂(l₁² + l₂² + 2l₁l₂ cos θ₂), m₂(l₂² + l₁l₂ cos θ₂)], [·, m₂l₂²]],
/// C p = m₂l₁l₂ sin θ₂ (−(2ω₁ω₂ + ω₂²), ω₁²), F = ∂V/∂θ with
/// V = −(m₁ + m₂) g l₁ cos θ₁ − m₂ g l₂ cos(θ₁ + θ₂), and p' = M⁻¹(−C p − F) by Cramer's rule.
fn double_pendulum(state: [f64; 4], params: [f64; 5]) -> AtPoint {
    let [t1, t2, w1, w2] = state;
    let [m1, m2, l1, l2, g] = params;
    let c2 = t2.cos();
    let m11 = m1 * l1 * l1 + m2 * (l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * c2);
    let m12 = m2 * (l2 * l2 + l1 * l2 * c2);
    let m22 = m2 * l2 * l2;
    let h = m2 * l1 * l2 * t2.sin();
    let cp = [-h * (2.0 * w1 * w2 + w2 * w2), h * w1 * w1];
    let f = [(m1 + m2) * g * l1 * t1.sin() + m2 * g * l2 * (t1 + t2).sin(), m2 * g * l2 * (t1 + t2).sin()];
    let rhs = [-cp[0] - f[0], -cp[1] - f[1]];
    let det = m11 * m22 - m12 * m12;
    let pdot = [(rhs[0] * m22 - m12 * rhs[1]) / det, (m11 * rhs[1] - m12 * rhs[0]) / det];
    AtPoint {
        M: vec![vec![m11, m12], vec![m12, m22]],
        Cp: cp.to_vec(),
        F: f.to_vec(),
        Q: vec![0.0; 2],
        pdot: pdot.to_vec(),
    }
}

#[test]
fn at_evaluates_the_double_pendulum_as_its_lagrangian_says() {
    let model = pendulum();
    let mut args = vec!["dynamics", &model, "--at", AT];
    for s in SET {
        args.extend_from_slice(&["--set", s]);
    }
    let (code, out, err) = poincare(&args);
    assert_eq!(code, 0, "{err}");
    let got: AtPoint = from_shared_json(&out).expect("JSON numbers");
    let want = double_pendulum([0.7, -1.1, 0.4, -1.3], [1.3, 0.6, 0.9, 1.2, 9.81]);
    let close = |what: &str, a: &[f64], b: &[f64]| {
        assert_eq!(a.len(), b.len(), "{what}");
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() <= 1e-12 * (1.0 + y.abs()), "{what}: {a:?} vs {b:?}");
        }
    };
    close("M", &got.M.concat(), &want.M.concat());
    close("Cp", &got.Cp, &want.Cp);
    close("F", &got.F, &want.F);
    close("Q", &got.Q, &want.Q);
    close("pdot", &got.pdot, &want.pdot);
    // A name given twice, and a value that is not finite, are refused naming the item.
    args[3] = "theta1=0.7,theta2=-1.1,w2=5,w1=0.4,w2=-1.3";
    let (code, _, err) = poincare(&args);
    assert_eq!(code, 2, "{err}");
    assert_eq!(err.trim(), "error: bad argument `--at w2=-1.3`: `w2` is given twice");
    for bad in ["nan", "1e400", "-inf"] {
        let at = format!("theta1={bad},theta2=-1.1,w1=0.4,w2=-1.3");
        let mut bad_args = args.clone();
        bad_args[3] = &at;
        let (code, _, err) = poincare(&bad_args);
        assert_eq!(code, 2, "{err}");
        assert_eq!(
            err.trim(),
            format!("error: bad argument `--at theta1={bad}`: the value of `theta1` is not finite")
        );
    }
}

/// What a simulation reads from `--only M,Cp,F,Q`.
#[derive(Deserialize)]
#[allow(non_snake_case)]
struct SimulationParts {
    M: Vec<Vec<Expr>>,
    Cp: Vec<Expr>,
    F: Vec<Expr>,
    Q: Vec<Expr>,
}

#[test]
fn only_writes_the_named_parts_with_the_same_expressions() {
    for model in [vehicle(), pendulum()] {
        let (code, whole, err) = poincare(&["dynamics", &model, "--emit", "json"]);
        assert_eq!(code, 0, "{err}");
        let (code, some, err) = poincare(&["dynamics", &model, "--emit", "json", "--only", "Q,M,Cp,F"]);
        assert_eq!(code, 0, "{err}");
        // The named parts in the document's order, the others absent.
        let at = |k: &str| some.find(&format!("\"{k}\":"));
        let positions: Vec<Option<usize>> = KEYS.iter().map(|k| at(k)).collect();
        let held: Vec<&str> =
            KEYS.iter().zip(&positions).filter(|(_, p)| p.is_some()).map(|(k, _)| *k).collect();
        assert_eq!(held, ["intermediates", "parameters", "M", "Cp", "F", "Q"], "{model}");
        let order: Vec<usize> = positions.into_iter().flatten().collect();
        assert!(order.windows(2).all(|w| w[0] < w[1]), "{model}: {order:?}");
        let (a, b): (Resolved, SimulationParts) =
            (from_shared_json(&whole).unwrap(), from_shared_json(&some).unwrap());
        assert_eq!((a.M, a.Cp, a.F, a.Q), (b.M, b.Cp, b.F, b.Q), "{model}");
        assert!(some.len() < whole.len(), "{model}");
    }
    let (code, text, err) = poincare(&["dynamics", &pendulum(), "--only", "M,F"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        text.contains("M =") && text.contains("F = [") && !text.contains("C p =") && !text.contains("q ="),
        "{text}"
    );
}

#[test]
fn only_refuses_unknown_and_repeated_parts_and_other_outputs() {
    for (args, says) in [
        (
            vec!["--emit", "json", "--only", "M,Cq"],
            "`Cq` is not a part of the equations (known: q, p, V, V_blocks, X, H, M, C, Cp, F, Q)",
        ),
        (vec!["--emit", "json", "--only", "M,M"], "`M` is given twice"),
        (vec!["--emit", "latex", "--only", "M"], "applies to --emit json and text"),
        (vec!["--only", "M", "--at", "th1=0,th2=0,w1=0,w2=0"], "is used with --emit, not with --at"),
    ] {
        let model = pendulum();
        let mut all = vec!["dynamics", model.as_str()];
        all.extend(args.iter().copied());
        let (code, _, err) = poincare(&all);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains("--only") && err.contains(says), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}

#[test]
fn the_steering_vehicle_prints_the_papers_matrices_with_subs_and_simplify() {
    let model = repo("crates/multibody/models/steering_vehicle.toml");
    let model = model.to_str().unwrap();
    let (code, out, err) =
        poincare(&["dynamics", model, "--subs", "m2=0,s=0", "--simplify", "--emit", "text"]);
    assert_eq!(code, 0, "{err}");
    for block in [
        "V =\n  [1, 0, 0, 0]\n  [0, _2, -_1, 0]\n  [0, _1, _2, 0]\n  [0, 0, 0, 1]",
        "M =\n  [Izz + Jzz, 0, 0, Izz]\n  [0, m1, 0, 0]\n  [0, 0, m1, 0]\n  [Izz, 0, 0, Izz]",
        // The paper prints the opposite sign (docs/benchmarks/paper-misprints.md).
        "C p = [0, -m1*vy*wth, m1*vx*wth, 0]",
        "F = [0, 0, 0, 0]",
    ] {
        assert!(out.contains(block), "`{block}` missing from\n{out}");
    }
    assert!(out.contains("_1 = sin(theta)") && out.contains("_2 = cos(theta)"), "{out}");
    // With m2 and s kept, --simplify finds M[1][1] = m1 + m2 and prints less.
    let (_, full, _) = poincare(&["dynamics", model, "--emit", "text"]);
    let (code, simple, err) = poincare(&["dynamics", model, "--simplify", "--emit", "text"]);
    assert_eq!(code, 0, "{err}");
    assert!(simple.contains("  [0, m1 + m2, 0, 0]"), "{simple}");
    assert!(simple.len() < full.len(), "{} bytes simplified, {} derived", simple.len(), full.len());
    for (subs, why) in [
        ("mass=0", "`mass` is not a symbol of the equations"),
        ("delta=0", "`delta` is a coordinate or quasi-velocity"),
        ("m2=0,m2=1", "`m2` is given twice"),
    ] {
        let (code, _, err) = poincare(&["dynamics", model, "--subs", subs]);
        assert_eq!(code, 2, "{subs}: {err}");
        assert!(err.contains(why) && err.lines().count() == 1, "{subs}: {err}");
    }
}
