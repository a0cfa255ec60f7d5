//! The columns a system's run records after its states, as `poincare simulate` writes them:
//! the outputs `y = h(x)`, in closed loop the references given (`<label>_ref`), and the
//! inputs `u` (constant in open loop, the law's `u = D⁺(v − c)` in closed loop).

use poincare_cas::Expr;
use poincare_jit::{ClosedLoop, JitError, JitEvaluator, JitFunction};
use poincare_model::ClosedLoopSpec;
use poincare_nlcontrol::System;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Functions of `(t, z)` evaluated at every recorded point.
pub(crate) struct Columns {
    /// The column names.
    pub names: Vec<String>,
    exprs: JitEvaluator,
    n_exprs: usize,
    args: Vec<f64>,
    n_z: usize,
    law: Option<ClosedLoop>,
}

/// `label`, or `label_out` when a state or an earlier column has that name already.
fn unique(label: String, taken: &[String]) -> String {
    if taken.contains(&label) { format!("{label}_out") } else { label }
}

impl Columns {
    fn new(
        labels: Vec<String>,
        exprs: &[Expr],
        states: &[Expr],
        params: &[(Expr, f64)],
        law: Option<ClosedLoop>,
    ) -> Result<Columns, JitError> {
        let mut taken: Vec<String> = states.iter().map(Expr::to_string).collect();
        let mut names = Vec::with_capacity(labels.len());
        for label in labels {
            let name = unique(label, &taken);
            taken.push(name.clone());
            names.push(name);
        }
        let mut layout = vec![Expr::symbol("t")];
        layout.extend_from_slice(states);
        layout.extend(params.iter().map(|p| p.0));
        let f = JitFunction::from_exprs(exprs, &layout)?;
        let mut args = vec![0.0; 1 + states.len()];
        args.extend(params.iter().map(|p| p.1));
        Ok(Columns { names, exprs: JitEvaluator::new(f), n_exprs: exprs.len(), args, n_z: states.len(), law })
    }

    /// The outputs and the (constant) inputs of an open-loop run with the parameter values
    /// `params` (the inputs among them).
    pub(crate) fn open_loop(sys: &System, params: &[(Expr, f64)]) -> Result<Columns, JitError> {
        let mut labels = sys.y().to_vec();
        labels.extend(sys.u().iter().map(Expr::to_string));
        let mut exprs = sys.h().to_vec();
        exprs.extend_from_slice(sys.u());
        Columns::new(labels, &exprs, sys.x(), params, None)
    }

    /// The outputs, the references marked in `given` and the law's inputs of a closed loop.
    pub(crate) fn closed_loop(
        sys: &System,
        spec: &ClosedLoopSpec,
        references: &[Expr],
        given: &[bool],
        law: ClosedLoop,
    ) -> Result<Columns, JitError> {
        let mut labels = sys.y().to_vec();
        let mut exprs = sys.h().to_vec();
        for ((label, r), g) in sys.y().iter().zip(references).zip(given) {
            if *g {
                labels.push(format!("{label}_ref"));
                exprs.push(*r);
            }
        }
        labels.extend(sys.u().iter().map(Expr::to_string));
        let mut z = spec.states.clone();
        z.extend_from_slice(&spec.estimates);
        Columns::new(labels, &exprs, &z, &spec.parameters, Some(law))
    }

    /// The columns at every row of `data` (`times.len()` rows of `n` states), row by row.
    pub(crate) fn table(&mut self, times: &[f64], data: &[f64], n: usize) -> Result<Vec<f64>, JitError> {
        let k = self.names.len();
        let mut out = vec![0.0; times.len() * k];
        for (i, t) in times.iter().enumerate() {
            let z = &data[i * n..(i + 1) * n];
            self.args[0] = *t;
            self.args[1..1 + self.n_z].copy_from_slice(&z[..self.n_z]);
            let (e, u) = out[i * k..(i + 1) * k].split_at_mut(self.n_exprs);
            self.exprs.eval(&self.args, e)?;
            if let Some(law) = &mut self.law {
                law.control(*t, z, u)?;
            }
        }
        Ok(out)
    }
}

/// Which outputs have a reference given: every one for a list, the keys of a dict, none
/// without a reference.
pub(crate) fn given_references(
    labels: &[String],
    reference: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<bool>> {
    let Some(r) = reference.filter(|r| !r.is_none()) else { return Ok(vec![false; labels.len()]) };
    let Ok(d) = r.cast::<PyDict>() else { return Ok(vec![true; labels.len()]) };
    let keys: Vec<String> = d.keys().iter().map(|k| k.extract()).collect::<PyResult<_>>()?;
    Ok(labels.iter().map(|l| keys.contains(l)).collect())
}
