"""Pinocchio reference for the URDF import tests (crates/multibody/tests/urdf.rs).

Reads one JSON request on stdin and prints one JSON answer on stdout.

  {"action": "locate", "files": ["ur_description/urdf/ur5_robot.urdf", ...]}
      -> {"paths": [absolute path, ...]}: the files of example-robot-data's robots folder.

  {"action": "dynamics", "urdf": PATH, "floating": bool, "states": [STATE, ...]}
      STATE = {"joints": {name: [q, v, tau]}, "base": {"xyz": [3], "yaw_pitch_roll": [3],
               "v_body": [3], "w_body": [3]}}   ("base" only with "floating")
      -> {"joints": [[name, idx_v, nv], ...],
          "results": [{"M": rows, "bias": [...], "gravity": [...], "aba": [...]}, ...]}
      M = crba (both triangles), bias = rnea(q, v, 0), gravity = computeGeneralizedGravity(q),
      aba = aba(q, v, tau), all in Pinocchio's velocity order. The floating base is
      JointModelFreeFlyer: q = (x, y, z, quaternion x, y, z, w), v = (linear; angular) in the
      root link's frame. Mimic joints are independent joints (buildModelFromUrdf's default).

Errors are {"error": message}.
"""

import json
import math
import os
import sys


def robots_dir():
    """example-robot-data's robots folder, found without assuming this machine's layout."""
    try:
        import example_robot_data

        return os.path.dirname(os.path.dirname(os.path.dirname(example_robot_data.getModelPath("ur5_robot.urdf"))))
    except Exception:
        pass
    candidates = []
    try:
        from importlib import metadata

        dist = metadata.distribution("example-robot-data")
        candidates.append(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")))
    except Exception:
        pass
    try:
        import cmeel

        candidates.append(os.path.join(os.path.dirname(os.path.dirname(cmeel.__file__)), "cmeel.prefix", "share",
                                       "example-robot-data", "robots"))
    except Exception:
        pass
    import pinocchio

    # pinocchio lives in PREFIX/lib/pythonX.Y/site-packages/pinocchio.
    prefix = os.path.abspath(os.path.join(os.path.dirname(pinocchio.__file__), "..", "..", "..", ".."))
    candidates.append(os.path.join(prefix, "share", "example-robot-data", "robots"))
    for c in candidates:
        if os.path.isdir(c):
            return c
    raise RuntimeError("example-robot-data not found (pip install example-robot-data)")


def rotation(yaw, pitch, roll):
    """Rz(yaw) Ry(pitch) Rx(roll)."""
    import numpy as np

    cy, sy = math.cos(yaw), math.sin(yaw)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cr, sr = math.cos(roll), math.sin(roll)
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


def dynamics(req):
    import numpy as np
    import pinocchio as pin

    if req["floating"]:
        model = pin.buildModelFromUrdf(req["urdf"], pin.JointModelFreeFlyer())
    else:
        model = pin.buildModelFromUrdf(req["urdf"])
    data = model.createData()
    joints = [[model.names[i], model.idx_vs[i], model.nvs[i]] for i in range(1, model.njoints)]
    results = []
    for st in req["states"]:
        q = pin.neutral(model)
        v = np.zeros(model.nv)
        tau = np.zeros(model.nv)
        for i in range(1, model.njoints):
            name, iq, iv = model.names[i], model.idx_qs[i], model.idx_vs[i]
            if model.nvs[i] == 6:
                b = st["base"]
                r = rotation(*b["yaw_pitch_roll"])
                quat = pin.Quaternion(r)
                q[iq:iq + 3] = b["xyz"]
                q[iq + 3:iq + 7] = quat.coeffs()
                v[iv:iv + 3] = b["v_body"]
                v[iv + 3:iv + 6] = b["w_body"]
                continue
            angle, rate, torque = st["joints"][name]
            if model.nqs[i] == 2:  # continuous joints: (cos, sin)
                q[iq:iq + 2] = [math.cos(angle), math.sin(angle)]
            else:
                q[iq] = angle
            v[iv] = rate
            tau[iv] = torque
        m = pin.crba(model, data, q)
        m = np.triu(m) + np.triu(m, 1).T
        bias = pin.rnea(model, data, q, v, np.zeros(model.nv))
        grav = pin.computeGeneralizedGravity(model, data, q)
        acc = pin.aba(model, data, q, v, tau)
        results.append({"M": m.tolist(), "bias": bias.tolist(), "gravity": grav.tolist(), "aba": acc.tolist()})
    return {"joints": joints, "results": results}


def main():
    req = json.load(sys.stdin)
    try:
        if req["action"] == "locate":
            d = robots_dir()
            out = {"paths": [os.path.join(d, f) for f in req["files"]]}
        else:
            out = dynamics(req)
        text = json.dumps(out, allow_nan=False)
    except Exception as e:  # reported to the test, which fails with it
        text = json.dumps({"error": f"{type(e).__name__}: {e}"})
    sys.stdout.write(text)


if __name__ == "__main__":
    main()
