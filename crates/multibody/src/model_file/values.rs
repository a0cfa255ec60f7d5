//! Reading typed values out of the span-preserving TOML tree, with 1-based lines in errors.

use std::collections::BTreeMap;

use poincare_cas::fixed::Mat3;
use poincare_cas::{Expr, Matrix, ParseOptions, parse_with};
use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::error::MultibodyError;

pub(super) type Value<'i> = Spanned<DeValue<'i>>;

/// The source text, for byte offset → line conversion.
pub(super) struct Source<'s> {
    pub text: &'s str,
    /// Byte offsets of the line breaks, so that a line is found by binary search: every body
    /// and joint records its line, and counting from the start each time made reading
    /// quadratic in the file's size.
    breaks: Vec<usize>,
}

impl<'s> Source<'s> {
    pub fn new(text: &'s str) -> Self {
        let breaks = text.bytes().enumerate().filter(|(_, b)| *b == b'\n').map(|(i, _)| i).collect();
        Source { text, breaks }
    }
}

impl Source<'_> {
    pub fn line(&self, offset: usize) -> usize {
        let end = offset.min(self.text.len());
        self.breaks.partition_point(|&b| b < end) + 1
    }

    pub fn line_of(&self, v: &Value<'_>) -> usize {
        self.line(v.span().start)
    }

    pub fn err(&self, v: &Value<'_>, message: impl Into<String>) -> MultibodyError {
        MultibodyError::Syntax { line: self.line_of(v), message: message.into() }
    }

    /// `e` located at the line of `v`.
    pub fn at(&self, v: &Value<'_>, e: MultibodyError) -> MultibodyError {
        MultibodyError::At { line: self.line_of(v), source: Box::new(e) }
    }

    /// A table's entries by key, refusing keys outside `allowed`.
    pub fn table<'v, 'i>(
        &self,
        v: &'v Value<'i>,
        what: &str,
        allowed: Option<&[&str]>,
    ) -> Result<BTreeMap<String, &'v Value<'i>>, MultibodyError> {
        let DeValue::Table(t) = v.get_ref() else {
            return Err(self.err(v, format!("{what} must be a table")));
        };
        self.entries(t, what, allowed)
    }

    pub fn entries<'v, 'i>(
        &self,
        t: &'v DeTable<'i>,
        what: &str,
        allowed: Option<&[&str]>,
    ) -> Result<BTreeMap<String, &'v Value<'i>>, MultibodyError> {
        let mut out = BTreeMap::new();
        for (k, val) in t.iter() {
            let key = k.get_ref().to_string();
            if let Some(allowed) = allowed
                && !allowed.contains(&key.as_str())
            {
                return Err(MultibodyError::Syntax {
                    line: self.line(k.span().start),
                    message: format!("unknown key `{key}` in {what} (allowed: {})", allowed.join(", ")),
                });
            }
            out.insert(key, val);
        }
        Ok(out)
    }

    pub fn array<'v, 'i>(&self, v: &'v Value<'i>, what: &str) -> Result<&'v [Value<'i>], MultibodyError> {
        match v.get_ref() {
            DeValue::Array(a) => Ok(a),
            _ => Err(self.err(v, format!("{what} must be an array"))),
        }
    }

    pub fn string(&self, v: &Value<'_>, what: &str) -> Result<String, MultibodyError> {
        match v.get_ref() {
            DeValue::String(s) => Ok(s.to_string()),
            _ => Err(self.err(v, format!("{what} must be a string"))),
        }
    }

    pub fn uint(&self, v: &Value<'_>, what: &str) -> Result<u32, MultibodyError> {
        match v.get_ref() {
            DeValue::Integer(i) => u32::from_str_radix(&i.as_str().replace('_', ""), i.radix())
                .map_err(|_| self.err(v, format!("{what} must be a nonnegative integer"))),
            _ => Err(self.err(v, format!("{what} must be an integer"))),
        }
    }

    /// An expression: a string in the CAS syntax, or a TOML number.
    pub fn expr(&self, v: &Value<'_>, what: &str) -> Result<Expr, MultibodyError> {
        match v.get_ref() {
            DeValue::String(s) => {
                parse_with(s, &ParseOptions { allow_undefined_functions: true }).map_err(|source| {
                    MultibodyError::Expression { line: self.line_of(v), text: s.to_string(), source }
                })
            }
            DeValue::Integer(i) => i64::from_str_radix(&i.as_str().replace('_', ""), i.radix())
                .map(Expr::int)
                .map_err(|_| self.err(v, format!("{what}: integer out of range"))),
            DeValue::Float(f) => f
                .as_str()
                .replace('_', "")
                .parse::<f64>()
                .map(Expr::float)
                .map_err(|_| self.err(v, format!("{what}: bad float"))),
            _ => Err(self.err(v, format!("{what} must be an expression (a string or a number)"))),
        }
    }

    pub fn expr_list(
        &self,
        v: &Value<'_>,
        what: &str,
        len: Option<usize>,
    ) -> Result<Vec<Expr>, MultibodyError> {
        let items = self.array(v, what)?;
        if let Some(n) = len
            && items.len() != n
        {
            return Err(self.err(v, format!("{what} must have {n} entries, it has {}", items.len())));
        }
        items.iter().map(|x| self.expr(x, what)).collect()
    }

    pub fn expr3(&self, v: &Value<'_>, what: &str) -> Result<[Expr; 3], MultibodyError> {
        let l = self.expr_list(v, what, Some(3))?;
        Ok([l[0], l[1], l[2]])
    }

    /// A matrix written as a list of rows of expressions, all of one length (an empty list is
    /// the `0x0` matrix).
    pub fn matrix(&self, v: &Value<'_>, what: &str) -> Result<Matrix, MultibodyError> {
        let rows: Vec<Vec<Expr>> =
            self.array(v, what)?.iter().map(|r| self.expr_list(r, what, None)).collect::<Result<_, _>>()?;
        let cols = rows.first().map_or(0, Vec::len);
        if let Some(r) = rows.iter().find(|r| r.len() != cols) {
            return Err(self.err(v, format!("{what}: rows of different lengths ({cols} and {})", r.len())));
        }
        Matrix::from_rows(rows).map_err(|e| self.at(v, e.into()))
    }

    pub fn matrix3(&self, v: &Value<'_>, what: &str) -> Result<Mat3, MultibodyError> {
        self.matrix(v, what)?.to_mat3().map_err(|_| self.err(v, format!("{what} must be 3x3")))
    }

    pub fn symbols(&self, v: &Value<'_>, what: &str) -> Result<Vec<Expr>, MultibodyError> {
        self.array(v, what)?
            .iter()
            .map(|x| {
                let s = self.string(x, what)?;
                let e = self.expr(x, what)?;
                if e.as_symbol().is_some() {
                    Ok(e)
                } else {
                    Err(self.err(x, format!("{what}: `{s}` is not a plain name")))
                }
            })
            .collect()
    }
}

/// A joint kind's parameter from a TOML value: a list of lists is a matrix, a list a vector,
/// anything else one expression.
pub(super) fn param_value(
    src: &Source<'_>,
    v: &Value<'_>,
    what: &str,
) -> Result<crate::ParamValue, MultibodyError> {
    use crate::ParamValue;
    match v.get_ref() {
        DeValue::Array(a) if a.iter().any(|x| matches!(x.get_ref(), DeValue::Array(_))) => {
            Ok(ParamValue::Matrix(src.matrix(v, what)?))
        }
        DeValue::Array(_) => Ok(ParamValue::Vector(src.expr_list(v, what, None)?)),
        _ => Ok(ParamValue::Scalar(src.expr(v, what)?)),
    }
}
