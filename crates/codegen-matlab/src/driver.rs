//! Driver scripts: simulate with `ode45` (through the generated function or a MEX gateway),
//! write the trajectory as CSV, plot the states.

use std::fmt::Write;

use poincare_codegen_c::NameMap;
use poincare_model::OdeModel;

use crate::error::MatlabError;
use crate::names::{comment, quoted};
use crate::ode_function::RESERVED;

/// The settings a driver script runs with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriverSettings {
    /// End time (the run starts at 0).
    pub tf: f64,
    /// Relative tolerance of `ode45`.
    pub rtol: f64,
    /// Absolute tolerance of `ode45`.
    pub atol: f64,
    /// Number of equally spaced output times on `[0, tf]` (at least 2).
    pub n_out: usize,
}

/// A script `<name>_run.m` that sets the parameters and initial state, integrates from 0 to
/// `tf` with `ode45` at `n_out` equally spaced output times and relative tolerance `rtol`,
/// writes `<name>_traj.csv` (`t` then the states, full precision) and plots the states (skipped
/// when the environment variable `POINCARE_NO_PLOT` is set, for batch runs). The absolute
/// tolerance is `rtol / 100`; [`driver_script_with`] takes it explicitly.
///
/// # Errors
/// A state without an initial value, or a parameter without a value.
pub fn driver_script(model: &OdeModel, tf: f64, rtol: f64, n_out: usize) -> Result<String, MatlabError> {
    driver_script_with(model, &DriverSettings { tf, rtol, atol: rtol * 1e-2, n_out })
}

/// [`driver_script`] with every setting given, the absolute tolerance among them.
///
/// # Errors
/// A state without an initial value, or a parameter without a value.
///
/// # Example
/// ```
/// use poincare_cas::Expr;
/// use poincare_codegen_matlab::{DriverSettings, driver_script_with};
/// use poincare_model::OdeModel;
///
/// let (t, x) = (Expr::symbol("t"), Expr::symbol("x"));
/// let model = OdeModel::builder(t).name("decay").state(x, -x).initial(x, 1.0).build().unwrap();
/// let s = driver_script_with(&model, &DriverSettings { tf: 2.0, rtol: 1e-9, atol: 1e-12, n_out: 21 }).unwrap();
/// assert!(s.contains("odeset('RelTol', 1e-9, 'AbsTol', 1e-12)"));
/// ```
pub fn driver_script_with(model: &OdeModel, settings: &DriverSettings) -> Result<String, MatlabError> {
    let DriverSettings { tf, rtol, atol, n_out } = *settings;
    let mut names = NameMap::with_reserved(RESERVED);
    let fname = names.get(model.name());
    let x0 = model.initial_state(&[])?;
    let p = model.parameter_values(&[])?;
    let mut s = format!(
        "% Simulates `{}` with ode45 and plots its states (written by poincare).\n",
        comment(model.name())
    );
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
    let _ = writeln!(s, "opts = odeset('RelTol', {rtol:?}, 'AbsTol', {atol:?});");
    let _ = writeln!(s, "[tt, xx] = ode45(@(t, x) {fname}(t, x, params), tspan, x0, opts);");
    let _ = writeln!(s, "dlmwrite('{}_traj.csv', [tt, xx], 'precision', '%.17g');", fname);
    plot_states(&mut s, model, &fname);
    Ok(s)
}

/// A script `<gateway>_run.m` for the MEX gateway of `poincare_codegen_c::emit_mex` (the
/// function `gateway`, `dx = gateway(t, x, u, p)`): it builds the gateway with `mex` when it
/// is not built yet (`mkoctfile --mex` in Octave does the same), integrates from 0 to `tf`
/// with `ode45` at the model's initial state and parameter values (inputs held at zero), writes
/// `<gateway>_traj.csv` (`t` then the states) and plots the states unless
/// `POINCARE_NO_PLOT` is set.
///
/// # Errors
/// A state without an initial value, or a parameter without a value.
///
/// # Example
/// ```
/// use poincare_cas::Expr;
/// use poincare_codegen_matlab::{DriverSettings, mex_driver_script};
/// use poincare_model::OdeModel;
///
/// let (t, x) = (Expr::symbol("t"), Expr::symbol("x"));
/// let model = OdeModel::builder(t).name("decay").state(x, -x).initial(x, 1.0).build().unwrap();
/// let settings = DriverSettings { tf: 1.0, rtol: 1e-8, atol: 1e-10, n_out: 11 };
/// let s = mex_driver_script(&model, "decay_mex", &settings).unwrap();
/// assert!(s.contains("ode45(@(t, x) decay_mex(t, x, u, p), tspan, x0, opts)"));
/// ```
pub fn mex_driver_script(
    model: &OdeModel,
    gateway: &str,
    settings: &DriverSettings,
) -> Result<String, MatlabError> {
    let DriverSettings { tf, rtol, atol, n_out } = *settings;
    let x0 = model.initial_state(&[])?;
    let p = model.parameter_values(&[])?;
    let list = |v: &[f64]| v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join("; ");
    let mut s = format!(
        "% Simulates `{}` with ode45 through the MEX gateway {gateway} (written by poincare).\n",
        comment(model.name())
    );
    let _ = writeln!(s, "if exist('{gateway}') ~= 3\n  mex {gateway}.c\nend");
    let _ = writeln!(s, "% Parameters, in order:");
    for sym in model.parameters() {
        let _ = writeln!(s, "%   {}", comment(&sym.to_string()));
    }
    let _ = writeln!(s, "p = [{}];", list(&p));
    let _ = writeln!(s, "u = zeros({}, 1);  % inputs, held at zero", model.n_inputs());
    let _ = writeln!(s, "x0 = [{}];", list(&x0));
    let _ = writeln!(s, "tspan = linspace(0, {tf:?}, {});", n_out.max(2));
    let _ = writeln!(s, "opts = odeset('RelTol', {rtol:?}, 'AbsTol', {atol:?});");
    let _ = writeln!(s, "[tt, xx] = ode45(@(t, x) {gateway}(t, x, u, p), tspan, x0, opts);");
    let _ = writeln!(s, "dlmwrite('{gateway}_traj.csv', [tt, xx], 'precision', '%.17g');");
    plot_states(&mut s, model, gateway);
    Ok(s)
}

/// The plot of the states against time, saved as `<file>_traj.png`, unless `POINCARE_NO_PLOT`
/// is set.
fn plot_states(s: &mut String, model: &OdeModel, file: &str) {
    let labels: Vec<String> =
        model.states().iter().map(|x| format!("'{}'", quoted(&x.to_string()))).collect();
    let _ = writeln!(s, "if isempty(getenv('POINCARE_NO_PLOT'))");
    let _ = writeln!(
        s,
        "  plot(tt, xx); xlabel('t'); legend({{{}}}); title('{}');",
        labels.join(", "),
        quoted(model.name())
    );
    let _ = writeln!(s, "  print('-dpng', '{file}_traj.png');");
    let _ = writeln!(s, "end");
}
