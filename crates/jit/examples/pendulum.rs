//! A pendulum compiled to native code and integrated with both solvers:
//! `cargo run -p poincare-jit --release --example pendulum [OUT_DIR]`.
//!
//! Prints the energy drift of each run and writes `pendulum.csv` and `pendulum.svg`.

use poincare_cas::Expr;
use poincare_jit::{CompiledModel, JitError};
use poincare_model::{Method, OdeModel, OutputTimes, SolverOptions, simulate};

fn main() -> Result<(), JitError> {
    let out_dir = std::env::args().nth(1).map(std::path::PathBuf::from).unwrap_or_else(std::env::temp_dir);
    let (t, th, w, g, l) = (
        Expr::symbol("t"),
        Expr::symbol("theta"),
        Expr::symbol("omega"),
        Expr::symbol("g"),
        Expr::symbol("L"),
    );
    let model = OdeModel::builder(t)
        .name("pendulum")
        .state(th, w)
        .state(w, -(g / l) * th.sin())
        .parameter(g, Some(9.81))
        .parameter(l, Some(1.0))
        .initial(th, 2.0)
        .initial(w, 0.0)
        .build()?;
    let compiled = CompiledModel::new(&model, true)?;
    let x0 = model.initial_state(&[])?;
    let energy = |x: &[f64]| 0.5 * x[1] * x[1] - 9.81 * x[0].cos();
    for method in [Method::Dopri5, Method::Rosenbrock23] {
        let mut sys = compiled.bind(&[], &model.parameter_values(&[])?)?;
        let opts = SolverOptions {
            rtol: 1e-9,
            atol: 1e-12,
            output: OutputTimes::linspace(0.0, 10.0, 500),
            ..SolverOptions::default()
        };
        let tr = simulate(&mut sys, method, 0.0, &x0, 10.0, &opts, None)?;
        let drift = (0..tr.len())
            .filter_map(|k| tr.state(k))
            .map(|x| (energy(x) - energy(&x0)).abs())
            .fold(0.0, f64::max);
        println!(
            "{method:?}: {} steps, {} rhs calls, energy drift {drift:.2e}",
            tr.stats.steps, tr.stats.rhs_evals
        );
        if method == Method::Dopri5 {
            tr.write(&out_dir.join("pendulum.csv"))?;
            tr.plot(&["theta", "omega"], &out_dir.join("pendulum.svg"), (800, 400))?;
        }
    }
    println!("wrote pendulum.csv and pendulum.svg in {}", out_dir.display());
    Ok(())
}
