//! `poincare control …` end to end on the system files of `crates/nlcontrol/examples/systems`.
//!
//! These tests need the `control` subcommand wired into `main.rs`.

use std::path::PathBuf;
use std::process::Command;

fn poincare(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_poincare")).args(args).output().expect("run poincare");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).trim().to_string(),
        String::from_utf8_lossy(&out.stderr).trim().to_string(),
    )
}

fn system_file(name: &str) -> String {
    let p: PathBuf =
        [env!("CARGO_MANIFEST_DIR"), "..", "nlcontrol", "examples", "systems", name].iter().collect();
    p.display().to_string()
}

fn temp_file(name: &str, text: &str) -> String {
    let dir = std::env::temp_dir().join(format!("poincare-control-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

#[test]
fn analyze_van_der_pol() {
    let (code, out, err) = poincare(&["control", "analyze", &system_file("vanderpol.toml")]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("relative degrees: y = 2 (zero test: generic)"), "{out}");
    assert!(out.contains("decoupling matrix: rank 1 for 1 outputs"), "{out}");
    assert!(out.contains("controllable: yes"), "{out}");
    assert!(out.contains("feedback linearizable: yes"), "{out}");
    assert!(out.contains("zero dynamics: 0 states"), "{out}");
}

#[test]
fn analyze_vehicle_has_three_dimensional_zero_dynamics() {
    let (code, out, err) = poincare(&["control", "analyze", &system_file("vehicle.toml"), "--json"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("\"degrees\": [\n      1,\n      1\n    ]"), "{out}");
    let (code, out, _) = poincare(&["control", "analyze", &system_file("vehicle.toml")]);
    assert_eq!(code, 0);
    assert!(out.contains("zero dynamics: 3 states (eta = delta, wdel, vy)"), "{out}");
}

#[test]
fn design_writes_json_with_plain_expressions() {
    let (code, out, err) =
        poincare(&["control", "design", &system_file("vanderpol.toml"), "--method", "io_linearize"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("\"method\": \"io_linearize\""), "{out}");
    assert!(out.contains("\"kind\": \"io_linearization\""), "{out}");
    assert!(out.contains("\"v\": [\n      \"v1\"\n    ]"), "{out}");
    let (code, out, err) = poincare(&[
        "control",
        "design",
        &system_file("vehicle.toml"),
        "--method",
        "local_zero_dynamics",
        "--order",
        "2",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("\"order\": 2"), "{out}");
    let (code, out, err) =
        poincare(&["control", "design", &system_file("singular.toml"), "--method", "singh"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("\"y2_d2 - y1_d2\"") || out.contains("\"-y1_d2 + y2_d2\""), "{out}");
}

#[test]
fn methods_lists_the_design_plugins() {
    let (code, out, _) = poincare(&["control", "methods"]);
    assert_eq!(code, 0);
    for m in
        ["io_linearize", "singh", "hirschorn", "local_zero_dynamics", "state_linearize", "dynamic_extension"]
    {
        assert!(out.lines().any(|l| l.starts_with(m)), "{m} missing:\n{out}");
    }
}

#[test]
fn bad_input_is_one_line_with_exit_code_2() {
    let (code, _, err) =
        poincare(&["control", "design", &system_file("singular.toml"), "--method", "io_linearize"]);
    assert_eq!(code, 2);
    assert!(err.contains("decoupling matrix is singular") && err.contains("singh"), "{err}");
    assert_eq!(err.lines().count(), 1);
    let (code, _, err) = poincare(&["control", "design", &system_file("vanderpol.toml"), "--method", "nope"]);
    assert_eq!(code, 2);
    assert!(err.contains("unknown design method `nope` (known: dynamic_extension"), "{err}");
    let f = temp_file(
        "unknown.toml",
        "states = [\"x\"]\ninputs = [\"u\"]\nfull_f = [\"-k*x + u\"]\nh = [\"x\"]\n",
    );
    let (code, _, err) = poincare(&["control", "analyze", &f]);
    assert_eq!(code, 2);
    assert!(
        err.contains("unknown symbol `k` in full_f[0]") || err.contains("unknown symbol `k` in f[0]"),
        "{err}"
    );
    let f =
        temp_file("affine.toml", "states = [\"x\"]\ninputs = [\"u\"]\nfull_f = [\"x*u^2\"]\nh = [\"x\"]\n");
    let (code, _, err) = poincare(&["control", "analyze", &f]);
    assert_eq!(code, 2);
    assert!(err.contains("not affine in input `u`"), "{err}");
    let (code, _, err) = poincare(&["control", "analyze", "/nonexistent/system.toml"]);
    assert_eq!(code, 2);
    assert!(err.contains("/nonexistent/system.toml"), "{err}");
}
