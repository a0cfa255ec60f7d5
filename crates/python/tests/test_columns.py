"""The outputs, references and inputs a system's run records after its states, against the
columns of `poincare simulate`'s CSV."""

import pickle

import numpy as np
import pytest

import poincare as pc
from test_simulate import cli_csv, sets

from conftest import ROOT

TRACKING = ROOT / "docs/examples/vanderpol_tracking.toml"
VDP = ROOT / "crates/nlcontrol/examples/systems/vanderpol.toml"
BEARING = ROOT / "examples/magbear/systems/magbear.toml"


def test_a_closed_loop_records_outputs_references_and_inputs_as_the_command_line():
    s = pc.load_system(TRACKING)
    r = pc.simulate(s, tf=2.0, points=20)
    header, want = cli_csv(TRACKING, "--tf", 2.0, "--points", 20)
    assert r.output_names == ["y", "y_ref", "u"]
    assert header == ["t", *r.names, *r.output_names]
    n = len(r.names)
    assert r.outputs.shape == (21, 3)
    np.testing.assert_allclose(r.outputs, want[:, n + 1 :], rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(r["y_ref"], np.sin(r.t), atol=1e-15)
    np.testing.assert_array_equal(r["y"], r["x1"])
    assert list(r.to_pandas().columns) == header
    back = pickle.loads(pickle.dumps(r))
    assert back.output_names == r.output_names
    np.testing.assert_array_equal(back.outputs, r.outputs)


def test_an_open_loop_records_the_outputs_and_the_constant_inputs():
    values = {"omega": 1.0, "xi": -0.5, "mu": 1.0, "u": 0.2}
    r = pc.simulate(pc.load_system(VDP), 3.0, x0=[1.0, 0.0], params=values, points=15)
    header, want = cli_csv(VDP, "--tf", 3.0, "--points", 15, "--set", "x1=1.0", "--set", "x2=0.0", *sets(values))
    assert header == ["t", *r.names, *r.output_names] == ["t", "x1", "x2", "y", "u"]
    np.testing.assert_allclose(r.outputs, want[:, 3:], rtol=1e-12, atol=1e-12)
    assert np.all(r["u"] == 0.2)


def test_the_bearings_loop_records_its_gaps_and_eight_voltages():
    r = pc.simulate(pc.load_system(BEARING), tf=0.01, points=5)
    header, want = cli_csv(BEARING, "--tf", 0.01, "--points", 5)
    assert header == ["t", *r.names, *r.output_names]
    assert len(r.output_names) == 5 + 8
    np.testing.assert_allclose(r.outputs, want[:, len(r.names) + 1 :], rtol=1e-8, atol=1e-9 * np.abs(want).max())


def test_a_models_run_has_no_extra_columns_and_unknown_names_are_listed():
    m = pc.load_model(ROOT / "docs/examples/double_pendulum.toml")
    r = pc.simulate(m, tf=0.1)
    assert r.output_names == [] and r.outputs.shape == (len(r.t), 0)
    with pytest.raises(KeyError, match="no column `y` .*theta1"):
        r["y"]
