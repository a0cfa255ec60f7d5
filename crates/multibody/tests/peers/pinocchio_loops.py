"""Pinocchio reference for the closed-loop tests (crates/multibody/tests/multibody/pinocchio_loops.rs).

The robot is read by pinocchio.buildModelFromUrdf from the same URDF file as the Rust test, and
its loops from the same loops file (TOML, read here with tomllib, independently of the Rust
reader). Each [[loops]] table becomes one RigidConstraintModel, ReferenceFrame.LOCAL:

- end `a` is joint1 and end `b` joint2: jointK = the parent joint of the link's BODY frame,
  placementK = that frame's placement in the joint frame composed with
  SE3(orientation, location) of the loop end (both in the link frame; orientation's columns are
  the end frame's axes, identity and the origin when absent);
- `point` and `planar` are CONTACT_3D (for `planar` the third row, along the plane normal, is
  zero), `weld` is CONTACT_6D; `revolute` has no counterpart: it is a CONTACT_6D too, of
  which only the rows 0 ... 4 (the three linear rows and the angular x and y rows, about the
  axes of frame a, whose z axis is the hinge) are used, and constraintDynamics, which would
  enforce all six, is not run for a mechanism with one.

Pinocchio's rows (c1 = placement1 on joint1) are J v = R1^T (p1' - p2') for CONTACT_3D and the twist
of body 1 minus that of body 2 at c1 in c1's axes ([linear; angular]) for CONTACT_6D, and
lambda_c is the force (and torque) on joint1's body at c1 along c1's axes:
M ddq + nle - tau = J^T lambda. The acceleration-level constraint is J ddq + gamma = 0, with
gamma the constraint's acceleration drift that constraintDynamics computes (the relative
acceleration of the contact at ddq = 0: contact1_acceleration_drift -
contact2_acceleration_drift of its RigidConstraintData, linear parts for CONTACT_3D; for
CONTACT_6D it includes (J v) x (c1Mc2 v2), so that J ddq + gamma = d/dt (J v)).

Reads one JSON request on stdin and prints one JSON answer on stdout:

  {"urdf": PATH, "loops": PATH, "gravity": [gx, gy, gz], "states": [STATE, ...]}
      STATE = {"joints": {name: [q, v, tau]}}     (every joint with a degree of freedom)
      -> {"joints": [[name, idx_v, nv], ...], "loops": [[name, rows, kind, used], ...],
          "results": [{"M": rows, "J": rows, "gamma": [...], "position_error": [...],
                       "layout_error": x, "cd": SOLUTION or null, "kkt": SOLUTION}, ...]}
      SOLUTION = {"ddq": [...], "lambda": [...], "Jt_lambda": [...], "dynamics_residual": x,
                  "iterations": n}
      M = crba (both triangles); J = getConstraintsJacobian (after computeJointJacobians and
      calc), all rows of every loop; gamma = the drift above, per row of J; used = the rows of
      the loop the KKT solve keeps (point [0, 1, 2], planar [0, 1], weld [0 ... 5], revolute
      [0 ... 4]); position_error = -c1Mc2.translation (3D) or log6 of c2Mc1 (6D) on the used
      rows; layout_error = the largest difference of a CONTACT_6D J from
      R1^T [(J1_lin - p1 x J1_ang) - (J2_lin - p1 x J2_ang); J1_ang - J2_ang] built from the
      joints' WORLD Jacobians (0 without one): its rows 0 ... 2 are linear, 3 ... 5 angular.
      "cd": ddq and lambda = constraintDynamics(model, data, q, v, tau, models, datas,
      ProximalSettings(1e-14, 1e-12, 20)) after initConstraintDynamics (no Baumgarte terms),
      null for a mechanism with a revolute loop. "kkt": the solve written here,
      [M -Js^T; Js 0] [ddq; lambda_s] = [tau - nle; -gamma_s] with Js, gamma_s the used rows
      (lambda is 0 on the others; iterations 0). Jt_lambda = J^T lambda; dynamics_residual =
      |M ddq + nle - tau - J^T lambda|_inf. Vectors are in Pinocchio's velocity order,
      constraint rows stacked in the order of the loops file.

Errors are {"error": message}.
"""

import json
import math
import sys

USED = {"point": [0, 1, 2], "planar": [0, 1], "weld": [0, 1, 2, 3, 4, 5], "revolute": [0, 1, 2, 3, 4]}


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
        elif kind in ("weld", "revolute"):
            ctype = pin.ContactType.CONTACT_6D
        else:
            raise ValueError(f"loop {loop['name']}: unknown kind {kind}")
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
        loops.append([loop["name"], 3 if ctype == pin.ContactType.CONTACT_3D else 6, kind, USED[kind]])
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


def layout_error(pin, np, model, data, cm, cd, jac):
    """How far a CONTACT_6D Jacobian is from [linear; angular] rows built from WORLD Jacobians."""
    r1, p1 = cd.oMc1.rotation, cd.oMc1.translation

    def at_c1(j):  # the twist of joint j's body at the point c1, linear rows over angular rows
        if j == 0:
            return np.zeros((6, model.nv))
        w = pin.getJointJacobian(model, data, j, pin.ReferenceFrame.WORLD)
        lin, ang = w[:3], w[3:]
        return np.vstack([lin - np.cross(p1, ang.T).T, ang])

    d = at_c1(cm.joint1_id) - at_c1(cm.joint2_id)
    mine = np.vstack([r1.T @ d[:3], r1.T @ d[3:]])
    return float(np.abs(mine - jac).max())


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
    offsets = np.cumsum([0] + [l[1] for l in loops])
    used = [int(offsets[k]) + r for k, l in enumerate(loops) for r in l[3]]
    run_cd = all(l[2] != "revolute" for l in loops)
    results = []
    for st in req["states"]:
        q, v, tau = configuration(pin, np, model, st)
        # constraintDynamics also computes the drifts gamma (before its solve, at ddq = 0).
        prox = pin.ProximalSettings(1e-14, 1e-12, 20)
        ddq = pin.constraintDynamics(model, data, q, v, tau, cms, cds, prox).copy()
        lam = data.lambda_c.copy()
        gamma = []
        for cm, cd in zip(cms, cds):
            drift = cd.contact1_acceleration_drift - cd.contact2_acceleration_drift
            gamma.extend(drift.linear.tolist() if cm.type == pin.ContactType.CONTACT_3D else drift.vector.tolist())
        gamma = np.array(gamma)
        m = pin.crba(model, data2, q)
        m = np.triu(m) + np.triu(m, 1).T
        pin.computeJointJacobians(model, data2, q)
        errors = []
        layout = 0.0
        for cm, cd, l in zip(cms, cds2, loops):
            cm.calc(model, data2, cd)
            if cm.type == pin.ContactType.CONTACT_3D:
                e = -cd.c1Mc2.translation
            else:
                e = pin.log6(cd.c1Mc2.inverse()).vector
                layout = max(layout, layout_error(pin, np, model, data2, cm, cd,
                                                  pin.getConstraintJacobian(model, data2, cm, cd)))
            errors.extend(e[l[3]].tolist())
        jac = pin.getConstraintsJacobian(model, data2, cms, cds2)
        nle = pin.nonLinearEffects(model, data2, q, v)

        def solution(ddq, lam, iterations):
            return {
                "ddq": ddq.tolist(),
                "lambda": lam.tolist(),
                "Jt_lambda": (jac.T @ lam).tolist(),
                "dynamics_residual": float(np.abs(m @ ddq + nle - tau - jac.T @ lam).max()),
                "iterations": iterations,
            }

        # The KKT solve on the used rows.
        js, nc = jac[used], len(used)
        kkt = np.block([[m, -js.T], [js, np.zeros((nc, nc))]])
        z = np.linalg.solve(kkt, np.concatenate([tau - nle, -gamma[used]]))
        lam_kkt = np.zeros(jac.shape[0])
        lam_kkt[used] = z[model.nv:]
        results.append({
            "M": m.tolist(),
            "J": jac.tolist(),
            "gamma": gamma.tolist(),
            "position_error": errors,
            "layout_error": layout,
            "cd": solution(ddq, lam, int(prox.iter)) if run_cd else None,
            "kkt": solution(z[:model.nv], lam_kkt, 0),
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
