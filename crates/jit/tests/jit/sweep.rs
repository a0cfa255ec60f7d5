//! Sweeps that stop each case at its own zero crossing: event times against closed forms;
//! sweeps stopped early by a cancellation check.

use std::sync::atomic::{AtomicUsize, Ordering};

use poincare_cas::{Expr, parse};
use poincare_jit::{CompiledModel, SweepCase, sweep, sweep_with};
use poincare_model::{Crossing, Method, ModelError, OdeModel, SolverOptions, StopWhen};

/// A ball falling under gravity `g`: `h' = v, v' = −g`, and a floor height `floor`.
fn ball() -> OdeModel {
    let [t, h, v, g, floor] = ["t", "h", "v", "g", "floor"].map(Expr::symbol);
    OdeModel::builder(t).state(h, v).state(v, -g).parameter(g, None).parameter(floor, None).build().unwrap()
}

fn opts(stop: &str) -> SolverOptions {
    let stop_when = Some(StopWhen::new(parse(stop).unwrap(), Crossing::Falling));
    SolverOptions { rtol: 1e-10, atol: 1e-12, stop_when, ..SolverOptions::default() }
}

#[test]
fn each_case_of_a_sweep_lands_at_its_own_closed_form_time() {
    let compiled = CompiledModel::new(&ball(), true).unwrap();
    // Heights 1 … 8 m, g from 9.81 down to 1.62, floors from 0 to 0.7 m.
    let cases: Vec<(f64, f64, f64)> =
        (0..8).map(|i| (1.0 + i as f64, 9.81 - 1.17 * i as f64, 0.1 * i as f64)).collect();
    let runs: Vec<SweepCase> = cases
        .iter()
        .map(|&(h, g, floor)| SweepCase { parameters: vec![g, floor], initial: vec![h, 0.0] })
        .collect();
    for method in [Method::Dopri5, Method::Rosenbrock23] {
        // A condition of the state only: the floor at 0, t = sqrt(2 h / g).
        let results = sweep(&compiled, &[], &runs, method, 0.0, 10.0, &opts("h"));
        // A condition naming a parameter: each case's floor, t = sqrt(2 (h − floor) / g).
        let above = sweep(&compiled, &[], &runs, method, 0.0, 10.0, &opts("h - floor"));
        for (i, &(h, g, floor)) in cases.iter().enumerate() {
            let tr = results[i].as_ref().unwrap();
            let event = tr.event.as_ref().unwrap_or_else(|| panic!("{method:?}, case {i}: no event"));
            let exact = (2.0 * h / g).sqrt();
            assert!((event.time - exact).abs() < 1e-9, "{method:?}, case {i}: {} vs {exact}", event.time);
            assert_eq!(tr.last().unwrap().0, event.time, "{method:?}, case {i}: the run ends at the event");
            let event = above[i].as_ref().unwrap().event.as_ref().unwrap();
            let exact = (2.0 * (h - floor) / g).sqrt();
            assert!((event.time - exact).abs() < 1e-9, "{method:?}, case {i}: {} vs {exact}", event.time);
            assert!((event.state[0] - floor).abs() < 1e-8, "{method:?}, case {i}: h = {}", event.state[0]);
        }
    }
}

#[test]
fn a_case_that_never_crosses_reaches_the_end_without_an_event() {
    let compiled = CompiledModel::new(&ball(), false).unwrap();
    // From 100 m under g = 1 the ball falls 50 m in 10 s: it stays above a floor at 10 m.
    let runs = [
        SweepCase { parameters: vec![1.0, 10.0], initial: vec![100.0, 0.0] },
        SweepCase { parameters: vec![1.0, 60.0], initial: vec![100.0, 0.0] },
    ];
    let results = sweep(&compiled, &[], &runs, Method::Dopri5, 0.0, 10.0, &opts("h - floor"));
    let first = results[0].as_ref().unwrap();
    assert!(first.event.is_none() && first.last().unwrap().0 == 10.0);
    let second = results[1].as_ref().unwrap().event.as_ref().unwrap();
    assert!((second.time - 80f64.sqrt()).abs() < 1e-9, "{}", second.time);
}

#[test]
fn a_stop_condition_naming_no_symbol_of_the_model_fails_every_case_naming_it() {
    let compiled = CompiledModel::new(&ball(), false).unwrap();
    let runs = vec![SweepCase { parameters: vec![9.81, 0.0], initial: vec![1.0, 0.0] }; 2];
    for r in sweep(&compiled, &[], &runs, Method::Dopri5, 0.0, 1.0, &opts("ceiling - h")) {
        match r {
            Err(ModelError::UnknownSymbol { name, context }) => {
                assert_eq!(name, "ceiling");
                assert_eq!(context, "the stop condition `ceiling - h`");
            }
            other => panic!("expected an unknown symbol, got {other:?}"),
        }
    }
}

/// How many times a sweep of `case` alone calls its cancellation check (once before the case,
/// once per right-hand-side evaluation).
fn checks(compiled: &CompiledModel, case: &SweepCase, o: &SolverOptions) -> usize {
    let n = AtomicUsize::new(0);
    let count = || {
        n.fetch_add(1, Ordering::Relaxed);
        false
    };
    let r = sweep_with(compiled, &[], std::slice::from_ref(case), Method::Dopri5, 0.0, 10.0, o, &count);
    assert!(r[0].is_ok());
    n.into_inner()
}

#[test]
fn a_sweep_stopped_after_some_cases_keeps_them_whole_and_reports_the_rest_interrupted() {
    let compiled = CompiledModel::new(&ball(), false).unwrap();
    let o = opts("h - floor");
    let runs: Vec<SweepCase> = (0..6)
        .map(|i| SweepCase { parameters: vec![9.81, 0.1 * i as f64], initial: vec![1.0 + i as f64, 0.0] })
        .collect();
    let full = sweep(&compiled, &[], &runs, Method::Dopri5, 0.0, 10.0, &o);
    let per_case: Vec<usize> = runs.iter().map(|c| checks(&compiled, c, &o)).collect();
    // One thread runs the cases one after another, in order: a check that trips after the
    // checks of the first cases stops the sweep right there.
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    for (done, extra) in [(3, 0), (1, 5)] {
        let limit = per_case[..done].iter().sum::<usize>() + extra;
        let n = AtomicUsize::new(0);
        let stop = || n.fetch_add(1, Ordering::Relaxed) >= limit;
        let results =
            pool.install(|| sweep_with(&compiled, &[], &runs, Method::Dopri5, 0.0, 10.0, &o, &stop));
        assert_eq!(results.len(), runs.len());
        for (i, r) in results.iter().enumerate() {
            match r {
                Ok(tr) if i < done => assert_eq!(Ok(tr), full[i].as_ref(), "case {i}"),
                // Tripped during case `done`'s integration: interrupted after a few steps.
                Err(ModelError::Interrupted { time }) if i == done && extra > 0 => {
                    let end = full[i].as_ref().unwrap().last().unwrap().0;
                    assert!(*time >= 0.0 && *time < end, "case {i}: interrupted at {time}");
                }
                // Never started.
                Err(ModelError::Interrupted { time }) if i >= done => assert_eq!(*time, 0.0, "case {i}"),
                other => panic!("{done} cases done, case {i}: {other:?}"),
            }
        }
    }
}
