//! Random expressions for the JIT tests.
#![allow(dead_code)]

use poincare_cas::Expr;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// A random expression DAG of `n` nodes over `inputs`, returned as every `stride`-th node
/// (so that almost all nodes are reachable from the outputs).
pub fn random_dag(inputs: &[Expr], n: usize, stride: usize, seed: u64) -> Vec<Expr> {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut nodes: Vec<Expr> = inputs.to_vec();
    let mut outputs = Vec::new();
    for k in 0..n {
        // Operands mostly from the recent past, so the DAG is deep and wide at once.
        let pick = |rng: &mut StdRng, nodes: &[Expr]| {
            let len = nodes.len();
            let back = rng.random_range(1..=len.min(64));
            nodes[len - back]
        };
        let a = pick(&mut rng, &nodes);
        let b = pick(&mut rng, &nodes);
        let c = Expr::float(rng.random_range(-2.0..2.0));
        let e = match rng.random_range(0..14) {
            0 | 1 => a + b,
            2 => a - b,
            3 | 4 => a * b,
            5 => a * c + b,
            6 => a.sin(),
            7 => a.cos(),
            8 => a.tanh() * b,
            9 => (a * a + 1).sqrt(),
            10 => a.powi(rng.random_range(-4..6)),
            11 => a.atan2(b),
            12 => (a * a + 1).pow(Expr::float(0.3)),
            _ => a / (b * b + 1),
        };
        nodes.push(e);
        if k % stride == stride - 1 {
            outputs.push(e);
        }
    }
    outputs.push(*nodes.last().unwrap());
    outputs
}

/// Whether two results agree bit for bit (any two NaNs agree: their payloads are not part of
/// the tape's semantics).
pub fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}
