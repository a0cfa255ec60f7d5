//! Writes the C driver, Fortran program and MEX gateway of a pendulum into a directory.
//!
//! `cargo run -p poincare-codegen-c --example emit_pendulum -- OUTDIR`, then for instance
//! `cc -O2 -std=c99 OUTDIR/pendulum.c -o pendulum -lm && ./pendulum tf=5 x.q=0.3`.

use poincare_cas::Expr;
use poincare_codegen_c::{CodegenOptions, emit_c, emit_fortran};
use poincare_model::OdeModel;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    std::fs::create_dir_all(&dir)?;
    let [t, q, p, g, l] = ["t", "q", "p", "g", "l"].map(Expr::symbol);
    let model = OdeModel::builder(t)
        .name("pendulum")
        .state(q, p)
        .state(p, -(g / l) * q.sin())
        .parameter(g, Some(9.81))
        .parameter(l, Some(1.0))
        .initial(q, 0.1)
        .initial(p, 0.0)
        .build()?;
    let opts = CodegenOptions::new();
    let c = emit_c(&model, &opts)?;
    println!("{}", c.write_to(&dir)?.display());
    let f = emit_fortran(&model, &opts)?;
    let path = dir.join(&f.file_name);
    std::fs::write(&path, &f.code)?;
    println!("{}", path.display());
    Ok(())
}
