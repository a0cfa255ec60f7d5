"""Closed loops from Python: a model file's loops and a URDF robot's loops file, simulated with
the constraints held and the multipliers recorded, against the command line's CSV."""

import csv
import io
import pickle

import numpy as np
import pytest

import poincare as pc
from conftest import ROOT, run_cli

FOUR_BAR = ROOT / "crates/multibody/models/loops/four_bar.toml"
URDF = ROOT / "crates/multibody/models/loops/urdf/five_bar.urdf"
LOOPS = ROOT / "crates/multibody/models/loops/urdf/five_bar.loops.toml"


def cli_csv(*args):
    text = run_cli("simulate", *args).stdout
    rows = list(csv.reader(io.StringIO(text)))
    return rows[0], np.array([[float(v) for v in r] for r in rows[1:]])


def test_a_four_bar_run_equals_the_command_line_and_keeps_its_loop_closed():
    x0 = {"theta1": 0.5, "w1": 8.0, "theta2": -0.5, "theta3": 1.2}
    m = pc.load_model(FOUR_BAR)
    r = pc.simulate(m, tf=2.0, x0=x0, rtol=1e-10, atol=1e-12, points=20)
    sets = [a for k, v in x0.items() for a in ("--set", f"{k}={v!r}")]
    header, want = cli_csv(FOUR_BAR, "--tf", 2, "--rtol", 1e-10, "--atol", 1e-12, "--points", 20, *sets)
    assert header == ["t", *r.names]
    assert r.names[-4:] == ["lambda_coupler_x", "lambda_coupler_y", "phi_norm", "Ap_norm"]
    np.testing.assert_allclose(r.x, want[:, 1:], rtol=1e-10, atol=1e-10)
    # The crank angle is held, the others moved onto the loop (Freudenstein holds at once).
    assert r["theta1"][0] == 0.5
    a, b, c, d = 0.3, 1.0, 0.8, 1.0
    th, psi = r["theta1"], r["theta3"]
    k1, k2, k3 = d / a, d / c, (a * a - b * b + c * c + d * d) / (2 * a * c)
    assert np.max(np.abs(k1 * np.cos(psi) - k2 * np.cos(th) + k3 - np.cos(th - psi))) < 1e-9
    assert np.max(r["phi_norm"]) < 1e-9 and np.max(r["Ap_norm"]) < 1e-9


def test_a_urdf_robot_with_a_loops_file_simulates_and_pickles():
    m = pc.load_model(URDF, loops=LOOPS)
    r = pc.simulate(m, tf=1.0, points=10)
    assert any(n.startswith("lambda_") for n in r.names)
    assert np.max(r["phi_norm"]) < 1e-9
    again = pickle.loads(pickle.dumps(m))
    r2 = pc.simulate(again, tf=1.0, points=10)
    np.testing.assert_array_equal(r.x, r2.x)
    # Without the loops file it is an open chain.
    open_chain = pc.simulate(pc.load_model(URDF), tf=0.1, points=2)
    assert not any(n.startswith("lambda_") for n in open_chain.names)


def test_loop_mistakes_are_named(tmp_path):
    with pytest.raises(ValueError, match="applies to robot descriptions"):
        pc.load_model(FOUR_BAR, loops=LOOPS)
    bad = tmp_path / "bad.loops.toml"
    bad.write_text(LOOPS.read_text().replace('link = "', 'link = "nope_', 1))
    with pytest.raises(pc.ModelError, match=r"bad\.loops\.toml: line \d+: .*no link `nope_"):
        pc.load_model(URDF, loops=bad)
    far = tmp_path / "far.toml"
    far.write_text(FOUR_BAR.read_text().replace("\nd = 1.0\n", "\nd = 3.0\n"))
    with pytest.raises(pc.SimulationError, match="coupler_x.*does not close"):
        pc.simulate(pc.load_model(far), tf=1.0)


def test_a_system_from_a_constrained_model_starts_on_its_loop_and_tracks():
    s = pc.load_system(ROOT / "docs/examples/five_bar_tracking.toml")
    x0 = {"theta1": 2.0, "theta3": 1.1, "theta2": -1.2, "theta4": 1.2}
    r = pc.simulate(s, x0=x0, rtol=1e-10, atol=1e-12, points=40)
    th1, th2, th3, th4 = (r[n] for n in ("theta1", "theta2", "theta3", "theta4"))
    d, l1, l2 = 0.4, 0.3, 0.4
    gap_x = (-d / 2 + l1 * np.cos(th1) + l2 * np.cos(th1 + th2)) - (d / 2 + l1 * np.cos(th3) + l2 * np.cos(th3 + th4))
    gap_y = (l1 * np.sin(th1) + l2 * np.sin(th1 + th2)) - (l1 * np.sin(th3) + l2 * np.sin(th3 + th4))
    assert np.max(np.abs(gap_x)) < 1e-8 and np.max(np.abs(gap_y)) < 1e-8
    late = r.t > 2.0
    assert np.max(np.abs(r["y1"][late] - r["y1_ref"][late])) < 1e-6
