//! Stop conditions written with names: [`StopWhen::resolve`] turns a condition that may name
//! parameters and outputs into one of the time and the states only, which the solvers check.

use poincare_cas::Expr;
use thiserror::Error;

use super::StopWhen;
use crate::error::ModelError;

/// What the names of a stop condition stand for, besides its time symbol: the states (kept),
/// the parameters with their values and named outputs with their expressions (both
/// substituted). See [`StopWhen::resolve`].
#[derive(Clone, Copy, Debug, Default)]
pub struct StopNames<'a> {
    /// The states, in any order.
    pub states: &'a [Expr],
    /// Parameters and their values.
    pub parameters: &'a [(Expr, f64)],
    /// Named outputs (for example a control system's `y1` or a recorded column) and their
    /// expressions of the time, the states and the parameters.
    pub outputs: &'a [(Expr, Expr)],
}

/// A stop condition names a symbol that is none of the names it may use; the fields list
/// what it may name, so that a front end can word its own message.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
#[error(
    "unknown symbol `{symbol}` in the stop condition `{condition}` (allowed: {})",
    self.allowed("outputs")
)]
pub struct StopError {
    /// The unknown symbol.
    pub symbol: Expr,
    /// The condition as given (outputs and parameters not yet replaced).
    pub condition: Expr,
    /// The time symbol.
    pub time: Expr,
    /// The states.
    pub states: Vec<Expr>,
    /// The parameters.
    pub parameters: Vec<Expr>,
    /// The named outputs.
    pub outputs: Vec<Expr>,
}

impl StopError {
    /// The names allowed, in words: `the time t and the states h, v, the parameters g, or the
    /// <outputs_word> y` (the parameters' and the outputs' parts only when there are any).
    pub fn allowed(&self, outputs_word: &str) -> String {
        let list = |v: &[Expr]| v.iter().map(Expr::to_string).collect::<Vec<_>>().join(", ");
        let mut text = format!("the time {} and the states {}", self.time, list(&self.states));
        let mut more = Vec::new();
        if !self.parameters.is_empty() {
            more.push(format!("the parameters {}", list(&self.parameters)));
        }
        if !self.outputs.is_empty() {
            more.push(format!("the {outputs_word} {}", list(&self.outputs)));
        }
        if let Some((last, rest)) = more.split_last() {
            for part in rest {
                text.push_str(", ");
                text.push_str(part);
            }
            text.push_str(", or ");
            text.push_str(last);
        }
        text
    }
}

impl From<StopError> for ModelError {
    fn from(e: StopError) -> ModelError {
        ModelError::UnknownSymbol {
            name: e.symbol.to_string(),
            context: format!("the stop condition `{}`", e.condition),
        }
    }
}

impl StopWhen {
    /// This condition with its outputs replaced by their expressions, then its parameters by
    /// their values: a condition of the time and the states that [`simulate`](crate::simulate)
    /// checks. The time symbol, the direction and the tolerance are kept.
    ///
    /// # Errors
    /// [`StopError`] naming the first symbol (in the order of
    /// [`Expr::free_symbols`]) that is neither the time, a state, a parameter nor an output,
    /// and listing those.
    ///
    /// # Example
    /// ```
    /// use poincare_cas::{Expr, parse};
    /// use poincare_model::{Crossing, StopNames, StopWhen};
    ///
    /// let [h, v, g, k, y] = ["h", "v", "g", "k", "y"].map(Expr::symbol);
    /// let names = StopNames { states: &[h, v], parameters: &[(k, 2.0)], outputs: &[(y, k * h)] };
    /// let stop = StopWhen::new(parse("y - 10").unwrap(), Crossing::Falling).resolve(&names).unwrap();
    /// assert_eq!(stop.expr.eval(&[(h, 5.0)]).unwrap(), 0.0);
    ///
    /// let err = StopWhen::new(parse("g - h").unwrap(), Crossing::Either).resolve(&names).unwrap_err();
    /// assert_eq!(err.symbol, g);
    /// assert_eq!(
    ///     err.to_string(),
    ///     "unknown symbol `g` in the stop condition `g - h` \
    ///      (allowed: the time t and the states h, v, the parameters k, or the outputs y)"
    /// );
    /// ```
    pub fn resolve(&self, names: &StopNames<'_>) -> Result<StopWhen, StopError> {
        let values: Vec<(Expr, Expr)> = names.parameters.iter().map(|(p, v)| (*p, Expr::float(*v))).collect();
        let expr = self.expr.subs(names.outputs).subs(&values);
        let known = |s: &Expr| *s == self.time || names.states.contains(s);
        if let Some(s) = expr.free_symbols().into_iter().find(|s| !known(s)) {
            // Name the symbol as the condition writes it; a stranger that only an output's
            // expression brings in is named as found there.
            let written = self.expr.free_symbols();
            let symbol = written.into_iter().find(|w| !known(w) && !is_named(w, names)).unwrap_or(s);
            return Err(StopError {
                symbol,
                condition: self.expr,
                time: self.time,
                states: names.states.to_vec(),
                parameters: names.parameters.iter().map(|p| p.0).collect(),
                outputs: names.outputs.iter().map(|o| o.0).collect(),
            });
        }
        Ok(StopWhen { expr, ..self.clone() })
    }
}

/// Whether `s` is one of the parameters or outputs of `names`.
fn is_named(s: &Expr, names: &StopNames<'_>) -> bool {
    names.parameters.iter().any(|p| p.0 == *s) || names.outputs.iter().any(|o| o.0 == *s)
}
