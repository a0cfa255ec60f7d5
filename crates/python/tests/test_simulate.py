"""Simulation against the command line's CSV, results, pandas, and bad runs."""

import csv
import io

import numpy as np
import pytest

import poincare as pc
from conftest import ROOT, require, run_cli

PENDULUM = ROOT / "docs/examples/double_pendulum.toml"
URDF = ROOT / "crates/python/tests/data/two_link.urdf"
VDP = ROOT / "crates/nlcontrol/examples/systems/vanderpol.toml"


def cli_csv(path, *args):
    text = run_cli("simulate", path, *args).stdout
    rows = list(csv.reader(io.StringIO(text)))
    return rows[0], np.array([[float(v) for v in r] for r in rows[1:]])


def sets(values):
    return [a for k, v in values.items() for a in ("--set", f"{k}={v!r}")]


def test_a_model_run_equals_the_command_lines_csv():
    x0 = {"theta1": 0.5, "theta2": -0.3, "w1": 0.0, "w2": 0.1}
    params = {"m1": 1.0, "m2": 2.0, "l1": 1.0, "l2": 0.5, "g": 9.81}
    m = pc.load_model(PENDULUM)
    r = pc.simulate(m, tf=2.0, x0=x0, params=params, rtol=1e-9, atol=1e-12, points=40)
    header, want = cli_csv(PENDULUM, "--tf", 2, "--rtol", 1e-9, "--atol", 1e-12, "--points", 40, *sets(x0), *sets(params))
    assert header == ["t", *r.names]
    assert r.t.shape == (41,) and r.x.shape == (41, 4)
    np.testing.assert_allclose(r.t, want[:, 0], rtol=1e-15)
    np.testing.assert_allclose(r.x, want[:, 1:], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(r["theta2"], want[:, 2], rtol=1e-12, atol=1e-12)
    assert r.stats["steps"] > 0


def test_a_urdf_run_with_the_stiff_solver_equals_the_command_line():
    m = pc.load_model(URDF)
    r = pc.simulate(m, 1.0, x0={"q_shoulder": 0.3}, params={"tau_elbow": 0.1}, method="rosenbrock", points=10)
    _, want = cli_csv(URDF, "--tf", 1.0, "--method", "rosenbrock", "--points", 10, "--set", "q_shoulder=0.3", "--set", "tau_elbow=0.1")
    np.testing.assert_allclose(r.x, want[:, 1:], rtol=1e-12, atol=1e-12)


def test_an_open_loop_system_run_equals_the_command_line():
    s = pc.load_system(VDP)
    values = {"omega": 1.0, "xi": -0.5, "mu": 1.0, "u": 0.2}
    r = pc.simulate(s, 5.0, x0=[1.0, 0.0], params=values, points=25)
    header, want = cli_csv(VDP, "--tf", 5.0, "--points", 25, "--set", "x1=1.0", "--set", "x2=0.0", *sets(values))
    assert header[:3] == ["t", "x1", "x2"]
    np.testing.assert_allclose(r.x, want[:, 1:3], rtol=1e-12, atol=1e-12)


def test_to_pandas():
    try:
        import pandas
    except ImportError:
        require("pandas (pip install pandas)")
    m = pc.load_model(PENDULUM)
    r = pc.simulate(m, 1.0, x0=[0.1, 0.0, 0.0, 0.0], params={"m1": 1, "m2": 1, "l1": 1, "l2": 1, "g": 9.81}, points=5)
    df = r.to_pandas()
    assert isinstance(df, pandas.DataFrame)
    assert list(df.columns) == ["t", "theta1", "theta2", "w1", "w2"]
    np.testing.assert_array_equal(df["w1"].to_numpy(), r["w1"])


def test_plot(tmp_path):
    try:
        import matplotlib

        matplotlib.use("Agg")
    except ImportError:
        require("matplotlib (pip install matplotlib)")
    m = pc.load_model(PENDULUM)
    r = pc.simulate(m, 1.0, x0=[0.1, 0.0, 0.0, 0.0], params={"m1": 1, "m2": 1, "l1": 1, "l2": 1, "g": 9.81}, points=5)
    ax = r.plot(["theta1", "w1"], path=tmp_path / "run.png")
    lines = ax.get_lines()
    assert [l.get_label() for l in lines] == ["theta1", "w1"]
    np.testing.assert_array_equal(lines[1].get_ydata(), r["w1"])
    np.testing.assert_array_equal(lines[0].get_xdata(), r.t)
    assert (tmp_path / "run.png").read_bytes()[:4] == b"\x89PNG"
    with pytest.raises(KeyError, match="no column `q9`"):
        r.plot(["q9"])


def test_bad_runs():
    m = pc.load_model(PENDULUM)
    params = {"m1": 1, "m2": 1, "l1": 1, "l2": 1, "g": 9.81}
    with pytest.raises(ValueError, match=r"x0: expected 4 values, got 2 \(one per state, in the order theta1, theta2, w1, w2\)"):
        pc.simulate(m, 1.0, x0=[0.1, 0.2], params=params)
    with pytest.raises(ValueError, match="not a finite number"):
        pc.simulate(m, 1.0, x0=[float("nan"), 0, 0, 0], params=params)
    with pytest.raises(ValueError, match="method"):
        pc.simulate(m, 1.0, params=params, method="euler")
    with pytest.raises(pc.SimulationError, match="invalid solver option"):
        pc.simulate(m, 1.0, params=params, rtol=-1.0)
    with pytest.raises(TypeError, match="Model or poincare.System"):
        pc.simulate("model.toml", 1.0)
    with pytest.raises(TypeError):
        pc.simulate(m, "one", params=params)
    x, = [pc.symbols("x")]
    blow = pc.System([x], [], [x**2], [], [x])
    with pytest.raises(pc.SimulationError):
        pc.simulate(blow, 10.0, x0=[1.0])
    with pytest.raises(KeyError, match="no column"):
        pc.simulate(m, 0.1, params=params)["q9"]


def test_ctrl_c_stops_a_long_run():
    import _thread
    import threading
    import time

    x, v = pc.symbols("x v")
    fast = pc.System([x, v], [], [v, -1e6 * x], [], [x])
    threading.Timer(0.3, _thread.interrupt_main).start()
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        pc.simulate(fast, 1e5, x0=[1.0, 0.0], rtol=1e-12, atol=1e-14, points=10)
    assert time.monotonic() - start < 10.0
    assert pc.simulate(fast, 1e-3, x0=[1.0, 0.0]).x.shape[1] == 2


def test_a_closed_loop_run_equals_the_command_line():
    s = pc.load_system(VDP)
    values = {"omega": 1.0, "xi": -0.5, "mu": 1.0}
    r = pc.simulate(s, 5.0, x0=[1.0, 0.0], params=values, law="io_linearize", poles=[-2, -3], reference={"y": "sin(t)"}, points=20)
    header, want = cli_csv(
        VDP, "--tf", 5.0, "--points", 20, "--law", "io_linearize", "--poles=-2,-3", "--reference", "y=sin(t)",
        "--set", "x1=1.0", "--set", "x2=0.0", *sets(values),
    )
    assert header[1:3] == r.names == ["x1", "x2"]
    np.testing.assert_allclose(r.x, want[:, 1:3], rtol=1e-12, atol=1e-12)
    # the output follows the reference
    assert abs(r["x1"][-1] - np.sin(5.0)) < 1e-3


def test_an_adaptive_loop_records_and_moves_the_estimates():
    x1, x2, u, th = pc.symbols("x1 x2 u th")
    a = pc.System([x1, x2], [u], [x2, th * x1**2], [[0], [1]], [x1], params=[th])
    r = pc.simulate(a, 10.0, x0=[0.5, 0.0], params={"th": 0.5}, law="adaptive_tracking", poles=[-1, -2], gain=5, points=10)
    assert r.names == ["x1", "x2", "thetabar1"]
    assert abs(r["x1"][-1]) < 1e-3 and r["thetabar1"][-1] > 0.0
    r2 = pc.simulate(a, 1.0, x0=[0.5, 0.0], params={"th": 0.5}, law="adaptive_tracking", poles=[-1, -2], gain=5, estimates={"thetabar1": 0.4})
    assert r2["thetabar1"][0] == 0.4
    with pytest.raises(pc.ControlError, match="poles"):
        pc.simulate(a, 1.0, x0=[0.5, 0.0], params={"th": 0.5}, law="adaptive_tracking")
    with pytest.raises(ValueError, match="law: `pid` is not one of"):
        pc.simulate(a, 1.0, x0=[0.5, 0.0], params={"th": 0.5}, law="pid")
    with pytest.raises(ValueError, match="need a control law"):
        pc.simulate(a, 1.0, x0=[0.5, 0.0], params={"th": 0.5}, reference=["sin(t)"])
    with pytest.raises(ValueError, match="one per output"):
        pc.simulate(a, 1.0, x0=[0.5, 0.0], params={"th": 0.5}, law="io_linearize", poles=[-1, -2], reference=["sin(t)", "t"])
    with pytest.raises(TypeError, match="needs a poincare.System"):
        pc.simulate(pc.load_model(PENDULUM), 1.0, law="io_linearize")


def test_the_bearings_adaptive_loop_equals_the_command_line():
    try:
        import tomllib
    except ImportError:
        require("tomllib (Python 3.11)")
    path = ROOT / "examples/magbear/systems/magbear.toml"
    doc = tomllib.loads(path.read_text())
    sim, design = doc["simulate"], doc["design"]
    x0 = {k: v for k, v in sim["initial"].items() if not k.startswith("thetabar")}
    estimates = {k: v for k, v in sim["initial"].items() if k.startswith("thetabar")}
    s = pc.load_system(path)
    r = pc.simulate(s, sim["tf"], x0=x0, params=sim["parameters"], rtol=sim["rtol"], atol=sim["atol"],
                    law=sim["law"], estimates=estimates, poles=design["poles"], gain=design["gain"], points=50)
    header, want = cli_csv(path, "--points", 50)
    n = len(r.names)
    assert header[1 : n + 1] == r.names and r.names[-2:] == ["thetabar1", "thetabar2"]
    np.testing.assert_allclose(r.x, want[:, 1 : n + 1], rtol=1e-9, atol=1e-15)
    assert abs(r["x1"][-1]) < 1e-9
    f = s.compile(sim["parameters"])
    assert f(0.0, np.zeros(18)).shape == (18,)


def test_stop_when_ends_the_run_at_the_located_crossing():
    h, v, g, k = pc.symbols("h v g k")
    ball = pc.System([h, v], [], [v, -g], [], [k * h], params=[g, k])
    values = {"g": 9.81, "k": 2.0}
    tight = dict(rtol=1e-10, atol=1e-12)
    r = pc.simulate(ball, 5.0, x0=[10.0, 0.0], params=values, stop_when="h", stop_direction="falling", **tight)
    assert abs(r.event_time - (2 * 10 / 9.81) ** 0.5) < 1e-9
    assert r.t[-1] == r.event_time and abs(r["h"][-1]) < 1e-9
    # The output y1 = k h by its label, the parameter at its value: y1 = 10 when h = 5.
    for method in ("dopri5", "bdf", "sdirk"):
        r = pc.simulate(ball, 5.0, x0=[10.0, 0.0], params=values, method=method, stop_when="y1 - 10", **tight)
        assert abs(r.event_time - (2 * 5 / 9.81) ** 0.5) < 1e-7, method
    # No crossing: the run reaches tf and has no event.
    r = pc.simulate(ball, 0.5, x0=[10.0, 0.0], params=values, stop_when="h")
    assert r.event_time is None and r.t[-1] == 0.5
    with pytest.raises(ValueError, match="stop_direction"):
        pc.simulate(ball, 1.0, x0=[10.0, 0.0], params=values, stop_when="h", stop_direction="down")
    with pytest.raises(ValueError, match="stop_direction needs stop_when"):
        pc.simulate(ball, 1.0, x0=[10.0, 0.0], params=values, stop_direction="rising")
    with pytest.raises(pc.Error, match="height"):
        pc.simulate(ball, 1.0, x0=[10.0, 0.0], params=values, stop_when="h - height")
