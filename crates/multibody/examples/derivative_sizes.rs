//! DAG nodes and tape operations of the plain derivative of the forward dynamics (the
//! measurement behind the choice in `derivatives.rs`), on the robots of example-robot-data:
//! `cargo run --release -p poincare-multibody --example derivative_sizes -- ROBOTS_DIR`
//! with `ROBOTS_DIR` example-robot-data's `robots` folder.
use poincare_cas::{Differentiator, Expr, Tape};
use poincare_multibody::{UrdfOptions, forward_dynamics, load_urdf_model};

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
        let fd = forward_dynamics(&model.system).unwrap();
        let n = fd.p.len();
        let fd_nodes = Expr::dag_size_all(&fd.p_dot);
        let layout: Vec<Expr> = fd.q.iter().chain(&fd.p).chain(&model.inputs).copied().collect();
        let fd_ops = Tape::compile(&fd.p_dot, &layout).unwrap().op_count();
        let t = std::time::Instant::now();
        let mut all = Vec::new();
        for x in fd.q.iter().chain(&fd.p) {
            let mut d = Differentiator::new(*x);
            all.extend(fd.p_dot.iter().map(|e| d.diff(*e)));
        }
        let dt = t.elapsed().as_secs_f64();
        let mut roots = fd.p_dot.clone();
        roots.extend(&all);
        let nodes = Expr::dag_size_all(&roots);
        let t = std::time::Instant::now();
        let ops = Tape::compile(&roots, &layout).unwrap().op_count();
        let tt = t.elapsed().as_secs_f64();
        println!(
            "{f}: n={n} nq={} FD nodes {fd_nodes} ops {fd_ops}; FD+dq+dp nodes {nodes} ({:.2}x FD*2n) ops {ops} ({:.2}x FDops*2n); diff {dt:.2}s tape {tt:.2}s",
            fd.q.len(),
            nodes as f64 / (fd_nodes * 2 * n) as f64,
            ops as f64 / (fd_ops * 2 * n) as f64
        );
    }
}
