//! The `System` object: `x' = f(x; θ) + g(x; θ) u`, `y = h(x)`, with the labels of states,
//! inputs, outputs, the uncertain parameters `θ`, the declared constants, and the results of
//! the analyses applied so far (the paper's `System[f, g, h, x, y, u, theta, analysisdata]`).

use std::collections::BTreeMap;

use poincare_cas::{Expr, Matrix, Node};
use serde::{Deserialize, Serialize};

use crate::analysis::Analysis;
use crate::error::NlError;

/// A control-affine system with its stored analyses. Made by [`make_system`]; every field is
/// validated (dimensions agree, every symbol is declared), so the accessors can be trusted.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "SystemRepr")]
pub struct System {
    f: Vec<Expr>,
    g: Matrix,
    h: Vec<Expr>,
    x: Vec<Expr>,
    u: Vec<Expr>,
    y: Vec<String>,
    theta: Vec<Expr>,
    constants: Vec<Expr>,
    analyses: BTreeMap<String, Analysis>,
}

/// The serialized form, validated on the way in through the builder.
#[derive(Deserialize)]
struct SystemRepr {
    f: Vec<Expr>,
    g: Matrix,
    h: Vec<Expr>,
    x: Vec<Expr>,
    u: Vec<Expr>,
    y: Vec<String>,
    theta: Vec<Expr>,
    constants: Vec<Expr>,
    #[serde(default)]
    analyses: BTreeMap<String, Analysis>,
}

impl TryFrom<SystemRepr> for System {
    type Error = NlError;
    fn try_from(r: SystemRepr) -> Result<System, NlError> {
        let mut s = make_system()
            .states(&r.x)
            .inputs(&r.u)
            .output_names(&r.y.iter().map(String::as_str).collect::<Vec<_>>())
            .parameters(&r.theta)
            .constants(&r.constants)
            .f(&r.f)
            .g(r.g)
            .h(&r.h)
            .build()?;
        s.analyses = r.analyses;
        Ok(s)
    }
}

/// Starts a [`SystemBuilder`] (the paper's `MakeSystem`).
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// use poincare_nlcontrol::make_system;
/// let [x1, x2, u] = ["x1", "x2", "u"].map(Expr::symbol);
/// let sys = make_system().states(&[x1, x2]).inputs(&[u]).full_f(&[x2, -x1 + u]).h(&[x1]).build().unwrap();
/// assert_eq!(sys.g()[(1, 0)], Expr::one());
/// ```
pub fn make_system() -> SystemBuilder {
    SystemBuilder::default()
}

/// Builder of a [`System`]; `build` validates.
#[derive(Clone, Debug, Default)]
pub struct SystemBuilder {
    f: Option<Vec<Expr>>,
    full_f: Option<Vec<Expr>>,
    g: Option<Matrix>,
    h: Vec<Expr>,
    x: Vec<Expr>,
    u: Vec<Expr>,
    y: Option<Vec<String>>,
    theta: Vec<Expr>,
    constants: Vec<Expr>,
}

impl SystemBuilder {
    /// The state symbols `x`.
    #[must_use]
    pub fn states(mut self, x: &[Expr]) -> Self {
        self.x = x.to_vec();
        self
    }
    /// The input symbols `u`.
    #[must_use]
    pub fn inputs(mut self, u: &[Expr]) -> Self {
        self.u = u.to_vec();
        self
    }
    /// Output labels (default `y1, y2, …`).
    #[must_use]
    pub fn output_names(mut self, y: &[&str]) -> Self {
        self.y = Some(y.iter().map(|s| s.to_string()).collect());
        self
    }
    /// The uncertain parameters `θ`.
    #[must_use]
    pub fn parameters(mut self, theta: &[Expr]) -> Self {
        self.theta = theta.to_vec();
        self
    }
    /// Symbols that are known constants (masses, gains, …).
    #[must_use]
    pub fn constants(mut self, c: &[Expr]) -> Self {
        self.constants = c.to_vec();
        self
    }
    /// The drift `f(x; θ)` (use with [`SystemBuilder::g`]).
    #[must_use]
    pub fn f(mut self, f: &[Expr]) -> Self {
        self.f = Some(f.to_vec());
        self
    }
    /// The full right-hand side `f(x, u; θ)`, affine in `u`; `g` is split off by coefficient
    /// extraction at `build`.
    #[must_use]
    pub fn full_f(mut self, f: &[Expr]) -> Self {
        self.full_f = Some(f.to_vec());
        self
    }
    /// The input matrix `g(x; θ)`, `n × m`.
    #[must_use]
    pub fn g(mut self, g: Matrix) -> Self {
        self.g = Some(g);
        self
    }
    /// The outputs `h(x)`.
    #[must_use]
    pub fn h(mut self, h: &[Expr]) -> Self {
        self.h = h.to_vec();
        self
    }

    /// Checks and assembles the system.
    ///
    /// # Errors
    /// [`NlError::Dimension`], [`NlError::UnknownSymbol`], [`NlError::DuplicateSymbol`],
    /// [`NlError::NotASymbol`], [`NlError::NotAffine`], [`NlError::Incomplete`].
    pub fn build(self) -> Result<System, NlError> {
        check_symbols(&self.x, &self.u, &self.theta, &self.constants)?;
        let n = self.x.len();
        let m = self.u.len();
        if n == 0 {
            return Err(NlError::Incomplete { what: "no states given".into() });
        }
        let (f, g) = match (self.f, self.full_f, self.g) {
            (Some(_), Some(_), _) => {
                return Err(NlError::Incomplete {
                    what: "give either f with g, or the full f(x, u), not both".into(),
                });
            }
            (None, Some(full), None) => {
                dim("f(x, u)", n, full.len())?;
                split_affine(&full, &self.u)?
            }
            (None, Some(_), Some(_)) => {
                return Err(NlError::Incomplete { what: "g given together with the full f(x, u)".into() });
            }
            (Some(f), None, g) => {
                let g = g.unwrap_or_else(|| Matrix::zeros(n, m));
                (f, g)
            }
            (None, None, _) => return Err(NlError::Incomplete { what: "no f given".into() }),
        };
        dim("f", n, f.len())?;
        dim("rows of g", n, g.rows())?;
        dim("columns of g", m, g.cols())?;
        let y = self.y.unwrap_or_else(|| (1..=self.h.len()).map(|i| format!("y{i}")).collect());
        dim("output names", self.h.len(), y.len())?;
        let known: Vec<Expr> = self.x.iter().chain(&self.theta).chain(&self.constants).copied().collect();
        check_free(&f, "f", &known)?;
        check_free(g.as_slice(), "g", &known)?;
        check_free(&self.h, "h", &known)?;
        Ok(System {
            f,
            g,
            h: self.h,
            x: self.x,
            u: self.u,
            y,
            theta: self.theta,
            constants: self.constants,
            analyses: BTreeMap::new(),
        })
    }
}

fn dim(what: &str, expected: usize, got: usize) -> Result<(), NlError> {
    if expected != got {
        return Err(NlError::Dimension { what: what.into(), expected, got });
    }
    Ok(())
}

/// States, inputs, parameters and constants must be distinct plain symbols.
fn check_symbols(x: &[Expr], u: &[Expr], theta: &[Expr], c: &[Expr]) -> Result<(), NlError> {
    let mut seen: BTreeMap<Expr, &str> = BTreeMap::new();
    for (role, list) in [("state", x), ("input", u), ("parameter", theta), ("constant", c)] {
        for &s in list {
            if !matches!(s.node(), Node::Sym(_)) {
                return Err(NlError::NotASymbol { expr: s.to_string(), role: format!("{role}s") });
            }
            if let Some(first) = seen.insert(s, role) {
                return Err(NlError::DuplicateSymbol {
                    symbol: s.to_string(),
                    first: first.into(),
                    second: role.into(),
                });
            }
        }
    }
    Ok(())
}

/// Every free symbol of `exprs` must be among `known`; the error names the first stranger and
/// the entry it sits in.
fn check_free(exprs: &[Expr], what: &str, known: &[Expr]) -> Result<(), NlError> {
    for (i, e) in exprs.iter().enumerate() {
        if let Some(s) = e.free_symbols().into_iter().find(|s| !known.contains(s)) {
            return Err(NlError::UnknownSymbol { symbol: s.to_string(), location: format!("{what}[{i}]") });
        }
    }
    Ok(())
}

/// Splits `F(x, u) = f(x) + g(x) u` row by row with the CAS's `linear_coefficients`
/// (`g_ij = ∂F_i/∂u_j` free of every input, `f = F(x, 0)`). On failure the error names the
/// input and the first summand of `F_i` whose derivative still contains an input.
fn split_affine(full: &[Expr], u: &[Expr]) -> Result<(Vec<Expr>, Matrix), NlError> {
    let n = full.len();
    let m = u.len();
    let mut g = vec![Expr::zero(); n * m];
    let mut f = Vec::with_capacity(n);
    for (i, &fi) in full.iter().enumerate() {
        match fi.linear_coefficients(u) {
            Ok((gi, f0)) => {
                g[i * m..(i + 1) * m].copy_from_slice(&gi);
                f.push(f0);
            }
            Err(poincare_cas::CasError::NotAffine { .. }) => {
                let (uj, term) = u
                    .iter()
                    .find_map(|&uj| {
                        summands(fi).into_iter().find(|t| t.diff(uj).depends_on_any(u)).map(|t| (uj, t))
                    })
                    .unwrap_or((u[0], fi));
                return Err(NlError::NotAffine { input: uj.to_string(), row: i, term: term.to_string() });
            }
            Err(e) => return Err(e.into()),
        }
    }
    Ok((f, Matrix::new(n, m, g)?))
}

/// The summands of a sum, or the expression itself.
fn summands(e: Expr) -> Vec<Expr> {
    match e.node() {
        Node::Add(_, terms) => terms.iter().map(|(k, t)| Expr::num(k.clone()) * *t).collect(),
        _ => vec![e],
    }
}

impl System {
    /// The drift `f`.
    pub fn f(&self) -> &[Expr] {
        &self.f
    }
    /// The input matrix `g`, `n × m`.
    pub fn g(&self) -> &Matrix {
        &self.g
    }
    /// The outputs `h`.
    pub fn h(&self) -> &[Expr] {
        &self.h
    }
    /// The state symbols.
    pub fn x(&self) -> &[Expr] {
        &self.x
    }
    /// The input symbols.
    pub fn u(&self) -> &[Expr] {
        &self.u
    }
    /// The output labels.
    pub fn y(&self) -> &[String] {
        &self.y
    }
    /// The uncertain parameters.
    pub fn theta(&self) -> &[Expr] {
        &self.theta
    }
    /// The declared constants.
    pub fn constants(&self) -> &[Expr] {
        &self.constants
    }
    /// State dimension `n`.
    pub fn n(&self) -> usize {
        self.x.len()
    }
    /// Number of inputs `m`.
    pub fn m(&self) -> usize {
        self.u.len()
    }
    /// The closed right-hand side `f + g u` in terms of the input symbols.
    pub fn rhs(&self) -> Vec<Expr> {
        // g has one column per input (checked by the builder), so the product cannot fail.
        let gu = self.g.mul_vec(&self.u).unwrap_or_else(|_| vec![Expr::zero(); self.f.len()]);
        self.f.iter().zip(gu).map(|(&fi, gui)| fi + gui).collect()
    }

    /// Stores a result under `name`, replacing an earlier one of that name.
    pub fn store(&mut self, name: &str, result: Analysis) {
        self.analyses.insert(name.to_string(), result);
    }

    /// The names of the stored analyses, sorted.
    pub fn analyses(&self) -> Vec<&str> {
        self.analyses.keys().map(String::as_str).collect()
    }

    /// The stored result of the analysis `name` (the paper's `GetResults`).
    ///
    /// # Errors
    /// [`NlError::NotFound`] listing what is stored.
    pub fn get_results(&self, name: &str) -> Result<&Analysis, NlError> {
        self.analyses
            .get(name)
            .ok_or_else(|| NlError::NotFound { name: name.into(), stored: self.analyses().join(", ") })
    }

    /// A readable listing of the system and of the analyses applied (the paper's `ShowSystem`).
    pub fn show(&self) -> String {
        use std::fmt::Write;
        let list = |v: &[Expr]| v.iter().map(Expr::to_string).collect::<Vec<_>>().join(", ");
        let mut s = String::new();
        let _ = writeln!(s, "System: {} states, {} inputs, {} outputs", self.n(), self.m(), self.h.len());
        let _ = writeln!(s, "  x = ({})", list(&self.x));
        let _ = writeln!(s, "  u = ({})", list(&self.u));
        let _ = writeln!(s, "  y = ({})", self.y.join(", "));
        let _ = writeln!(s, "  theta = ({})", list(&self.theta));
        let _ = writeln!(s, "  constants = ({})", list(&self.constants));
        for (i, fi) in self.f.iter().enumerate() {
            let _ = writeln!(s, "  f[{i}] = {fi}");
        }
        for i in 0..self.g.rows() {
            let _ = writeln!(s, "  g[{i}] = [{}]", list(self.g.row_vec(i).unwrap_or_default()));
        }
        for (name, hi) in self.y.iter().zip(&self.h) {
            let _ = writeln!(s, "  {name} = {hi}");
        }
        if self.analyses.is_empty() {
            let _ = write!(s, "analyses: none");
        } else {
            let _ = write!(s, "analyses: {}", self.analyses().join(", "));
        }
        s
    }

    /// JSON text of the system with its analyses, expressions in plain syntax over shared
    /// intermediates (see [`poincare_cas::to_shared_json_pretty`]).
    ///
    /// # Errors
    /// [`NlError::Json`] if serialization fails.
    pub fn to_json(&self) -> Result<String, NlError> {
        poincare_cas::to_shared_json_pretty(self).map_err(NlError::json("the system"))
    }

    /// Reads a system written by [`System::to_json`], validating it.
    ///
    /// # Errors
    /// [`NlError::Json`] with the parser's error (which names the line and column) as the
    /// source.
    pub fn from_json(text: &str) -> Result<System, NlError> {
        poincare_cas::from_shared_json(text).map_err(NlError::json("the system"))
    }
}
