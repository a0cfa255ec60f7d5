"""MuJoCo reference for the MJCF import tests (crates/multibody/tests/multibody/mjcf_mujoco.rs).

Reads one JSON request on stdin and prints one JSON answer on stdout.

  {"action": "locate"}
      -> {"gymnasium": DIR, "dm_control": DIR}: the folders of Gymnasium's MuJoCo assets
         (gymnasium/envs/mujoco/assets) and of dm_control's suite models (dm_control/suite).

  {"action": "dynamics", "model": PATH, "states": N, "seed": S}
      -> {"joints": [{"name", "type", "qposadr", "dofadr"}], "actuators": [name, ...],
          "qpos0": [...], "samples": [{"qpos", "qvel", "ctrl", "M", "rhs", "qacc"}, ...]}
      N random states: hinge U(-pi, pi), slide qpos0 + U(-1, 1), ball and free rotations
      uniform random unit quaternions, free positions qpos0 + U(-1, 1), qvel N(0, 1),
      ctrl U(-1, 1). Everything that is not smooth dynamics is switched off: constraints
      (contacts, limits, friction loss, equality constraints), fluid forces and gravity
      compensation. M is mj_fullM (armature included), rhs = qfrc_passive + qfrc_actuator -
      qfrc_bias (so M qacc = rhs), qacc from mj_forward. ctrl is not clamped
      (mjDSBL_CLAMPCTRL), as poincare does not clamp its inputs.

Errors are {"error": message}.
"""

import json
import os
import sys

TYPES = {0: "free", 1: "ball", 2: "slide", 3: "hinge"}


def locate():
    import dm_control
    import gymnasium

    return {
        "gymnasium": os.path.join(os.path.dirname(gymnasium.__file__), "envs", "mujoco", "assets"),
        "dm_control": os.path.join(os.path.dirname(dm_control.__file__), "suite"),
    }


def dynamics(request):
    import mujoco
    import numpy as np

    m = mujoco.MjModel.from_xml_path(request["model"])
    d = mujoco.MjData(m)
    off = mujoco.mjtDisableBit
    m.opt.disableflags |= (
        off.mjDSBL_CONSTRAINT | off.mjDSBL_CONTACT | off.mjDSBL_LIMIT | off.mjDSBL_EQUALITY
        | off.mjDSBL_FRICTIONLOSS | off.mjDSBL_CLAMPCTRL
    )
    m.opt.density = 0.0
    m.opt.viscosity = 0.0
    m.opt.wind[:] = 0.0
    m.body_gravcomp[:] = 0.0
    rng = np.random.default_rng(request["seed"])
    name = lambda kind, i: mujoco.mj_id2name(m, kind, i) or ""
    joints = [
        {
            "name": name(mujoco.mjtObj.mjOBJ_JOINT, j),
            "type": TYPES[int(m.jnt_type[j])],
            "qposadr": int(m.jnt_qposadr[j]),
            "dofadr": int(m.jnt_dofadr[j]),
        }
        for j in range(m.njnt)
    ]
    out = {
        "joints": joints,
        "actuators": [name(mujoco.mjtObj.mjOBJ_ACTUATOR, i) for i in range(m.nu)],
        "qpos0": m.qpos0.tolist(),
        "samples": [],
    }
    full = np.zeros((m.nv, m.nv))
    for _ in range(request["states"]):
        for j in range(m.njnt):
            a, t = m.jnt_qposadr[j], m.jnt_type[j]
            if t == mujoco.mjtJoint.mjJNT_FREE:
                d.qpos[a : a + 3] = m.qpos0[a : a + 3] + rng.uniform(-1, 1, 3)
                q = rng.normal(size=4)
                d.qpos[a + 3 : a + 7] = q / np.linalg.norm(q)
            elif t == mujoco.mjtJoint.mjJNT_BALL:
                q = rng.normal(size=4)
                d.qpos[a : a + 4] = q / np.linalg.norm(q)
            elif t == mujoco.mjtJoint.mjJNT_SLIDE:
                d.qpos[a] = m.qpos0[a] + rng.uniform(-1, 1)
            else:
                d.qpos[a] = rng.uniform(-np.pi, np.pi)
        d.qvel[:] = rng.normal(size=m.nv)
        d.ctrl[:] = rng.uniform(-1, 1, m.nu)
        d.act[:] = 0.0
        d.qfrc_applied[:] = 0.0
        d.xfrc_applied[:] = 0.0
        mujoco.mj_forward(m, d)
        mujoco.mj_fullM(m, d, full)
        out["samples"].append(
            {
                "qpos": d.qpos.tolist(),
                "qvel": d.qvel.tolist(),
                "ctrl": d.ctrl.tolist(),
                "M": full.tolist(),
                "rhs": (d.qfrc_passive + d.qfrc_actuator - d.qfrc_bias).tolist(),
                "qacc": d.qacc.tolist(),
            }
        )
    return out


def main():
    request = json.load(sys.stdin)
    try:
        if request["action"] == "locate":
            answer = locate()
        elif request["action"] == "dynamics":
            answer = dynamics(request)
        else:
            answer = {"error": f"unknown action {request['action']}"}
    except Exception as e:  # the test prints it
        answer = {"error": f"{type(e).__name__}: {e}"}
    json.dump(answer, sys.stdout)


if __name__ == "__main__":
    main()
