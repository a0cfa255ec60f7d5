//! Output that keeps the DAG shared: every compound node used more than once becomes a named
//! intermediate, written once; outputs and later intermediates refer to it by name.
//!
//! A DAG of n nodes printed as trees can be exponentially long (the equations of a 20-link
//! chain print to 10¹³ bytes); written this way its length is linear in n. The names are
//! `_s1`, `_s2`, … (more underscores in front if the expressions already use such a symbol),
//! symbols that [`crate::parse`] and SymPy's `parse_expr` read as they are.

use rustc_hash::{FxHashMap, FxHashSet};

use crate::error::CasError;
use crate::store::{Expr, Node};

/// Expressions rewritten over named intermediates.
#[derive(Clone, Debug, PartialEq)]
pub struct Shared {
    /// `(name, definition)` in dependency order: a definition refers only to earlier names.
    pub intermediates: Vec<(Expr, Expr)>,
    /// The inputs, in order, over the intermediates' names.
    pub outputs: Vec<Expr>,
}

impl Shared {
    /// Names the compound nodes used more than once in the DAG of `roots` (counting a root as a
    /// use) and rewrites everything over those names. Nodes whose rewritten form is a tree of
    /// at most three nodes are repeated instead, so a document is at most a constant factor
    /// longer than its DAG.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Shared};
    /// let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
    /// let s = (x + y).sin();
    /// let shared = Shared::new(&[s * x, s * y]);
    /// assert_eq!(shared.intermediates.len(), 1);
    /// assert_eq!(shared.intermediates[0].1.to_string(), "sin(x + y)");
    /// assert_eq!(shared.outputs[0].to_string(), "_s1*x");
    /// assert_eq!(shared.expand_all().unwrap(), vec![s * x, s * y]);
    /// ```
    pub fn new(roots: &[Expr]) -> Shared {
        let order = Expr::postorder(roots);
        let mut uses: FxHashMap<Expr, u32> = FxHashMap::default();
        for &e in &order {
            e.node().for_each_child(|c| *uses.entry(c).or_default() += 1);
        }
        for &r in roots {
            *uses.entry(r).or_default() += 1;
        }
        let prefix = name_prefix(roots);
        let mut short: FxHashMap<Expr, Expr> = FxHashMap::default();
        let mut intermediates = Vec::new();
        let mut sizes: FxHashMap<Expr, u64> = FxHashMap::default();
        for &e in &order {
            if is_atom(e) {
                continue;
            }
            // Rebuilding over symbols is value-preserving; on the (unreachable) failure of a
            // constructor the node is kept as it is.
            let rebuilt = e.map_children(|c| short.get(&c).copied().unwrap_or(c)).unwrap_or(e);
            // Small shared nodes (`cos(q1)`, `-x`, `s^2`) are cheaper to repeat than to name.
            if uses.get(&e).copied().unwrap_or(0) >= 2 && tree_size(rebuilt, &mut sizes) > INLINE_NODES {
                let name = Expr::symbol(&format!("{prefix}{}", intermediates.len() + 1));
                intermediates.push((name, rebuilt));
                short.insert(e, name);
            } else {
                short.insert(e, rebuilt);
            }
        }
        let outputs = roots.iter().map(|r| short.get(r).copied().unwrap_or(*r)).collect();
        Shared { intermediates, outputs }
    }

    /// The outputs with every name replaced by what it stands for (the inputs of
    /// [`Shared::new`]).
    ///
    /// # Errors
    /// [`CasError::DivisionByZero`] when a definition makes a divisor an exact zero (possible
    /// only for hand-written intermediates).
    pub fn expand_all(&self) -> Result<Vec<Expr>, CasError> {
        let mut values: FxHashMap<Expr, Expr> = FxHashMap::default();
        for (name, def) in &self.intermediates {
            let v = resolve(*def, &values)?;
            values.insert(*name, v);
        }
        self.outputs.iter().map(|o| resolve(*o, &values)).collect()
    }
}

/// `e` with the symbols of `values` replaced, walking only `e`'s own (small) DAG: the values
/// are not entered, so resolving a whole document is linear in its length.
pub(crate) fn resolve(e: Expr, values: &FxHashMap<Expr, Expr>) -> Result<Expr, CasError> {
    if values.is_empty() {
        return Ok(e);
    }
    let mut memo: FxHashMap<Expr, Expr> = FxHashMap::default();
    for n in Expr::postorder(&[e]) {
        let v = match values.get(&n) {
            Some(v) => *v,
            None if is_atom(n) => n,
            None => n.map_children(|c| memo.get(&c).copied().unwrap_or(c))?,
        };
        memo.insert(n, v);
    }
    Ok(memo.get(&e).copied().unwrap_or(e))
}

/// Shared nodes whose rewritten tree has at most this many nodes are written out at each use.
const INLINE_NODES: u64 = 3;

/// The number of nodes of `e` printed as a tree (names count one), memoized.
fn tree_size(e: Expr, sizes: &mut FxHashMap<Expr, u64>) -> u64 {
    if let Some(n) = sizes.get(&e) {
        return *n;
    }
    let mut n = 1u64;
    e.node().for_each_child(|c| n = n.saturating_add(tree_size(c, sizes)));
    sizes.insert(e, n);
    n
}

fn is_atom(e: Expr) -> bool {
    matches!(e.node(), Node::Num(_) | Node::Const(_) | Node::Sym(_))
}

/// `_s`, with more underscores in front while a symbol of the expressions has that form.
fn name_prefix(roots: &[Expr]) -> String {
    let taken: FxHashSet<String> = crate::free_symbols_all(roots)
        .into_iter()
        .filter_map(|s| s.as_symbol().map(str::to_string))
        .collect();
    let mut prefix = String::from("_s");
    while taken
        .iter()
        .any(|t| t.strip_prefix(prefix.as_str()).is_some_and(|n| n.chars().all(|c| c.is_ascii_digit())))
    {
        prefix.insert(0, '_');
    }
    prefix
}
