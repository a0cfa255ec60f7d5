//! `poincare expr …`: the expression engine from a shell.

use clap::{Subcommand, ValueEnum};
use poincare_cas::{Expr, parse};

use crate::error::CliError;

/// Operations on one expression given in conventional syntax (`"sin(x)^2 + 2*x*y"`).
#[derive(Subcommand)]
pub enum ExprCommand {
    /// Simplify (rational cancellation, trigonometric identities).
    Simplify {
        /// The expression.
        expr: String,
    },
    /// Expand products and integer powers.
    Expand {
        /// The expression.
        expr: String,
        /// Refuse expansions with more terms than this (in the result or on the way).
        #[arg(long, default_value_t = 200_000, allow_negative_numbers = true)]
        max_terms: usize,
    },
    /// Differentiate with respect to one or more variables in turn (`diff "x^3*y" x x y`).
    Diff {
        /// The expression.
        expr: String,
        /// Variables, differentiated in the order given.
        #[arg(required = true)]
        vars: Vec<String>,
    },
    /// Multivariate Taylor polynomial to a total order (`series "exp(x)*cos(y)" --at x=0,y=0 --order 3`).
    Series {
        /// The expression.
        expr: String,
        /// Expansion point as `var=value` pairs, comma separated.
        #[arg(long)]
        at: String,
        /// Total order (at most 100).
        #[arg(long, default_value_t = 3, allow_negative_numbers = true)]
        order: usize,
    },
    /// Evaluate numerically (`eval "x^2 + y" --at x=1.5,y=2`).
    Eval {
        /// The expression.
        expr: String,
        /// Values as `var=value` pairs, comma separated (values may be expressions like `pi/2`).
        #[arg(long, default_value = "")]
        at: String,
    },
    /// Print in another syntax.
    Print {
        /// Target syntax.
        #[arg(long, value_enum, default_value_t = Syntax::Plain)]
        to: Syntax,
        /// The expression.
        expr: String,
    },
}

/// Output syntaxes of `poincare expr print`.
#[derive(Clone, Copy, ValueEnum)]
pub enum Syntax {
    /// The engine's own syntax (readable back, and by SymPy).
    Plain,
    /// C99.
    C,
    /// MATLAB/Octave.
    Matlab,
    /// LaTeX.
    Latex,
}

fn parse_arg(what: &str, text: &str) -> Result<Expr, CliError> {
    parse(text).map_err(CliError::cas(what))
}

/// `x=1,y=pi/2` into pairs of a symbol and an expression.
fn bindings(text: &str) -> Result<Vec<(Expr, Expr)>, CliError> {
    let mut out = Vec::new();
    for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (name, value) = part.split_once('=').ok_or_else(|| CliError::BadArgument {
            arg: part.to_string(),
            why: "expected `name=value`".into(),
        })?;
        let var = parse_arg(&format!("variable `{}`", name.trim()), name.trim())?;
        if var.as_symbol().is_none() {
            return Err(CliError::BadArgument {
                arg: part.to_string(),
                why: "left side is not a symbol".into(),
            });
        }
        out.push((var, parse_arg(&format!("value of `{}`", name.trim()), value.trim())?));
    }
    Ok(out)
}

/// Runs one `expr` subcommand and returns what to print.
pub fn run(cmd: ExprCommand) -> Result<String, CliError> {
    Ok(match cmd {
        ExprCommand::Simplify { expr } => parse_arg("expression", &expr)?.simplify().to_string(),
        ExprCommand::Expand { expr, max_terms } => parse_arg("expression", &expr)?
            .try_expand(max_terms)
            .map_err(CliError::cas("expression"))?
            .to_string(),
        ExprCommand::Diff { expr, vars } => {
            let mut e = parse_arg("expression", &expr)?;
            for v in &vars {
                let x = parse_arg(&format!("variable `{v}`"), v)?;
                if x.as_symbol().is_none() {
                    return Err(CliError::BadArgument { arg: v.clone(), why: "not a symbol".into() });
                }
                e = e.diff(x);
            }
            e.to_string()
        }
        ExprCommand::Series { expr, at, order } => {
            let e = parse_arg("expression", &expr)?;
            let (vars, point): (Vec<Expr>, Vec<Expr>) = bindings(&at)?.into_iter().unzip();
            e.series(&vars, &point, order).map_err(CliError::cas("expression"))?.to_string()
        }
        ExprCommand::Eval { expr, at } => {
            let e = parse_arg("expression", &expr)?;
            let mut values = Vec::new();
            for (var, value) in bindings(&at)? {
                let v = value.eval(&[]).map_err(CliError::cas(format!("value of `{var}`")))?;
                values.push((var, v));
            }
            let v = e.eval(&values).map_err(CliError::cas("eval"))?;
            format!("{v:?}")
        }
        ExprCommand::Print { to, expr } => {
            let e = parse_arg("expression", &expr)?;
            match to {
                Syntax::Plain => e.to_string(),
                Syntax::C => poincare_cas::to_c(e).map_err(CliError::cas("C printer"))?,
                Syntax::Matlab => poincare_cas::to_matlab(e).map_err(CliError::cas("MATLAB printer"))?,
                Syntax::Latex => poincare_cas::to_latex(e),
            }
        }
    })
}
