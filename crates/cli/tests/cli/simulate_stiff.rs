//! `poincare simulate --method bdf|sdirk` and `--stop-when` end to end, and their mistakes.

use crate::common::poincare;
use std::path::PathBuf;

/// A file in a fresh directory of the system's temporary folder.
fn file(tag: &str, text: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("poincare-stiff-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join("model.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// The falling ball: h = 10 − g τ²/2, stopping where it lands.
const BALL: &str = include_str!("../../../../docs/examples/falling_ball.toml");

const ROBERTSON: &str = r#"
name = "robertson"
[[state]]
name = "y1"
initial = 1.0
rhs = "-0.04*y1 + 1e4*y2*y3"
[[state]]
name = "y2"
initial = 0.0
rhs = "0.04*y1 - 1e4*y2*y3 - 3e7*y2^2"
[[state]]
name = "y3"
initial = 0.0
rhs = "3e7*y2^2"
[simulate]
tf = 40.0
rtol = 1e-8
atol = 1e-14
"#;

fn last_row(csv: &str) -> Vec<f64> {
    csv.lines().last().unwrap().split(',').map(|v| v.parse().unwrap()).collect()
}

#[test]
fn the_file_stop_condition_ends_the_run_where_the_ball_lands_with_every_method() {
    let path = file("ball", BALL);
    let exact = (2.0 * 10.0 / 9.81f64).sqrt();
    for method in ["dopri5", "rosenbrock", "bdf", "sdirk"] {
        let (code, out, err) = poincare(&["simulate", path.to_str().unwrap(), "--method", method]);
        assert_eq!(code, 0, "{method}: {err}");
        let row = last_row(&out);
        assert!((row[0] - exact).abs() < 1e-9, "{method}: {row:?}");
        assert!(row[1].abs() < 1e-8, "{method}: {row:?}");
    }
    // The command line overrides the file: stop when the ball has fallen 5 m, in the file's
    // time symbol.
    let (code, out, err) =
        poincare(&["simulate", path.to_str().unwrap(), "--stop-when", "h - 5", "--stop-direction", "either"]);
    assert_eq!(code, 0, "{err}");
    let row = last_row(&out);
    assert!((row[0] - (10.0 / 9.81f64).sqrt()).abs() < 1e-9, "{row:?}");
    let (code, out, err) = poincare(&["simulate", path.to_str().unwrap(), "--stop-when", "tau - 0.5"]);
    assert_eq!(code, 0, "{err}");
    assert!((last_row(&out)[0] - 0.5).abs() < 1e-11);
}

#[test]
fn the_summary_names_the_event_and_json_records_it() {
    let path = file("ball-json", BALL);
    let json = path.with_file_name("ball.json");
    let (code, out, err) = poincare(&["simulate", path.to_str().unwrap(), "--out", json.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("stopped at the zero crossing of the stop condition at t = 1.4278"), "{out}");
    let text = std::fs::read_to_string(&json).unwrap();
    let at = text.find("\"event\":{").expect("an event entry");
    let rest = &text[at..];
    let time = &rest[rest.find("\"time\":").unwrap() + 7..];
    let t: f64 = time[..time.find([',', '}']).unwrap()].parse().unwrap();
    assert!((t - (2.0 * 10.0 / 9.81f64).sqrt()).abs() < 1e-9, "{rest}");
}

#[test]
fn bdf_and_sdirk_integrate_robertson_to_the_reference() {
    let path = file("robertson", ROBERTSON);
    for method in ["bdf", "sdirk"] {
        let (code, out, err) = poincare(&["simulate", path.to_str().unwrap(), "--method", method]);
        assert_eq!(code, 0, "{method}: {err}");
        let row = last_row(&out);
        assert_eq!(row[0], 40.0);
        for (x, r) in row[1..].iter().zip([0.7158270687, 9.185534764e-6, 0.2841637457]) {
            assert!(((x - r) / r).abs() < 1e-5, "{method}: {row:?}");
        }
    }
}

#[test]
fn a_stop_condition_with_an_unknown_symbol_is_one_line_naming_it() {
    let path = file("bad", BALL);
    let (code, _, err) = poincare(&["simulate", path.to_str().unwrap(), "--stop-when", "h - height"]);
    assert_eq!(code, 2, "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("--stop-when h - height") && err.contains("`height`"), "{err}");
    let (code, _, err) = poincare(&["simulate", path.to_str().unwrap(), "--stop-when", "h +* 2"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--stop-when"), "{err}");
    let robertson = file("nostop", ROBERTSON);
    let (code, _, err) = poincare(&["simulate", robertson.to_str().unwrap(), "--stop-direction", "rising"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--stop-direction") && err.contains("needs --stop-when"), "{err}");
}

#[test]
fn a_system_file_stops_on_a_recorded_output_by_its_name() {
    // y = k x2 with x2' = x1 u under io_linearize and pole −1: y = 0.5 k e^{−t} reaches 0.25 k at
    // t = ln 2. The output's expression holds a parameter, which takes its value.
    let path = file(
        "output",
        "states = [\"x1\", \"x2\"]\ninputs = [\"u\"]\noutputs = [\"y\"]\nconstants = [\"k\"]\n\
         f = [\"1\", \"0\"]\ng = [[\"0\"], [\"x1\"]]\nh = [\"k*x2\"]\n",
    );
    let p = path.to_str().unwrap();
    let run = ["simulate", p, "--tf", "3", "--law", "io_linearize", "--poles", "-1", "--set", "x1=1"];
    let mut args = run.to_vec();
    args.extend(["--set", "x2=0.5", "--set", "k=2", "--rtol", "1e-10", "--atol", "1e-12"]);
    args.extend(["--stop-when", "y - 0.5"]);
    let (code, out, err) = poincare(&args);
    assert_eq!(code, 0, "{err}");
    let last = last_row(&out);
    assert!((last[0] - 2f64.ln()).abs() < 1e-7, "{last:?}");
    // The file's constant `k` by name, at the value of `--set`: y = e^{−t} falls to k/4 = 0.5
    // at t = ln 2.
    let mut args = run.to_vec();
    args.extend(["--set", "x2=0.5", "--set", "k=2", "--rtol", "1e-10", "--atol", "1e-12"]);
    args.extend(["--stop-when", "y - k/4"]);
    let (code, out, err) = poincare(&args);
    assert_eq!(code, 0, "{err}");
    assert!((last_row(&out)[0] - 2f64.ln()).abs() < 1e-7, "{out}");
    // An unknown name lists the parameters and the recorded outputs next to the time and the
    // states.
    let mut args = run.to_vec();
    args.extend(["--set", "x2=0.5", "--set", "k=2", "--stop-when", "z - 1"]);
    let (code, _, err) = poincare(&args);
    assert_eq!(code, 2);
    assert!(
        err.contains(
            "unknown symbol `z` (allowed: the time t and the states x1, x2, the parameters k, \
                      or the recorded outputs y"
        ) && err.contains("--stop-when z - 1"),
        "{err}"
    );
}

/// The ball of [`BALL`], in the time `t`, stopping at a floor height given as a parameter.
fn ball_floor() -> String {
    BALL.replace("name = \"ball\"", "name = \"ball_floor\"")
        .replace("time = \"tau\"\n", "")
        .replace("g = 9.81", "g = 9.81\nfloor = 2.0")
        .replace("stop_when = \"h\"", "stop_when = \"h - floor\"")
}

#[test]
fn a_stop_condition_names_a_parameter_of_the_file_at_its_value_after_set() {
    let path = file("floor", &ball_floor());
    let p = path.to_str().unwrap();
    // From 10 m to the floor at 2 m: t = sqrt(2 · 8 / 9.81).
    let (code, out, err) = poincare(&["simulate", p]);
    assert_eq!(code, 0, "{err}");
    let row = last_row(&out);
    assert!((row[0] - (16.0 / 9.81f64).sqrt()).abs() < 1e-9, "{row:?}");
    assert!((row[1] - 2.0).abs() < 1e-8, "{row:?}");
    // `--set` moves the floor and changes gravity: t = sqrt(2 (10 − 5) / 1.62).
    for method in ["dopri5", "rosenbrock", "bdf", "sdirk"] {
        let (code, out, err) =
            poincare(&["simulate", p, "--set", "floor=5", "--set", "g=1.62", "--method", method]);
        assert_eq!(code, 0, "{method}: {err}");
        let row = last_row(&out);
        assert!((row[0] - (10.0 / 1.62f64).sqrt()).abs() < 1e-9, "{method}: {row:?}");
    }
    // On the command line too, with the parameter inside a larger expression.
    let (code, out, err) = poincare(&["simulate", p, "--stop-when", "h - 2*floor", "--set", "floor=1.5"]);
    assert_eq!(code, 0, "{err}");
    assert!((last_row(&out)[0] - (14.0 / 9.81f64).sqrt()).abs() < 1e-9, "{out}");
    // An unknown name now lists the parameters as allowed.
    let (code, _, err) = poincare(&["simulate", p, "--stop-when", "h - ceiling"]);
    assert_eq!(code, 2, "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains(
            "bad argument `--stop-when h - ceiling`: unknown symbol `ceiling` (allowed: the time t and \
             the states h, v, or the parameters floor, g)"
        ),
        "{err}"
    );
}

/// The time of the last row `simulate` prints for the dynamics pendulum with these arguments
/// (the event's, when a stop condition ends the run before `tf` = 3 s).
fn pendulum_event(extra: &[&str]) -> f64 {
    let path = file("pendulum-stop", include_str!("../models/pendulum.toml"));
    let mut args = vec!["simulate", path.to_str().unwrap(), "--set", "l=0.5"];
    args.extend_from_slice(extra);
    let (code, out, err) = poincare(&args);
    assert_eq!(code, 0, "{extra:?}: {err}");
    last_row(&out)[0]
}

#[test]
fn a_dynamics_model_stop_condition_names_its_parameters_at_their_values() {
    // theta = 1.2 swings down through g l / 9.81 = 0.5 (l = 0.5 after --set) and through 0.
    let named = pendulum_event(&["--stop-when", "theta - g*l/9.81"]);
    let written = pendulum_event(&["--stop-when", "theta - 0.5"]);
    assert!(named > 0.0 && (named - written).abs() < 1e-10, "{named} {written}");
    let moved = pendulum_event(&["--stop-when", "theta - g*l/9.81", "--set", "g=19.62"]);
    let bottom = pendulum_event(&["--stop-when", "theta"]);
    assert!(0.0 < moved && moved < named && named < bottom && bottom < 3.0, "{moved} {named} {bottom}");
}
