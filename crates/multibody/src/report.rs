//! The equations as a document: JSON (plain-syntax strings), text, or LaTeX. Expressions keep
//! the DAG shared: common subexpressions are named intermediates (`_1`, `_2`, …) written
//! once, and the matrices refer to them, so a document grows with the DAG.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use poincare_cas::{Expr, Matrix, Shared};
use serde::Serialize;

use crate::equations::Equations;

/// Output formats of [`EquationsReport::render`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Emit {
    /// JSON with every expression as a plain-syntax string.
    Json,
    /// Readable text.
    Text,
    /// LaTeX `bmatrix` environments.
    Latex,
}

/// A part of the equations that a document holds, named as its JSON key.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Part {
    /// Coordinates `q`.
    Coordinates,
    /// Quasi-velocities `p`.
    Velocities,
    /// `V` (q' = V p).
    V,
    /// `V_blocks`, V per joint.
    VBlocks,
    /// `X`, the joint motions.
    X,
    /// `H`, the joint maps.
    H,
    /// `M`, the inertia matrix.
    M,
    /// `C`, the matrix of velocity products.
    C,
    /// `Cp`, the velocity products C p.
    Cp,
    /// `F`.
    F,
    /// `Q`, the generalized forces.
    Q,
}

impl Part {
    /// Every part, in the order of the document.
    pub const ALL: [Part; 11] = [
        Part::Coordinates,
        Part::Velocities,
        Part::V,
        Part::VBlocks,
        Part::X,
        Part::H,
        Part::M,
        Part::C,
        Part::Cp,
        Part::F,
        Part::Q,
    ];

    /// The part's name: its key in the JSON document (`q`, `p`, `V`, `V_blocks`, `X`, `H`,
    /// `M`, `C`, `Cp`, `F`, `Q`; case matters, `q` and `Q` differ).
    pub fn name(self) -> &'static str {
        match self {
            Part::Coordinates => "q",
            Part::Velocities => "p",
            Part::V => "V",
            Part::VBlocks => "V_blocks",
            Part::X => "X",
            Part::H => "H",
            Part::M => "M",
            Part::C => "C",
            Part::Cp => "Cp",
            Part::F => "F",
            Part::Q => "Q",
        }
    }

    /// The part named `name`, `None` for any other name.
    ///
    /// # Example
    /// ```
    /// # use poincare_multibody::Part;
    /// assert_eq!(Part::from_name("Cp"), Some(Part::Cp));
    /// assert_eq!(Part::from_name("cp"), None);
    /// ```
    pub fn from_name(name: &str) -> Option<Part> {
        Part::ALL.into_iter().find(|p| p.name() == name)
    }
}

/// The equations and their ingredients, with expressions in plain syntax (matrices as rows).
/// A part left out (see [`EquationsReport::with_parts`]) is empty and absent from the JSON.
#[derive(Clone, Debug, PartialEq)]
#[allow(non_snake_case)]
pub struct EquationsReport {
    /// Shared subexpressions `[name, definition]`, each definition over earlier names only.
    pub intermediates: Vec<[String; 2]>,
    /// Declared parameter symbols.
    pub parameters: Vec<String>,
    /// Coordinates.
    pub q: Vec<String>,
    /// Quasi-velocities.
    pub p: Vec<String>,
    /// q' = V p.
    pub V: Vec<Vec<String>>,
    /// V per simple joint (and per flexible body).
    pub V_blocks: Vec<Vec<Vec<String>>>,
    /// X(q) per joint number.
    pub X: BTreeMap<u32, Vec<Vec<String>>>,
    /// H(q) per joint number.
    pub H: BTreeMap<u32, Vec<Vec<String>>>,
    /// Inertia matrix.
    pub M: Vec<Vec<String>>,
    /// C(q, p).
    pub C: Vec<Vec<String>>,
    /// C(q, p) p.
    pub Cp: Vec<String>,
    /// F(q, p).
    pub F: Vec<String>,
    /// Generalized forces.
    pub Q: Vec<String>,
    /// The parts the report holds.
    pub parts: Vec<Part>,
}

impl Serialize for EquationsReport {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap as _;
        let mut m = s.serialize_map(None)?;
        m.serialize_entry("intermediates", &self.intermediates)?;
        m.serialize_entry("parameters", &self.parameters)?;
        for part in self.parts.iter().copied() {
            let key = part.name();
            match part {
                Part::Coordinates => m.serialize_entry(key, &self.q)?,
                Part::Velocities => m.serialize_entry(key, &self.p)?,
                Part::V => m.serialize_entry(key, &self.V)?,
                Part::VBlocks => m.serialize_entry(key, &self.V_blocks)?,
                Part::X => m.serialize_entry(key, &self.X)?,
                Part::H => m.serialize_entry(key, &self.H)?,
                Part::M => m.serialize_entry(key, &self.M)?,
                Part::C => m.serialize_entry(key, &self.C)?,
                Part::Cp => m.serialize_entry(key, &self.Cp)?,
                Part::F => m.serialize_entry(key, &self.F)?,
                Part::Q => m.serialize_entry(key, &self.Q)?,
            }
        }
        m.end()
    }
}

fn strings(v: &[Expr]) -> Vec<String> {
    v.iter().map(Expr::to_string).collect()
}

/// The entries of every expression of the report, in the order the report lists them.
fn entries(m: &Matrix) -> impl Iterator<Item = Expr> + '_ {
    (0..m.rows()).flat_map(move |i| (0..m.cols()).map(move |j| m[(i, j)]))
}

/// Hands out the shared outputs in the order they were collected; exact zeros (most entries
/// of V, M and C of a large tree) are not collected and print as `0`.
struct Outputs<I: Iterator<Item = Expr>>(I);

impl<I: Iterator<Item = Expr>> Outputs<I> {
    fn rows(&mut self, m: &Matrix) -> Vec<Vec<String>> {
        (0..m.rows()).map(|i| (0..m.cols()).map(|j| self.next(m[(i, j)])).collect()).collect()
    }

    fn list(&mut self, v: &[Expr]) -> Vec<String> {
        v.iter().map(|e| self.next(*e)).collect()
    }

    fn next(&mut self, e: Expr) -> String {
        if e.is_zero() {
            return "0".into();
        }
        self.0.next().map(|e| e.to_string()).unwrap_or_default()
    }
}

impl EquationsReport {
    /// The report of `eq`, listing `parameters`.
    ///
    /// # Example
    /// ```
    /// # use poincare_multibody::{EquationsReport, Emit, create_model_sim, models};
    /// let eq = create_model_sim(&models::pendulum_chain(1).unwrap()).unwrap();
    /// let r = EquationsReport::new(&eq, &[]);
    /// assert!(r.render(Emit::Json).contains("\"M\""));
    /// ```
    pub fn new(eq: &Equations, parameters: &[Expr]) -> EquationsReport {
        EquationsReport::with_parts(eq, parameters, &Part::ALL)
    }

    /// The report of `eq` holding only `parts` (in the document's order whatever their order
    /// here); the intermediates are those the parts need. `M`, `Cp`, `F` and `Q` are what a
    /// simulation needs; on a long chain `C` is most of the document.
    ///
    /// Text shows the parts it shows anyway (q, p, V, M, C p, F, Q) that are held; LaTeX
    /// writes the whole equation, with empty matrices for parts left out.
    ///
    /// # Example
    /// ```
    /// # use poincare_multibody::{EquationsReport, Emit, Part, create_model_sim, models};
    /// let eq = create_model_sim(&models::pendulum_chain(2).unwrap()).unwrap();
    /// let r = EquationsReport::with_parts(&eq, &[], &[Part::M, Part::Cp, Part::F, Part::Q]);
    /// let json = r.render(Emit::Json);
    /// assert!(json.contains("\"Cp\"") && !json.contains("\"C\""));
    /// ```
    pub fn with_parts(eq: &Equations, parameters: &[Expr], parts: &[Part]) -> EquationsReport {
        let has = |p: Part| parts.contains(&p);
        let mut roots: Vec<Expr> = Vec::new();
        let push = |roots: &mut Vec<Expr>, m: &Matrix| roots.extend(entries(m).filter(|e| !e.is_zero()));
        if has(Part::V) {
            push(&mut roots, &eq.v);
        }
        if has(Part::VBlocks) {
            eq.v_blocks.iter().for_each(|m| push(&mut roots, m));
        }
        if has(Part::X) {
            eq.x.values().for_each(|m| push(&mut roots, m));
        }
        if has(Part::H) {
            eq.h.values().for_each(|m| push(&mut roots, m));
        }
        if has(Part::M) {
            push(&mut roots, &eq.m);
        }
        if has(Part::C) {
            push(&mut roots, &eq.c);
        }
        for (part, list) in [(Part::Cp, &eq.cp), (Part::F, &eq.f), (Part::Q, &eq.q_forces)] {
            if has(part) {
                roots.extend(list.iter().copied().filter(|e| !e.is_zero()));
            }
        }
        let shared = Shared::new(&roots);
        let mut out = Outputs(shared.outputs.into_iter());
        let empty = Matrix::zeros(0, 0);
        let or_empty = |p: Part, m| if has(p) { m } else { &empty };
        let keep: Vec<Part> = Part::ALL.into_iter().filter(|p| has(*p)).collect();
        EquationsReport {
            intermediates: shared.intermediates.iter().map(|(n, d)| [n.to_string(), d.to_string()]).collect(),
            parameters: strings(parameters),
            q: if has(Part::Coordinates) { strings(&eq.q) } else { Vec::new() },
            p: if has(Part::Velocities) { strings(&eq.p) } else { Vec::new() },
            V: out.rows(or_empty(Part::V, &eq.v)),
            V_blocks: if has(Part::VBlocks) {
                eq.v_blocks.iter().map(|m| out.rows(m)).collect()
            } else {
                Vec::new()
            },
            X: if has(Part::X) {
                eq.x.iter().map(|(k, m)| (*k, out.rows(m))).collect()
            } else {
                BTreeMap::new()
            },
            H: if has(Part::H) {
                eq.h.iter().map(|(k, m)| (*k, out.rows(m))).collect()
            } else {
                BTreeMap::new()
            },
            M: out.rows(or_empty(Part::M, &eq.m)),
            C: out.rows(or_empty(Part::C, &eq.c)),
            Cp: if has(Part::Cp) { out.list(&eq.cp) } else { Vec::new() },
            F: if has(Part::F) { out.list(&eq.f) } else { Vec::new() },
            Q: if has(Part::Q) { out.list(&eq.q_forces) } else { Vec::new() },
            parts: keep,
        }
    }

    /// The document in format `emit`.
    pub fn render(&self, emit: Emit) -> String {
        match emit {
            // Compact: a large model's document is mostly intermediates, one short pair each.
            Emit::Json => serde_json::to_string(self).unwrap_or_default(),
            Emit::Text => self.text(),
            Emit::Latex => self.latex(),
        }
    }

    fn text(&self) -> String {
        let mut s = String::new();
        let mat = |s: &mut String, name: &str, m: &[Vec<String>]| {
            let _ = writeln!(s, "{name} =");
            for r in m {
                let _ = writeln!(s, "  [{}]", r.join(", "));
            }
        };
        if !self.intermediates.is_empty() {
            let _ = writeln!(s, "where");
            for [name, def] in &self.intermediates {
                let _ = writeln!(s, "  {name} = {def}");
            }
        }
        let has = |p: Part| self.parts.contains(&p);
        let mut lines = String::new();
        if has(Part::Coordinates) {
            let _ = writeln!(lines, "q = [{}]", self.q.join(", "));
        }
        if has(Part::Velocities) {
            let _ = writeln!(lines, "p = [{}]", self.p.join(", "));
        }
        if has(Part::V) {
            mat(&mut lines, "V", &self.V);
        }
        if has(Part::M) {
            mat(&mut lines, "M", &self.M);
        }
        for (part, name, v) in [(Part::Cp, "C p", &self.Cp), (Part::F, "F", &self.F), (Part::Q, "Q", &self.Q)]
        {
            if has(part) {
                let _ = writeln!(lines, "{name} = [{}]", v.join(", "));
            }
        }
        s.push_str(lines.trim_end_matches('\n'));
        s
    }

    fn latex(&self) -> String {
        let tex = |e: &str| -> String {
            poincare_cas::parse_with(e, &poincare_cas::ParseOptions { allow_undefined_functions: true })
                .map(poincare_cas::to_latex)
                .unwrap_or_else(|_| e.to_string())
        };
        let mat = |m: &[Vec<String>]| -> String {
            let body: Vec<String> =
                m.iter().map(|r| r.iter().map(|e| tex(e)).collect::<Vec<_>>().join(" & ")).collect();
            format!("\\begin{{bmatrix}} {} \\end{{bmatrix}}", body.join(" \\\\ "))
        };
        let col = |v: &[String]| mat(&v.iter().map(|e| vec![e.clone()]).collect::<Vec<_>>());
        let dot = |v: &[String]| -> String {
            let body: Vec<String> = v.iter().map(|e| format!("\\dot{{{}}}", tex(e))).collect();
            format!("\\begin{{bmatrix}} {} \\end{{bmatrix}}", body.join(" \\\\ "))
        };
        let mut defs = String::new();
        for [name, def] in &self.intermediates {
            let _ = writeln!(defs, "{} &= {} \\\\", tex(name), tex(def));
        }
        let defs =
            if defs.is_empty() { defs } else { format!("\\begin{{aligned}}\n{defs}\\end{{aligned}}\n") };
        format!(
            "{defs}{} = {} {}\n{} {} + {} + {} = {}",
            dot(&self.q),
            mat(&self.V),
            col(&self.p),
            mat(&self.M),
            dot(&self.p),
            col(&self.Cp),
            col(&self.F),
            col(&self.Q)
        )
    }
}
