//! Output that keeps the DAG shared: every compound node used more than once becomes a named
//! intermediate, written once; outputs and later intermediates refer to it by name.
//!
//! A DAG of n nodes printed as trees can be exponentially long (the equations of a 20-link
//! chain print to 10¹³ bytes); written this way its length is linear in n. The names are `_`
//! and a base-36 serial, `_1`, …, `_9`, `_a`, …, `_z`, `_10`, … (short, since a document is
//! mostly references to them; more underscores in front if the expressions already use such a
//! symbol), symbols that [`crate::parse`] and SymPy's `parse_expr` read as they are.

use rustc_hash::{FxHashMap, FxHashSet};

use crate::error::CasError;
use crate::number::Number;
use crate::store::{Expr, Node};

mod names;

use names::{FloatNames, atom_len, digits, serial_name, worth_a_name};

/// Expressions rewritten over named intermediates.
#[derive(Clone, Debug, PartialEq)]
pub struct Shared {
    /// `(name, definition)` in dependency order: a definition refers only to earlier names.
    pub intermediates: Vec<(Expr, Expr)>,
    /// The inputs, in order, over the intermediates' names.
    pub outputs: Vec<Expr>,
}

impl Shared {
    /// Names what is cheaper to write once than at every use, and rewrites everything over
    /// those names: a compound node used more than once (counting a root as a use), and a float
    /// printed more than once (model data such as `0.23632206349619692`, written as a
    /// coefficient in many products). Each is named when naming it makes the document shorter:
    /// `(u − 1)·L > (u + 1)·l + 7` for `u` uses of an `L`-byte form and an `l`-byte name, the
    /// 7 bytes being the definition's punctuation. So small shared nodes (`cos(q1)`, `-x`)
    /// are repeated unless used very often, and a document is at most a constant factor
    /// longer than its DAG (plus its floats).
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Shared};
    /// let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
    /// let s = (x + y).sin();
    /// let k = 0.23632206349619692;
    /// let roots = [s * x, s * y, s * 2.5, k * x, k * y];
    /// let shared = Shared::new(&roots);
    /// // `sin(x + y)`, used three times, is named; so is the float written twice. The cheap
    /// // `2.5` stays where it is.
    /// assert_eq!(shared.intermediates.len(), 2);
    /// assert_eq!(shared.intermediates[0].1.to_string(), "0.23632206349619692");
    /// assert_eq!(shared.intermediates[1].1.to_string(), "sin(x + y)");
    /// assert_eq!(shared.outputs[0].to_string(), "_2*x");
    /// assert_eq!(shared.outputs[3].to_string(), "_1*x");
    /// assert_eq!(shared.expand_all().unwrap(), roots.to_vec());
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
        let mut intermediates = Vec::new();
        let floats = FloatNames::new(&order, &uses, &prefix, &mut intermediates);
        let mut short: FxHashMap<Expr, Expr> = FxHashMap::default();
        // Printed length of what each node is written as (its name, or its rewritten form).
        let mut len: FxHashMap<Expr, u64> = FxHashMap::default();
        for &e in &order {
            if let Node::Num(Number::Float(x)) = e.node()
                && let Some(name) = floats.name(*x)
            {
                len.insert(e, name.len);
                short.insert(e, name.signed(*x < 0.0));
                continue;
            }
            if is_atom(e) {
                len.insert(e, atom_len(e));
                continue;
            }
            // Rebuilding over symbols is value-preserving; on the (unreachable) failure of a
            // constructor the node is kept as it is.
            let rebuilt = floats.rebuild(e, |c| short.get(&c).copied().unwrap_or(c)).unwrap_or(e);
            let l = floats.form_len(e, &len);
            let name_len = (prefix.len() + digits(intermediates.len() + 1)) as u64;
            if worth_a_name(uses.get(&e).copied().unwrap_or(0), l, name_len) {
                let name = serial_name(&prefix, intermediates.len() + 1);
                intermediates.push((name, rebuilt));
                short.insert(e, name);
                len.insert(e, name_len);
            } else {
                short.insert(e, rebuilt);
                len.insert(e, l);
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

fn is_atom(e: Expr) -> bool {
    matches!(e.node(), Node::Num(_) | Node::Const(_) | Node::Sym(_))
}

/// `_`, with more underscores in front while a symbol of the expressions has the form of a
/// name (the prefix and lower-case base-36 digits).
fn name_prefix(roots: &[Expr]) -> String {
    let taken: FxHashSet<String> = crate::free_symbols_all(roots)
        .into_iter()
        .filter_map(|s| s.as_symbol().map(str::to_string))
        .collect();
    let mut prefix = String::from("_");
    while taken.iter().any(|t| {
        t.strip_prefix(prefix.as_str())
            .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit() || b.is_ascii_lowercase()))
    }) {
        prefix.insert(0, '_');
    }
    prefix
}
