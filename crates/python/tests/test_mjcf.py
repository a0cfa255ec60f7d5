"""MuJoCo models (MJCF) from Python: `load_model` reads Gymnasium's and dm_control's files (with
their includes, also when unpickled), runs start from the file's reference configuration, and
the forward dynamics equal MuJoCo's `mj_forward` with its constraints switched off."""

import os
import pickle

import numpy as np
import pytest

import poincare as pc
from conftest import require


def assets():
    try:
        import dm_control
        import gymnasium
        import mujoco  # noqa: F401
    except ImportError:
        require("MuJoCo with Gymnasium and dm_control (pip install mujoco gymnasium dm_control)")
    gym = os.path.join(os.path.dirname(gymnasium.__file__), "envs", "mujoco", "assets")
    dm = os.path.join(os.path.dirname(dm_control.__file__), "suite")
    return gym, dm


def mujoco_qacc(path, qpos, qvel, ctrl):
    import mujoco

    m = mujoco.MjModel.from_xml_path(path)
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONSTRAINT | mujoco.mjtDisableBit.mjDSBL_CLAMPCTRL
    d = mujoco.MjData(m)
    d.qpos[:], d.qvel[:], d.ctrl[:] = qpos, qvel, ctrl
    mujoco.mj_forward(m, d)
    return d.qacc.copy()


def test_hopper_starts_upright_and_falls_as_mujoco_says():
    gym, _ = assets()
    path = os.path.join(gym, "hopper.xml")
    m = pc.load_model(path)
    assert [str(q) for q in m.q] == [
        "q_rootx", "q_rootz", "q_rooty", "q_thigh_joint", "q_leg_joint", "q_foot_joint",
    ]
    assert m.simulate_table == {"initial": {"q_rootz": 1.25}}
    r = pc.simulate(m, tf=0.5, rtol=1e-10, atol=1e-12)
    # No contacts: the hopper falls freely from its drawn height.
    assert r["q_rootz"][0] == 1.25
    assert abs(r["q_rootz"][-1] - (1.25 - 9.81 * 0.5**2 / 2)) < 1e-8
    rng = np.random.default_rng(3)
    q, p = rng.uniform(-1, 1, 6), rng.normal(size=6)
    q[1] += 1.25
    u = rng.uniform(-1, 1, 3)
    inputs = {f"u_actuator{i}": v for i, v in enumerate(u)}
    pdot = m.forward_dynamics(q, p, params=inputs)
    np.testing.assert_allclose(pdot, mujoco_qacc(path, q, p, u), rtol=1e-9, atol=1e-9)


def test_a_model_with_includes_survives_pickling():
    _, dm = assets()
    m = pc.load_model(os.path.join(dm, "cartpole.xml"))
    back = pickle.loads(pickle.dumps(m))
    assert back.name == m.name and [str(q) for q in back.q] == [str(q) for q in m.q]
    q, p = [0.1, 0.3], [0.2, -0.4]
    np.testing.assert_allclose(back.forward_dynamics(q, p, params={"u_slide": 0.5}),
                               m.forward_dynamics(q, p, params={"u_slide": 0.5}))


def test_fluid_forces_are_refused_naming_the_element():
    gym, _ = assets()
    with pytest.raises(pc.ModelError, match=r"swimmer\.xml:\d+: <option>: `density` is not zero"):
        pc.load_model(os.path.join(gym, "swimmer.xml"))
