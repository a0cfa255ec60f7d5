"""ODE model files (docs/simulate-format.md) loaded by poincare.load_model: the falling ball
against its closed form and against `poincare simulate` and `poincare codegen` of the same
file, inputs held as parameters, sweeps, pickling, and files that do not read."""

import csv
import io
import pickle

import numpy as np
import pytest

import poincare as pc
from conftest import ROOT, run_cli

# The falling ball the CLI tests use too: h = 10 − g τ²/2 until it lands.
BALL = (ROOT / "docs/examples/falling_ball.toml").read_text()

G = 9.81
LANDS = (2 * 10 / G) ** 0.5


@pytest.fixture
def ball(tmp_path):
    path = tmp_path / "ball.toml"
    path.write_text(BALL)
    return path


def cli_csv(path, *args):
    text = run_cli("simulate", path, *args).stdout
    rows = list(csv.reader(io.StringIO(text)))
    return rows[0], np.array([[float(v) for v in r] for r in rows[1:]])


def test_the_ball_falls_as_its_closed_form_and_lands_on_time(ball):
    m = pc.load_model(ball)
    assert m.name == "ball"
    assert m.state_names == ["h", "v"]
    assert [str(p) for p in m.parameters] == ["g"]
    assert m.initial_state == {"h": 10.0, "v": 0.0}
    assert m.simulate_table["stop_when"] == "h"
    r = pc.simulate(m, points=50)  # tf, tolerances and the stop condition from [simulate]
    assert abs(r.event_time - LANDS) < 1e-9
    np.testing.assert_allclose(r["h"], 10 - G * r.t**2 / 2, atol=1e-9)
    np.testing.assert_allclose(r["v"], -G * r.t, atol=1e-9)
    # Keywords replace the file's values: another g, another start, no stop.
    r = pc.simulate(m, tf=1.0, x0={"h": 20.0}, params={"g": 2.0}, stop_when="0", method="rosenbrock")
    assert r.t[-1] == 1.0 and abs(r["h"][-1] - (20 - 2.0 / 2)) < 1e-6


def test_a_run_equals_the_command_lines_csv(ball):
    m = pc.load_model(ball)
    for args in ([], ["--method", "bdf"]):
        method = args[1] if args else "dopri5"
        r = pc.simulate(m, points=40, method=method)
        header, want = cli_csv(ball, "--points", 40, *args)
        assert header == ["t", *r.names]
        np.testing.assert_allclose(r.t, want[:, 0], rtol=1e-14)
        np.testing.assert_allclose(r.x, want[:, 1:], rtol=1e-12, atol=1e-12)
    r = pc.simulate(m, params={"g": 3.0}, points=10)
    _, want = cli_csv(ball, "--points", 10, "--set", "g=3.0")
    np.testing.assert_allclose(r.x, want[:, 1:], rtol=1e-12, atol=1e-12)


def test_c_code_equals_the_command_lines(ball, tmp_path):
    m = pc.load_model(ball)
    (mine,) = pc.codegen("c", m, tmp_path / "py")
    run_cli("codegen", "c", ball, "--out", tmp_path / "cli")
    assert mine.name == "ball.c"
    assert mine.read_text() == (tmp_path / "cli" / "ball.c").read_text()


def test_generated_code_keeps_the_files_inputs_as_inputs_as_the_command_line_does(tmp_path):
    path = tmp_path / "thrust.toml"
    path.write_text(BALL.replace('rhs = "-g"', 'rhs = "-g + u"') + "[inputs]\nu = 1.81\n")
    m = pc.load_model(path)
    for target, name in [("c", "ball.c"), ("fortran", "ball.f90")]:
        (mine, *_) = pc.codegen(target, m, tmp_path / f"py-{target}")
        run_cli("codegen", target, path, "--out", tmp_path / f"cli-{target}")
        assert mine.name == name
        assert mine.read_text() == (tmp_path / f"cli-{target}" / name).read_text(), target
    c = (tmp_path / "py-c" / "ball.c").read_text()
    assert "#define POINCARE_NU 1" in c and "#define POINCARE_NP 1" in c
    # A value given by name changes the input's value, not the model's inputs.
    (changed,) = pc.codegen("c", m, tmp_path / "py-u", params={"u": 4.0})
    assert "#define POINCARE_NU 1" in changed.read_text() and changed.read_text() != c


def test_inputs_are_parameters_at_the_files_values(tmp_path):
    path = tmp_path / "thrust.toml"
    path.write_text(BALL.replace('rhs = "-g"', 'rhs = "-g + u"') + "[inputs]\nu = 1.81\n")
    m = pc.load_model(path)
    assert [str(p) for p in m.parameters] == ["g", "u"]
    r = pc.simulate(m, tf=1.0, stop_when="0", points=4)
    np.testing.assert_allclose(r["h"], 10 - (G - 1.81) * r.t**2 / 2, atol=1e-9)
    _, want = cli_csv(path, "--tf", 1.0, "--stop-when", "tau - 2", "--points", 4)
    np.testing.assert_allclose(r.x, want[:, 1:], rtol=1e-12, atol=1e-12)
    r = pc.simulate(m, tf=1.0, params={"u": G}, stop_when="0")
    assert abs(r["h"][-1] - 10.0) < 1e-12
    with pytest.raises(ValueError, match=r"params: `k` is not a parameter of the model \(known: g, u\)"):
        pc.simulate(m, tf=1.0, params={"k": 1.0})


def test_an_input_set_by_name_runs_as_the_command_lines_set_and_a_stop_condition_names_it(tmp_path):
    path = tmp_path / "thrust.toml"
    path.write_text(BALL.replace('rhs = "-g"', 'rhs = "-g + u"') + "[inputs]\nu = 1.81\n")
    m = pc.load_model(path)
    held = pc.simulate(m, tf=1.0, stop_when="0")
    r = pc.simulate(m, tf=1.0, stop_when="0", params={"u": 4.0})
    _, want = cli_csv(path, "--tf", 1.0, "--stop-when", "tau - 2", "--set", "u=4.0")
    np.testing.assert_allclose(r.x[-1], want[-1, 1:], rtol=0, atol=1e-12)
    assert abs(r["h"][-1] - (10 - (G - 4.0) / 2)) < 1e-9
    assert abs(held["h"][-1] - r["h"][-1]) > 1.0 and abs(held["v"][-1] - r["v"][-1]) > 1.0
    # h = u where 10 − (g − u) τ²/2 = u, with u after the override, on both sides.
    lands = (2 * (10 - 4.0) / (G - 4.0)) ** 0.5
    r = pc.simulate(m, params={"u": 4.0}, stop_when="h - u")
    _, want = cli_csv(path, "--set", "u=4.0", "--stop-when", "h - u")
    assert abs(r.event_time - lands) < 1e-9 and abs(want[-1, 0] - lands) < 1e-9
    np.testing.assert_allclose(r.x[-1], want[-1, 1:], rtol=0, atol=1e-12)


def test_a_sweep_lands_each_case_and_the_model_pickles(ball):
    m = pc.load_model(ball)
    gs = [9.81, 4.0, 1.0]
    runs = pc.sweep(m, [{"g": g} for g in gs])
    for g, r in zip(gs, runs):
        assert abs(r.event_time - (20 / g) ** 0.5) < 1e-8, g
    again = pickle.loads(pickle.dumps(m))
    assert again.name == "ball" and again.initial_state == m.initial_state
    np.testing.assert_array_equal(pc.simulate(again, points=5).x, pc.simulate(m, points=5).x)


def test_an_ode_model_has_no_multibody_equations(ball):
    m = pc.load_model(ball)
    with pytest.raises(TypeError, match="ODE model file"):
        m.equations()
    with pytest.raises(TypeError, match="ODE model file"):
        m.q
    with pytest.raises(TypeError, match=r"\(q, p, equations, evaluate, forward_dynamics\)"):
        m.forward_dynamics([10.0], [0.0])
    f = m.compile()
    np.testing.assert_allclose(f(0.0, np.array([10.0, 1.0])), [1.0, -G])


@pytest.mark.parametrize(
    "change, message",
    [
        (('rhs = "v"', 'rhs = "v +* 2"'), r"bad\.toml: rhs of h: "),
        (("g = 9.81", 'g = "fast"'), r"bad\.toml: parameter g: expected a number"),
        (("tf = 5.0", "tf = 5.0\n[solver]\nx = 1"), r"bad\.toml: line 16, column 2: unknown field `solver`, expected one of `name`"),
        (('name = "v"', 'name = "2*v"'), r"bad\.toml: `2\*v`: state name must be a plain name"),
        (('rhs = "-g"', 'rhs = "-g*k"'), r"bad\.toml: .*`k` in rhs of v"),
    ],
)
def test_a_file_that_does_not_read_names_the_file_and_the_key(tmp_path, change, message):
    path = tmp_path / "bad.toml"
    path.write_text(BALL.replace(*change))
    with pytest.raises(pc.ModelError, match=message):
        pc.load_model(path)
