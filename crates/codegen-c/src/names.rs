//! Identifiers for the tools that read generated code: MATLAB (the `matlab` target's functions
//! and fields, the names of MEX gateways and Simulink S-functions), C (file stems and FMU model
//! identifiers) and FMI variable names. A name that is not valid for its tool is mangled
//! consistently (a `v_` prefix, `_` for characters the tool does not take, a counter for a
//! clash), and each generator writes the mapping into its file as a comment.

use std::collections::{BTreeMap, BTreeSet};

/// MATLAB's limit on identifier length (`namelengthmax`).
const MATLAB_MAX_LEN: usize = 63;

const MATLAB_KEYWORDS: &[&str] = &[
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

/// C99's keywords (those starting with `_` cannot occur: a C name here starts with a letter).
const C_KEYWORDS: &[&str] = &[
    "auto", "break", "case", "char", "const", "continue", "default", "do", "double", "else", "enum",
    "extern", "float", "for", "goto", "if", "inline", "int", "long", "register", "restrict", "return",
    "short", "signed", "sizeof", "static", "struct", "switch", "typedef", "union", "unsigned", "void",
    "volatile", "while",
];

/// A length no file system refuses for a stem with a short suffix.
const C_MAX_LEN: usize = 200;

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

/// What a tool accepts as a name.
#[derive(Clone, Copy, Debug)]
struct Rules {
    /// The characters kept; every other one becomes `_`.
    keep: fn(char) -> bool,
    /// Whether a name (after replacing characters) needs the prefix `v_`.
    needs_prefix: fn(&str) -> bool,
    /// The longest name.
    max_len: usize,
}

fn identifier_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

const MATLAB: Rules = Rules {
    keep: identifier_char,
    needs_prefix: |s| {
        !s.starts_with(|c: char| c.is_ascii_alphabetic())
            || MATLAB_KEYWORDS.contains(&s)
            || shadows_a_function(s)
    },
    max_len: MATLAB_MAX_LEN,
};

/// C identifiers that start with a letter (one starting with `_` is reserved at file scope).
const C: Rules = Rules {
    keep: identifier_char,
    needs_prefix: |s| !s.starts_with(|c: char| c.is_ascii_alphabetic()) || C_KEYWORDS.contains(&s),
    max_len: C_MAX_LEN,
};

/// FMI 2.0 names under `variableNamingConvention="flat"`: any non-empty text without a line
/// break or a tab; other control characters cannot be written in XML 1.0 at all.
const FMI_FLAT: Rules = Rules { keep: |c| !c.is_control(), needs_prefix: str::is_empty, max_len: usize::MAX };

/// A consistent mapping from names to valid, distinct identifiers of one tool: MATLAB
/// ([`NameMap::default`], [`NameMap::with_reserved`]), C ([`NameMap::c`]) or FMI variable
/// names ([`NameMap::fmi_flat`]).
#[derive(Clone, Debug)]
pub struct NameMap {
    rules: Rules,
    /// Characters kept free after each identifier, for the suffixes of derived names.
    room: usize,
    map: BTreeMap<String, String>,
    /// The renamings of [`NameMap::fresh`].
    fresh: Vec<(String, String)>,
    used: BTreeSet<String>,
}

impl Default for NameMap {
    /// A map to MATLAB identifiers: they start with a letter, hold letters, digits and `_`
    /// only, are no keyword, shadow no function the generated code calls and have at most 63
    /// characters (`namelengthmax`).
    fn default() -> Self {
        NameMap::with_rules(MATLAB, &[])
    }
}

impl NameMap {
    fn with_rules(rules: Rules, reserved: &[&str]) -> Self {
        NameMap {
            rules,
            room: 0,
            map: BTreeMap::new(),
            fresh: Vec::new(),
            used: reserved.iter().map(|s| s.to_string()).collect(),
        }
    }

    /// A map to MATLAB identifiers in which `reserved` identifiers (the generated code's own
    /// variables) are taken.
    ///
    /// # Example
    /// ```
    /// # use poincare_codegen_c::NameMap;
    /// let mut names = NameMap::with_reserved(&["x", "t"]);
    /// assert_eq!(names.get("x"), "x_2");
    /// ```
    pub fn with_reserved(reserved: &[&str]) -> Self {
        NameMap::with_rules(MATLAB, reserved)
    }

    /// A map to C identifiers that start with a letter and are no C keyword (file stems, FMU
    /// model identifiers).
    ///
    /// # Example
    /// ```
    /// # use poincare_codegen_c::NameMap;
    /// let mut names = NameMap::c();
    /// assert_eq!(names.get("2link"), "v_2link");
    /// assert_eq!(names.get("my-robot"), "my_robot");
    /// assert_eq!(names.get("double"), "v_double");
    /// assert_eq!(names.get("sin"), "sin");
    /// ```
    pub fn c() -> Self {
        NameMap::with_rules(C, &[])
    }

    /// A map to FMI 2.0 variable names of the flat naming convention: names are kept except
    /// for control characters (line breaks and tabs are not allowed), and stay distinct.
    ///
    /// # Example
    /// ```
    /// # use poincare_codegen_c::NameMap;
    /// let mut names = NameMap::fmi_flat();
    /// assert_eq!(names.get("q_joint-1"), "q_joint-1");
    /// assert_eq!(names.get("der(x)"), "der(x)");
    /// assert_eq!(names.get("a\tb"), "a_b");
    /// ```
    pub fn fmi_flat() -> Self {
        NameMap::with_rules(FMI_FLAT, &[])
    }

    /// The same map, with identifiers short enough that `suffix_len` more characters (a
    /// suffix such as `_build_model`) still give a valid one.
    ///
    /// # Example
    /// ```
    /// # use poincare_codegen_c::NameMap;
    /// let mut names = NameMap::default().leaving_room("_build_model".len());
    /// assert_eq!(names.get(&"a".repeat(80)).len() + "_build_model".len(), 63 - 4);
    /// ```
    #[must_use]
    pub fn leaving_room(mut self, suffix_len: usize) -> Self {
        self.room = suffix_len;
        self
    }

    /// The identifier for `name`, the same every time it is asked; distinct names get distinct
    /// identifiers.
    ///
    /// # Example
    /// ```
    /// # use poincare_codegen_c::NameMap;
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
        let id = self.new_identifier(name);
        self.map.insert(name.to_string(), id.clone());
        id
    }

    /// An identifier for one more thing named `name`, distinct from every identifier given so
    /// far even when `name` was asked before (FMI's `der(x)` against a parameter named so).
    ///
    /// # Example
    /// ```
    /// # use poincare_codegen_c::NameMap;
    /// let mut names = NameMap::fmi_flat();
    /// assert_eq!(names.fresh("der(x)"), "der(x)");
    /// assert_eq!(names.get("der(x)"), "der(x)_2");
    /// ```
    pub fn fresh(&mut self, name: &str) -> String {
        let id = self.new_identifier(name);
        if id != name {
            self.fresh.push((name.to_string(), id.clone()));
        }
        id
    }

    fn new_identifier(&mut self, name: &str) -> String {
        let keep = self.rules.keep;
        let mut base: String = name.chars().map(|c| if keep(c) { c } else { '_' }).collect();
        if (self.rules.needs_prefix)(&base) {
            base = format!("v_{base}");
        }
        // Room for the counter of a clash (`_99`) and for the suffixes.
        let max = self.rules.max_len.saturating_sub(4 + self.room).max(8);
        if let Some((end, _)) = base.char_indices().nth(max) {
            base.truncate(end);
        }
        let mut id = base.clone();
        let mut k = 2;
        while self.used.contains(&id) {
            id = format!("{base}_{k}");
            k += 1;
        }
        self.used.insert(id.clone());
        id
    }

    /// The names that had to change, with their identifiers, in the order of the names.
    ///
    /// # Example
    /// ```
    /// # use poincare_codegen_c::NameMap;
    /// let mut names = NameMap::default();
    /// names.get("ok");
    /// names.get("1abc");
    /// assert_eq!(names.renamed(), [("1abc", "v_1abc")]);
    /// ```
    pub fn renamed(&self) -> Vec<(&str, &str)> {
        let mut out: Vec<(&str, &str)> =
            self.map.iter().filter(|(n, id)| n != id).map(|(n, id)| (n.as_str(), id.as_str())).collect();
        out.extend(self.fresh.iter().map(|(n, id)| (n.as_str(), id.as_str())));
        out.sort_unstable();
        out
    }

    /// The names that had to change, as `% name -> identifier` MATLAB comment lines after a
    /// title line (empty when none changed).
    pub fn comment(&self) -> String {
        let changed: Vec<String> =
            self.renamed().iter().map(|(n, id)| format!("%   {} -> {id}\n", comment(n))).collect();
        if changed.is_empty() {
            String::new()
        } else {
            format!("% Renamed to valid MATLAB identifiers:\n{}", changed.concat())
        }
    }
}

/// `s` as text in a `%` comment: a line break would end the comment.
fn comment(s: &str) -> String {
    s.chars().map(|c| if c.is_control() { ' ' } else { c }).collect()
}
