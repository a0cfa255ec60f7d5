//! MATLAB identifiers: names that are not valid identifiers are mangled consistently, and the
//! mapping is written into the generated file as a comment.

use std::collections::{BTreeMap, BTreeSet};

/// MATLAB's limit on identifier length (`namelengthmax`).
const MAX_LEN: usize = 63;

const KEYWORDS: &[&str] = &[
    "break",
    "case",
    "catch",
    "classdef",
    "continue",
    "else",
    "elseif",
    "end",
    "for",
    "function",
    "global",
    "if",
    "otherwise",
    "parfor",
    "persistent",
    "return",
    "spmd",
    "switch",
    "try",
    "while",
];

/// MATLAB/Octave functions the generated files call: a model, parameter or state named like
/// one of them would shadow it (a function file `sin.m` that calls `sin` calls itself).
const BUILTINS: &[&str] = &[
    "abs",
    "acos",
    "any",
    "asin",
    "atan",
    "atan2",
    "cos",
    "cosh",
    "disp",
    "dlmwrite",
    "error",
    "exist",
    "exp",
    "eye",
    "figure",
    "fprintf",
    "getenv",
    "hypot",
    "inv",
    "isempty",
    "isfinite",
    "legend",
    "length",
    "linspace",
    "log",
    "max",
    "mex",
    "min",
    "mkoctfile",
    "norm",
    "numel",
    "ode15s",
    "ode45",
    "odeset",
    "ones",
    "pi",
    "pinv",
    "plot",
    "power",
    "print",
    "rank",
    "sign",
    "sin",
    "sinh",
    "size",
    "sqrt",
    "struct",
    "sum",
    "svd",
    "tan",
    "tanh",
    "title",
    "xlabel",
    "zeros",
];

/// Whether `id` would shadow a function the generated code calls: a listed builtin or the
/// MATLAB spelling of a registered function.
fn shadows_a_function(id: &str) -> bool {
    BUILTINS.contains(&id)
        || poincare_cas::known_functions()
            .iter()
            .any(|f| poincare_cas::FuncId::lookup(f).is_ok_and(|f| f.get().matlab_name == id))
}

/// `s` inside a single-quoted MATLAB string: quotes doubled, line breaks (which would end the
/// string) as spaces.
pub(crate) fn quoted(s: &str) -> String {
    comment(s).replace('\'', "''")
}

/// `s` as text in a `%` comment: a line break would end the comment.
pub(crate) fn comment(s: &str) -> String {
    s.chars().map(|c| if c.is_control() { ' ' } else { c }).collect()
}

/// A consistent mapping from names to valid, distinct MATLAB identifiers.
#[derive(Clone, Debug, Default)]
pub struct NameMap {
    map: BTreeMap<String, String>,
    used: BTreeSet<String>,
}

impl NameMap {
    /// A map in which `reserved` identifiers (the generated code's own variables) are taken.
    pub fn with_reserved(reserved: &[&str]) -> Self {
        NameMap { map: BTreeMap::new(), used: reserved.iter().map(|s| s.to_string()).collect() }
    }

    /// The identifier for `name`, the same every time it is asked.
    ///
    /// # Example
    /// ```
    /// # use poincare_codegen_matlab::NameMap;
    /// let mut names = NameMap::default();
    /// assert_eq!(names.get("omega"), "omega");
    /// assert_eq!(names.get("end"), "v_end");
    /// assert_eq!(names.get("exp"), "v_exp");
    /// assert_eq!(names.get("x.1"), "x_1");
    /// assert_eq!(names.get("x_1"), "x_1_2");
    /// assert_eq!(names.get("x.1"), "x_1");
    /// ```
    pub fn get(&mut self, name: &str) -> String {
        if let Some(id) = self.map.get(name) {
            return id.clone();
        }
        let mut base: String =
            name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect();
        if !base.starts_with(|c: char| c.is_ascii_alphabetic())
            || KEYWORDS.contains(&base.as_str())
            || shadows_a_function(&base)
        {
            base = format!("v_{base}");
        }
        base.truncate(MAX_LEN - 4);
        let mut id = base.clone();
        let mut k = 2;
        while self.used.contains(&id) {
            id = format!("{base}_{k}");
            k += 1;
        }
        self.used.insert(id.clone());
        self.map.insert(name.to_string(), id.clone());
        id
    }

    /// The names that had to change, as `% name -> identifier` comment lines.
    pub fn comment(&self) -> String {
        let changed: Vec<String> = self
            .map
            .iter()
            .filter(|(n, id)| n != id)
            .map(|(n, id)| format!("%   {} -> {id}\n", comment(n)))
            .collect();
        if changed.is_empty() {
            String::new()
        } else {
            format!("% Renamed to valid MATLAB identifiers:\n{}", changed.concat())
        }
    }
}
