//! A driver script: simulate with `ode45`, write the trajectory as CSV, plot the states.

use std::fmt::Write;

use poincare_jit::OdeModel;

use crate::error::MatlabError;
use crate::names::NameMap;
use crate::ode_function::RESERVED;

/// A script `<name>_run.m` that sets the parameters and initial state, integrates from 0 to
/// `tf` with `ode45` at `n_out` equally spaced output times and relative tolerance `rtol`,
/// writes `<name>_traj.csv` (`t` then the states, full precision) and plots the states (skipped
/// when the environment variable `POINCARE_NO_PLOT` is set, for batch runs).
///
/// # Errors
/// A state without an initial value, or a parameter without a value.
pub fn driver_script(model: &OdeModel, tf: f64, rtol: f64, n_out: usize) -> Result<String, MatlabError> {
    let mut names = NameMap::with_reserved(RESERVED);
    let fname = names.get(model.name());
    let x0 = model.initial_state(&[]).map_err(|e| MatlabError::MissingInitial { name: e.to_string() })?;
    let p = model.parameter_values(&[]).map_err(|e| MatlabError::MissingParameter { name: e.to_string() })?;
    let mut s =
        format!("% Simulates `{}` with ode45 and plots its states (written by poincare).\n", model.name());
    s.push_str("params = struct();\n");
    for u in model.inputs() {
        let _ = writeln!(s, "params.{} = 0;  % input {u}, held at zero", names.get(&u.to_string()));
    }
    for (sym, v) in model.parameters().iter().zip(&p) {
        let _ = writeln!(s, "params.{} = {v:?};", names.get(&sym.to_string()));
    }
    let x0: Vec<String> = x0.iter().map(|v| format!("{v:?}")).collect();
    let _ = writeln!(s, "x0 = [{}];", x0.join("; "));
    let _ = writeln!(s, "tspan = linspace(0, {tf:?}, {});", n_out.max(2));
    let _ = writeln!(s, "opts = odeset('RelTol', {rtol:?}, 'AbsTol', {:?});", rtol * 1e-2);
    let _ = writeln!(s, "[tt, xx] = ode45(@(t, x) {fname}(t, x, params), tspan, x0, opts);");
    let _ = writeln!(s, "dlmwrite('{}_traj.csv', [tt, xx], 'precision', '%.17g');", fname);
    let labels: Vec<String> = model.states().iter().map(|x| format!("'{x}'")).collect();
    let _ = writeln!(s, "if isempty(getenv('POINCARE_NO_PLOT'))");
    let _ = writeln!(
        s,
        "  plot(tt, xx); xlabel('t'); legend({{{}}}); title('{}');",
        labels.join(", "),
        model.name()
    );
    let _ = writeln!(s, "  print('-dpng', '{fname}_traj.png');");
    let _ = writeln!(s, "end");
    Ok(s)
}
