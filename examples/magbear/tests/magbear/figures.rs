//! The paper's Figs. 10 and 11 as its captions and text state them: spins 1e5 (the captions) and
//! 1e4 (its MATLAB rules), initial gaps up to 0.45 mm (just under the 0.5 mm nominal gap), 10 %
//! initial parameter error; and the sweep of the spin from 10 to 1e5 from the same gaps.

use magbear::{
    CONVERGED_AFTER, FIGURE_GAP, FIGURE_SPINS, OUTPUT_BOUND, RunOptions, SWEEP, assess, design,
    simulate_bearing, sweep, write_figures,
};

#[test]
fn figures_10_and_11_stabilize_from_gaps_near_the_nominal_gap() {
    let d = design().unwrap();
    let dir = std::env::temp_dir().join(format!("magbear_figures_{}", std::process::id()));
    for p in FIGURE_SPINS {
        let o = RunOptions::figure(p);
        assert_eq!(o.gap, FIGURE_GAP);
        let tr = simulate_bearing(&d, &o).unwrap();
        assert_eq!(tr.last().unwrap().0, o.tf);
        let v = assess(&d, &tr, p).unwrap();
        // Seeded uniform gaps in ±0.45 mm: the largest is 0.427 mm, 85 % of the nominal gap.
        assert!(v.max_output_initial > 4.0e-4 && v.max_output_initial <= FIGURE_GAP, "{}", v.line());
        assert!(v.passed(), "{}", v.line());
        let settled = v.settled_at.expect("the gaps never settle");
        assert!(settled < CONVERGED_AFTER, "settled at {settled} s: {}", v.line());
        assert!(v.max_output_after < OUTPUT_BOUND);
        // Positive fluxes, and the magnets never come near closing the gap.
        assert!(v.min_flux > 1.0e-3, "{}", v.line());
        let written = write_figures(&d, &o, &tr, &dir).unwrap();
        for ext in ["png", "svg"] {
            for stem in ["gaps", "estimate"] {
                let f = dir.join(format!("{stem}_p{p:e}.{ext}"));
                assert!(written.contains(&f.display().to_string()), "{written:?}");
                assert!(std::fs::metadata(&f).unwrap().len() > 1000, "{} is nearly empty", f.display());
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_sweep_of_the_spin_stabilizes_every_value_from_045_mm() {
    let d = design().unwrap();
    assert_eq!(SWEEP.len(), 9);
    assert_eq!((SWEEP[0], SWEEP[8]), (10.0, 1.0e5));
    let verdicts = sweep(&d, &SWEEP, &RunOptions::figure(1.0));
    for (p, v) in SWEEP.iter().zip(verdicts) {
        let v = v.unwrap_or_else(|e| panic!("p = {p}: {e}"));
        assert_eq!(v.p, *p);
        assert!(v.max_output_initial > 4.0e-4, "{}", v.line());
        assert!(v.passed(), "{}", v.line());
        assert!(v.settled_at.is_some_and(|t| t < CONVERGED_AFTER), "{}", v.line());
    }
}
