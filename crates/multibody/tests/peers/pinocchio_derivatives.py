"""Pinocchio reference for the derivatives tests (crates/multibody/tests/multibody/derivatives_pinocchio.rs).

Reads one JSON request on stdin and prints one JSON answer on stdout.

  {"urdf": PATH, "floating": bool, "states": [STATE, ...]}
      STATE = {"joints": {name: [q, v, tau, a]},
               "base": {"xyz": [3], "yaw_pitch_roll": [3], "v_body": [3], "w_body": [3],
                        "f_body": [3], "t_body": [3], "a_lin": [3], "a_ang": [3]}}
               ("base" only with "floating"; forces and accelerations in the root link's frame)
      -> {"joints": [[name, idx_v, nv], ...],
          "results": [{"aba": [...], "ddq_dq": rows, "ddq_dv": rows, "ddq_dtau": rows,
                       "rnea": [...], "dtau_dq": rows, "dtau_dv": rows, "dtau_da": rows}, ...]}
      aba and its derivatives computeABADerivatives(q, v, tau); rnea(q, v, a) and its
      derivatives computeRNEADerivatives(q, v, a); every matrix in Pinocchio's velocity
      order, both triangles of the symmetric ones. Derivatives in q are Pinocchio's: in the
      tangent space at q, a free flyer displaced by integrate(q, dq) (a twist in its own frame).

Errors are {"error": message}.
"""

import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pinocchio_urdf import rotation  # noqa: E402


def symmetric(m):
    import numpy as np

    return np.triu(m) + np.triu(m, 1).T


def derivatives(req):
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
        a = np.zeros(model.nv)
        for i in range(1, model.njoints):
            name, iq, iv = model.names[i], model.idx_qs[i], model.idx_vs[i]
            if model.nvs[i] == 6:
                b = st["base"]
                quat = pin.Quaternion(rotation(*b["yaw_pitch_roll"]))
                q[iq:iq + 3] = b["xyz"]
                q[iq + 3:iq + 7] = quat.coeffs()
                v[iv:iv + 3] = b["v_body"]
                v[iv + 3:iv + 6] = b["w_body"]
                tau[iv:iv + 3] = b["f_body"]
                tau[iv + 3:iv + 6] = b["t_body"]
                a[iv:iv + 3] = b["a_lin"]
                a[iv + 3:iv + 6] = b["a_ang"]
                continue
            angle, rate, torque, acc = st["joints"][name]
            if model.nqs[i] == 2:  # continuous joints: (cos, sin)
                q[iq:iq + 2] = [math.cos(angle), math.sin(angle)]
            else:
                q[iq] = angle
            v[iv] = rate
            tau[iv] = torque
            a[iv] = acc
        ddq_dq, ddq_dv, ddq_dtau = pin.computeABADerivatives(model, data, q, v, tau)
        aba = pin.aba(model, data, q, v, tau)
        dtau_dq, dtau_dv, dtau_da = pin.computeRNEADerivatives(model, data, q, v, a)
        rnea = pin.rnea(model, data, q, v, a)
        results.append({
            "aba": aba.tolist(),
            "ddq_dq": np.array(ddq_dq).tolist(),
            "ddq_dv": np.array(ddq_dv).tolist(),
            "ddq_dtau": symmetric(np.array(ddq_dtau)).tolist(),
            "rnea": rnea.tolist(),
            "dtau_dq": np.array(dtau_dq).tolist(),
            "dtau_dv": np.array(dtau_dv).tolist(),
            "dtau_da": symmetric(np.array(dtau_da)).tolist(),
        })
    return {"joints": joints, "results": results}


def main():
    req = json.load(sys.stdin)
    try:
        text = json.dumps(derivatives(req), allow_nan=False)
    except Exception as e:  # reported to the test, which fails with it
        text = json.dumps({"error": f"{type(e).__name__}: {e}"})
    sys.stdout.write(text)


if __name__ == "__main__":
    main()
