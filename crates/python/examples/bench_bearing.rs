//! The Rust side of `bench/bench.py`: the bearing's compiled open-loop right-hand side called
//! from Rust, and its 1 s adaptive closed loop (design, compilation, integration) run with the
//! library, from the values of `examples/magbear/systems/magbear.toml`. Prints one line per
//! figure: `rhs_ns <nanoseconds per call>` and `closed_loop_ms <milliseconds> <steps> <|x1(1)|>`.
//!
//! `cargo run --release -p poincare-python --example bench_bearing`

use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use poincare_cas::{Expr, free_symbols_all};
use poincare_jit::{ClosedLoop, CompiledModel};
use poincare_model::{Method, OdeModel, OdeSystem, SolverOptions, simulate};
use poincare_nlcontrol::{ControlLaw, SystemFile, closed_loop};

type Failure = Box<dyn std::error::Error>;

/// `name = value` pairs of a `[simulate]` sub-table.
fn values(table: &toml::Value, key: &str) -> Vec<(Expr, f64)> {
    let Some(t) = table.get(key).and_then(toml::Value::as_table) else { return Vec::new() };
    t.iter()
        .filter_map(|(k, v)| Some((Expr::symbol(k), v.as_float().or(v.as_integer().map(|i| i as f64))?)))
        .collect()
}

/// The shortest of `repeat` timings of `f`, in seconds.
fn best(repeat: usize, mut f: impl FnMut()) -> f64 {
    (0..repeat)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() -> Result<(), Failure> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/magbear/systems/magbear.toml");
    let file = SystemFile::load(&path)?;
    let sys = file.system()?;
    let table = file.simulate.clone().ok_or("the bearing file has no [simulate] table")?;
    let params = values(&table, "parameters");
    let initial = values(&table, "initial");
    let t = Expr::symbol("t");

    // The open-loop plant as `System.compile(params)` builds it: inputs 0, parameters bound.
    let rhs = sys.rhs();
    let mut b = OdeModel::builder(t).name("system").states(sys.x(), &rhs);
    let mut theta = Vec::new();
    for s in free_symbols_all(&rhs).into_iter().filter(|s| !sys.x().contains(s) && *s != t) {
        let v = params.iter().find(|(k, _)| *k == s).map_or(0.0, |p| p.1);
        b = b.parameter(s, Some(v));
        theta.push(v);
    }
    let model = b.build()?;
    let mut plant = CompiledModel::new(&model, false)?.bind(&[], &theta)?;
    let x: Vec<f64> =
        sys.x().iter().map(|s| initial.iter().find(|(k, _)| k == s).map_or(0.0, |p| p.1)).collect();
    let mut dx = vec![0.0; x.len()];
    let n = 1_000_000;
    let per_call = best(3, || {
        for _ in 0..n {
            plant.rhs(0.0, black_box(&x), &mut dx).expect("the plant evaluates");
            black_box(&dx);
        }
    }) / n as f64;
    println!("rhs_ns {:.1}", per_call * 1e9);

    // The 1 s adaptive closed loop: design, compilation and integration, as `simulate` runs it.
    let design_opts = file.design_options(None)?;
    let estimates: Vec<(Expr, f64)> = initial.iter().filter(|(k, _)| !sys.x().contains(k)).copied().collect();
    let get = |k: &str| table.get(k).and_then(toml::Value::as_float).ok_or(format!("[simulate] {k}"));
    let (tf, rtol, atol) = (get("tf")?, get("rtol")?, get("atol")?);
    let opts = SolverOptions { rtol, atol, ..SolverOptions::default() };
    let references = vec![Expr::zero(); sys.y().len()];
    let mut last = None;
    let mut failure = None;
    let time = best(5, || {
        let run = || -> Result<_, Failure> {
            let design =
                closed_loop(&sys, ControlLaw::AdaptiveTracking, &design_opts, &references, t, &params)?;
            let z0 = design.initial_state(&x, &estimates)?;
            let mut cl = ClosedLoop::new(&design.spec)?;
            Ok(simulate(&mut cl, Method::Dopri5, 0.0, &z0, tf, &opts, None)?)
        };
        match run() {
            Ok(tr) => last = Some(tr),
            Err(e) => failure = Some(e),
        }
    });
    if let Some(e) = failure {
        return Err(e);
    }
    let tr = last.ok_or("no run")?;
    let x1 = tr.last().map_or(f64::NAN, |(_, z)| z[0]);
    println!("closed_loop_ms {:.3} {} {:.3e}", time * 1e3, tr.stats.steps, x1.abs());
    Ok(())
}
