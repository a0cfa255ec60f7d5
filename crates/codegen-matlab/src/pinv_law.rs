//! The `MATLABSimulate` form for laws too large to print: the function evaluates `D` and `c`,
//! calls `pinv` at run time and integrates the parameter update law with the plant.

use std::fmt::Write;

use poincare_cas::{Expr, Tape};
use poincare_codegen_c::{CodegenError, NameMap};
use poincare_model::ClosedLoopSpec;

use crate::error::MatlabError;
use crate::files::MatlabFiles;
use crate::names::{comment, quoted};
use crate::ode_function::RESERVED;
use crate::statements::tape_code;

/// Writes `zdot = name(t, z, params)` for the closed loop `z = [x; θ̂]`:
/// `u = pinv(D(x, θ̂)) * (v(t, x) − c(x, θ̂))`, `x' = f(t, x, u)`, `θ̂' = g(t, x, θ̂, u)`.
/// The fixed parameters of the spec are fields of `params` (the driver sets them to the
/// spec's values).
///
/// # Errors
/// [`MatlabError::Cas`] when a piece uses a symbol that is not declared in the spec.
pub fn closed_loop_function(spec: &ClosedLoopSpec, name: &str) -> Result<MatlabFiles, MatlabError> {
    let mut names = NameMap::with_reserved(&[RESERVED, &["z", "zdot", "D", "c", "v", "law", "dyn"]].concat());
    let fname = names.get(name);
    let (n_x, n_th, m, n_u) = (spec.states.len(), spec.estimates.len(), spec.drift.len(), spec.inputs.len());
    let params: Vec<Expr> = spec.parameters.iter().map(|(p, _)| *p).collect();

    // Law pieces of (t, x, θ̂, params); dynamics of (t, x, θ̂, u, params).
    let mut law_inputs = vec![spec.time];
    law_inputs.extend(spec.states.iter().chain(&spec.estimates));
    let mut dyn_inputs = law_inputs.clone();
    law_inputs.extend(&params);
    dyn_inputs.extend(spec.inputs.iter().chain(&params));
    let mut law_out: Vec<Expr> = spec.decoupling.as_slice().to_vec();
    law_out.extend(spec.drift.iter().chain(&spec.reference));
    let dyn_out: Vec<Expr> = spec.plant.iter().chain(&spec.update).copied().collect();
    let law_tape = Tape::compile(&law_out, &law_inputs)?;
    let dyn_tape = Tape::compile(&dyn_out, &dyn_inputs)?;

    let shown = comment(name);
    let mut f = format!(
        "function zdot = {fname}(t, z, params)\n\
         % Closed loop `{shown}` written by poincare: u = pinv(D)*(v - c) computed numerically at\n\
         % run time, plant and parameter update law integrated together.\n% State z:\n"
    );
    for (i, s) in spec.states.iter().chain(&spec.estimates).enumerate() {
        let _ = writeln!(f, "%   z({}) = {s}", i + 1);
    }
    let param_fields: Vec<String> =
        params.iter().map(|p| format!("params.{}", names.get(&p.to_string()))).collect();
    f.push_str(&names.comment());
    let zs: Vec<String> = (1..=n_x + n_th).map(|i| format!("z({i})")).collect();
    let t = vec!["t".to_string()];
    let _ = writeln!(
        f,
        "law = {fname}_law(t, [{}]);",
        [t.clone(), zs.clone(), param_fields.clone()].concat().join("; ")
    );
    let _ = writeln!(f, "D = reshape(law(1:{}), {n_u}, {m}).';", m * n_u);
    let _ = writeln!(f, "c = law({}:{});", m * n_u + 1, m * n_u + m);
    let _ = writeln!(f, "v = law({}:{});", m * n_u + m + 1, m * n_u + 2 * m);
    let _ = writeln!(f, "u = pinv(D) * (v - c);");
    let us: Vec<String> = (1..=n_u).map(|i| format!("u({i})")).collect();
    let _ = writeln!(f, "zdot = {fname}_dyn(t, [{}]);", [t, zs, us, param_fields].concat().join("; "));
    f.push_str("end\n");

    let mut files = MatlabFiles::default();
    let mut extra = MatlabFiles::default();
    for (part, tape, n_out) in [("law", &law_tape, law_out.len()), ("dyn", &dyn_tape, dyn_out.len())] {
        let pname = format!("{fname}_{part}");
        let code = tape_code(tape, &pname);
        let _ = writeln!(f, "\nfunction out = {pname}(t, in)");
        f.push_str(&code.body);
        let _ = writeln!(f, "out = zeros({}, 1);", n_out.max(1));
        for (i, slot) in tape.output_slots().iter().enumerate() {
            let _ = writeln!(f, "out({}) = s({});", i + 1, slot + 1);
        }
        f.push_str("end\n");
        f.push_str(&code.local_functions);
        extra.extend(code.extra_files);
    }
    files.push(format!("{fname}.m"), f);
    files.extend(extra);
    Ok(files)
}

/// A driver script `<name>_run.m` for [`closed_loop_function`]: sets `params` to the spec's
/// values, integrates from `z0` over `[0, tf]` with `ode45` at `n_out` output times, and writes
/// `<name>_traj.csv`; plots unless `POINCARE_NO_PLOT` is set.
///
/// # Errors
/// [`MatlabError::Codegen`] ([`CodegenError::Dimension`]) when `z0` does not have one value
/// per state and estimate.
pub fn closed_loop_driver(
    spec: &ClosedLoopSpec,
    name: &str,
    z0: &[f64],
    tf: f64,
    rtol: f64,
    n_out: usize,
) -> Result<String, MatlabError> {
    let mut names = NameMap::with_reserved(&[RESERVED, &["z", "zdot", "D", "c", "v", "law", "dyn"]].concat());
    let fname = names.get(name);
    let n = spec.states.len() + spec.estimates.len();
    if z0.len() != n {
        return Err(CodegenError::Dimension { what: "initial state z0", expected: n, got: z0.len() }.into());
    }
    let mut s = format!(
        "% Simulates the closed loop `{}` with ode45 (written by poincare).\nparams = struct();\n",
        comment(name)
    );
    for (p, v) in &spec.parameters {
        let _ = writeln!(s, "params.{} = {v:?};", names.get(&p.to_string()));
    }
    let z0: Vec<String> = z0.iter().map(|v| format!("{v:?}")).collect();
    let _ = writeln!(s, "z0 = [{}];", z0.join("; "));
    let _ = writeln!(s, "tspan = linspace(0, {tf:?}, {});", n_out.max(2));
    let _ = writeln!(s, "opts = odeset('RelTol', {rtol:?}, 'AbsTol', {rtol:?});");
    let _ = writeln!(s, "[tt, zz] = ode45(@(t, z) {fname}(t, z, params), tspan, z0, opts);");
    let _ = writeln!(s, "dlmwrite('{fname}_traj.csv', [tt, zz], 'precision', '%.17g');");
    let _ = writeln!(s, "if isempty(getenv('POINCARE_NO_PLOT'))");
    let _ =
        writeln!(s, "  plot(tt, zz(:, 1:{})); xlabel('t'); title('{}');", spec.states.len(), quoted(name));
    let _ = writeln!(s, "  print('-dpng', '{fname}_traj.png');");
    let _ = writeln!(s, "end");
    Ok(s)
}
