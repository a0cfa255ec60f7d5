//! FMI 2.0 Model Exchange FMUs: archive layout, and validation and simulation by FMPy when
//! it is importable.

use crate::common;
use crate::loops;

use std::process::Command;

use poincare_cas::Expr;
use poincare_codegen_c::{
    CodegenOptions, build_closed_loop_fmu, build_fmu, emit_closed_loop_fmu_sources, emit_fmu_sources,
    simulate_c,
};
use poincare_model::InterpretedClosedLoop;
use poincare_model::{Method, OdeModel, OutputTimes, SolverOptions, simulate};

fn fmpy_available() -> bool {
    poincare_testkit::python_modules(&["fmpy"], "pip install fmpy")
}

/// Validates the FMU with FMPy, simulates it with CVode and returns rows `t, <outputs>`.
fn fmpy_simulate(fmu: &std::path::Path, start: &str, outputs: &[&str], tf: f64, dt: f64) -> Vec<Vec<f64>> {
    let script = format!(
        r#"
import sys
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu
problems = validate_fmu(r"{fmu}")
if problems:
    print("\n".join(problems), file=sys.stderr)
    sys.exit(1)
res = simulate_fmu(r"{fmu}", start_values={{{start}}}, stop_time={tf}, output_interval={dt},
                   relative_tolerance=1e-10, output={outputs:?})
for row in res:
    print(" ".join(repr(float(v)) for v in row))
"#,
        fmu = fmu.display(),
    );
    let out = Command::new("python3").args(["-c", &script]).output().unwrap();
    assert!(out.status.success(), "FMPy failed:\n{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
        .collect()
}

/// The pendulum integrated independently: classic RK4 with a fixed small step.
fn rk4_pendulum(q0: f64, w2: f64, t: f64) -> f64 {
    let n = (t / 1e-3).ceil() as usize;
    let h = t / n as f64;
    let f = |q: f64, p: f64| (p, -w2 * q.sin());
    let (mut q, mut p) = (q0, 0.0);
    for _ in 0..n {
        let k1 = f(q, p);
        let k2 = f(q + 0.5 * h * k1.0, p + 0.5 * h * k1.1);
        let k3 = f(q + 0.5 * h * k2.0, p + 0.5 * h * k2.1);
        let k4 = f(q + h * k3.0, p + h * k3.1);
        q += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
        p += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
    }
    q
}

#[test]
fn fmu_archive_has_the_standard_layout() {
    let model = common::pendulum();
    let dir = tempfile::tempdir().unwrap();
    let path = build_fmu(&model, &CodegenOptions::new(), dir.path()).unwrap();
    // Python's zipfile reads the archive (Python is on every machine that runs these tests).
    let out = Command::new("python3")
        .args(["-c", "import sys, zipfile; print('\\n'.join(zipfile.ZipFile(sys.argv[1]).namelist()))"])
        .arg(&path)
        .output()
        .expect("python3 lists the archive");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let listing = String::from_utf8_lossy(&out.stdout);
    for entry in ["modelDescription.xml", "sources/pendulum.c", "binaries/linux64/pendulum.so"] {
        assert!(listing.contains(entry), "{entry} missing from\n{listing}");
    }
    let src = emit_fmu_sources(&model, &CodegenOptions::new()).unwrap();
    assert!(src.model_description.contains(&format!("guid=\"{}\"", src.guid)));
    assert!(src.source.code.contains(&src.guid));
}

#[test]
fn fmpy_validates_and_simulates_the_pendulum_fmu() {
    if !fmpy_available() {
        return;
    }
    let model = common::pendulum();
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_fmu(&model, &CodegenOptions::new(), dir.path()).unwrap();
    let (q0, g, l) = (0.8, 9.81, 1.5);
    let rows = fmpy_simulate(&fmu, &format!("'q': {q0}, 'g': {g}, 'l': {l}"), &["q", "p"], 3.0, 0.1);
    assert!(rows.len() >= 31, "{} rows", rows.len());
    let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    let c = simulate_c(
        &model,
        &[q0, 0.0],
        &[g, l],
        3.0,
        &CodegenOptions::new().rtol(1e-11).atol(1e-13).output_times(times.clone()),
    )
    .unwrap();
    for (row, xc) in rows.iter().zip(c.rows().map(|r| r.1)) {
        // CVode at rtol 1e-10 against Dormand-Prince at 1e-11 and an independent RK4.
        assert!((row[1] - xc[0]).abs() < 1e-6, "t={}: FMPy {} vs C {}", row[0], row[1], xc[0]);
        assert!((row[2] - xc[1]).abs() < 1e-6, "t={}: FMPy {} vs C {}", row[0], row[2], xc[1]);
        assert!((row[1] - rk4_pendulum(q0, g / l, row[0])).abs() < 1e-6);
    }
}

#[test]
fn fmpy_drives_inputs_of_an_fmu() {
    if !fmpy_available() {
        return;
    }
    // x' = -k x + u with constant u: x(t) = u/k + (x0 - u/k) e^{-k t}.
    let [t, x, u, k] = ["t", "x", "u", "k"].map(Expr::symbol);
    let model = OdeModel::builder(t)
        .name("first order")
        .state(x, -k * x + u)
        .input(u)
        .parameter(k, Some(2.0))
        .initial(x, 1.0)
        .build()
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_fmu(&model, &CodegenOptions::new(), dir.path()).unwrap();
    assert!(fmu.ends_with("first_order.fmu"));
    let rows = fmpy_simulate(&fmu, "'u': 3.0, 'k': 0.5", &["x"], 2.0, 0.25);
    for r in &rows {
        let exact = 6.0 + (1.0 - 6.0) * (-0.5 * r[0]).exp();
        assert!((r[1] - exact).abs() < 1e-6, "t={}: {} vs {exact}", r[0], r[1]);
    }
}

#[test]
fn closed_loop_fmu_describes_states_parameters_and_input_outputs() {
    let spec = loops::wide();
    let src = emit_closed_loop_fmu_sources(&spec, &[0.4, 0.0, 0.2], &CodegenOptions::new()).unwrap();
    let md = &src.model_description;
    for needle in [
        r#"modelIdentifier="closed_loop""#,
        r#"name="ah" valueReference="2" causality="local""#,
        r#"name="der(ah)" valueReference="5""#,
        r#"name="gamma" valueReference="8" causality="parameter""#,
        r#"name="u1" valueReference="10" causality="output""#,
        r#"<Outputs>
      <Unknown index="11"/>
      <Unknown index="12"/>
    </Outputs>"#,
    ] {
        assert!(md.contains(needle), "{needle} in\n{md}");
    }
    assert!(emit_closed_loop_fmu_sources(&spec, &[0.4], &CodegenOptions::new()).is_err());
}

#[test]
fn fmpy_validates_and_simulates_a_closed_loop_fmu() {
    if !fmpy_available() {
        return;
    }
    let spec = loops::wide();
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_closed_loop_fmu(&spec, &[0.4, 0.0, 0.2], &CodegenOptions::new(), dir.path()).unwrap();
    // Start values and a parameter changed through FMPy: z0 = (0.5, 0.1, 0.3), k = 4.
    let start = "'x': 0.5, 'w': 0.1, 'ah': 0.3, 'k': 4.0";
    let rows = fmpy_simulate(&fmu, start, &["x", "w", "ah", "u1", "u2"], 3.0, 0.1);
    assert!(rows.len() >= 31, "{} rows", rows.len());
    let mut spec4 = spec.clone();
    spec4.parameters[1].1 = 4.0;
    let mut cl = InterpretedClosedLoop::new(&spec4).unwrap();
    let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    let opts =
        SolverOptions { rtol: 1e-11, atol: 1e-13, output: OutputTimes::Grid(times), ..Default::default() };
    let ours = simulate(&mut cl, Method::Dopri5, 0.0, &[0.5, 0.1, 0.3], 3.0, &opts, None).unwrap();
    assert_eq!(ours.len(), rows.len());
    let mut u = [0.0; 2];
    for (k, row) in rows.iter().enumerate() {
        let z = ours.state(k).unwrap();
        cl.control(row[0], z, &mut u).unwrap();
        // CVode at rtol 1e-10 against Dormand-Prince at 1e-11.
        for (i, want) in z.iter().chain(&u).enumerate() {
            assert!((row[1 + i] - want).abs() < 1e-6, "t={}: FMPy {:?} vs poincare {z:?} {u:?}", row[0], row);
        }
    }
}

#[test]
fn fmpy_reports_the_rank_loss_of_a_closed_loop_fmu() {
    if !fmpy_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_closed_loop_fmu(&loops::losing_rank(), &[1.5, 1.0], &CodegenOptions::new(), dir.path())
        .unwrap();
    let script = format!(
        r#"
from fmpy import simulate_fmu
try:
    simulate_fmu(r"{}", stop_time=2.0, output_interval=0.1, relative_tolerance=1e-8, output=["y"])
    print("finished")
except Exception as e:
    print("failed:", e)
"#,
        fmu.display()
    );
    let out = Command::new("python3").args(["-c", &script]).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("failed:") && text.contains("rank loss"),
        "{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// FMU identifiers and variable names made valid: a model named `2link` (a C identifier
/// cannot start with a digit) is `v_2link`, `my-robot` is `my_robot`, `int` (a C keyword)
/// `v_int`; `sin` stays (a model identifier is no function); a state whose name holds a tab is
/// renamed (the flat naming convention forbids tabs and line breaks), and a parameter named
/// like a derivative gets a name of its own. FMPy validates each FMU and simulates it:
/// q'' = -k q from q = 1 is cos(2 t) at k = 4.
#[test]
fn fmu_names_are_valid_and_fmpy_validates_and_simulates_them() {
    let [t, q, w, k] = ["t", "q-1", "w\tz", "der(q-1)"].map(Expr::symbol);
    let model = |name: &str| {
        OdeModel::builder(t)
            .name(name)
            .state(q, w)
            .state(w, -k * q)
            .parameter(k, Some(1.0))
            .initial(q, 1.0)
            .initial(w, 0.0)
            .build()
            .unwrap()
    };
    let cases = [("2link", "v_2link"), ("my-robot", "my_robot"), ("int", "v_int"), ("sin", "sin")];
    for (name, id) in cases {
        let src = emit_fmu_sources(&model(name), &CodegenOptions::new()).unwrap();
        assert_eq!(src.model_identifier, id);
        let d = &src.model_description;
        assert!(d.contains(&format!("modelIdentifier=\"{id}\"")), "{d}");
        assert!(d.contains(&format!("modelName=\"{name}\"")), "{d}");
        for v in ["q-1", "w_z", "der(q-1)", "der(w_z)", "der(q-1)_2"] {
            assert!(d.contains(&format!("<ScalarVariable name=\"{v}\"")), "{v} in\n{d}");
        }
        assert!(!d.contains('\t'));
        // The comment says what was renamed, in both files.
        assert!(d.contains(r"w\tz -> w_z") && d.contains("der(q-1) -> der(q-1)_2"), "{d}");
        assert!(src.source.code.contains(r"w\tz -> w_z"));
        assert_eq!(d.contains(&format!("The model `{name}` has the identifier {id}")), name != id, "{d}");
    }
    if !fmpy_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for (name, id) in cases {
        let fmu = build_fmu(&model(name), &CodegenOptions::new(), dir.path()).unwrap();
        assert!(fmu.ends_with(format!("{id}.fmu")), "{}", fmu.display());
        let rows = fmpy_simulate(&fmu, "'der(q-1)_2': 4.0", &["q-1", "w_z"], 2.0, 0.25);
        assert_eq!(rows.len(), 9, "{name}");
        for r in &rows {
            assert!((r[1] - (2.0 * r[0]).cos()).abs() < 1e-6, "{name}, t={}: {} vs cos(2t)", r[0], r[1]);
            assert!((r[2] + 2.0 * (2.0 * r[0]).sin()).abs() < 1e-6, "{name}, t={}: {}", r[0], r[2]);
        }
    }
}
