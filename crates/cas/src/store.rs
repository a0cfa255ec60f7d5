//! The interning store: every distinct node exists once, and an [`Expr`] is its index.
//!
//! # Sharing across threads
//!
//! There is one process-wide store. Nodes live in an append-only, lock-free vector
//! (`boxcar`), so reading a node through an `Expr` never takes a lock and returns a
//! `&'static Node`. Interning a new node takes the lock of one of 64 shards of the hash table,
//! chosen by the node's structural hash, so threads building expressions in parallel (sweeps,
//! JIT chunks) rarely contend. `Expr` is `Copy + Send + Sync`; handles may be freely sent
//! between threads and compared there. Nodes are never freed: the store grows for the life of
//! the process, which is the usual trade-off of hash-consing CAS kernels and keeps handles
//! valid forever.
//!
//! Children are always interned before their parents, so a node's id is larger than the ids of
//! all its children: sorting any set of nodes by id gives a valid bottom-up order, which every
//! pass ([`crate::diff`], [`crate::subs`], evaluation, CSE) relies on.

use std::hash::{Hash, Hasher};
use std::sync::{LazyLock, Mutex};

use hashbrown::HashTable;
use rustc_hash::{FxHashSet, FxHasher};

use crate::function::FuncId;
use crate::number::Number;

/// A handle to an interned expression. Cheap to copy; equality is structural equality.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Expr(pub(crate) u32);

/// Named mathematical constants.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Constant {
    /// π.
    Pi,
    /// Euler's number e.
    E,
}

impl Constant {
    /// Numeric value.
    pub fn value(self) -> f64 {
        match self {
            Constant::Pi => std::f64::consts::PI,
            Constant::E => std::f64::consts::E,
        }
    }
}

/// One node of the expression DAG. Canonical forms are maintained by the constructors (the
/// arithmetic operators and the methods of [`Expr`]); a `Node` seen through [`Expr::node`]
/// always satisfies them.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A number.
    Num(Number),
    /// A named constant.
    Const(Constant),
    /// A symbol.
    Sym(Box<str>),
    /// `c + Σ kᵢ·tᵢ`: terms sorted, distinct, never numbers or products with a coefficient,
    /// and never sums except a sum of at least four terms under a float `kᵢ ≠ ±1` (kept whole so
    /// that scaling by model data shares it); `kᵢ ≠ 0`; at least one term, and not a lone `1·t`
    /// with `c = 0`.
    Add(Number, Box<[(Number, Expr)]>),
    /// `c · Π fᵢ`: factors sorted, with distinct bases, never numbers or products; `c ≠ 0`; not a
    /// lone factor with `c = 1`.
    Mul(Number, Box<[Expr]>),
    /// `base ^ exponent`.
    Pow(Expr, Expr),
    /// A registered function applied to arguments.
    Func(FuncId, Box<[Expr]>),
    /// An undefined function `name(args…)`.
    Undef(Box<str>, Box<[Expr]>),
    /// The partial derivative of the undefined function `name`, `orders[i]` times in argument
    /// `i`, evaluated at `args`.
    Deriv(Box<str>, Box<[Expr]>, Box<[u32]>),
}

impl Node {
    /// Calls `f` on every child, in order.
    pub fn for_each_child(&self, mut f: impl FnMut(Expr)) {
        match self {
            Node::Num(_) | Node::Const(_) | Node::Sym(_) => {}
            Node::Add(_, terms) => terms.iter().for_each(|(_, t)| f(*t)),
            Node::Mul(_, fs) => fs.iter().for_each(|x| f(*x)),
            Node::Pow(b, e) => {
                f(*b);
                f(*e);
            }
            Node::Func(_, args) | Node::Undef(_, args) | Node::Deriv(_, args, _) => {
                args.iter().for_each(|x| f(*x))
            }
        }
    }

    /// Sort rank of the node kind, the first key of the canonical operand order.
    fn rank(&self) -> u8 {
        match self {
            Node::Num(_) => 0,
            Node::Const(_) => 1,
            Node::Sym(_) => 2,
            Node::Func(..) | Node::Undef(..) | Node::Deriv(..) => 3,
            Node::Pow(..) => 4,
            Node::Mul(..) => 5,
            Node::Add(..) => 6,
        }
    }
}

struct Entry {
    node: Node,
    /// Structural hash: built from children's structural hashes, never from ids, so it is the
    /// same in every run and on every thread.
    hash: u64,
}

const SHARDS: usize = 64;

struct Store {
    nodes: boxcar::Vec<Entry>,
    shards: Vec<Mutex<HashTable<u32>>>,
}

static STORE: LazyLock<Store> = LazyLock::new(|| Store {
    nodes: boxcar::Vec::new(),
    shards: (0..SHARDS).map(|_| Mutex::new(HashTable::new())).collect(),
});

fn structural_hash(node: &Node) -> u64 {
    let mut h = FxHasher::default();
    std::mem::discriminant(node).hash(&mut h);
    match node {
        Node::Num(n) => n.hash(&mut h),
        Node::Const(c) => c.hash(&mut h),
        Node::Sym(s) => s.hash(&mut h),
        Node::Add(c, terms) => {
            c.hash(&mut h);
            for (k, t) in terms.iter() {
                k.hash(&mut h);
                t.shash().hash(&mut h);
            }
        }
        Node::Mul(c, fs) => {
            c.hash(&mut h);
            fs.iter().for_each(|x| x.shash().hash(&mut h));
        }
        Node::Pow(b, e) => {
            b.shash().hash(&mut h);
            e.shash().hash(&mut h);
        }
        Node::Func(id, args) => {
            id.name().hash(&mut h);
            args.iter().for_each(|x| x.shash().hash(&mut h));
        }
        Node::Undef(name, args) => {
            name.hash(&mut h);
            args.iter().for_each(|x| x.shash().hash(&mut h));
        }
        Node::Deriv(name, args, orders) => {
            name.hash(&mut h);
            args.iter().for_each(|x| x.shash().hash(&mut h));
            orders.hash(&mut h);
        }
    }
    // Finalize (FxHash has weak high bits, which tag the table's entries).
    let x = h.finish();
    x ^ (x >> 29).wrapping_mul(0xbf58_476d_1ce4_e5b9)
}

/// Interns a node that already satisfies the canonical-form invariants.
pub(crate) fn intern(node: Node) -> Expr {
    let store = &*STORE;
    let hash = structural_hash(&node);
    // The shard is picked by middle bits: a table finds its buckets by the low bits and tags
    // them with the top seven, so shards of equal top bits would leave the tags useless (every
    // probe comparing nodes).
    let shard = &store.shards[(hash >> 32) as usize % SHARDS];
    let mut table = shard.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    let eq = |id: &u32| store.nodes[*id as usize].node == node;
    if let Some(id) = table.find(hash, eq) {
        return Expr(*id);
    }
    let idx = store.nodes.push(Entry { node, hash });
    let id = u32::try_from(idx).expect("expression store exceeded 2^32 nodes");
    table.insert_unique(hash, id, |id| store.nodes[*id as usize].hash);
    Expr(id)
}

impl Expr {
    /// The node behind the handle.
    #[inline]
    pub fn node(self) -> &'static Node {
        &STORE.nodes[self.0 as usize].node
    }

    /// The structural hash (stable across runs).
    #[inline]
    pub fn shash(self) -> u64 {
        STORE.nodes[self.0 as usize].hash
    }

    /// The raw id (children have smaller ids than parents).
    pub fn id(self) -> u32 {
        self.0
    }

    /// Canonical operand order: by node kind, symbols by name, numbers by value, then by
    /// structural hash; deterministic across runs.
    pub fn canonical_cmp(self, other: Expr) -> std::cmp::Ordering {
        use std::cmp::Ordering;
        if self == other {
            return Ordering::Equal;
        }
        let (a, b) = (self.node(), other.node());
        a.rank()
            .cmp(&b.rank())
            .then_with(|| match (a, b) {
                (Node::Sym(x), Node::Sym(y)) => x.cmp(y),
                (Node::Num(x), Node::Num(y)) => x.cmp_value(y),
                (Node::Const(x), Node::Const(y)) => x.cmp(y),
                (Node::Pow(b1, _), Node::Pow(b2, _)) if b1 != b2 => b1.canonical_cmp(*b2),
                _ => Ordering::Equal,
            })
            .then_with(|| self.shash().cmp(&other.shash()))
            .then_with(|| self.0.cmp(&other.0))
    }

    /// All distinct nodes reachable from `roots`, children before parents.
    pub fn postorder(roots: &[Expr]) -> Vec<Expr> {
        let mut seen = FxHashSet::default();
        let mut stack: Vec<Expr> = roots.to_vec();
        let mut out = Vec::new();
        while let Some(e) = stack.pop() {
            if seen.insert(e) {
                out.push(e);
                e.node().for_each_child(|c| {
                    if !seen.contains(&c) {
                        stack.push(c)
                    }
                });
            }
        }
        out.sort_unstable();
        out
    }

    /// Like [`Expr::postorder`], but does not enter nodes for which `known` holds (a pass's
    /// memo), so repeated passes over a shared DAG cost only the new nodes.
    pub fn postorder_unknown(roots: &[Expr], known: impl Fn(Expr) -> bool) -> Vec<Expr> {
        let mut seen = FxHashSet::default();
        let mut stack: Vec<Expr> = roots.iter().copied().filter(|r| !known(*r)).collect();
        let mut out = Vec::new();
        while let Some(e) = stack.pop() {
            if seen.insert(e) {
                out.push(e);
                e.node().for_each_child(|c| {
                    if !seen.contains(&c) && !known(c) {
                        stack.push(c)
                    }
                });
            }
        }
        out.sort_unstable();
        out
    }

    /// Number of unique nodes in the DAG of this expression.
    pub fn dag_size(self) -> usize {
        Self::postorder(&[self]).len()
    }

    /// Number of unique nodes shared by a list of expressions.
    pub fn dag_size_all(exprs: &[Expr]) -> usize {
        Self::postorder(exprs).len()
    }

    /// Total number of nodes ever interned in this process.
    pub fn store_len() -> usize {
        STORE.nodes.count()
    }
}

impl std::fmt::Debug for Expr {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{self}")
    }
}
