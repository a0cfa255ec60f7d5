//! DAG nodes and tape operations of two constructions of the derivatives of the forward
//! dynamics `p'`, with `∂p'/∂q`, `∂p'/∂p` and `M⁻¹` (the measurement behind the choice in
//! `derivatives.rs`), on the robots of example-robot-data:
//! `cargo run --release -p poincare-multibody --example derivative_sizes -- ROBOTS_DIR`
//! with `ROBOTS_DIR` example-robot-data's `robots` folder.
//!
//! - plain: one memoized differentiator per variable over the articulated-body DAG;
//! - structured: `∂p'/∂x = −M⁻¹ ∂τ/∂x` at `a = p'` (`x` = q, p), `τ` the recursive
//!   Newton–Euler inverse dynamics differentiated the same way, `M⁻¹ = ∂p'/∂τ`;
//! - hybrid: `p'`, `M⁻¹` and `∂τ/∂x` at `a = p'` as tapes, the products left to numbers.
use poincare_cas::{Expr, Matrix, Tape, subs_all};
use poincare_multibody::{
    UrdfOptions, forward_dynamics_derivatives, inverse_dynamics_derivatives, load_urdf_model,
};

fn main() {
    let Some(dir) = std::env::args().nth(1) else {
        eprintln!("usage: derivative_sizes ROBOTS_DIR (example-robot-data's robots folder)");
        std::process::exit(2);
    };
    for (f, floating) in [
        ("ur_description/urdf/ur5_robot.urdf", false),
        ("panda_description/urdf/panda.urdf", false),
        ("solo_description/robots/solo12.urdf", true),
        ("anymal_c_simple_description/urdf/anymal.urdf", true),
        ("talos_data/robots/talos_full_v2.urdf", true),
    ] {
        let path = std::path::Path::new(&dir).join(f);
        let options =
            UrdfOptions { floating_base: floating, mimic_as_independent: true, ..UrdfOptions::default() };
        let model = load_urdf_model(&path, &options).unwrap();
        let t = std::time::Instant::now();
        let d = forward_dynamics_derivatives(&model.system).unwrap();
        let plain_s = t.elapsed().as_secs_f64();
        let n = d.p.len();
        let layout: Vec<Expr> = d.q.iter().chain(&d.p).chain(&d.tau).chain(&model.inputs).copied().collect();
        let ops = |roots: &[Expr]| Tape::compile(roots, &layout).unwrap().op_count();
        let fd_nodes = Expr::dag_size_all(&d.p_dot);
        let fd_ops = ops(&d.p_dot);
        let mut plain = d.p_dot.clone();
        for m in [&d.dpdot_dq, &d.dpdot_dp, &d.dpdot_dtau] {
            plain.extend_from_slice(m.as_slice());
        }
        let t = std::time::Instant::now();
        let id = inverse_dynamics_derivatives(&model.system).unwrap();
        let at: Vec<(Expr, Expr)> = id.id.a.iter().copied().zip(d.p_dot.iter().copied()).collect();
        let minv = &d.dpdot_dtau;
        let product = |b: &Matrix| -> Vec<Expr> {
            let b = subs_all(b.as_slice(), &at);
            let cols = b.len() / n;
            let mut out = Vec::with_capacity(n * cols);
            for r in 0..n {
                for c in 0..cols {
                    out.push(-Expr::add_all((0..n).map(|k| minv[(r, k)] * b[k * cols + c])));
                }
            }
            out
        };
        let mut structured = d.p_dot.clone();
        structured.extend(product(&id.dtau_dq));
        structured.extend(product(&id.dtau_dp));
        structured.extend_from_slice(minv.as_slice());
        let structured_s = t.elapsed().as_secs_f64();
        let mut hybrid = d.p_dot.clone();
        hybrid.extend_from_slice(minv.as_slice());
        hybrid.extend(subs_all(id.dtau_dq.as_slice(), &at));
        hybrid.extend(subs_all(id.dtau_dp.as_slice(), &at));
        let nonzero = hybrid[n + n * n..].iter().filter(|e| !e.is_zero()).count();
        println!(
            "{f}: n = {n}; p' {fd_nodes} nodes, {fd_ops} ops; plain {} nodes, {} ops ({plain_s:.2} s); \
             structured {} nodes, {} ops (+{structured_s:.2} s)",
            Expr::dag_size_all(&plain),
            ops(&plain),
            Expr::dag_size_all(&structured),
            ops(&structured),
        );
        println!(
            "  hybrid (p', M⁻¹, ∂τ/∂q, ∂τ/∂p at a = p'; product numeric): {} ops, {} of {} entries of ∂τ/∂(q, p) nonzero; M⁻¹ with p' alone {} ops",
            ops(&hybrid),
            nonzero,
            hybrid.len() - n - n * n,
            ops(&hybrid[..n + n * n])
        );
    }
}
