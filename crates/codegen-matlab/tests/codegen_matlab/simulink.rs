//! The Simulink S-functions (of a model, of a closed loop) compiled against a stand-in
//! `simstruc.h` (written here: Simulink is not available) and driven through their callbacks,
//! compared with poincare's own simulation.

use std::process::Command;

use crate::loops;

use poincare_cas::Expr;
use poincare_codegen_matlab::{simulink_closed_loop_files, simulink_files};
use poincare_model::{InterpretedClosedLoop, InterpretedModel};
use poincare_model::{Method, OdeModel, OdeSystem, SolverOptions, simulate};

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
    int nparams_expected, nparams_given, ncont, nin, nout, in_width, out_width[2];
    const mxArray *params[2];
    const char *err;
    double t, *x, *dx, *y[2];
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
#define ssSetOutputPortWidth(S, p, w) ((S)->out_width[p] = (w))
#define ssSetNumSampleTimes(S, n) ((void)(n))
#define ssSetOptions(S, o) ((void)(o))
#define ssSetSampleTime(S, i, v) ((void)(v))
#define ssSetOffsetTime(S, i, v) ((void)(v))
#define ssGetContStates(S) ((S)->x)
#define ssGetdX(S) ((S)->dx)
#define ssGetT(S) ((S)->t)
#define ssGetOutputPortRealSignal(S, p) ((S)->y[p])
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
    s.x = x; s.dx = dx; s.y[0] = y; s.uptrs[0] = &u;
    mdlInitializeSizes(&s);
    if (s.err || s.ncont != 2 || s.in_width != 1 || s.out_width[0] != 2) { printf("bad sizes\n"); return 1; }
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

/// The torque pendulum q' = w, w' = -(g/l) sin q - c w + u, named `name`.
fn torque_pendulum(name: &str) -> OdeModel {
    let s = Expr::symbol;
    let (t, q, w, u, g, l, c) = (s("t"), s("q"), s("w"), s("u"), s("g"), s("l"), s("c"));
    OdeModel::builder(t)
        .name(name)
        .state(q, w)
        .state(w, -g / l * q.sin() - c * w + u)
        .input(u)
        .parameter(g, Some(9.81))
        .parameter(l, Some(0.8))
        .parameter(c, Some(0.25))
        .initial(q, 0.4)
        .initial(w, 0.0)
        .build()
        .unwrap()
}

/// Compiles the S-function `files` of [`torque_pendulum`] against the stand-ins, runs the
/// stand-in engine over 2 s and compares with poincare's simulation.
fn sfunction_integrates_like_poincare(
    files: &poincare_codegen_matlab::MatlabFiles,
    model: &OdeModel,
    tag: &str,
) {
    let dir = std::env::temp_dir().join(format!("poincare-sfun-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    files.write_to(&dir).unwrap();
    std::fs::write(dir.join("simstruc.h"), SIMSTRUC_H).unwrap();
    std::fs::write(dir.join("simulink.c"), SIMULINK_C).unwrap();
    let exe = dir.join("sfun_test");
    let out = Command::new("cc")
        .args(["-std=c99", "-O2", "-Wall", "-Werror", "-DMATLAB_MEX_FILE", "-I"])
        .arg(&dir)
        .arg(dir.join(&files.files()[0].name))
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
    let _ = std::fs::remove_dir_all(&dir);

    let compiled = InterpretedModel::new(model, false).unwrap();
    let mut sys = compiled.bind(&[0.3], &[9.81, 0.8, 0.25]).unwrap();
    let opts = SolverOptions { rtol: 1e-11, atol: 1e-13, ..Default::default() };
    let ours = simulate(&mut sys, Method::Dopri5, 0.0, &[0.4, 0.0], 2.0, &opts, None).unwrap();
    let (_, last) = ours.last().unwrap();
    for i in 0..2 {
        approx::assert_abs_diff_eq!(got[i], last[i], epsilon = 1e-9);
    }
}

#[test]
fn sfunction_compiles_against_stand_in_and_integrates_like_poincare() {
    let model = torque_pendulum("torque pendulum");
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
    sfunction_integrates_like_poincare(&files, &model, "torque");
}

/// Octave stand-ins for the Simulink functions a build script calls: each checks that the
/// names it is given are names MATLAB accepts (a letter first: Octave itself also takes a
/// leading `_`) and logs its call to `calls.txt`; `mex` checks that the file exists.
const SIMULINK_STUBS: &[(&str, &str)] = &[
    (
        "valid_name.m",
        "function valid_name(what, s)\n  if isempty(regexp(s, '^[A-Za-z][A-Za-z0-9_]{0,62}$', 'once'))\n    error('stub:name', '%s `%s` is not a valid MATLAB name', what, s);\n  end\nend\n",
    ),
    (
        "log_call.m",
        "function log_call(varargin)\n  f = fopen('calls.txt', 'a');\n  fprintf(f, '%s|', varargin{:});\n  fprintf(f, '\\n');\n  fclose(f);\nend\n",
    ),
    (
        "mex.m",
        "function mex(file)\n  if exist(file, 'file') ~= 2, error('stub:mex', 'no file %s', file); end\n  [~, stem] = fileparts(file);\n  valid_name('mex function', stem);\n  log_call('mex', file);\nend\n",
    ),
    (
        "new_system.m",
        "function new_system(m)\n  valid_name('model', m);\n  log_call('new_system', m);\nend\n",
    ),
    ("open_system.m", "function open_system(m)\n  log_call('open_system', m);\nend\n"),
    (
        "add_block.m",
        "function add_block(src, dst, varargin)\n  for i = 1:2:numel(varargin)\n    if strcmp(varargin{i}, 'FunctionName'), valid_name('S-function', varargin{i + 1}); end\n  end\n  log_call('add_block', src, dst, varargin{:});\nend\n",
    ),
    ("add_line.m", "function add_line(m, a, b)\n  log_call('add_line', m, a, b);\nend\n"),
    ("set_param.m", "function set_param(m, varargin)\n  log_call('set_param', m, varargin{:});\nend\n"),
    ("save_system.m", "function save_system(m)\n  log_call('save_system', m);\nend\n"),
];

/// Models named as MATLAB cannot name a function (a leading digit, a `-`, a builtin, a name
/// too long) get S-functions, scripts and Simulink models with valid names: the S-function
/// compiles and integrates like poincare, and the build script, run by its name in Octave
/// with stand-ins for Simulink's functions, builds the model from valid names.
#[test]
fn sfunctions_of_names_matlab_cannot_take_are_renamed_and_their_scripts_run() {
    let long = "b".repeat(90);
    let cases = [
        ("2link", "v_2link"),
        ("1abc", "v_1abc"),
        ("my-robot", "my_robot"),
        ("sin", "v_sin"),
        ("ode45", "v_ode45"),
        (long.as_str(), ""),
    ];
    let octave = poincare_testkit::tool("octave-cli", "apt-get install octave");
    for (k, (name, want)) in cases.into_iter().enumerate() {
        let model = torque_pendulum(name);
        let files = simulink_files(&model, 2.0, 1e-7).unwrap();
        let sfun = files.files()[0].name.strip_suffix("_sfun.c").unwrap().to_string();
        if !want.is_empty() {
            assert_eq!(sfun, want, "{name}");
        }
        assert_eq!(files.files()[1].name, format!("{sfun}_build_model.m"));
        assert!(format!("{sfun}_build_model").len() <= 63, "{sfun}");
        let script = &files.files()[1].contents;
        assert_eq!(script.contains(&format!("%   {name} -> {sfun}")), name != sfun, "{script}");
        sfunction_integrates_like_poincare(&files, &model, &format!("name{k}"));
        if !octave {
            continue;
        }
        let dir = std::env::temp_dir().join(format!("poincare-sfun-octave{k}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        files.write_to(&dir).unwrap();
        for (file, text) in SIMULINK_STUBS {
            std::fs::write(dir.join(file), text).unwrap();
        }
        let out = Command::new("octave-cli")
            .args(["-q", "--no-gui", "--norc", "--eval", &format!("{sfun}_build_model")])
            .current_dir(&dir)
            .output()
            .unwrap();
        assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
        let calls = std::fs::read_to_string(dir.join("calls.txt")).unwrap();
        for needle in [
            format!("mex|{sfun}_sfun.c|"),
            format!("new_system|{sfun}_model|"),
            format!("FunctionName|{sfun}_sfun|"),
            format!("add_line|{sfun}_model|u/1|{sfun}/1|"),
            format!("save_system|{sfun}_model|"),
        ] {
            assert!(calls.contains(&needle), "{needle} in\n{calls}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// Stands in for Simulink's engine on the closed-loop S-function (`NZ` states, `NUC` plant
/// inputs, `NP` parameters, `PARAMS`, `Z0`, `STEPS`, `H` defined before it): sizes and
/// conditions, one output and derivative evaluation at t = 0 (printed), then classical RK4
/// through mdlDerivatives, printing z and u at the end.
const SIMULINK_CL_C: &str = r#"
#include <stdio.h>
static void print(const double *v, int n) { int i; for (i = 0; i < n; ++i) printf("%.17g ", v[i]); printf("\n"); }
int main(void)
{
    SimStruct s = {0};
    double params[NP] = PARAMS, z0[NZ] = Z0;
    mxArray p = {NP, params}, ic = {NZ, z0};
    double z[NZ], dz[NZ], y[NZ], u[NUC], k[4][NZ], zs[NZ];
    int n, j, i;
    s.params[0] = &p; s.params[1] = &ic; s.nparams_given = 2;
    s.x = z; s.dx = dz; s.y[0] = y; s.y[1] = u;
    mdlInitializeSizes(&s);
    if (s.err || s.ncont != NZ || s.nin != 0 || s.nout != 2 || s.out_width[0] != NZ || s.out_width[1] != NUC) {
        printf("bad sizes\n");
        return 1;
    }
    mdlInitializeSampleTimes(&s);
    mdlInitializeConditions(&s);
    mdlOutputs(&s, 0);
    mdlDerivatives(&s);
    if (s.err) { printf("%s\n", s.err); return 1; }
    print(y, NZ); print(u, NUC); print(dz, NZ);
    for (n = 0; n < STEPS; ++n) {
        double t0 = n * H, z_saved[NZ];
        for (i = 0; i < NZ; ++i) z_saved[i] = z[i];
        for (j = 0; j < 4; ++j) {
            double c = (j == 0) ? 0.0 : (j == 3 ? 1.0 : 0.5);
            for (i = 0; i < NZ; ++i) zs[i] = z_saved[i] + (j == 0 ? 0.0 : c * H * k[j - 1][i]);
            for (i = 0; i < NZ; ++i) z[i] = zs[i];
            s.t = t0 + c * H;
            mdlDerivatives(&s);
            if (s.err) { printf("%s at t = %.17g\n", s.err, s.t); return 1; }
            for (i = 0; i < NZ; ++i) k[j][i] = dz[i];
        }
        for (i = 0; i < NZ; ++i) z[i] = z_saved[i] + H / 6.0 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
    }
    s.t = STEPS * H;
    mdlOutputs(&s, 0);
    mdlTerminate(&s);
    print(y, NZ); print(u, NUC);
    return s.err ? 1 : 0;
}
"#;

/// Compiles `<id>_sfun.c` of `files` with the stand-ins and the engine `engine` (preceded by
/// `defines`), runs it, and returns its output lines as numbers.
fn run_standin(
    files: &poincare_codegen_matlab::MatlabFiles,
    tag: &str,
    defines: &str,
    engine: &str,
) -> Vec<Vec<f64>> {
    let dir = std::env::temp_dir().join(format!("poincare-sfun-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    files.write_to(&dir).unwrap();
    std::fs::write(dir.join("simstruc.h"), SIMSTRUC_H).unwrap();
    std::fs::write(dir.join("simulink.c"), format!("{defines}{engine}")).unwrap();
    let exe = dir.join("sfun_test");
    let out = Command::new("cc")
        .args(["-std=c99", "-O2", "-Wall", "-Werror", "-DMATLAB_MEX_FILE", "-I"])
        .arg(&dir)
        .arg(dir.join(&files.files()[0].name))
        .arg("-o")
        .arg(&exe)
        .arg("-lm")
        .output()
        .expect("cc");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let run = Command::new(&exe).output().unwrap();
    let text = String::from_utf8_lossy(&run.stdout).into_owned();
    assert!(run.status.success(), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
    text.lines().map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect()).collect()
}

#[test]
fn closed_loop_sfunction_matches_poincare_closed_loop() {
    let spec = loops::wide();
    let z0 = [0.4, 0.0, 0.2];
    let files = simulink_closed_loop_files(&spec, &z0, 1.0, 1e-8).unwrap();
    let names: Vec<&str> = files.files().iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["closed_loop_sfun.c", "closed_loop_build_model.m", "closed_loop.c"]);
    let script = &files.files()[1].contents;
    for needle in [
        "mex closed_loop_sfun.c",
        "add_block('simulink/User-Defined Functions/S-Function', [model '/closed_loop'], 'FunctionName', 'closed_loop_sfun', 'Parameters', 'params, z0');",
        "add_line(model, 'closed_loop/2', 'inputs/1');",
        "params = [0.7; 3.0; 2.0; 0.1];",
        "z0 = [0.4; 0.0; 0.2];",
    ] {
        assert!(script.contains(needle), "{needle} in\n{script}");
    }
    assert!(simulink_closed_loop_files(&spec, &z0[..2], 1.0, 1e-8).is_err());

    let (steps, h) = (1000, 1e-3);
    let defines = format!(
        "#define NZ 3\n#define NUC 2\n#define NP 4\n#define PARAMS {{0.7, 3.0, 2.0, 0.1}}\n\
         #define Z0 {{0.4, 0.0, 0.2}}\n#define STEPS {steps}\n#define H {h:e}\n"
    );
    let rows = run_standin(&files, "cl", &defines, SIMULINK_CL_C);
    assert_eq!(rows.len(), 5, "{rows:?}");

    // One evaluation at (0, z0) against the JIT closed loop.
    let mut cl = InterpretedClosedLoop::new(&spec).unwrap();
    let mut dz = [0.0; 3];
    cl.rhs(0.0, &z0, &mut dz).unwrap();
    let close = |got: &[f64], want: &[f64], tol: f64| {
        assert_eq!(got.len(), want.len());
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() <= tol * (1.0 + w.abs()), "S-function {got:?} vs poincare {want:?}");
        }
    };
    close(&rows[0], &z0, 0.0);
    close(&rows[1], cl.last_input(), 1e-13);
    close(&rows[2], &dz, 1e-13);

    // RK4 with h = 1e-3 over [0, 1] against an adaptive run at rtol 1e-12.
    let opts = SolverOptions { rtol: 1e-12, atol: 1e-14, ..Default::default() };
    let ours = simulate(&mut cl, Method::Dopri5, 0.0, &z0, 1.0, &opts, None).unwrap();
    let (_, last) = ours.last().unwrap();
    close(&rows[3], last, 1e-9);
    let mut u = [0.0; 2];
    cl.control(1.0, last, &mut u).unwrap();
    close(&rows[4], &u, 1e-9);
}
