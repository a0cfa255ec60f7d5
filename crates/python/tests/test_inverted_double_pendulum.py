"""docs/examples/inverted_double_pendulum_lqr.py: LQR on Gymnasium's inverted double pendulum
(an MJCF file read as a control system), simulated by poincare and by MuJoCo's mj_step."""

import importlib.util
import json

import numpy as np

from conftest import ROOT, require, run_cli

EXAMPLE = ROOT / "docs/examples/inverted_double_pendulum_lqr.py"


def example():
    try:
        import gymnasium  # noqa: F401
        import matplotlib  # noqa: F401
        import mujoco  # noqa: F401
    except ImportError:
        require("MuJoCo, Gymnasium and matplotlib (pip install mujoco gymnasium matplotlib)")
    spec = importlib.util.spec_from_file_location("inverted_double_pendulum_lqr", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_lqr_balances_and_mujoco_agrees(tmp_path):
    png = tmp_path / "idp.png"
    r = example().main(["--tf", "4", "--plot", str(png)])
    assert png.stat().st_size > 10_000
    names = r["names"]
    assert names == ["q_slider", "q_hinge", "q_hinge2", "p_slider", "p_hinge", "p_hinge2"]
    # The upright equilibrium is tilted by Gymnasium's 1e-5 m/s² gravity along x.
    assert abs(r["x_star"][1] + 1e-5 / 9.81) < 1e-8 and abs(r["u_star"]) < 1e-6
    assert (r["poles"].real < 0).all() and np.isclose(r["poles"].real.max(), -2.49, atol=0.01)
    # The nonlinear closed loop from a 0.1 rad tilt is back upright after 4 s, the law within
    # the actuator's ctrlrange of ±1.
    assert (r["final_angles"] < 1e-3).all(), r["final_angles"]
    assert r["max_u"] < 1.0
    # The open loop falls.
    assert r["open_loop_max_angle"] > 1.0
    # The law set at every RK4 stage (mjcb_control): both programs integrate the same
    # continuous-time loop, so the difference is RK4's error at dt = 1e-3 plus poincare's
    # (rtol 1e-10), measured 8.6e-10 in the angles and 3.9e-8 in the velocities, falling 16-fold
    # when dt halves. 1e-6 leaves a margin of 25 while a 0.1 % change of the second pole's
    # mass moves the trajectory by 1.5e-4 and leaving out the 1e-5 m/s² of gravity along x by 8e-6.
    assert r["dt"] == 1e-3
    assert (r["max_diff"] < 1e-6).all(), r["max_diff"]
    # The law held over each mj_step, as an agent acts: the difference is the O(dt) of sampling
    # (measured 5.1e-4 rad at dt = 1e-3, 5.1e-5 at 1e-4).
    assert (r["max_diff_step"][:3] < 2e-3).all(), r["max_diff_step"]
    assert (r["max_diff_step"][:3] > 1e-5).any()


def test_the_printed_command_runs_the_same_loop(tmp_path):
    r = example().main(["--tf", "2", "--plot", ""])
    out = tmp_path / "run.json"
    run_cli(*r["command"][1:], "--out", out)
    got = json.loads(out.read_text())
    assert got["names"][:6] == r["names"] and got["names"][6] == "u_slide"
    final = [got["states"][n][-1] for n in r["names"]]
    assert got["t"][-1] == r["t"][-1] == 2.0
    np.testing.assert_allclose(final, r["poincare"]["x"][-1], rtol=0, atol=1e-8)
    np.testing.assert_allclose(got["states"]["u_slide"][-1], r["poincare"]["u"][-1], rtol=0, atol=1e-8)
