//! The example binary: the `poincare` command line with the sliding-mode design linked in.

use std::path::PathBuf;
use std::process::Command;

use poincare_nlcontrol::Analysis;
use sliding_mode_design as _;

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_sliding-mode-design")).args(args).output().unwrap();
    let text = |b: Vec<u8>| String::from_utf8(b).unwrap();
    (out.status.code().unwrap_or(-1), text(out.stdout), text(out.stderr))
}

fn pendulum() -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("systems/pendulum.toml").display().to_string()
}

fn temp_file(name: &str, text: &str) -> String {
    let path = std::env::temp_dir().join(format!("sliding-mode-design-{}-{name}", std::process::id()));
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

#[test]
fn control_design_runs_the_plugin_from_the_design_table_and_the_method_flag() {
    let (code, out, err) = run(&["control", "design", &pendulum()]);
    assert_eq!(code, 0, "{err}");
    let (method, result) = Analysis::from_design_json(&out).unwrap();
    assert_eq!(method, "sliding_mode");
    let Analysis::Plugin(p) = result else { panic!("{out}") };
    let sm = p.downcast_ref::<sliding_mode_design::SlidingMode>().unwrap();
    assert_eq!((sm.relative_degree, sm.lambda, sm.switching_gain), (2, 2.0, 1.5));
    let (code, flagged, err) = run(&["control", "design", "--method", "sliding_mode", &pendulum()]);
    assert_eq!((code, flagged), (0, out), "{err}");
}

#[test]
fn the_plugin_is_listed_with_the_builtins() {
    let (code, out, _) = run(&["control", "methods"]);
    assert_eq!(code, 0);
    assert!(out.lines().any(|l| l.starts_with("sliding_mode ")), "{out}");
    assert!(out.lines().any(|l| l.starts_with("io_linearize ")), "{out}");
}

#[test]
fn mistakes_are_one_line_with_exit_code_2() {
    let text = std::fs::read_to_string(pendulum()).unwrap();
    let typo = temp_file("typo.toml", &text.replace("lambda = 2.0", "lamda = 2.0"));
    let (code, _, err) = run(&["control", "design", &typo]);
    assert_eq!((code, err.lines().count()), (2, 1), "{err}");
    assert!(err.contains("unknown field `lamda`") && err.contains("`lambda`"), "{err}");
    let bad = temp_file("bad.toml", &text.replace("switching_gain = 1.5", "switching_gain = -1"));
    let (code, _, err) = run(&["control", "design", &bad]);
    assert_eq!((code, err.lines().count()), (2, 1), "{err}");
    assert!(err.contains("switching_gain"), "{err}");
    let (code, _, err) = run(&["control", "design", "--method", "io_linearize", &pendulum()]);
    assert_eq!((code, err.lines().count()), (2, 1), "{err}");
    assert!(err.contains("unknown field `boundary_layer` in [design] (line 12) for io_linearize"), "{err}");
}
