"""Model.derivatives, Model.inverse_dynamics and Model.inverse_dynamics_derivatives: against
Pinocchio's computeABADerivatives, rnea and computeRNEADerivatives on the UR5 and Solo12 (fixed base) of example-robot-data, against finite differences, and bad input
refused with errors naming it."""

import math
import sys

import numpy as np
import pytest

import poincare
from conftest import ROOT, require

PENDULUM = ROOT / "docs/examples/double_pendulum.toml"
PARAMS = {"m1": 1.0, "m2": 0.5, "l1": 1.0, "l2": 0.8, "g": 9.81}

MASSLESS_TIP = """<robot name="massless_tip">
  <link name="base"/>
  <link name="arm"><inertial><mass value="1"/><origin xyz="0.5 0 0"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="hand"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="wrist" type="revolute"><parent link="arm"/><child link="hand"/>
    <origin xyz="1 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
</robot>
"""


def pinocchio_robot(relative):
    """(pinocchio, the robot's path) or a skip (a failure under POINCARE_REQUIRE_PEERS=1)."""
    try:
        import pinocchio
    except ImportError:
        require("Pinocchio (pip install pin example-robot-data)")
    sys.path.insert(0, str(ROOT / "crates/multibody/tests/peers"))
    from pinocchio_urdf import robots_dir

    try:
        path = f"{robots_dir()}/{relative}"
    except RuntimeError:
        require("example-robot-data (pip install example-robot-data)")
    return pinocchio, path


def rel(a, b):
    return np.linalg.norm(np.asarray(a) - np.asarray(b)) / np.linalg.norm(b)


@pytest.mark.parametrize(
    "relative", ["ur_description/urdf/ur5_robot.urdf", "solo_description/robots/solo12.urdf"]
)
def test_derivatives_agree_with_pinocchio(relative):
    pin, path = pinocchio_robot(relative)
    robot = pin.buildModelFromUrdf(path)
    data = robot.createData()
    model = poincare.load_model(path)
    names = [str(s) for s in model.q]
    n = len(names)
    # Our coordinate k is Pinocchio's velocity index perm[k].
    perm = [robot.idx_vs[robot.getJointId(s[len("q_"):])] for s in names]
    rng = np.random.default_rng(5)
    for _ in range(3):
        q, v, tau, a = (rng.uniform(-1, 1, n) for _ in range(4))
        qp, vp, tp, ap = (np.zeros(robot.nv) for _ in range(4))
        qp = pin.neutral(robot)
        for k, i in enumerate(perm):
            qp[i], vp[i], tp[i], ap[i] = q[k], v[k], tau[k], a[k]
        dq, dv, dtau = model.derivatives(q, v, tau)
        assert dq.shape == dv.shape == dtau.shape == (n, n)
        assert dq.flags.f_contiguous
        ddq_dq, ddq_dv, minv = pin.computeABADerivatives(robot, data, qp, vp, tp)
        ix = np.ix_(perm, perm)
        assert rel(dq, ddq_dq[ix]) < 1e-8
        assert rel(dv, ddq_dv[ix]) < 1e-8
        assert rel(dtau, minv[ix]) < 1e-8
        tq, _, _ = model.derivatives(q, v, tau, tangent=True)
        assert rel(tq, dq) < 1e-14
        tau_id = model.inverse_dynamics(q, v, a)
        assert rel(tau_id, pin.rnea(robot, data, qp, vp, ap)[perm]) < 1e-8
        dtq, dtv, dta = model.inverse_dynamics_derivatives(q, v, a)
        dtau_dq, dtau_dv, dtau_da = pin.computeRNEADerivatives(robot, data, qp, vp, ap)
        assert rel(dtq, dtau_dq[ix]) < 1e-8
        assert rel(dtv, dtau_dv[ix]) < 1e-8
        m = np.triu(dtau_da) + np.triu(dtau_da, 1).T
        assert rel(dta, m[ix]) < 1e-8


def test_derivatives_agree_with_finite_differences_and_inverse_dynamics():
    model = poincare.load_model(PENDULUM)
    q, v = np.array([0.7, -1.1]), np.array([0.3, -2.0])
    dq, dv, dtau = model.derivatives(q, v, [0.0, 0.0], params=PARAMS)
    h = 1e-4

    def central(f, x):
        cols = []
        for k in range(len(x)):
            e = np.zeros(len(x))
            e[k] = h
            cols.append((f(x + e) - f(x - e)) / (2 * h))
        return np.array(cols).T

    fd = model.forward_dynamics
    np.testing.assert_allclose(dq, central(lambda x: fd(x, v, PARAMS), q), rtol=1e-7, atol=1e-8)
    np.testing.assert_allclose(dv, central(lambda x: fd(q, x, PARAMS), v), rtol=1e-7, atol=1e-8)
    m = model.evaluate(q, v, PARAMS)["M"]
    np.testing.assert_allclose(dtau, np.linalg.inv(m), rtol=1e-12)
    # τ(q, v, a) is M a + C p + F: the inverse of the forward dynamics.
    tau = np.array([0.4, -0.9])
    a = fd(q, v, PARAMS) + np.linalg.solve(m, tau)
    np.testing.assert_allclose(model.inverse_dynamics(q, v, a, params=PARAMS), tau, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(model.inverse_dynamics(q, v, [0, 0], params=PARAMS) - model.inverse_dynamics(q, v, [1, 0], params=PARAMS), -m[:, 0], rtol=1e-12)
    with pytest.raises(poincare.ModelError, match="no value for g, l1, l2, m1, m2"):
        model.derivatives(q, v, [0.0, 0.0])


def test_bad_input_is_refused_naming_it(tmp_path):
    urdf = tmp_path / "massless_tip.urdf"
    urdf.write_text(MASSLESS_TIP)
    model = poincare.load_model(urdf)
    with pytest.raises(ValueError, match="q: expected 2 values, got 3"):
        model.derivatives([0, 0, 0], [0, 0], [0, 0])
    with pytest.raises(ValueError, match="tau"):
        model.derivatives([0, 0], [0, 0], [0])
    with pytest.raises(ValueError, match="v: NaN is not a finite number"):
        model.derivatives([0, 0], [0, math.nan], [0, 0])
    with pytest.raises(ValueError, match="a: inf is not a finite number"):
        model.inverse_dynamics([0, 0], [0, 0], [math.inf, 0])
    # The hand is massless: its joint has no inertia and M is singular.
    with pytest.raises(poincare.ModelError, match="inertia matrix is singular"):
        model.derivatives([0.1, 0.2], [0, 0], [0, 0])
    # The inverse dynamics need no solve.
    assert np.all(np.isfinite(model.inverse_dynamics([0.1, 0.2], [0.3, 0.4], [1, 2])))
    ode = tmp_path / "decay.toml"
    ode.write_text('[[state]]\nname = "x"\nrhs = "-x"\ninitial = 1.0\n')
    with pytest.raises(TypeError, match="ODE model file"):
        poincare.load_model(ode).derivatives([1.0], [], [])
