"""Pinocchio reference for the closed-loop tests (crates/multibody/tests/multibody/pinocchio_loops.rs).

The robot is read by pinocchio.buildModelFromUrdf from the same URDF file as the Rust test, and
its loops from the same loops file (TOML, read here with tomllib, independently of the Rust
reader). Each [[loops]] table becomes one RigidConstraintModel, ReferenceFrame.LOCAL:

- end `a` is joint1 and end `b` joint2: jointK = the parent joint of the link's BODY frame,
  placementK = that frame's placement in the joint frame composed with
  SE3(orientation, location) of the loop end (both in the link frame; orientation's columns are
  the end frame's axes, identity and the origin when absent);
- `point` and `planar` are CONTACT_3D (for `planar` the third row, along the plane normal, is
  zero), `weld` is CONTACT_6D; `revolute` has no counterpart and is refused.

Pinocchio's rows (c1 = placement1 on joint1) are J v = R1^T (p1' - p2') for CONTACT_3D and the twist
of body 1 minus that of body 2 at c1 in c1's axes ([linear; angular]) for CONTACT_6D, and
lambda_c is the force (and torque) on joint1's body at c1 along c1's axes:
M ddq + nle - tau = J^T lambda.

Reads one JSON request on stdin and prints one JSON answer on stdout:

  {"urdf": PATH, "loops": PATH, "gravity": [gx, gy, gz], "states": [STATE, ...]}
      STATE = {"joints": {name: [q, v, tau]}}     (every joint with a degree of freedom)
      -> {"joints": [[name, idx_v, nv], ...], "loops": [[name, rows], ...],
          "results": [{"M": rows, "ddq": [...], "lambda": [...], "J": rows, "Jt_lambda": [...],
                       "position_error": [...], "dynamics_residual": x, "iterations": n}, ...]}
      M = crba (both triangles); ddq and lambda = constraintDynamics(model, data, q, v, tau,
      models, datas, ProximalSettings(1e-14, 1e-12, 20)) after initConstraintDynamics (no
      Baumgarte terms); J = getConstraintsJacobian (after computeJointJacobians and calc),
      Jt_lambda = J^T lambda; position_error = -c1Mc2.translation (3D) or log6 of c2Mc1 (6D)
      per loop; dynamics_residual = |M ddq + nle - tau - J^T lambda|_inf. Vectors are in
      Pinocchio's velocity order, constraint rows stacked in the order of the loops file.

Errors are {"error": message}.
"""

import json
import math
import sys


def build(req):
    import numpy as np
    import pinocchio as pin
    import tomllib

    model = pin.buildModelFromUrdf(req["urdf"])
    model.gravity.linear = np.array(req["gravity"], dtype=float)
    with open(req["loops"], "rb") as f:
        spec = tomllib.load(f)
    cms = pin.StdVec_RigidConstraintModel()
    loops = []
    for loop in spec["loops"]:
        kind = loop["kind"]
        if kind in ("point", "planar"):
            ctype = pin.ContactType.CONTACT_3D
        elif kind == "weld":
            ctype = pin.ContactType.CONTACT_6D
        else:
            raise ValueError(f"loop {loop['name']}: kind {kind} has no RigidConstraintModel counterpart")
        ends = []
        for key in ("a", "b"):
            end = loop[key]
            if not model.existFrame(end["link"], pin.FrameType.BODY):
                raise ValueError(f"loop {loop['name']} end {key}: no link {end['link']}")
            frame = model.frames[model.getFrameId(end["link"], pin.FrameType.BODY)]
            rot = np.array(end.get("orientation", np.eye(3)), dtype=float)
            loc = np.array(end.get("location", [0.0, 0.0, 0.0]), dtype=float)
            ends.append((frame.parentJoint, frame.placement * pin.SE3(rot, loc)))
        (j1, p1), (j2, p2) = ends
        cms.append(pin.RigidConstraintModel(ctype, model, j1, p1, j2, p2, pin.ReferenceFrame.LOCAL))
        loops.append([loop["name"], 3 if ctype == pin.ContactType.CONTACT_3D else 6])
    return model, cms, loops


def configuration(pin, np, model, st):
    q = pin.neutral(model)
    v = np.zeros(model.nv)
    tau = np.zeros(model.nv)
    for i in range(1, model.njoints):
        name, iq, iv = model.names[i], model.idx_qs[i], model.idx_vs[i]
        if model.nvs[i] != 1:
            raise ValueError(f"joint {name}: {model.nvs[i]} velocities (only 1-dof joints are handled)")
        angle, rate, torque = st["joints"][name]
        if model.nqs[i] == 2:  # continuous joints: (cos, sin)
            q[iq:iq + 2] = [math.cos(angle), math.sin(angle)]
        else:
            q[iq] = angle
        v[iv] = rate
        tau[iv] = torque
    return q, v, tau


def dynamics(req):
    import numpy as np
    import pinocchio as pin

    model, cms, loops = build(req)
    data = model.createData()
    cds = pin.StdVec_RigidConstraintData()
    for cm in cms:
        cds.append(cm.createData())
    # A second data set for crba and the Jacobians, so that nothing constraintDynamics left in
    # `data` is read back by mistake.
    data2 = model.createData()
    cds2 = pin.StdVec_RigidConstraintData()
    for cm in cms:
        cds2.append(cm.createData())
    pin.initConstraintDynamics(model, data, cms, cds)
    joints = [[model.names[i], model.idx_vs[i], model.nvs[i]] for i in range(1, model.njoints)]
    results = []
    for st in req["states"]:
        q, v, tau = configuration(pin, np, model, st)
        prox = pin.ProximalSettings(1e-14, 1e-12, 20)
        ddq = pin.constraintDynamics(model, data, q, v, tau, cms, cds, prox).copy()
        lam = data.lambda_c.copy()
        m = pin.crba(model, data2, q)
        m = np.triu(m) + np.triu(m, 1).T
        pin.computeJointJacobians(model, data2, q)
        errors = []
        for cm, cd in zip(cms, cds2):
            cm.calc(model, data2, cd)
            if cm.type == pin.ContactType.CONTACT_3D:
                errors.extend((-cd.c1Mc2.translation).tolist())
            else:
                errors.extend(pin.log6(cd.c1Mc2.inverse()).vector.tolist())
        jac = pin.getConstraintsJacobian(model, data2, cms, cds2)
        nle = pin.nonLinearEffects(model, data2, q, v)
        residual = np.abs(m @ ddq + nle - tau - jac.T @ lam).max()
        results.append({
            "M": m.tolist(),
            "ddq": ddq.tolist(),
            "lambda": lam.tolist(),
            "J": jac.tolist(),
            "Jt_lambda": (jac.T @ lam).tolist(),
            "position_error": errors,
            "dynamics_residual": float(residual),
            "iterations": int(prox.iter),
        })
    return {"joints": joints, "loops": loops, "results": results}


def main():
    req = json.load(sys.stdin)
    try:
        text = json.dumps(dynamics(req), allow_nan=False)
    except Exception as e:  # reported to the test, which fails with it
        text = json.dumps({"error": f"{type(e).__name__}: {e}"})
    sys.stdout.write(text)


if __name__ == "__main__":
    main()
