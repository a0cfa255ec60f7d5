//! The bearing's closed loop in the runtime-`pinv` MATLAB form (the paper's `MATLABSimulate`),
//! run by GNU Octave's `ode45` and compared with poincare's own simulation. Skips, saying so,
//! when `octave-cli` is not on the PATH.

use std::process::Command;

use magbear::{RunOptions, closed_loop, closed_loop_spec, design, initial_state};
use poincare_codegen_matlab::{closed_loop_driver, closed_loop_function};
use poincare_model::{Method, OutputTimes, SolverOptions, simulate};

#[test]
fn runtime_pinv_bearing_law_in_octave_matches_poincare() {
    if !poincare_testkit::tool("octave-cli", "apt-get install octave") {
        return;
    }
    let d = design().unwrap();
    let spec = closed_loop_spec(&d, 1.0e4);
    let z0 = initial_state(&d, &RunOptions::default()).unwrap();
    let (tf, n) = (0.01, 11);
    let files = closed_loop_function(&spec, "magsim").unwrap();
    assert!(files.files()[0].contents.contains("u = pinv(D) * (v - c);"));
    let dir = std::env::temp_dir().join(format!("poincare-magsim-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    files.write_to(&dir).unwrap();
    std::fs::write(dir.join("magsim_run.m"), closed_loop_driver(&spec, "magsim", &z0, tf, 1e-10, n).unwrap())
        .unwrap();
    let out = Command::new("octave-cli")
        .args(["--no-gui", "--quiet", "--no-window-system", "--eval", "magsim_run"])
        .current_dir(&dir)
        .env("POINCARE_NO_PLOT", "1")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = std::fs::read_to_string(dir.join("magsim_traj.csv")).unwrap();
    let octave: Vec<Vec<f64>> =
        csv.lines().map(|l| l.split(',').map(|v| v.trim().parse().unwrap()).collect()).collect();

    let mut cl = closed_loop(&d, 1.0e4).unwrap();
    let opts = SolverOptions {
        rtol: 1e-10,
        atol: 1e-12,
        output: OutputTimes::linspace(0.0, tf, n - 1),
        ..Default::default()
    };
    let ours = simulate(&mut cl, Method::Dopri5, 0.0, &z0, tf, &opts, None).unwrap();
    assert_eq!(octave.len(), ours.len());
    for (k, row) in octave.iter().enumerate() {
        let state = ours.state(k).unwrap();
        for (i, v) in row[1..].iter().enumerate() {
            // Gaps are ~1e-4 m and converge to ~1e-10: compare relatively with a 1e-11 floor.
            assert!(
                (v - state[i]).abs() <= 1e-5 * state[i].abs() + 1e-11,
                "t = {}, z{i}: {v} vs {}",
                row[0],
                state[i]
            );
        }
    }
    // The gaps shrink under the law in both.
    let last = octave.last().unwrap();
    assert!(last[1..6].iter().all(|g| g.abs() < 1e-5), "{:?}", &last[1..6]);
}
