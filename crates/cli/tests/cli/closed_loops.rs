//! Closed loops and rolling from the command line: every model of `models/loops` simulates
//! with its constraints held (the residual columns stay at rounding level), a URDF robot
//! closes its loops from a loops file and Cassie's SDF closes its four, the five-bar arm's
//! end point tracks a circle under an input–output linearizing law, and the rolling disk's
//! contact point is reported as not static-feedback linearizable.

use crate::common::{poincare, repo};

/// The CSV `poincare simulate ARGS…` prints: the header and the rows.
fn simulate(args: &[&str]) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut all = vec!["simulate"];
    all.extend_from_slice(args);
    let (code, out, err) = poincare(&all);
    assert_eq!(code, 0, "{args:?}: {err}");
    let mut lines = out.lines();
    let header = lines.next().unwrap().split(',').map(str::to_string).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    (header, rows)
}

/// The largest value of column `name`.
fn worst(header: &[String], rows: &[Vec<f64>], name: &str) -> f64 {
    let i = header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}: {header:?}"));
    rows.iter().map(|r| r[i].abs()).fold(0.0, f64::max)
}

#[test]
fn every_loop_model_simulates_with_its_constraints_held() {
    for (name, tf) in [
        ("four_bar", "2"),
        ("slider_crank", "2"),
        ("five_bar", "2"),
        ("delta_robot", "1"),
        ("knee_leg", "1"),
        ("rolling_disk", "2"),
        ("chaplygin_sled", "2"),
        ("steering_vehicle_no_slip", "2"),
    ] {
        let file = repo(&format!("crates/multibody/models/loops/{name}.toml"));
        let (header, rows) = simulate(&[file.to_str().unwrap(), "--tf", tf, "--points", "50"]);
        assert_eq!(rows.len(), 51, "{name}");
        assert!(header.iter().any(|h| h.starts_with("lambda_")), "{name}: {header:?}");
        let ap = worst(&header, &rows, "Ap_norm");
        let phi =
            if header.iter().any(|h| h == "phi_norm") { worst(&header, &rows, "phi_norm") } else { 0.0 };
        eprintln!("{name}: |phi| {phi:e}, |A p| {ap:e}");
        assert!(phi < 1e-8 && ap < 1e-8, "{name}: |phi| {phi}, |A p| {ap}");
    }
}

#[test]
fn a_urdf_robot_closes_its_loops_from_a_loops_file() {
    let dir = repo("crates/multibody/models/loops/urdf");
    let urdf = dir.join("five_bar.urdf");
    let loops = dir.join("five_bar.loops.toml");
    let args = [urdf.to_str().unwrap(), "--loops", loops.to_str().unwrap(), "--tf", "1", "--points", "20"];
    let (header, rows) = simulate(&args);
    assert!(worst(&header, &rows, "phi_norm") < 1e-8);
    // Without the loops file the same robot is an open chain: no multiplier columns.
    let (open, _) = simulate(&[urdf.to_str().unwrap(), "--tf", "0.1", "--points", "2"]);
    assert!(!open.iter().any(|h| h.starts_with("lambda_")), "{open:?}");
}

#[test]
fn the_five_bar_end_point_tracks_its_circle() {
    let file = repo("docs/examples/five_bar_tracking.toml");
    let (header, rows) = simulate(&[file.to_str().unwrap()]);
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    let (t, y1, r1, y2, r2) = (col("t"), col("y1"), col("y1_ref"), col("y2"), col("y2_ref"));
    assert_eq!(rows[0][col("theta1")], 2.0);
    assert_eq!(rows[0][col("theta3")], 1.1);
    let late = rows.iter().filter(|r| r[t] > 2.0);
    let err = late.map(|r| (r[y1] - r[r1]).abs().max((r[y2] - r[r2]).abs())).fold(0.0, f64::max);
    assert!(err < 1e-6, "tracking error {err}");
}

#[test]
fn the_rolling_disk_contact_point_needs_dynamic_extension() {
    let file = repo("docs/examples/rolling_disk_contact.toml");
    let (code, out, err) = poincare(&["control", "analyze", file.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("decoupling matrix: rank 1 for 2 outputs"), "{out}");
    assert!(out.contains("feedback linearizable: no"), "{out}");
    let (code, out, err) =
        poincare(&["control", "design", file.to_str().unwrap(), "--method", "dynamic_extension"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("\"added_states\"") && out.contains("zeta0_1"), "{out}");
}

#[test]
fn cassie_closes_its_four_loops_from_its_sdf_file() {
    if !poincare_testkit::python_modules(&["pinocchio"], "pip install pin example-robot-data") {
        return;
    }
    let script = "import glob, site\nprint(glob.glob(site.getsitepackages()[0] + \
        '/cmeel.prefix/share/example-robot-data/robots/cassie_description/robots/cassie_v2.sdf')[0])";
    let out = std::process::Command::new("python3").args(["-c", script]).output().unwrap();
    let path = String::from_utf8_lossy(&out.stdout).trim().to_string();
    assert!(out.status.success() && !path.is_empty(), "example-robot-data's Cassie not found");
    let dir = std::env::temp_dir().join(format!("poincare-cassie-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("cassie.csv");
    let (code, summary, err) = poincare(&["simulate", &path, "--tf", "0.5", "--out", csv.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(summary.contains("left_plantar_foot_joint_z") && summary.contains("left out"), "{summary}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let header: Vec<String> = text.lines().next().unwrap().split(',').map(str::to_string).collect();
    let rows: Vec<Vec<f64>> =
        text.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(header.iter().filter(|h| h.starts_with("lambda_")).count(), 10);
    assert!(worst(&header, &rows, "phi_norm") < 1e-9 && worst(&header, &rows, "Ap_norm") < 1e-9);
    let _ = std::fs::remove_dir_all(&dir);
}
