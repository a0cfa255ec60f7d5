//! `poincare dynamics MODEL [--emit json|latex|text] [--only M,Cp,F,Q] [--at q1=…,p1=… --set name=value]`: the
//! equations of motion of a multibody model file (TOML or URDF),
//! `q' = V(q) p`, `M(q) p' + C(q,p) p + F(q,p) = Q`, symbolically or at one numeric state.

use std::path::{Path, PathBuf};

use clap::ValueEnum;
use poincare_cas::{Expr, Tape, free_symbols_all};
use poincare_multibody::{
    Emit, Equations, EquationsOptions, EquationsReport, MultibodyError, MultibodySystem, Part, UrdfModel,
    UrdfOptions, create_model_sim_with, forward_dynamics, is_robot_file, load_model, load_robot,
    multiplier_form,
};

use crate::error::CliError;
use crate::simulate::settings::{set_values, split_binding};

/// Arguments of `poincare dynamics`.
#[derive(clap::Args)]
pub struct DynamicsArgs {
    /// The model file: TOML (see docs/model-format.md), URDF (`.urdf`), SDF (`.sdf`) or MJCF
    /// (`.xml`).
    pub model: PathBuf,
    /// A robot's loop closures: a loops file (TOML `[[loops]]` whose ends name links).
    #[arg(long)]
    pub loops: Option<PathBuf>,
    /// MJCF only: refuse a file with elements that are read past (contacts, joint limits, sites,
    /// …), listing them.
    #[arg(long)]
    pub strict: bool,
    /// Output format: JSON (named shared intermediates, then the matrices), LaTeX, or text.
    #[arg(long, value_enum, default_value_t = EmitFormat::Text)]
    pub emit: EmitFormat,
    /// Emit only these parts, comma separated, by their JSON names: q, p, V, V_blocks, X, H, M,
    /// C, Cp, F, Q (`--only M,Cp,F,Q` is what a simulation needs, and leaves out C, most of a
    /// long chain's document, which is then not derived). JSON and text.
    #[arg(long)]
    pub only: Option<String>,
    /// Substitute parameters symbolically before printing, comma separated, values or
    /// expressions: `--subs m2=0,s=0` (the paper's special cases), `--subs "l2=2*l1"`.
    #[arg(long, allow_hyphen_values = true)]
    pub subs: Option<String>,
    /// Simplify the printed equations: every shared intermediate and entry once, bottom up
    /// (rational functions in lowest terms, sin² + cos² = 1), size-limited.
    #[arg(long)]
    pub simplify: bool,
    /// Evaluate at a state instead: every coordinate and quasi-velocity as `name=value`, comma
    /// separated (`--at q1=0.1,q2=0.2,w1=0,w2=0`). Prints M, Cp, F, Q and pdot as JSON numbers.
    #[arg(long, allow_hyphen_values = true)]
    pub at: Option<String>,
    /// A parameter's value for `--at` (repeatable): `--set m1=2.5`. Symbols of Q that are not
    /// declared parameters are inputs and default to zero.
    #[arg(long = "set", allow_hyphen_values = true)]
    pub set: Vec<String>,
    /// URDF only: give the root link a free joint (a floating base, as Pinocchio's free-flyer).
    #[arg(long)]
    pub floating_base: bool,
    /// URDF only: read `<mimic>` joints as independent joints (Pinocchio's default) instead of
    /// refusing them.
    #[arg(long)]
    pub mimic_independent: bool,
}

/// Output formats of `poincare dynamics`.
#[derive(Clone, Copy, ValueEnum)]
pub enum EmitFormat {
    /// JSON: intermediates, then q, p, V, X, H, M, C, Cp, F, Q as plain-syntax strings.
    Json,
    /// LaTeX matrices.
    Latex,
    /// Readable text.
    Text,
}

/// Reads a TOML model file or a robot description (URDF, SDF) with the loops of `loops`.
pub(crate) fn load(
    path: &Path,
    urdf: &UrdfOptions,
    loops: Option<&Path>,
) -> Result<(MultibodySystem, Vec<Expr>), CliError> {
    let robot = is_robot_file(path);
    if !robot && (urdf.floating_base || urdf.mimic_as_independent || urdf.strict || loops.is_some()) {
        let arg = if urdf.floating_base {
            "--floating-base"
        } else if urdf.mimic_as_independent {
            "--mimic-independent"
        } else if urdf.strict {
            "--strict"
        } else {
            "--loops"
        };
        return Err(CliError::BadArgument {
            arg: arg.into(),
            why: "applies to robot descriptions (.urdf, .sdf, MJCF .xml); a TOML model says its joints and loops itself"
                .into(),
        });
    }
    let bad = CliError::model_argument(path.display().to_string());
    if robot {
        load_robot(path, urdf, loops).map(UrdfModel::into_loaded).map_err(bad)
    } else {
        load_model(path).map_err(bad)
    }
}

/// Derives the equations of the model file and renders them, or their values at `--at`.
///
/// # Errors
/// [`CliError::ModelArgument`] naming the file, with the model error (which names the joint or
/// body and the line) as the source; for `--at`, [`CliError::BadArgument`] naming the missing,
/// unknown or non-numeric coordinate, or [`CliError::ModelArgument`] for equations that do
/// not evaluate there.
pub fn run(args: DynamicsArgs) -> Result<String, CliError> {
    let urdf = UrdfOptions {
        floating_base: args.floating_base,
        mimic_as_independent: args.mimic_independent,
        strict: args.strict,
        ..UrdfOptions::default()
    };
    let parts = match &args.only {
        Some(list) => {
            let why = if args.at.is_some() {
                Some("is used with --emit, not with --at")
            } else if matches!(args.emit, EmitFormat::Latex) {
                Some("applies to --emit json and text (LaTeX writes the whole equation)")
            } else {
                None
            };
            if let Some(why) = why {
                return Err(CliError::BadArgument { arg: "--only".into(), why: why.into() });
            }
            only_parts(list)?
        }
        None => Part::ALL.to_vec(),
    };
    let (sys, params) = load(&args.model, &urdf, args.loops.as_deref())?;
    let options = EquationsOptions { matrix_c: parts.contains(&Part::C) || args.at.is_some() };
    let eq = create_model_sim_with(&sys, options)
        .map_err(CliError::model_argument(args.model.display().to_string()))?;
    if let Some(at) = &args.at {
        return at_point(&sys, &eq, &params, at, &args.set);
    }
    if !args.set.is_empty() {
        return Err(CliError::BadArgument { arg: "--set".into(), why: "is used with --at".into() });
    }
    let mut eq = eq;
    if let Some(list) = &args.subs {
        eq = eq.substituted(&substitutions(list, &eq, &params)?);
    }
    if args.simplify {
        eq = eq.simplified();
    }
    let emit = match args.emit {
        EmitFormat::Json => Emit::Json,
        EmitFormat::Latex => Emit::Latex,
        EmitFormat::Text => Emit::Text,
    };
    Ok(EquationsReport::with_parts(&eq, &params, &parts).render(emit))
}

/// The pairs of `--subs name=value,…`: each name a symbol of the equations other than a
/// coordinate or quasi-velocity, each value an expression, no name twice.
fn substitutions(list: &str, eq: &Equations, declared: &[Expr]) -> Result<Vec<(Expr, Expr)>, CliError> {
    let mut roots: Vec<Expr> = eq.m.as_slice().to_vec();
    roots.extend(eq.v.as_slice().iter().chain(&eq.cp).chain(&eq.f).chain(&eq.q_forces));
    let symbols = free_symbols_all(&roots);
    let mut pairs: Vec<(Expr, Expr)> = Vec::new();
    for item in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (name, value) = split_binding(item)?;
        let bad = |why: String| CliError::BadArgument { arg: format!("--subs {item}"), why };
        let s = Expr::symbol(name);
        if eq.q.contains(&s) || eq.p.contains(&s) {
            return Err(bad(format!("`{name}` is a coordinate or quasi-velocity; substitute parameters")));
        }
        if !symbols.contains(&s) && !declared.contains(&s) {
            return Err(bad(format!("`{name}` is not a symbol of the equations")));
        }
        if pairs.iter().any(|(k, _)| *k == s) {
            return Err(bad(format!("`{name}` is given twice")));
        }
        let e = poincare_cas::parse(value).map_err(CliError::cas(format!("--subs {item}")))?;
        pairs.push((s, e));
    }
    Ok(pairs)
}

/// The parts named in `--only`, refusing an unknown or repeated name.
fn only_parts(list: &str) -> Result<Vec<Part>, CliError> {
    let mut parts = Vec::new();
    for name in list.split(',').map(str::trim) {
        let bad = |why: String| CliError::BadArgument { arg: format!("--only {list}"), why };
        let part = Part::from_name(name).ok_or_else(|| {
            let known: Vec<&str> = Part::ALL.iter().map(|p| p.name()).collect();
            bad(format!("`{name}` is not a part of the equations (known: {})", known.join(", ")))
        })?;
        if parts.contains(&part) {
            return Err(bad(format!("`{name}` is given twice")));
        }
        parts.push(part);
    }
    Ok(parts)
}

/// `--at` and `--set`: the state and parameters by name, checked, then evaluated. `pdot` comes
/// from the articulated-body forward dynamics where they apply (trees of rigid bodies without
/// constraints), else from the M solve; with constraints, `pdot` and the multipliers `lambda`
/// from the KKT system, at a state on the constraints.
fn at_point(
    sys: &MultibodySystem,
    eq: &Equations,
    declared: &[Expr],
    at: &str,
    set: &[String],
) -> Result<String, CliError> {
    let states: Vec<Expr> = eq.q.iter().chain(&eq.p).copied().collect();
    let mut values: Vec<(Expr, f64)> = Vec::new();
    for item in at.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (name, value) = split_binding(item)?;
        let v: f64 = value.trim().parse().map_err(|_| CliError::BadArgument {
            arg: format!("--at {item}"),
            why: format!("the value of `{name}` is not a number"),
        })?;
        if !v.is_finite() {
            return Err(CliError::BadArgument {
                arg: format!("--at {item}"),
                why: format!("the value of `{name}` is not finite"),
            });
        }
        let s = Expr::symbol(name);
        if !states.contains(&s) {
            let known: Vec<String> = states.iter().map(Expr::to_string).collect();
            return Err(CliError::BadArgument {
                arg: format!("--at {item}"),
                why: format!("`{name}` is not a coordinate or quasi-velocity (known: {})", known.join(", ")),
            });
        }
        if values.iter().any(|(e, _)| *e == s) {
            return Err(CliError::BadArgument {
                arg: format!("--at {item}"),
                why: format!("`{name}` is given twice"),
            });
        }
        values.push((s, v));
    }
    let missing: Vec<String> =
        states.iter().filter(|s| values.iter().all(|(e, _)| e != *s)).map(Expr::to_string).collect();
    if !missing.is_empty() {
        return Err(CliError::BadArgument {
            arg: "--at".into(),
            why: format!("no value for {}", missing.join(", ")),
        });
    }
    let symbols =
        free_symbols_all(&eq.m.as_slice().iter().chain(&eq.cp).chain(&eq.f).copied().collect::<Vec<_>>());
    let q_symbols = free_symbols_all(&eq.q_forces);
    for (name, v) in set_values(set)? {
        let s = Expr::symbol(&name);
        if states.contains(&s) {
            return Err(CliError::BadArgument {
                arg: format!("--set {name}={v}"),
                why: "give states with --at".into(),
            });
        }
        if !symbols.contains(&s) && !q_symbols.contains(&s) && !declared.contains(&s) {
            return Err(CliError::BadArgument {
                arg: format!("--set {name}={v}"),
                why: format!("`{name}` is not a symbol of the equations"),
            });
        }
        if values.iter().any(|(e, _)| *e == s) {
            return Err(CliError::BadArgument {
                arg: format!("--set {name}={v}"),
                why: format!("`{name}` is given twice"),
            });
        }
        values.push((s, v));
    }
    // Undeclared symbols of Q are inputs, zero unless set (as in `simulate`).
    for s in q_symbols {
        if !declared.contains(&s) && !symbols.contains(&s) && values.iter().all(|(e, _)| *e != s) {
            values.push((s, 0.0));
        }
    }
    // A parameter without a value is one `--set` did not give, not a fault of `--at`.
    let at_error = |e: MultibodyError| match e {
        MultibodyError::MissingValues { names } => CliError::BadArgument {
            arg: "--set".into(),
            why: format!("no value for parameter {} (give --set NAME=VALUE)", names.join(", ")),
        },
        other => CliError::model_argument("--at")(other),
    };
    if !sys.constraints().is_empty() {
        let mult = multiplier_form(sys, eq).map_err(CliError::model_argument("--at"))?;
        let point = eq.at_point_constrained(&mult, &values).map_err(at_error)?;
        return Ok(point.to_json());
    }
    let mut point = eq.at_point(&values).map_err(at_error)?;
    if let Some(pdot) = articulated_pdot(sys, &values) {
        point.pdot = pdot;
    }
    Ok(point.to_json())
}

/// `p'` at `values` by [`forward_dynamics`], or `None` where it does not apply (flexible bodies,
/// constraints) or is not finite.
fn articulated_pdot(sys: &MultibodySystem, values: &[(Expr, f64)]) -> Option<Vec<f64>> {
    let fd = forward_dynamics(sys).ok()?;
    let inputs: Vec<Expr> = values.iter().map(|v| v.0).collect();
    let tape = Tape::compile(&fd.p_dot, &inputs).ok()?;
    let x: Vec<f64> = values.iter().map(|v| v.1).collect();
    let (mut scratch, mut out) = (vec![0.0; tape.scratch_len()], vec![0.0; fd.p_dot.len()]);
    tape.eval(&x, &mut scratch, &mut out).ok()?;
    out.iter().all(|v| v.is_finite()).then_some(out)
}
