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

/// The equations and their ingredients, with expressions in plain syntax (matrices as rows).
#[derive(Clone, Debug, PartialEq, Serialize)]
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
}

fn strings(v: &[Expr]) -> Vec<String> {
    v.iter().map(Expr::to_string).collect()
}

/// The entries of every expression of the report, in the order the report lists them.
fn entries(m: &Matrix) -> impl Iterator<Item = Expr> + '_ {
    (0..m.rows()).flat_map(move |i| (0..m.cols()).map(move |j| m[(i, j)]))
}

/// Hands out the shared outputs in the order they were collected.
struct Outputs<I: Iterator<Item = Expr>>(I);

impl<I: Iterator<Item = Expr>> Outputs<I> {
    fn rows(&mut self, m: &Matrix) -> Vec<Vec<String>> {
        (0..m.rows()).map(|_| (0..m.cols()).map(|_| self.next()).collect()).collect()
    }

    fn list(&mut self, v: &[Expr]) -> Vec<String> {
        v.iter().map(|_| self.next()).collect()
    }

    fn next(&mut self) -> String {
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
        let mut roots: Vec<Expr> = entries(&eq.v).collect();
        eq.v_blocks.iter().for_each(|m| roots.extend(entries(m)));
        eq.x.values().for_each(|m| roots.extend(entries(m)));
        eq.h.values().for_each(|m| roots.extend(entries(m)));
        roots.extend(entries(&eq.m));
        roots.extend(entries(&eq.c));
        roots.extend(eq.cp.iter().chain(&eq.f).chain(&eq.q_forces).copied());
        let shared = Shared::new(&roots);
        let mut out = Outputs(shared.outputs.into_iter());
        EquationsReport {
            intermediates: shared.intermediates.iter().map(|(n, d)| [n.to_string(), d.to_string()]).collect(),
            parameters: strings(parameters),
            q: strings(&eq.q),
            p: strings(&eq.p),
            V: out.rows(&eq.v),
            V_blocks: eq.v_blocks.iter().map(|m| out.rows(m)).collect(),
            X: eq.x.iter().map(|(k, m)| (*k, out.rows(m))).collect(),
            H: eq.h.iter().map(|(k, m)| (*k, out.rows(m))).collect(),
            M: out.rows(&eq.m),
            C: out.rows(&eq.c),
            Cp: out.list(&eq.cp),
            F: out.list(&eq.f),
            Q: out.list(&eq.q_forces),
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
        let _ = writeln!(s, "q = [{}]", self.q.join(", "));
        let _ = writeln!(s, "p = [{}]", self.p.join(", "));
        mat(&mut s, "V", &self.V);
        mat(&mut s, "M", &self.M);
        let _ = writeln!(s, "C p = [{}]", self.Cp.join(", "));
        let _ = writeln!(s, "F = [{}]", self.F.join(", "));
        let _ = write!(s, "Q = [{}]", self.Q.join(", "));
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
