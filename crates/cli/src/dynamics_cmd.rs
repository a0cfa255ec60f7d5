//! `poincare dynamics MODEL.toml [--emit json|latex|text]`: the equations of motion of a
//! multibody model file, `q' = V(q) p`, `M(q) p' + C(q,p) p + F(q,p) = Q`.

use std::path::PathBuf;

use clap::ValueEnum;
use poincare_multibody::{Emit, EquationsReport, create_model_sim, load_model};

use crate::error::CliError;

/// Arguments of `poincare dynamics`.
#[derive(clap::Args)]
pub struct DynamicsArgs {
    /// The model file (TOML, see docs/model-format.md).
    pub model: PathBuf,
    /// Output format: JSON with every expression as a plain-syntax string, LaTeX, or text.
    #[arg(long, value_enum, default_value_t = EmitFormat::Text)]
    pub emit: EmitFormat,
}

/// Output formats of `poincare dynamics`.
#[derive(Clone, Copy, ValueEnum)]
pub enum EmitFormat {
    /// JSON: q, p, V, X, H, M, C, Cp, F, Q as plain-syntax strings.
    Json,
    /// LaTeX matrices.
    Latex,
    /// Readable text.
    Text,
}

/// Derives the equations of the model file and renders them.
///
/// # Errors
/// [`CliError::BadArgument`] naming the file, with the model error (which names the joint or
/// body and the line) as the reason.
pub fn run(args: DynamicsArgs) -> Result<String, CliError> {
    let bad = |e: poincare_multibody::MultibodyError| CliError::BadArgument {
        arg: args.model.display().to_string(),
        why: e.to_string(),
    };
    let (sys, params) = load_model(&args.model).map_err(bad)?;
    let eq = create_model_sim(&sys).map_err(bad)?;
    let emit = match args.emit {
        EmitFormat::Json => Emit::Json,
        EmitFormat::Latex => Emit::Latex,
        EmitFormat::Text => Emit::Text,
    };
    Ok(EquationsReport::new(&eq, &params).render(emit))
}
