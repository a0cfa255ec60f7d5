//! `poincare dynamics …` end to end on the shipped steering vehicle model.

use std::process::Command;

fn poincare(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_poincare")).args(args).output().expect("run poincare");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).trim().to_string(),
        String::from_utf8_lossy(&out.stderr).trim().to_string(),
    )
}

fn vehicle() -> String {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../multibody/models/steering_vehicle.toml")
        .display()
        .to_string()
}

#[test]
fn json_holds_the_equations_as_plain_strings() {
    let (code, out, err) = poincare(&["dynamics", &vehicle(), "--emit", "json"]);
    assert_eq!(code, 0, "{err}");
    for key in ["q", "p", "V", "X", "H", "M", "C", "Cp", "F", "Q"] {
        assert!(out.contains(&format!("\"{key}\": ")), "{key} missing from\n{out}");
    }
    let compact: String = out.split_whitespace().collect();
    assert!(compact.contains(r#""q":["theta","x","y","delta"]"#), "{compact}");
    assert!(compact.contains(r#"["0","cos(theta)","-sin(theta)","0"]"#), "{compact}");
    // Every string is an expression the CAS parser reads back.
    let strings: Vec<&str> = out.split('"').skip(1).step_by(2).collect();
    let opts = poincare_cas::ParseOptions { allow_undefined_functions: true };
    for s in strings.iter().filter(|s| {
        !["q", "p", "V", "V_blocks", "X", "H", "M", "C", "Cp", "F", "Q", "parameters", "1", "2"].contains(s)
    }) {
        poincare_cas::parse_with(s, &opts).unwrap_or_else(|e| panic!("`{s}`: {e}"));
    }
}

#[test]
fn text_and_latex() {
    let (code, out, _) = poincare(&["dynamics", &vehicle()]);
    assert_eq!(code, 0);
    assert!(out.starts_with("q = [theta, x, y, delta]"), "{out}");
    let (code, out, _) = poincare(&["dynamics", &vehicle(), "--emit", "latex"]);
    assert_eq!(code, 0);
    assert!(out.contains("\\begin{bmatrix}"), "{out}");
}

#[test]
fn a_bad_model_is_one_line_with_the_line_number() {
    let dir = std::env::temp_dir().join(format!("poincare-dynamics-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.toml");
    std::fs::write(&path, "[[joints]]\nnumber = 1\nkind = \"hinge\"\nq = [\"a\"]\np = [\"w\"]\n").unwrap();
    let (code, _, err) = poincare(&["dynamics", path.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("line 1") && err.contains("hinge") && err.contains("revolute"), "{err}");
    let (code, _, err) = poincare(&["dynamics", "/nonexistent/model.toml"]);
    assert_eq!(code, 2);
    assert!(err.contains("cannot read"), "{err}");
}
