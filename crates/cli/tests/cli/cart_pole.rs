//! The cart-pole of `docs/examples/`: its equations against the Lagrangian written out by hand,
//! and the tracking run of `cart_pole_tracking.toml` against the closed-form error dynamics
//! that its poles place.

use poincare_cas::from_shared_json;
use serde::Deserialize;

use crate::common::{Scratch, poincare, repo, rows};

/// `--at`'s numbers.
#[derive(Deserialize)]
#[allow(non_snake_case)]
struct AtPoint {
    M: Vec<Vec<f64>>,
    Cp: Vec<f64>,
    F: Vec<f64>,
    Q: Vec<f64>,
}

#[test]
fn the_cart_pole_has_the_equations_of_its_lagrangian() {
    // L = ½(mc + mp) v² − mp l cos θ v w + ½ (4/3) mp l² w² − mp g l cos θ (the rod's center at
    // (x − l sin θ, l cos θ), its inertia about the center mp (2l)²/12).
    let (mc, mp, l, g, force) = (1.3, 0.2, 0.7, 9.81, 0.4);
    for (x, th, v, w) in [(0.3, 0.4, -0.5, 1.2), (-1.0, 2.5, 0.8, -0.3), (0.0, -1.1, 0.0, 2.0)] {
        let at = format!("x={x},theta={th},v={v},w={w}");
        let mut args =
            vec!["dynamics".to_string(), repo("docs/examples/cart_pole.toml").display().to_string()];
        args.extend(["--at".into(), at]);
        for (name, value) in [("mc", mc), ("mp", mp), ("l", l), ("g", g), ("F", force)] {
            args.extend(["--set".to_string(), format!("{name}={value}")]);
        }
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, out, err) = poincare(&args);
        assert_eq!(code, 0, "{err}");
        let got: AtPoint = from_shared_json(&out).expect("JSON numbers");
        let (s, c) = (f64::sin(th), f64::cos(th));
        let m = [[mc + mp, -mp * l * c], [-mp * l * c, 4.0 * mp * l * l / 3.0]];
        let cp = [mp * l * s * w * w, 0.0];
        let f = [0.0, -mp * g * l * s];
        for i in 0..2 {
            for (j, want) in m[i].iter().enumerate() {
                assert!((got.M[i][j] - want).abs() < 1e-14, "M[{i}][{j}] {} vs {want}", got.M[i][j]);
            }
            assert!((got.Cp[i] - cp[i]).abs() < 1e-14, "Cp[{i}] {} vs {}", got.Cp[i], cp[i]);
            assert!((got.F[i] - f[i]).abs() < 1e-13, "F[{i}] {} vs {}", got.F[i], f[i]);
        }
        assert_eq!(got.Q, [force, 0.0]);
    }
}

#[test]
fn the_cart_pole_tracks_its_reference_with_the_placed_error_dynamics() {
    // e = θ − 0.05 sin 2t with e'' + 9 e' + 20 e = 0 (poles −4, −5), e(0) = 0.1, e'(0) = −0.1:
    // e = 0.4 e^(−4t) − 0.3 e^(−5t).
    let dir = Scratch::new("cart-pole");
    let out = dir.0.join("run.csv");
    let file = repo("docs/examples/cart_pole_tracking.toml");
    let (code, _, err) = poincare(&["simulate", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    assert_eq!(header, ["t", "x", "theta", "v", "w", "angle", "angle_ref", "F"]);
    let table = rows(&text, true);
    assert_eq!(table.len(), 601);
    let mut worst = 0.0f64;
    for r in &table {
        let t = r[0];
        assert!((r[6] - 0.05 * (2.0 * t).sin()).abs() < 1e-12, "reference at t = {t}");
        let e = 0.4 * (-4.0 * t).exp() - 0.3 * (-5.0 * t).exp();
        worst = worst.max((r[5] - r[6] - e).abs());
    }
    assert!(worst < 1e-8, "tracking error off the closed form by {worst:e}");
    // The cart drifts along its zero dynamics while the angle is held to the reference.
    assert!(table.last().unwrap()[1].abs() > 1.0, "{:?}", table.last());
}

#[test]
fn the_generated_closed_loop_answers_help_with_its_names() {
    if !poincare_testkit::tool("cc", "apt-get install gcc") {
        return;
    }
    let dir = Scratch::new("cart-pole-help");
    let out = dir.0.join("gen");
    let file = repo("docs/examples/cart_pole_tracking.toml");
    let (code, _, err) = poincare(&["codegen", "c", file.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    crate::common::run(
        "cc",
        &["-O2", "-std=c99", "-Wall", "-Werror", "closed_loop.c", "-o", "cl", "-lm"],
        &out,
    );
    for flag in ["--help", "-h"] {
        let help = crate::common::run("./cl", &[flag], &out);
        assert!(help.starts_with("usage: ./cl [key=value ...]"), "{help}");
        assert!(help.contains("states: x ") && help.contains(" theta ") && help.contains(" w"), "{help}");
        assert!(help.contains("parameters: g=9.81 l=0.5 mc=1 mp=0.1"), "{help}");
    }
    // Anything else that is not key=value is still refused.
    let status = std::process::Command::new("./cl").arg("--frobnicate").current_dir(&out).output().unwrap();
    assert_eq!(status.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&status.stderr).contains("expected key=value: --frobnicate"));
}
