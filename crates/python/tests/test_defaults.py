"""The files' [simulate] and [design] tables as the defaults of simulate, design and codegen,
as `poincare simulate` and `poincare control design` read them; keywords override them."""

import pickle

import numpy as np
import pytest

import poincare as pc
from test_simulate import cli_csv

from conftest import ROOT

PENDULUM = ROOT / "docs/examples/double_pendulum.toml"
TRACKING = ROOT / "docs/examples/vanderpol_tracking.toml"
BEARING = ROOT / "examples/magbear/systems/magbear.toml"

SCALAR = """
states = ["x"]
inputs = ["u"]
outputs = ["y"]
parameters = ["th"]
f = ["th*x^2"]
g = [["1"]]
h = ["x"]

[design]
method = "adaptive_tracking"
poles = [-2]
gain = 5
"""


def columns(header, data, names):
    return data[:, [header.index(n) for n in names]]


def test_a_model_file_runs_from_its_table_as_the_command_line_does():
    m = pc.load_model(PENDULUM)
    assert m.simulate_table["tf"] > 0
    r = pc.simulate(m)
    header, want = cli_csv(PENDULUM)
    np.testing.assert_allclose(r.t, want[:, 0], rtol=1e-15)
    np.testing.assert_allclose(r.x, columns(header, want, r.names), rtol=1e-12, atol=1e-12)
    # Keywords override the table, dict entries name by name.
    r = pc.simulate(m, tf=0.5, x0={"theta1": 0.2}, params={"g": 3.0})
    header, want = cli_csv(PENDULUM, "--tf", 0.5, "--set", "theta1=0.2", "--set", "g=3.0")
    np.testing.assert_allclose(r.x, columns(header, want, r.names), rtol=1e-12, atol=1e-12)


def test_a_closed_loop_file_runs_from_its_table_as_the_command_line_does():
    s = pc.load_system(TRACKING)
    assert s.simulate_table["law"] == "io_linearize"
    r = pc.simulate(s)
    header, want = cli_csv(TRACKING)
    np.testing.assert_allclose(r.t, want[:, 0], rtol=1e-15)
    np.testing.assert_allclose(r.x, columns(header, want, r.names), rtol=1e-12, atol=1e-12)
    # The table's poles give way to keywords; the reference by label too.
    r = pc.simulate(s, tf=2.0, poles=[-4, -5], reference={"y": "0"})
    header, want = cli_csv(TRACKING, "--tf", 2.0, "--poles", "-4,-5", "--reference", "y=0")
    np.testing.assert_allclose(r.x, columns(header, want, r.names), rtol=1e-12, atol=1e-12)
    # law=False: the open loop of a file whose table names a law.
    r = pc.simulate(s, tf=1.0, law=False)
    assert r.names == ["x1", "x2"]


def test_the_bearing_file_runs_its_adaptive_loop_with_its_estimates():
    s = pc.load_system(BEARING)
    r = pc.simulate(s, tf=0.02, points=4)
    header, want = cli_csv(BEARING, "--tf", 0.02, "--points", 4)
    assert r.names[18:] == ["thetabar1", "thetabar2"]
    assert r.x[0, 18] == 11000.0
    np.testing.assert_allclose(r.x, columns(header, want, r.names), rtol=1e-10, atol=1e-14)


def test_design_takes_the_method_and_options_of_the_design_table(tmp_path):
    path = tmp_path / "scalar.toml"
    path.write_text(SCALAR)
    s = pc.load_system(path)
    explicit = pc.load_system(path).design("adaptive_tracking", poles=[-2], gain=5)
    assert str(s.design()["update"]) == str(explicit["update"])
    # One keyword replaces one key of the table: the poles stay.
    assert str(s.design(gain=7)["update"]) == str(s.design("adaptive_tracking", poles=[-2], gain=7)["update"])
    assert str(s.design(gain=7)["update"]) != str(explicit["update"])
    # The defaults travel with a pickled system (to Dask workers).
    assert str(pickle.loads(pickle.dumps(s)).design()["update"]) == str(explicit["update"])
    with pytest.raises(TypeError, match="no method given"):
        x, u = pc.symbols("x u")
        pc.System([x], [u], [0], [[1]], [x]).design()


def test_codegen_takes_the_table_as_defaults(tmp_path):
    s = pc.load_system(TRACKING)
    pc.codegen("c", s, tmp_path)
    args = (tmp_path / "closed_loop.args").read_text()
    assert "x0=1.0,0.0" in args


def test_constant_inputs_of_a_table_are_used_and_expressions_named(tmp_path):
    text = (ROOT / "crates/nlcontrol/examples/systems/vanderpol.toml").read_text()
    path = tmp_path / "vdp.toml"
    values = "[simulate.parameters]\nomega = 1.0\nxi = -0.5\nmu = 1.0\n"
    path.write_text(text + "\n[simulate]\ntf = 2.0\n[simulate.inputs]\nu = 0.2\n" + values)
    s = pc.load_system(path)
    r = pc.simulate(s, x0=[1.0, 0.0], points=10)
    want = pc.simulate(s, x0=[1.0, 0.0], points=10, params={"u": 0.2})
    np.testing.assert_array_equal(r.x, want.x)
    assert not np.array_equal(r.x, pc.simulate(s, x0=[1.0, 0.0], points=10, params={"u": 0.0}).x)
    path.write_text(text + '\n[simulate]\ntf = 2.0\n[simulate.inputs]\nu = "-x1"\n' + values)
    with pytest.raises(ValueError, match=r"\[simulate.inputs\] u = '-x1'"):
        pc.simulate(pc.load_system(path))


def test_the_tables_stop_condition_is_a_default_that_a_keyword_replaces(tmp_path):
    # x' = 1 from 0 (the input does not act): the table stops where y = x rises through 2.
    path = tmp_path / "ramp.toml"
    path.write_text(
        'states = ["x"]\ninputs = ["u"]\noutputs = ["y"]\nf = ["1"]\ng = [["0"]]\nh = ["x"]\n'
        '[simulate]\ntf = 3.0\nstop_when = "y - 2"\nstop_direction = "rising"\n'
    )
    s = pc.load_system(path)
    assert abs(pc.simulate(s).event_time - 2.0) < 1e-9
    # A condition in the call replaces the table's, direction included (either here).
    assert abs(pc.simulate(s, stop_when="1 - x").event_time - 1.0) < 1e-9
    assert pc.simulate(s, stop_when="x - 1", stop_direction="falling").event_time is None


def test_a_sweep_takes_the_tables_stop_condition_for_every_case(tmp_path):
    # x' = 1 from x(0) = a: the table's condition y - 2 = x - 2 rises through 0 at t = 2 - a.
    path = tmp_path / "ramp.toml"
    path.write_text(
        'states = ["x"]\ninputs = ["u"]\noutputs = ["y"]\nf = ["1"]\ng = [["0"]]\nh = ["x"]\n'
        '[simulate]\ntf = 3.0\nstop_when = "y - 2"\nstop_direction = "rising"\n'
    )
    runs = pc.sweep(pc.load_system(path), [{"x": a} for a in (0.0, 0.5, 1.5)])
    assert [r.event_time for r in runs] == pytest.approx([2.0, 1.5, 0.5], abs=1e-9)
    # The call's condition replaces it.
    runs = pc.sweep(pc.load_system(path), [{"x": 0.0}], stop_when="x - 1")
    assert runs[0].event_time == pytest.approx(1.0, abs=1e-9)
