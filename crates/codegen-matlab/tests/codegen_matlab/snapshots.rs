//! Golden text of the generated MATLAB functions and scripts and the Simulink S-functions, on
//! a driven pendulum and a small adaptive closed loop. The snapshots under `tests/snapshots/`
//! are the reviewed output (`insta` fails on a mismatch, and writes nothing, when `CI` is set);
//! what the files compute is checked by running them in `octave.rs` and `simulink.rs`.

use crate::loops;

use poincare_cas::Expr;
use poincare_codegen_matlab::{
    MatlabFiles, MatlabOptions, ParameterMode, closed_loop_driver, closed_loop_function, driver_script,
    ode_function, simulink_closed_loop_files, simulink_files,
};
use poincare_model::OdeModel;

/// `[x, w, â](0)` of [`loops::wide`].
const WIDE_Z0: [f64; 3] = [0.5, 0.0, 0.2];

/// `q' = p`, `p' = -(g/l) sin q - b p + tau / (m l²)`, with the torque `tau` as input.
fn driven_pendulum() -> OdeModel {
    let [t, q, p, g, l, b, m, tau] = ["t", "q", "p", "g", "l", "b", "m", "tau"].map(Expr::symbol);
    OdeModel::builder(t)
        .name("pendulum")
        .state(q, p)
        .state(p, -(g / l) * q.sin() - b * p + tau / (m * l.powi(2)))
        .input(tau)
        .parameter(g, Some(9.81))
        .parameter(l, Some(0.5))
        .parameter(b, Some(0.1))
        .parameter(m, Some(2.0))
        .initial(q, 0.3)
        .initial(p, 0.0)
        .build()
        .unwrap()
}

/// One snapshot per file, named `<prefix>-<file name>`; the file names themselves are checked.
fn assert_files(prefix: &str, files: &MatlabFiles, names: &[&str]) {
    let got: Vec<&str> = files.files().iter().map(|f| f.name.as_str()).collect();
    assert_eq!(got, names);
    for f in files.files() {
        insta::assert_snapshot!(format!("{prefix}-{}", f.name), f.contents);
    }
}

#[test]
fn pendulum_function_with_a_params_struct() {
    let files = ode_function(&driven_pendulum(), &MatlabOptions::default()).unwrap();
    assert_files("struct", &files, &["pendulum.m"]);
}

#[test]
fn pendulum_function_with_fixed_parameters() {
    let opts = MatlabOptions { parameters: ParameterMode::Fixed(vec![("m".into(), 3.0)]) };
    let files = ode_function(&driven_pendulum(), &opts).unwrap();
    assert_files("fixed", &files, &["pendulum.m"]);
}

#[test]
fn pendulum_driver() {
    let script = driver_script(&driven_pendulum(), 5.0, 1e-8, 101).unwrap();
    insta::assert_snapshot!(script);
}

#[test]
fn pendulum_simulink_block() {
    let files = simulink_files(&driven_pendulum(), 5.0, 1e-8).unwrap();
    // The model's C file is poincare-codegen-c's, with its own snapshots there.
    let names: Vec<&str> = files.files().iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["pendulum_sfun.c", "pendulum_build_model.m", "pendulum.c"]);
    for f in &files.files()[..2] {
        insta::assert_snapshot!(format!("simulink-{}", f.name), f.contents);
    }
}

#[test]
fn closed_loop_function_and_driver() {
    let spec = loops::wide();
    let files = closed_loop_function(&spec, "wide_loop").unwrap();
    assert_files("pinv", &files, &["wide_loop.m"]);
    let driver = closed_loop_driver(&spec, "wide_loop", &WIDE_Z0, 4.0, 1e-8, 81).unwrap();
    insta::assert_snapshot!(driver);
}

#[test]
fn closed_loop_simulink_block() {
    let files = simulink_closed_loop_files(&loops::wide(), &WIDE_Z0, 4.0, 1e-8).unwrap();
    let names: Vec<&str> = files.files().iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["closed_loop_sfun.c", "closed_loop_build_model.m", "closed_loop.c"]);
    for f in &files.files()[..2] {
        insta::assert_snapshot!(format!("simulink-{}", f.name), f.contents);
    }
}

/// A missing value is named by the error: the state without an initial value, the parameter
/// without a value, and an override naming no parameter.
#[test]
fn missing_values_are_named() {
    let [t, q, k] = ["t", "q", "k"].map(Expr::symbol);
    let no_initial =
        OdeModel::builder(t).name("decay").state(q, -k * q).parameter(k, Some(1.0)).build().unwrap();
    let e = driver_script(&no_initial, 1.0, 1e-6, 11).unwrap_err();
    assert_eq!(e.to_string(), "state `q` has no initial value");
    let no_value = OdeModel::builder(t)
        .name("decay")
        .state(q, -k * q)
        .initial(q, 1.0)
        .parameter(k, None)
        .build()
        .unwrap();
    let e = driver_script(&no_value, 1.0, 1e-6, 11).unwrap_err();
    assert_eq!(e.to_string(), "parameter `k` has no value to fix");
    let opts = MatlabOptions { parameters: ParameterMode::Fixed(vec![("mu".into(), 1.0)]) };
    let e = ode_function(&no_value, &opts).unwrap_err();
    assert!(e.to_string().contains("`mu`"), "{e}");
    let e = closed_loop_driver(&loops::wide(), "wide_loop", &[0.5], 4.0, 1e-8, 81).unwrap_err();
    assert_eq!(e.to_string(), "initial state z0: expected 3 values, got 1");
}
