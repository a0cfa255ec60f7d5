//! The identification experiment: under an exciting whirl reference the series–parallel
//! identifier brings `p̂` to within 1 % of `p`; under regulation the same identifier, with the
//! same gain, learns nothing (the regressor vanishes with the outputs).

use magbear::{
    ESTIMATE, IdentifyOptions, assess_identification, design, identifier_gain, regressor, regressor_power,
    simulate_identification, write_identification_figure,
};

#[test]
fn the_gain_is_scaled_to_the_regressor_of_the_whirl() {
    let d = design().unwrap();
    // p enters the four rate equations x6'..x9' only.
    let rows: Vec<usize> = regressor(&d).iter().map(|(i, _)| *i).collect();
    assert_eq!(rows, vec![5, 6, 7, 8]);
    // On the steady whirl x6 − x7 = 2aω cos ωt, x8 − x9 = −2aω sin ωt, so
    // |F|² = 2 (Jx/(2Jy))² ((x6 − x7)² + (x8 − x9)²) = 8 (Jx/(2Jy))² a² ω², constant.
    let (jx, jy): (f64, f64) = (0.037, 0.635);
    for (a, w) in [(1.0e-4, 300.0), (5.0e-5, 700.0)] {
        let o = IdentifyOptions { amplitude: a, omega: w, ..IdentifyOptions::default() };
        let expected = 8.0 * (jx / (2.0 * jy)).powi(2) * a * a * w * w;
        let power = regressor_power(&d, &o).unwrap();
        assert!((power / expected - 1.0).abs() < 1e-9, "{power} vs {expected}");
        let g = identifier_gain(&d, &o).unwrap();
        assert!((g * expected / (o.rate * o.observer_gain) - 1.0).abs() < 1e-9);
        // The regulation run shares the gain of the exciting one.
        assert_eq!(identifier_gain(&d, &IdentifyOptions { excite: false, ..o }).unwrap(), g);
    }
}

#[test]
fn an_exciting_reference_identifies_the_spin_and_regulation_does_not() {
    let d = design().unwrap();
    let dir = std::env::temp_dir().join(format!("magbear_identify_{}", std::process::id()));
    for p in [1.0e5, 1.0e4] {
        let o = IdentifyOptions { p, ..IdentifyOptions::default() };
        let tr = simulate_identification(&d, &o).unwrap();
        let v = assess_identification(&d, &o, &tr).unwrap();
        let est = tr.column(ESTIMATE).unwrap();
        assert!((est[0] / p - 1.1).abs() < 1e-12, "the estimate starts 10 % off");
        assert!(v.final_error < 0.01, "{}", v.line());
        assert!(v.within_one_percent_after.is_some_and(|t| t < 0.5), "{}", v.line());
        assert!(v.min_flux > 0.0, "{}", v.line());
        // The outputs follow the whirl (0.1 mm amplitude) closely once p̂ is near p.
        let late = tr.times().iter().position(|&t| t >= 0.5).unwrap();
        let yd = magbear::reference(&o, d.time, false);
        for k in late..tr.len() {
            let t = tr.times()[k];
            for (i, y) in yd.iter().enumerate() {
                let e = (tr.state(k).unwrap()[i] - y.eval(&[(d.time, t)]).unwrap()).abs();
                assert!(e < 1.0e-6, "t = {t}, y{}: |y − y_d| = {e}", i + 1);
            }
        }
        // The identifier's Lyapunov function V = ½|x − x̂|² + (p − p̂)²/(2γ) never grows
        // (V' = −L|x − x̂|²), checked on the recorded states.
        let gamma = identifier_gain(&d, &o).unwrap();
        let xs: Vec<Vec<f64>> = (6..=9).map(|i| tr.column(&format!("x{i}")).unwrap()).collect();
        let xh: Vec<Vec<f64>> = (6..=9).map(|i| tr.column(&format!("xhat{i}")).unwrap()).collect();
        let lyap: Vec<f64> = (0..tr.len())
            .map(|k| {
                let e2: f64 = (0..4).map(|j| (xs[j][k] - xh[j][k]).powi(2)).sum();
                0.5 * e2 + (p - est[k]).powi(2) / (2.0 * gamma)
            })
            .collect();
        for k in 1..lyap.len() {
            assert!(lyap[k] <= lyap[k - 1] + 1e-6 * lyap[0], "V grows at t = {}", tr.times()[k]);
        }
        assert!(lyap.last().unwrap() < &(1e-6 * lyap[0]));

        let r = IdentifyOptions { excite: false, ..o.clone() };
        let tr_r = simulate_identification(&d, &r).unwrap();
        let vr = assess_identification(&d, &r, &tr_r).unwrap();
        assert!(vr.final_error > 0.03, "regulation cannot identify p: {}", vr.line());
        assert!(vr.within_one_percent_after.is_none());
        let written = write_identification_figure(p, &tr, &tr_r, &dir).unwrap();
        assert_eq!(written.len(), 3);
        for f in &written {
            assert!(std::fs::metadata(f).unwrap().len() > 1000, "{f} is nearly empty");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn at_low_spin_regulation_leaves_the_estimate_where_it_started() {
    // At p = 1e4 the regulated loop stays at the equilibrium: the regressor is zero throughout
    // and the estimate does not move at all.
    let d = design().unwrap();
    let o = IdentifyOptions { p: 1.0e4, excite: false, ..IdentifyOptions::default() };
    let tr = simulate_identification(&d, &o).unwrap();
    let v = assess_identification(&d, &o, &tr).unwrap();
    assert!((v.final_error - 0.1).abs() < 1e-9, "{}", v.line());
    assert!(v.max_tracking_error < 1e-9, "{}", v.line());
}

#[test]
fn at_the_captions_spin_a_ten_percent_estimate_cannot_hold_the_equilibrium() {
    // With θ̂ = (p̂, p̂²) and p̂ = 1.1 p at p = 1e5 the regulated equilibrium is unstable: a
    // rounding-level tilt grows into a whirl of about 0.1 mm (which excites the identifier, so
    // p̂ drops to about 1.05 p, where the whirl dies out). At p̂ = 1.05 p it holds. The growth
    // is the same at a 100 times tighter tolerance: a property of the closed loop, not of the
    // integration.
    let d = design().unwrap();
    let peak = |factor: f64, tol: f64| {
        let o = IdentifyOptions {
            p: 1.0e5,
            excite: false,
            estimate_factor: factor,
            tol,
            ..IdentifyOptions::default()
        };
        let tr = simulate_identification(&d, &o).unwrap();
        let v = assess_identification(&d, &o, &tr).unwrap();
        (v.max_tracking_error, v.final_error)
    };
    let (burst, after) = peak(1.1, 1e-8);
    assert!(burst > 5.0e-5 && burst < 2.0e-4, "peak gap {burst}");
    assert!(after > 0.04 && after < 0.05, "|p̂/p − 1| after the burst: {after}");
    let (burst_fine, _) = peak(1.1, 1e-10);
    assert!((burst_fine / burst - 1.0).abs() < 0.2, "{burst_fine} vs {burst}");
    let (quiet, stays) = peak(1.05, 1e-8);
    assert!(quiet < 1.0e-12, "peak gap {quiet}");
    assert!((stays - 0.05).abs() < 1e-9);
}
