//! Running a prepared simulation: solver options from the command line and the file, the
//! integration with an optional progress bar, recorded outputs and inputs as extra columns,
//! and the trajectory written, plotted or printed.

use poincare_cas::Expr;
use poincare_jit::{ClosedLoop, JitError, JitEvaluator, JitFunction};
use poincare_model::ModelError;
use poincare_model::{
    Crossing, Method, OdeSystem, OutputTimes, SolverOptions, StopNames, StopWhen, Trajectory, simulate,
    with_outputs,
};

use super::settings::{DirectionArg, MethodArg, SimulateEntry, bad};
use crate::error::CliError;
use crate::simulate_cmd::SimulateArgs;

/// A system ready to integrate, with its initial state and settings.
pub(crate) struct Plan {
    /// The model's name, for the summary.
    pub name: String,
    /// The compiled system.
    pub system: Box<dyn OdeSystem>,
    /// The method it was compiled for.
    pub method: Method,
    /// The initial state.
    pub x0: Vec<f64>,
    /// The file's solver settings (the command line overrides them).
    pub settings: SimulateEntry,
    /// The parameters' values after the overrides (`--set`; an ODE file's constant inputs
    /// among them), which a stop condition may name.
    pub parameters: Vec<(Expr, f64)>,
    /// Quantities recorded next to the states (outputs, inputs).
    pub columns: Option<Columns>,
    /// What the set-up did that the user should know (a constrained model's initial values
    /// moved onto its constraints), printed with the summary or on standard error.
    pub notes: Vec<String>,
}

/// The integration method chosen on the command line or in the file (default DOPRI5).
pub(crate) fn method(args: &SimulateArgs, settings: &SimulateEntry) -> Method {
    match args.method.or(settings.method).unwrap_or(MethodArg::Dopri5) {
        MethodArg::Dopri5 => Method::Dopri5,
        MethodArg::Rosenbrock => Method::Rosenbrock23,
        MethodArg::Bdf => Method::Bdf,
        MethodArg::Sdirk => Method::Sdirk,
    }
}

/// The stop condition of `--stop-when` (or `simulate.stop_when`): an expression of the time and
/// the `names` (states, parameters at their values, recorded output columns), resolved by
/// [`StopWhen::resolve`]; an unknown name is reported against the option.
fn stop_condition(
    args: &SimulateArgs,
    settings: &SimulateEntry,
    names: &StopNames<'_>,
) -> Result<Option<StopWhen>, CliError> {
    let (text, what) = match (&args.stop_when, &settings.stop_when) {
        (Some(t), _) => (t, "--stop-when"),
        (None, Some(t)) => (t, "simulate.stop_when"),
        (None, None) => {
            if args.stop_direction.is_some() {
                return Err(bad("--stop-direction", "needs --stop-when (or simulate.stop_when)"));
            }
            return Ok(None);
        }
    };
    let expr = poincare_cas::parse(text).map_err(CliError::cas(format!("{what} {text}")))?;
    // A condition from the command line does not take the file's direction.
    let file_direction = if args.stop_when.is_some() { None } else { settings.stop_direction };
    let direction = match args.stop_direction.or(file_direction).unwrap_or(DirectionArg::Either) {
        DirectionArg::Rising => Crossing::Rising,
        DirectionArg::Falling => Crossing::Falling,
        DirectionArg::Either => Crossing::Either,
    };
    let time = Expr::symbol(settings.time.as_deref().unwrap_or("t"));
    let stop = StopWhen { time, ..StopWhen::new(expr, direction) }.resolve(names).map_err(|e| {
        bad(
            format!("{what} {text}"),
            format!("unknown symbol `{}` (allowed: {})", e.symbol, e.allowed("recorded outputs")),
        )
    })?;
    Ok(Some(stop))
}

/// Functions of `(t, x)` recorded as extra trajectory columns: expressions compiled over
/// `[t, x..., parameters...]`, then the inputs a closed loop computes.
pub(crate) struct Columns {
    names: Vec<String>,
    exprs: JitEvaluator,
    n_exprs: usize,
    args: Vec<f64>,
    n_x: usize,
    law: Option<ClosedLoop>,
    /// Each expression column's name with its expression of `(t, x)` and the parameters: the
    /// outputs a stop condition may name.
    definitions: Vec<(Expr, Expr)>,
}

impl Columns {
    /// Columns `names` (expressions first, then one per input of `law`).
    ///
    /// # Errors
    /// Compilation errors, or a symbol outside `[t, states, parameters]`.
    pub fn new(
        names: Vec<String>,
        exprs: &[Expr],
        time: Expr,
        states: &[Expr],
        params: &[(Expr, f64)],
        law: Option<ClosedLoop>,
    ) -> Result<Columns, JitError> {
        let mut layout = vec![time];
        layout.extend_from_slice(states);
        layout.extend(params.iter().map(|p| p.0));
        let f = JitFunction::from_exprs(exprs, &layout)?;
        let mut args = vec![0.0; 1 + states.len()];
        args.extend(params.iter().map(|p| p.1));
        let definitions = names.iter().zip(exprs).map(|(n, e)| (Expr::symbol(n), *e)).collect();
        Ok(Columns {
            names,
            exprs: JitEvaluator::new(f),
            n_exprs: exprs.len(),
            args,
            n_x: states.len(),
            law,
            definitions,
        })
    }

    fn eval(&mut self, t: f64, x: &[f64], out: &mut [f64]) -> Result<(), ModelError> {
        self.args[0] = t;
        self.args[1..1 + self.n_x].copy_from_slice(&x[..self.n_x]);
        let (e, u) = out.split_at_mut(self.n_exprs);
        self.exprs.eval(&self.args, e)?;
        if let Some(law) = &mut self.law {
            law.control(t, x, u)?;
        }
        Ok(())
    }

    /// The trajectory with the columns appended.
    fn extend(&mut self, tr: &Trajectory) -> Result<Trajectory, ModelError> {
        let mut names = tr.names().to_vec();
        names.extend(self.names.iter().cloned());
        let mut out = Trajectory::new(names);
        let n = tr.names().len();
        let mut row = vec![0.0; n + self.names.len()];
        for k in 0..tr.len() {
            let x = tr.state(k).unwrap_or(&[]);
            row[..n].copy_from_slice(x);
            self.eval(tr.times()[k], x, &mut row[n..])?;
            out.push(tr.times()[k], &row);
        }
        out.stats = tr.stats.clone();
        out.event = tr.event.clone();
        Ok(out)
    }
}

/// Names that a column may not take twice: `label`, or `label_out` when a state or an
/// earlier column has the name already.
pub(crate) fn unique_name(label: &str, taken: &[String]) -> String {
    let mut name = label.to_string();
    while taken.contains(&name) {
        name.push_str("_out");
    }
    name
}

/// A failed write as [`CliError::Output`], the path named once.
fn io_error(path: &std::path::Path, e: ModelError) -> CliError {
    CliError::Output { path: path.display().to_string(), source: Box::new(e) }
}

fn write_outputs(
    tr: &Trajectory,
    args: &SimulateArgs,
    plot_vars: &[String],
) -> Result<Vec<String>, CliError> {
    let mut notes = Vec::new();
    if let Some(out) = &args.out {
        tr.write(out).map_err(|e| io_error(out, e))?;
        notes.push(format!("wrote {}", out.display()));
    }
    if let Some(plot) = &args.plot {
        let vars: Vec<&str> = plot_vars.iter().map(String::as_str).collect();
        tr.plot(&vars, plot, (1000, 600)).map_err(|e| io_error(plot, e))?;
        notes.push(format!("wrote {}", plot.display()));
    }
    Ok(notes)
}

/// The most output intervals `--points` (or `simulate.points`) may ask for: a trajectory of
/// that many rows is already hundreds of megabytes of CSV.
pub(crate) const MAX_POINTS: usize = 10_000_000;

/// Integrates the plan: the CSV trajectory when `--out` is not given, else a summary.
///
/// # Errors
/// [`CliError::BadArgument`] for options that do not fit (no end time, unknown plot
/// variables), [`CliError::Simulation`] for a run that stops early (after writing the partial
/// trajectory), [`CliError::Output`] for files that cannot be written.
pub(crate) fn execute(file: &str, mut plan: Plan, args: &SimulateArgs) -> Result<String, CliError> {
    let settings = &plan.settings;
    let t0 = args.t0.or(settings.t0).unwrap_or(0.0);
    let tf = args.tf.or(settings.tf).ok_or_else(|| bad("--tf", "no end time (give --tf or simulate.tf)"))?;
    let mut opts = SolverOptions::default();
    opts.rtol = args.rtol.or(settings.rtol).unwrap_or(opts.rtol);
    opts.atol = args.atol.or(settings.atol).unwrap_or(opts.atol);
    if let Some(n) = args.points.or(settings.points) {
        if !(1..=MAX_POINTS).contains(&n) {
            return Err(bad("--points", format!("{n} output intervals; give 1 to {MAX_POINTS}")));
        }
        opts.output = OutputTimes::linspace(t0, tf, n);
    }
    let state_names = plan.system.state_names();
    let recorded = plan.columns.as_ref().map_or(&[][..], |c| &c.definitions[..]);
    let states: Vec<Expr> = state_names.iter().map(|s| Expr::symbol(s)).collect();
    let names = StopNames { states: &states, parameters: &plan.parameters, outputs: recorded };
    opts.stop_when = stop_condition(args, settings, &names)?;
    let mut names = state_names.clone();
    names.extend(plan.system.output_names());
    if let Some(c) = &plan.columns {
        names.extend(c.names.iter().cloned());
    }
    let plot_vars: Vec<String> = if !args.vars.is_empty() {
        args.vars.clone()
    } else if let Some(v) = &settings.plot {
        v.clone()
    } else {
        names.clone()
    };
    if let Some(v) = plot_vars.iter().find(|v| !names.contains(v)) {
        return Err(bad(
            format!("--vars {v}"),
            format!("not a recorded variable (known: {})", names.join(", ")),
        ));
    }

    let bar = args.progress.then(|| {
        let bar = indicatif::ProgressBar::new(1000);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {percent:>3}% t = {msg} ({elapsed})")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar
    });
    let mut report = |t: f64| {
        if let Some(b) = &bar {
            b.set_position(((t - t0) / (tf - t0) * 1000.0) as u64);
            b.set_message(format!("{t:.4}"));
        }
    };
    let result = simulate(plan.system.as_mut(), plan.method, t0, &plan.x0, tf, &opts, Some(&mut report));
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    match result {
        Ok(tr) => {
            let tr = with_outputs(plan.system.as_mut(), &tr).map_err(CliError::jit(file))?;
            let tr = match &mut plan.columns {
                Some(c) => c.extend(&tr).map_err(CliError::jit(file))?,
                None => tr,
            };
            let mut notes = plan.notes.clone();
            notes.extend(write_outputs(&tr, args, &plot_vars)?);
            if args.out.is_none() {
                for n in &plan.notes {
                    eprintln!("note: {n}");
                }
                return Ok(tr.to_csv().trim_end().to_string());
            }
            Ok(summary(&plan.name, &tr, plan.method, &notes))
        }
        Err(source) => {
            let partial = match &source {
                ModelError::NonFinite { partial, .. }
                | ModelError::BlowUp { partial, .. }
                | ModelError::StepSizeTooSmall { partial, .. }
                | ModelError::TooManySteps { partial, .. }
                | ModelError::SolverFailed { partial, .. }
                | ModelError::RhsFailed { partial, .. } => Some(partial.as_ref()),
                _ => None,
            };
            let mut written = String::new();
            if let Some(p) = partial.filter(|p| !p.is_empty()) {
                // The columns may fail where the run failed; the states are written then.
                let with = with_outputs(plan.system.as_mut(), p).ok();
                let p = with.as_ref().unwrap_or(p);
                let extended = plan.columns.as_mut().and_then(|c| c.extend(p).ok());
                let p = extended.as_ref().unwrap_or(p);
                let vars: Vec<String> = plot_vars.iter().filter(|v| p.names().contains(v)).cloned().collect();
                for n in write_outputs(p, args, &vars)? {
                    written.push_str(&format!("; partial trajectory: {n}"));
                }
            }
            let at = match &source {
                ModelError::RhsFailed { state, .. } => {
                    let values: Vec<String> =
                        state_names.iter().zip(state).map(|(n, v)| format!("{n} = {v:e}")).collect();
                    format!(" (state there: {})", values.join(", "))
                }
                _ => String::new(),
            };
            Err(CliError::Simulation { file: file.to_string(), source: Box::new(source), at, written })
        }
    }
}

fn summary(name: &str, tr: &Trajectory, method: Method, notes: &[String]) -> String {
    let s = &tr.stats;
    let mut out = format!(
        "{name}: {method:?} to t = {}, {} steps ({} rejected), {} rhs evaluations, {} points",
        tr.last().map(|l| l.0).unwrap_or(f64::NAN),
        s.steps,
        s.rejected,
        s.rhs_evals,
        tr.len()
    );
    if let Some(e) = &tr.event {
        out.push_str(&format!("\nstopped at the zero crossing of the stop condition at t = {:.12e}", e.time));
    }
    if let Some((_, x)) = tr.last() {
        let finals: Vec<String> = tr.names().iter().zip(x).map(|(n, v)| format!("{n} = {v:.10e}")).collect();
        out.push_str(&format!("\nfinal: {}", finals.join(", ")));
    }
    for n in notes {
        out.push('\n');
        out.push_str(n);
    }
    out
}
