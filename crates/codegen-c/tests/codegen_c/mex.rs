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
