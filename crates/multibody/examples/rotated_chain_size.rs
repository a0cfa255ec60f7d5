//! Derives rotated chains of the given lengths and prints time, DAG nodes and JSON bytes.
//! `cargo run --release -p poincare-multibody --example rotated_chain_size -- 5 10 20`

use poincare_multibody::{Emit, EquationsReport, create_model_sim, models};

fn main() {
    for n in std::env::args().skip(1).filter_map(|a| a.parse::<usize>().ok()) {
        let sys = models::rotated_chain(n, 1).expect("chain");
        let t = std::time::Instant::now();
        let eq = create_model_sim(&sys).expect("derive");
        let derive = t.elapsed().as_secs_f64();
        let mut all: Vec<_> = eq.m.as_slice().to_vec();
        all.extend_from_slice(&eq.cp);
        all.extend_from_slice(&eq.f);
        let dag = poincare_cas::Expr::dag_size_all(&all);
        let mut every = all.clone();
        every.extend_from_slice(eq.c.as_slice());
        every.extend_from_slice(eq.v.as_slice());
        eq.x.values().chain(eq.h.values()).for_each(|m| every.extend_from_slice(m.as_slice()));
        println!(
            "  all report expressions: {} nodes; C alone {}",
            poincare_cas::Expr::dag_size_all(&every),
            poincare_cas::Expr::dag_size_all(eq.c.as_slice())
        );
        let t = std::time::Instant::now();
        let json = EquationsReport::new(&eq, &[]).render(Emit::Json);
        let doc = |roots: &[poincare_cas::Expr]| poincare_cas::to_shared_json(&roots.to_vec()).unwrap().len();
        let widths = |roots: &[poincare_cas::Expr]| {
            let order = poincare_cas::Expr::postorder(roots);
            let terms: usize = order
                .iter()
                .map(|e| match e.node() {
                    poincare_cas::Node::Add(_, t) => t.len(),
                    poincare_cas::Node::Mul(_, f) => f.len(),
                    _ => 0,
                })
                .sum();
            (order.len(), terms)
        };
        println!(
            "  JSON of M, Cp, F: {} bytes {:?}; C alone: {} bytes {:?}",
            doc(&all),
            widths(&all),
            doc(eq.c.as_slice()),
            widths(eq.c.as_slice())
        );
        if std::env::var("DUMP").is_ok() {
            std::fs::write(format!("/tmp/x/chain{n}.json"), &json).unwrap();
        }
        println!(
            "n = {n}: derive {derive:.3} s, DAG {dag} nodes (M, Cp, F), JSON {} bytes in {:.3} s",
            json.len(),
            t.elapsed().as_secs_f64()
        );
    }
}
