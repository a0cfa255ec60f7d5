//! The closed loop in Fortran and behind a MEX gateway: the same numbers as the C closed loop
//! and the JIT, and the rank-loss stop. The gateway is compiled against a stand-in `mex.h`
//! (the few C Matrix API functions it uses).

use crate::loops;
use crate::standin_mex;

use std::process::Command;

use poincare_codegen_c::{
    CodegenError, CodegenOptions, emit_closed_loop_mex, fortran_available, simulate_closed_loop_c,
    simulate_closed_loop_fortran,
};
use poincare_model::InterpretedClosedLoop;
use poincare_model::OdeSystem;

#[test]
fn the_fortran_closed_loop_runs_as_the_c_one_and_stops_at_a_rank_loss() {
    let opts = CodegenOptions::new().n_output(20).rtol(1e-10).atol(1e-12);
    if !poincare_testkit::tool("gfortran", "apt-get install gfortran") || !fortran_available(&opts) {
        return;
    }
    let spec = loops::wide();
    let z0 = [0.4, 0.0, 0.0];
    let c = simulate_closed_loop_c(&spec, &z0, 4.0, &opts).unwrap();
    let f = simulate_closed_loop_fortran(&spec, &z0, 4.0, &opts).unwrap();
    assert_eq!(f.names(), c.names());
    assert_eq!(f.times(), c.times());
    // The same tapes, least-norm solve and driver: the same numbers.
    for (a, b) in f.rows().map(|r| r.1).zip(c.rows().map(|r| r.1)) {
        for (p, q) in a.iter().zip(b) {
            assert!((p - q).abs() <= 1e-14 * q.abs().max(1.0), "{a:?} vs {b:?}");
        }
    }
    // D loses rank at t = 1.
    let err = simulate_closed_loop_fortran(&loops::losing_rank(), &[1.0, 0.5], 2.0, &opts).unwrap_err();
    let text = err.to_string();
    assert!(matches!(err, CodegenError::RunFailed { .. }), "{text}");
    assert!(text.contains("rank loss") && text.contains("at t = 1.0"), "{text}");
}

/// Calls `[dz, u] = closed_loop_mex(t, z, p)` of the wide loop (3 states, 4 parameters, 2
/// inputs) at `t`, `z` given on the command line and prints `dz` then `u`.
const CALLER: &str = r#"
#include "mex.h"
void mexFunction(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]);
int main(int argc, char **argv)
{
    double t = atof(argv[1]), z[3] = {atof(argv[2]), atof(argv[3]), atof(argv[4])};
    double p[4] = {0.7, 3.0, 2.0, 0.1};
    mxArray at = {1, 1, &t}, az = {3, 1, z}, ap = {4, 1, p};
    const mxArray *in[3];
    mxArray *out[2];
    int i;
    in[0] = &at; in[1] = &az; in[2] = &ap;
    mexFunction(2, out, 3, in);
    for (i = 0; i < 3; ++i) printf("%.17g ", mxGetPr(out[0])[i]);
    printf("%.17g %.17g\n", mxGetPr(out[1])[0], mxGetPr(out[1])[1]);
    return 0;
}
"#;

#[test]
fn the_closed_loop_mex_gateway_returns_the_jit_derivative_and_input() {
    if !poincare_testkit::tool("cc", "apt-get install gcc") {
        return;
    }
    let spec = loops::wide();
    let src = emit_closed_loop_mex(&spec, &CodegenOptions::new()).unwrap();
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
    let mut jit = InterpretedClosedLoop::new(&spec).unwrap();
    for (t, z) in [(0.3, [0.4, -0.1, 0.2]), (2.5, [-1.2, 0.7, 0.05])] {
        let args: Vec<String> = [t, z[0], z[1], z[2]].iter().map(|v| format!("{v:?}")).collect();
        let out = Command::new(dir.path().join("caller")).args(&args).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let got: Vec<f64> =
            String::from_utf8(out.stdout).unwrap().split_whitespace().map(|v| v.parse().unwrap()).collect();
        let mut dz = [0.0; 3];
        jit.rhs(t, &z, &mut dz).unwrap();
        let want: Vec<f64> = dz.iter().chain(jit.last_input()).copied().collect();
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).abs() <= 1e-14 * w.abs().max(1.0), "{got:?} vs {want:?}");
        }
    }
}
