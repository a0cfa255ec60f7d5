//! `xdot = name(t, x, params)` for `ode45`/`ode15s`.

use std::fmt::Write;

use poincare_cas::{Expr, Tape, subs_all};
use poincare_codegen_c::NameMap;
use poincare_model::OdeModel;

use crate::error::MatlabError;
use crate::files::MatlabFiles;
use crate::names::comment;
use crate::statements::tape_code;

/// How parameters reach the generated function.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum ParameterMode {
    /// As fields of a struct argument: `xdot = name(t, x, params)`; inputs are fields too.
    #[default]
    Struct,
    /// Fixed by substitution before code is written (the model's defaults, with these
    /// overrides by name): `xdot = name(t, x)`, or `xdot = name(t, x, u)` when there are inputs.
    Fixed(Vec<(String, f64)>),
}

/// Options of [`ode_function`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MatlabOptions {
    /// How parameters are passed.
    pub parameters: ParameterMode,
}

/// Identifiers the generated code uses for itself.
pub(crate) const RESERVED: &[&str] = &["t", "x", "u", "params", "xdot", "s", "in", "out", "M"];

/// Writes the model as a MATLAB function file named after the model (plus overflow part files
/// for very large models).
///
/// # Errors
/// [`MatlabError::MissingParameter`] when fixing a parameter that has no value,
/// [`MatlabError::Model`] for an override naming no parameter;
/// [`MatlabError::Cas`] when the tape cannot be built (an undefined function).
pub fn ode_function(model: &OdeModel, opts: &MatlabOptions) -> Result<MatlabFiles, MatlabError> {
    let mut names = NameMap::with_reserved(RESERVED);
    let fname = names.get(model.name());
    let n = model.n_states();
    let mut exprs: Vec<Expr> = model.rhs().to_vec();
    if let Some(block) = model.mass() {
        match block.constraints() {
            // The rows' right-hand sides, then the KKT matrix [M A'; A 0].
            Some(c) => {
                exprs.extend_from_slice(c.b());
                exprs.extend_from_slice(block.kkt_matrix().as_slice());
            }
            None => exprs.extend_from_slice(block.matrix().as_slice()),
        }
    }
    let mut inputs: Vec<Expr> = vec![model.time()];
    inputs.extend_from_slice(model.states());
    inputs.extend_from_slice(model.inputs());
    let mut header = String::new();
    let mut in_vector = vec!["t".to_string()];
    in_vector.extend((1..=n).map(|i| format!("x({i})")));
    let signature = match &opts.parameters {
        ParameterMode::Struct => {
            for s in model.inputs().iter().chain(model.parameters()) {
                in_vector.push(format!("params.{}", names.get(&s.to_string())));
            }
            inputs.extend_from_slice(model.parameters());
            format!("function xdot = {fname}(t, x, params)")
        }
        ParameterMode::Fixed(overrides) => {
            let ov: Vec<(&str, f64)> = overrides.iter().map(|(k, v)| (k.as_str(), *v)).collect();
            let values = model.parameter_values(&ov)?;
            let pairs: Vec<(Expr, Expr)> =
                model.parameters().iter().zip(&values).map(|(p, v)| (*p, Expr::float(*v))).collect();
            exprs = subs_all(&exprs, &pairs);
            in_vector.extend((1..=model.n_inputs()).map(|i| format!("u({i})")));
            let _ = writeln!(header, "% Parameters fixed at:");
            for (p, v) in model.parameters().iter().zip(&values) {
                let _ = writeln!(header, "%   {p} = {v:?}");
            }
            if model.n_inputs() == 0 {
                format!("function xdot = {fname}(t, x)")
            } else {
                format!("function xdot = {fname}(t, x, u)")
            }
        }
    };
    let tape = Tape::compile(&exprs, &inputs)?;
    let code = tape_code(&tape, &fname);

    let mut f = format!(
        "{signature}\n% Right-hand side of `{}`, written by poincare for ode45/ode15s.\n",
        comment(model.name())
    );
    f.push_str(&header);
    let _ = writeln!(f, "% States:");
    for (i, s) in model.states().iter().enumerate() {
        let _ = writeln!(f, "%   x({}) = {s}", i + 1);
    }
    if let ParameterMode::Struct = opts.parameters {
        let _ = writeln!(f, "% Fields of params (inputs, then parameters):");
        for s in model.inputs().iter().chain(model.parameters()) {
            let _ = writeln!(f, "%   params.{} = {s}", names.get(&s.to_string()));
        }
    }
    f.push_str(&names.comment());
    let _ = writeln!(f, "in = [{}];", in_vector.join("; "));
    f.push_str(&code.body);
    let _ = writeln!(f, "out = zeros({}, 1);", exprs.len().max(1));
    for (i, slot) in tape.output_slots().iter().enumerate() {
        let _ = writeln!(f, "out({}) = s({});", i + 1, slot + 1);
    }
    let _ = writeln!(f, "xdot = out(1:{n});");
    if let Some(block) = model.mass() {
        let (k, m) = (block.start(), block.size());
        match block.constraints() {
            Some(c) => {
                let (r, nk) = (c.len(), m + c.len());
                let _ = writeln!(
                    f,
                    "% Mass-matrix block with {r} constraint rows: M * xdot({}:{}) = rhs({}:{}) + A' * lambda,\n\
                     % A * xdot({}:{}) = b, solved with the KKT matrix [M A'; A 0] at every call.",
                    k + 1,
                    k + m,
                    k + 1,
                    k + m,
                    k + 1,
                    k + m
                );
                let _ = writeln!(f, "M = reshape(out({}:{}), {nk}, {nk}).';", n + r + 1, n + r + nk * nk);
                let _ = writeln!(f, "out = M \\ [xdot({}:{}); out({}:{})];", k + 1, k + m, n + 1, n + r);
                let _ = writeln!(f, "xdot({}:{}) = out(1:{m});", k + 1, k + m);
            }
            None => {
                let _ = writeln!(
                    f,
                    "% Mass-matrix block: M * xdot({}:{}) = rhs({}:{}).",
                    k + 1,
                    k + m,
                    k + 1,
                    k + m
                );
                let _ = writeln!(f, "M = reshape(out({}:{}), {m}, {m}).';", n + 1, n + m * m);
                let _ = writeln!(f, "xdot({}:{}) = M \\ xdot({}:{});", k + 1, k + m, k + 1, k + m);
            }
        }
    }
    f.push_str("end\n");
    f.push_str(&code.local_functions);

    let mut files = MatlabFiles::default();
    files.push(format!("{fname}.m"), f);
    files.extend(code.extra_files);
    Ok(files)
}
