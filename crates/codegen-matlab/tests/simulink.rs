//! The Simulink S-function compiled against a stand-in `simstruc.h` (written here: Simulink is
//! not available) and driven through its callbacks, compared with poincare's own simulation.

use std::process::Command;

use poincare_cas::Expr;
use poincare_codegen_matlab::simulink_files;
use poincare_jit::{CompiledModel, Method, OdeModel, SolverOptions, simulate};

/// Just the part of the SimStruct API the generated S-function uses.
const SIMSTRUC_H: &str = r#"
#include <stddef.h>
typedef double real_T;
typedef int int_T;
typedef struct { size_t n; double *pr; } mxArray;
static size_t mxGetNumberOfElements(const mxArray *a) { return a->n; }
static double *mxGetPr(const mxArray *a) { return a->pr; }
typedef const real_T *const *InputRealPtrsType;
typedef struct SimStruct {
    int nparams_expected, nparams_given, ncont, nin, nout, in_width, out_width;
    const mxArray *params[2];
    const char *err;
    double t, *x, *dx, *y;
    const real_T *uptrs[16];
} SimStruct;
#define CONTINUOUS_SAMPLE_TIME 0.0
#define SS_OPTION_EXCEPTION_FREE_CODE 1
#define ssSetNumSFcnParams(S, n) ((S)->nparams_expected = (n))
#define ssGetNumSFcnParams(S) ((S)->nparams_expected)
#define ssGetSFcnParamsCount(S) ((S)->nparams_given)
#define ssGetSFcnParam(S, i) ((S)->params[i])
#define ssSetErrorStatus(S, msg) ((S)->err = (msg))
#define ssGetErrorStatus(S) ((S)->err)
#define ssSetNumContStates(S, n) ((S)->ncont = (n))
#define ssSetNumDiscStates(S, n) ((void)(n))
#define ssSetNumInputPorts(S, n) ((S)->nin = (n), 1)
#define ssSetInputPortWidth(S, p, w) ((S)->in_width = (w))
#define ssSetInputPortDirectFeedThrough(S, p, f) ((void)(f))
#define ssSetNumOutputPorts(S, n) ((S)->nout = (n), 1)
#define ssSetOutputPortWidth(S, p, w) ((S)->out_width = (w))
#define ssSetNumSampleTimes(S, n) ((void)(n))
#define ssSetOptions(S, o) ((void)(o))
#define ssSetSampleTime(S, i, v) ((void)(v))
#define ssSetOffsetTime(S, i, v) ((void)(v))
#define ssGetContStates(S) ((S)->x)
#define ssGetdX(S) ((S)->dx)
#define ssGetT(S) ((S)->t)
#define ssGetOutputPortRealSignal(S, p) ((S)->y)
#define ssGetInputPortRealSignalPtrs(S, p) ((InputRealPtrsType)(S)->uptrs)
"#;

/// Stands in for Simulink's engine: sizes, conditions, then classical RK4 through
/// mdlDerivatives, printing the outputs at the end.
const SIMULINK_C: &str = r#"
#include <stdio.h>
int main(void)
{
    SimStruct s = {0};
    double params[3] = {9.81, 0.8, 0.25}, x0[2] = {0.4, 0.0}, u = 0.3;
    mxArray p = {3, params}, ic = {2, x0};
    double x[2], dx[2], y[2], k[4][2], xs[2];
    int n, j, i;
    const double h = 1e-4;
    s.params[0] = &p; s.params[1] = &ic; s.nparams_given = 2;
    s.x = x; s.dx = dx; s.y = y; s.uptrs[0] = &u;
    mdlInitializeSizes(&s);
    if (s.err || s.ncont != 2 || s.in_width != 1 || s.out_width != 2) { printf("bad sizes\n"); return 1; }
    mdlInitializeSampleTimes(&s);
    mdlInitializeConditions(&s);
    for (n = 0; n < 20000; ++n) {
        double t0 = n * h, x_saved[2] = {x[0], x[1]};
        for (j = 0; j < 4; ++j) {
            double c = (j == 0) ? 0.0 : (j == 3 ? 1.0 : 0.5);
            for (i = 0; i < 2; ++i) xs[i] = x_saved[i] + (j == 0 ? 0.0 : c * h * k[j - 1][i]);
            x[0] = xs[0]; x[1] = xs[1]; s.t = t0 + c * h;
            mdlDerivatives(&s);
            k[j][0] = dx[0]; k[j][1] = dx[1];
        }
        for (i = 0; i < 2; ++i) x[i] = x_saved[i] + h / 6.0 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
    }
    mdlOutputs(&s, 0);
    mdlTerminate(&s);
    printf("%.17g %.17g\n", y[0], y[1]);
    return 0;
}
"#;

#[test]
fn sfunction_compiles_against_stand_in_and_integrates_like_poincare() {
    let s = Expr::symbol;
    let (t, q, w, u, g, l, c) = (s("t"), s("q"), s("w"), s("u"), s("g"), s("l"), s("c"));
    let model = OdeModel::builder(t)
        .name("torque pendulum")
        .state(q, w)
        .state(w, -g / l * q.sin() - c * w + u)
        .input(u)
        .parameter(g, Some(9.81))
        .parameter(l, Some(0.8))
        .parameter(c, Some(0.25))
        .initial(q, 0.4)
        .initial(w, 0.0)
        .build()
        .unwrap();
    let files = simulink_files(&model, 2.0, 1e-7).unwrap();
    let names: Vec<&str> = files.files().iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["torque_pendulum_sfun.c", "torque_pendulum_build_model.m", "torque_pendulum.c"]);
    let script = &files.files()[1].contents;
    for needle in [
        "add_block('simulink/User-Defined Functions/S-Function'",
        "add_line(model, 'u/1'",
        "mex torque_pendulum_sfun.c",
    ] {
        assert!(script.contains(needle), "{needle} in\n{script}");
    }

    let dir = std::env::temp_dir().join(format!("poincare-sfun-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    files.write_to(&dir).unwrap();
    std::fs::write(dir.join("simstruc.h"), SIMSTRUC_H).unwrap();
    std::fs::write(dir.join("simulink.c"), SIMULINK_C).unwrap();
    let exe = dir.join("sfun_test");
    let out = Command::new("cc")
        .args(["-std=c99", "-O2", "-Wall", "-Werror", "-DMATLAB_MEX_FILE", "-I"])
        .arg(&dir)
        .arg(dir.join("torque_pendulum_sfun.c"))
        .arg("-o")
        .arg(&exe)
        .arg("-lm")
        .output()
        .expect("cc");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let run = Command::new(&exe).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stdout));
    let text = String::from_utf8_lossy(&run.stdout);
    let got: Vec<f64> = text.split_whitespace().map(|v| v.parse().unwrap()).collect();

    let compiled = CompiledModel::new(&model, false).unwrap();
    let mut sys = compiled.bind(&[0.3], &[9.81, 0.8, 0.25]).unwrap();
    let opts = SolverOptions { rtol: 1e-11, atol: 1e-13, ..Default::default() };
    let ours = simulate(&mut sys, Method::Dopri5, 0.0, &[0.4, 0.0], 2.0, &opts, None).unwrap();
    let (_, last) = ours.last().unwrap();
    for i in 0..2 {
        approx::assert_abs_diff_eq!(got[i], last[i], epsilon = 1e-9);
    }
}
