//! Writes the C driver of a chain of `N` coupled nonlinear oscillators (a large tape), to see
//! how the function splitting keeps C compile times in check.
//!
//! `cargo run -p poincare-codegen-c --example emit_chain -- N MAX_OPS OUTDIR`, then time
//! `cc -O2 -std=c99 OUTDIR/chain.c -o chain -lm`.

use poincare_cas::Expr;
use poincare_codegen_c::{CodegenOptions, emit_c};
use poincare_model::OdeModel;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().unwrap_or_else(|| "200".into()).parse()?;
    let max_ops: usize = args.next().unwrap_or_else(|| "2000".into()).parse()?;
    let dir = std::path::PathBuf::from(args.next().unwrap_or_else(|| ".".into()));
    std::fs::create_dir_all(&dir)?;
    let t = Expr::symbol("t");
    let q: Vec<Expr> = (0..n).map(|i| Expr::symbol(&format!("q{i}"))).collect();
    let p: Vec<Expr> = (0..n).map(|i| Expr::symbol(&format!("p{i}"))).collect();
    let mut b = OdeModel::builder(t).name("chain");
    for i in 0..n {
        let left = if i > 0 { (q[i] - q[i - 1]).sin() } else { q[i].sin() };
        let right = if i + 1 < n { (q[i + 1] - q[i]).sin() } else { Expr::int(0) };
        let damping = (q[i] * p[i]).cos().powi(3) * 0.01;
        b = b.state(q[i], p[i]).state(p[i], right - left - damping).initial(q[i], 0.01).initial(p[i], 0.0);
    }
    let src = emit_c(&b.build()?, &CodegenOptions::new().max_ops_per_function(max_ops))?;
    println!("{}", src.write_to(&dir)?.display());
    Ok(())
}
