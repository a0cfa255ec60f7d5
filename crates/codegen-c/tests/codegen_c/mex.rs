//! The MEX gateway, compiled and run against a stand-in `mex.h` (MATLAB is not available
//! here; the stand-in implements the few C Matrix API functions the gateway uses).

use crate::common;
use crate::standin_mex;

use std::process::Command;

use approx::assert_relative_eq;
use poincare_codegen_c::{CodegenOptions, emit_mex};

const CALLER: &str = r#"
#include "mex.h"
void mexFunction(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]);
int main(int argc, char **argv)
{
    double t = 0.5, x[2] = {0.3, -0.2}, p[2] = {9.81, 0.8}, u[1] = {0};
    mxArray at = {1, 1, &t}, ax = {2, 1, x}, au = {0, 0, u}, ap = {2, 1, p};
    const mxArray *in[4];
    mxArray *out[1];
    in[0] = &at; in[1] = &ax; in[2] = &au; in[3] = &ap;
    if (argc > 1) ax.m = 3; /* a wrong size, to see the gateway refuse it */
    mexFunction(1, out, 4, in);
    printf("%.17g %.17g\n", mxGetPr(out[0])[0], mxGetPr(out[0])[1]);
    return 0;
}
"#;

#[test]
fn mex_gateway_compiles_against_a_standin_and_computes_the_rhs() {
    let model = common::pendulum();
    let src = emit_mex(&model, &CodegenOptions::new()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    src.write_to(dir.path()).unwrap();
    std::fs::write(dir.path().join("mex.h"), standin_mex::MEX_H).unwrap();
    std::fs::write(dir.path().join("caller.c"), CALLER).unwrap();
    let cc = Command::new("cc")
        .args([
            "-O2",
            "-Wall",
            "-Werror",
            "-std=c99",
            "-I.",
            &src.file_name,
            "caller.c",
            "-o",
            "caller",
            "-lm",
        ])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(cc.status.success(), "{}", String::from_utf8_lossy(&cc.stderr));
    let out = Command::new(dir.path().join("caller")).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let v: Vec<f64> = text.split_whitespace().map(|s| s.parse().unwrap()).collect();
    assert_relative_eq!(v[0], -0.2, max_relative = 1e-15);
    assert_relative_eq!(v[1], -(9.81 / 0.8) * 0.3f64.sin(), max_relative = 1e-14);

    let bad = Command::new(dir.path().join("caller")).arg("wrong-size").output().unwrap();
    assert!(!bad.status.success());
    let msg = String::from_utf8_lossy(&bad.stderr);
    assert!(msg.contains("poincare:size") && msg.contains("x must have 2 elements"), "{msg}");
}

/// Whether `name` is a MATLAB identifier: a letter, then letters, digits and `_`, at most 63
/// characters (`isvarname` in MATLAB; Octave also accepts a leading `_`, MATLAB does not).
fn matlab_name(name: &str) -> bool {
    name.len() <= 63
        && name.starts_with(|c: char| c.is_ascii_alphabetic())
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Models named as MATLAB cannot call a function (a leading digit, a `-`, a space, a keyword,
/// a builtin, a name too long) get gateways MATLAB can call: each is built by `mkoctfile --mex`
/// and called from Octave, where the builtins they are named after still work.
#[test]
fn mex_gateways_of_names_matlab_cannot_call_build_and_run_in_octave() {
    let long = "a".repeat(80);
    let cases = [
        ("1abc", "v_1abc_mex"),
        ("2link", "v_2link_mex"),
        ("my-robot", "my_robot_mex"),
        ("double pendulum", "double_pendulum_mex"),
        ("sin", "v_sin_mex"),
        ("ode45", "v_ode45_mex"),
        ("end", "v_end_mex"),
        (long.as_str(), ""),
    ];
    let dir = tempfile::tempdir().unwrap();
    let mut gateways = Vec::new();
    for (name, want) in cases {
        let model = common::pendulum().with_initial_state(name, &[0.3, -0.2]).unwrap();
        let src = emit_mex(&model, &CodegenOptions::new()).unwrap();
        let gateway = src.file_name.strip_suffix(".c").unwrap().to_string();
        if !want.is_empty() {
            assert_eq!(gateway, want, "{name}");
        }
        // Its driver script `<gateway>_run` must be a valid name too.
        assert!(matlab_name(&format!("{gateway}_run")), "{name}: {gateway}");
        assert_eq!(
            src.code.contains(&format!("The model `{name}` is named {}", gateway.trim_end_matches("_mex"))),
            gateway != format!("{name}_mex"),
            "{name}: the renaming comment\n{}",
            &src.code[..400]
        );
        src.write_to(dir.path()).unwrap();
        gateways.push(gateway);
    }
    if !poincare_testkit::tool("octave-cli", "apt-get install octave")
        || !poincare_testkit::tool("mkoctfile", "apt-get install liboctave-dev")
    {
        return;
    }
    let mut script = String::new();
    for g in &gateways {
        let build =
            Command::new("mkoctfile").args(["--mex", &format!("{g}.c")]).current_dir(dir.path()).output();
        let build = build.unwrap();
        assert!(build.status.success(), "{g}: {}", String::from_utf8_lossy(&build.stderr));
        script.push_str(&format!(
            "dx = {g}(0.5, [0.3; -0.2], [], [9.81; 0.8]); printf('%.17g %.17g\\n', dx);\n"
        ));
    }
    // The builtins the models are named after are not shadowed.
    script.push_str("printf('%.17g\\n', sin(0.3));\n[tt, xx] = ode45(@(t, x) -x, [0 1], 1); printf('%.17g\\n', xx(end));\n");
    let out = Command::new("octave-cli")
        .args(["-q", "--no-gui", "--norc", "--eval", &script])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<Vec<f64>> =
        text.lines().map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(lines.len(), gateways.len() + 2, "{text}");
    for (g, v) in gateways.iter().zip(&lines) {
        assert_relative_eq!(v[0], -0.2, max_relative = 1e-15);
        assert_relative_eq!(v[1], -(9.81 / 0.8) * 0.3f64.sin(), max_relative = 1e-14);
        assert_eq!(v.len(), 2, "{g}");
    }
    assert_relative_eq!(lines[gateways.len()][0], 0.3f64.sin(), max_relative = 1e-15);
    assert_relative_eq!(lines[gateways.len() + 1][0], (-1f64).exp(), max_relative = 1e-3);
}
