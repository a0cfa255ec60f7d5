//! Simulink: a level-2 C S-function around the C right-hand side of `poincare-codegen-c`, and a
//! MATLAB script that builds a model around it with `add_block`/`add_line`.
//!
//! The S-function has the model's states as continuous states, one input port with the
//! model's inputs (none when it has no inputs), one output port with the states, and two
//! dialog parameters: the parameter vector and the initial state. It includes the generated
//! model file compiled with `POINCARE_NO_MAIN`, so the code Simulink runs is exactly the C
//! that `poincare-codegen-c` compiles and tests. Simulink itself cannot be run here: this
//! crate's tests compile the S-function against a small stand-in `simstruc.h` and drive its
//! callbacks from a stand-in `simulink.c`. For a closed loop (plant, law and parameter
//! estimates in one block) see [`crate::simulink_closed_loop_files`].

use std::fmt::Write;

use poincare_codegen_c::{CodegenOptions, NameMap, emit_c};
use poincare_model::OdeModel;

use crate::error::MatlabError;
use crate::files::MatlabFiles;
use crate::names::comment;

/// The longest suffix after a block's stem: its script `<id>_build_model.m`.
const SUFFIXES: &str = "_build_model";

/// The renamings of `names` as lines of the S-function's opening comment.
fn renamed(names: &NameMap) -> String {
    names
        .renamed()
        .iter()
        .map(|(name, id)| {
            format!("\n   The model `{}` is named {id} here (a valid MATLAB name).", c_text(name))
        })
        .collect()
}

/// `s` inside a C comment.
fn c_text(s: &str) -> String {
    comment(s).replace("*/", "*\\/")
}

/// The files of a Simulink block for `model`: `<id>_sfun.c`, `<id>_build_model.m` and the
/// model's C file (named as [`poincare_codegen_c::emit_c`] names it).
///
/// `<id>` is the model's name as a MATLAB identifier ([`NameMap`], as in the `matlab`
/// target: `2link` is `v_2link`, `my-robot` is `my_robot`, `sin` is `v_sin`), short enough
/// that the S-function `<id>_sfun`, the script `<id>_build_model` and the Simulink model
/// `<id>_model` are valid names; both files say what was renamed.
///
/// # Errors
/// [`MatlabError::Codegen`] when the C code cannot be generated.
///
/// # Example
/// ```
/// use poincare_cas::Expr;
/// use poincare_codegen_matlab::simulink_files;
/// use poincare_model::OdeModel;
///
/// let (t, x) = (Expr::symbol("t"), Expr::symbol("x"));
/// let model = OdeModel::builder(t).name("2link").state(x, -x).initial(x, 1.0).build().unwrap();
/// let files = simulink_files(&model, 1.0, 1e-6).unwrap();
/// let names: Vec<&str> = files.files().iter().map(|f| f.name.as_str()).collect();
/// assert_eq!(names, ["v_2link_sfun.c", "v_2link_build_model.m", "v_2link.c"]);
/// assert!(files.files()[1].contents.contains("%   2link -> v_2link"));
/// ```
pub fn simulink_files(model: &OdeModel, tf: f64, rtol: f64) -> Result<MatlabFiles, MatlabError> {
    let c = emit_c(model, &CodegenOptions::new())?;
    let mut names = NameMap::default().leaving_room(SUFFIXES.len());
    let id = names.get(model.name());
    let (nu, np) = (model.n_inputs(), model.n_parameters());
    let mut files = MatlabFiles::default();
    files.push(format!("{id}_sfun.c"), sfunction(&id, &c.file_name, nu > 0, &renamed(&names)));
    files.push(format!("{id}_build_model.m"), build_script(model, &id, &names, nu, np, tf, rtol)?);
    files.push(c.file_name, c.code);
    Ok(files)
}

/// The opening of an S-function: the comment `doc`, the includes and `mdlCheckParameters` for
/// the dialog parameters `params` (POINCARE_NP values) and `<state>0` (POINCARE_NX values).
pub(crate) fn sfunction_head(id: &str, c_file: &str, doc: &str, state: &str) -> String {
    format!(
        "/* {id}_sfun.c: {doc}\n*/\n\
         #define S_FUNCTION_NAME {id}_sfun\n#define S_FUNCTION_LEVEL 2\n#include \"simstruc.h\"\n\n\
         #define POINCARE_NO_MAIN\n#include \"{c_file}\"\n\n\
         #define MDL_CHECK_PARAMETERS\nstatic void mdlCheckParameters(SimStruct *S)\n{{\n    \
         if (mxGetNumberOfElements(ssGetSFcnParam(S, 0)) != POINCARE_NP)\n        \
         ssSetErrorStatus(S, \"params must have POINCARE_NP elements\");\n    \
         else if (mxGetNumberOfElements(ssGetSFcnParam(S, 1)) != POINCARE_NX)\n        \
         ssSetErrorStatus(S, \"{state}0 must have POINCARE_NX elements\");\n}}\n\n"
    )
}

/// Continuous sample time, and the initial states from dialog parameter 2 (`<state>0`).
pub(crate) fn sample_times_and_initial_conditions(state: &str) -> String {
    format!(
        "static void mdlInitializeSampleTimes(SimStruct *S)\n{{\n    \
         ssSetSampleTime(S, 0, CONTINUOUS_SAMPLE_TIME);\n    ssSetOffsetTime(S, 0, 0.0);\n}}\n\n\
         #define MDL_INITIALIZE_CONDITIONS\nstatic void mdlInitializeConditions(SimStruct *S)\n{{\n    \
         real_T *{state} = ssGetContStates(S);\n    const real_T *{state}0 = mxGetPr(ssGetSFcnParam(S, 1));\n    \
         int_T i;\n    for (i = 0; i < POINCARE_NX; ++i) {state}[i] = {state}0[i];\n}}\n\n"
    )
}

/// `mdlTerminate` and the closing includes every S-function ends with.
pub(crate) const SFUNCTION_TAIL: &str = "static void mdlTerminate(SimStruct *S)\n{\n    (void)S;\n}\n\n\
     #ifdef MATLAB_MEX_FILE\n#include \"simulink.c\"\n#else\n#include \"cg_sfun.h\"\n#endif\n";

fn sfunction(id: &str, c_file: &str, has_inputs: bool, renamed: &str) -> String {
    let doc = format!(
        "level-2 C S-function generated by poincare.\n   \
         Build in MATLAB with `mex {id}_sfun.c`. Dialog parameters: params (POINCARE_NP values),\n   \
         x0 (POINCARE_NX values). Input port: the model's inputs; output port: the states.{renamed}"
    );
    let mut s = sfunction_head(id, c_file, &doc, "x");
    s.push_str("static void mdlInitializeSizes(SimStruct *S)\n{\n    ssSetNumSFcnParams(S, 2);\n");
    s.push_str("    if (ssGetNumSFcnParams(S) != ssGetSFcnParamsCount(S)) return;\n");
    s.push_str("    mdlCheckParameters(S);\n    if (ssGetErrorStatus(S) != NULL) return;\n");
    s.push_str("    ssSetNumContStates(S, POINCARE_NX);\n    ssSetNumDiscStates(S, 0);\n");
    if has_inputs {
        s.push_str(
            "    if (!ssSetNumInputPorts(S, 1)) return;\n    ssSetInputPortWidth(S, 0, POINCARE_NU);\n",
        );
        s.push_str("    ssSetInputPortDirectFeedThrough(S, 0, 0);\n");
    } else {
        s.push_str("    if (!ssSetNumInputPorts(S, 0)) return;\n");
    }
    s.push_str("    if (!ssSetNumOutputPorts(S, 1)) return;\n    ssSetOutputPortWidth(S, 0, POINCARE_NX);\n");
    s.push_str("    ssSetNumSampleTimes(S, 1);\n    ssSetOptions(S, SS_OPTION_EXCEPTION_FREE_CODE);\n}\n\n");
    s.push_str(&sample_times_and_initial_conditions("x"));
    s.push_str(
        "static void mdlOutputs(SimStruct *S, int_T tid)\n{\n    \
         real_T *y = ssGetOutputPortRealSignal(S, 0);\n    const real_T *x = ssGetContStates(S);\n    int_T i;\n    \
         (void)tid;\n    for (i = 0; i < POINCARE_NX; ++i) y[i] = x[i];\n}\n\n",
    );
    s.push_str("#define MDL_DERIVATIVES\nstatic void mdlDerivatives(SimStruct *S)\n{\n");
    s.push_str("    double u[POINCARE_NU_ALLOC] = {0};\n");
    if has_inputs {
        s.push_str("    InputRealPtrsType up = ssGetInputPortRealSignalPtrs(S, 0);\n    int_T i;\n");
        s.push_str("    for (i = 0; i < POINCARE_NU; ++i) u[i] = *up[i];\n");
    }
    s.push_str(
        "    rhs(ssGetT(S), ssGetContStates(S), u, mxGetPr(ssGetSFcnParam(S, 0)), ssGetdX(S));\n}\n\n",
    );
    s.push_str(SFUNCTION_TAIL);
    s
}

fn build_script(
    model: &OdeModel,
    id: &str,
    names: &NameMap,
    nu: usize,
    np: usize,
    tf: f64,
    rtol: f64,
) -> Result<String, MatlabError> {
    let params: Vec<String> =
        model.parameter_defaults().iter().map(|v| format!("{:?}", v.unwrap_or(0.0))).collect();
    let x0: Vec<String> = model.initial_values().iter().map(|v| format!("{:?}", v.unwrap_or(0.0))).collect();
    let mut s = format!(
        "% Builds the Simulink model `{id}_model` around the S-function {id}_sfun (written by poincare).\n"
    );
    s.push_str(&names.comment());
    let _ = writeln!(s, "% Parameters, in order:");
    for p in model.parameters() {
        let _ = writeln!(s, "%   {}", comment(&p.to_string()));
    }
    let _ = writeln!(s, "mex {id}_sfun.c");
    let _ = writeln!(s, "params = [{}];  % {np} values", params.join("; "));
    let _ = writeln!(s, "x0 = [{}];", x0.join("; "));
    let _ = writeln!(s, "model = '{id}_model';");
    let _ = writeln!(s, "new_system(model);\nopen_system(model);");
    let _ = writeln!(
        s,
        "add_block('simulink/User-Defined Functions/S-Function', [model '/{id}'], 'FunctionName', '{id}_sfun', 'Parameters', 'params, x0');"
    );
    if nu > 0 {
        let _ =
            writeln!(s, "add_block('simulink/Sources/Constant', [model '/u'], 'Value', 'zeros({nu}, 1)');");
        let _ = writeln!(s, "add_line(model, 'u/1', '{id}/1');");
    }
    let _ = writeln!(s, "add_block('simulink/Sinks/Scope', [model '/scope']);");
    let _ =
        writeln!(s, "add_block('simulink/Sinks/To Workspace', [model '/states'], 'VariableName', 'states');");
    let _ = writeln!(s, "add_line(model, '{id}/1', 'scope/1');\nadd_line(model, '{id}/1', 'states/1');");
    let _ = writeln!(s, "set_param(model, 'Solver', 'ode45', 'StopTime', '{tf:?}', 'RelTol', '{rtol:?}');");
    let _ = writeln!(s, "save_system(model);");
    Ok(s)
}
