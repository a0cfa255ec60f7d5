//! What every generator needs from an [`OdeModel`]: names, one compiled tape of the
//! right-hand sides (and mass matrix), and its lowering into chunks.

use poincare_cas::{Expr, Tape};
use poincare_model::OdeModel;

use crate::error::CodegenError;
use crate::lower::{Lowered, lower};
use crate::names::NameMap;
use crate::options::CodegenOptions;

/// The mass block `M x'[start..start+size] = rhs[start..start+size]`, with `rows` constraint
/// rows `A x'[block] = b` and their multipliers: then the tape writes `b` after the
/// right-hand sides and the matrix is the KKT matrix `[M Aᵀ; A 0]` of size `size + rows`,
/// which the generated code solves by LU.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct MassShape {
    pub start: usize,
    pub size: usize,
    pub rows: usize,
    /// For a symmetric matrix, the sparse `Lᵀ L` pattern that the generated C and Fortran
    /// factor over; `None`: LU only.
    pub ltl: Option<LtlPattern>,
}

/// The structural pattern of the `Lᵀ L` factor of a mass block in compressed rows, 0-based:
/// row k's columns below the diagonal (fill included, in decreasing order, as
/// [`poincare_model::SparseLtl::pattern`] gives them) are `cols[start[k]..start[k + 1]]`.
/// Computed once here so that every language eliminates over the same entries.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct LtlPattern {
    /// `size + 1` offsets into `cols`.
    pub start: Vec<usize>,
    /// The column indices of all rows, row after row.
    pub cols: Vec<usize>,
}

impl LtlPattern {
    /// The pattern of the factor of a symmetric `n × n` matrix whose entry (i, j), i > j, may
    /// be nonzero where `nonzero(i, j)`.
    fn new(n: usize, nonzero: impl Fn(usize, usize) -> bool) -> LtlPattern {
        let ltl = poincare_model::SparseLtl::new(n, nonzero);
        let mut start = vec![0];
        let mut cols = Vec::with_capacity(ltl.nonzeros());
        for row in ltl.pattern() {
            cols.extend_from_slice(row);
            start.push(cols.len());
        }
        LtlPattern { start, cols }
    }
}

/// A model ready for printing in any language.
///
/// The tape's inputs are [`OdeModel::input_layout`] (`[t, x..., u..., θ...]`); its outputs
/// are the `n` right-hand sides followed by the mass matrix entries, row-major (with
/// constraint rows: the right-hand sides, the rows' `b`, then the KKT matrix, see
/// [`MassShape`]).
pub(crate) struct Prepared<'m> {
    pub model: &'m OdeModel,
    /// A C identifier derived from the model name ([`NameMap::c`]: file names, FMU model
    /// identifier).
    pub ident: String,
    pub states: Vec<String>,
    pub inputs: Vec<String>,
    pub params: Vec<String>,
    pub lowered: Lowered,
    pub mass: Option<MassShape>,
}

impl<'m> Prepared<'m> {
    pub fn new(model: &'m OdeModel, opts: &CodegenOptions) -> Result<Self, CodegenError> {
        opts.validate()?;
        if !opts.inputs.is_empty() && opts.inputs.len() != model.n_inputs() {
            return Err(CodegenError::Dimension {
                what: "inputs",
                expected: model.n_inputs(),
                got: opts.inputs.len(),
            });
        }
        let mut outputs: Vec<Expr> = model.rhs().to_vec();
        let mass = model.mass().map(|b| {
            if let Some(c) = b.constraints() {
                outputs.extend_from_slice(c.b());
                outputs.extend_from_slice(b.kkt_matrix().as_slice());
                return MassShape { start: b.start(), size: b.size(), rows: c.len(), ltl: None };
            }
            outputs.extend_from_slice(b.matrix().as_slice());
            let m = b.matrix();
            let at = |i: usize, j: usize| m.get(i, j).unwrap_or_default();
            let n = b.size();
            let symmetric = (0..n).all(|i| (0..i).all(|j| at(i, j) == at(j, i)));
            let ltl = symmetric.then(|| LtlPattern::new(n, |i, j| !at(i, j).is_zero()));
            MassShape { start: b.start(), size: b.size(), rows: 0, ltl }
        });
        let tape = Tape::compile(&outputs, &model.input_layout())?;
        let lowered = lower(&tape, opts.max_ops_per_function);
        Ok(Prepared {
            model,
            ident: NameMap::c().get(model.name()),
            states: names(model.states()),
            inputs: names(model.inputs()),
            params: names(model.parameters()),
            lowered,
            mass,
        })
    }

    pub fn nx(&self) -> usize {
        self.states.len()
    }

    pub fn nu(&self) -> usize {
        self.inputs.len()
    }

    pub fn np(&self) -> usize {
        self.params.len()
    }

    /// Which vector tape input `i` comes from, and its position there.
    pub fn input_source(&self, i: u32) -> InputSource {
        let i = i as usize;
        let (nx, nu) = (self.nx(), self.nu());
        if i == 0 {
            InputSource::Time
        } else if i <= nx {
            InputSource::State(i - 1)
        } else if i <= nx + nu {
            InputSource::Input(i - 1 - nx)
        } else {
            InputSource::Param(i - 1 - nx - nu)
        }
    }
}

/// Where a tape input lives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum InputSource {
    Time,
    State(usize),
    Input(usize),
    Param(usize),
}

fn names(symbols: &[Expr]) -> Vec<String> {
    symbols.iter().map(|s| s.as_symbol().map_or_else(|| s.to_string(), str::to_string)).collect()
}

/// `s` as text inside a C comment: `*/` would end the comment and a line break would leave
/// it, so both are broken up.
pub(crate) fn c_comment(s: &str) -> String {
    s.replace("*/", "*\\/").chars().map(|c| if c.is_control() { ' ' } else { c }).collect()
}

/// `s` as the body of a C string literal (also valid in XML attributes after XML escaping,
/// which is done separately).
pub(crate) fn c_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\{:03o}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identifiers_are_valid_c() {
        let c = |name: &str| NameMap::c().get(name);
        assert_eq!(c("double pendulum"), "double_pendulum");
        assert_eq!(c("2link"), "v_2link");
        assert_eq!(c(""), "v_");
        assert_eq!(c("int"), "v_int");
        assert_eq!(c_string("a\"b\\"), "\"a\\\"b\\\\\"");
    }
}
