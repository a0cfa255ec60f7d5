"""Pinocchio reference for the MJCF closed-loop tests (crates/multibody/tests/multibody/mjcf_loops.rs).

The robot and its loops are read by pinocchio.buildModelAndLegacyConstraintsFromMJCF from the
same MJCF file as the Rust test: each <equality><connect> becomes a RigidConstraintModel of type
CONTACT_3D, each <weld> one of type CONTACT_6D, both ReferenceFrame.LOCAL, with joint1 the joint
of body1 and joint2 that of body2 (0, the universe, for the world or a body fixed to it), placed
so that the two frames coincide in the file's configuration qpos0 (connect: the anchor in body1's
axes; weld: the anchor on body2 in body2's axes, or relpose on body1). The gravity is the file's
<option gravity> (Pinocchio's reader does not read it; read here with ElementTree), and the
generalized forces are those of the file's <motor> actuators, gear * ctrl on their joint (read
here too; the test gives ctrl by actuator name).

Pinocchio's rows (c1 = joint1_placement on joint1) are J v = R1^T (p1' - p2') for CONTACT_3D and
the twist of body 1 minus that of body 2 at c1 along c1's axes ([linear; angular]) for
CONTACT_6D; lambda_c is the force (and torque) on joint1's body at c1 along c1's axes:
M ddq + nle - tau = J^T lambda. The acceleration-level constraint is J ddq + gamma = 0, with gamma
the acceleration drift constraintDynamics computes (contact1_acceleration_drift -
contact2_acceleration_drift of its RigidConstraintData, linear parts for CONTACT_3D).

Reads one JSON request on stdin and prints one JSON answer on stdout:

  {"mjcf": PATH, "states": [STATE, ...]}
      STATE = {"joints": {name: [q, v]}, "ctrl": {actuator name: u}}   (every joint)
      -> {"joints": [[name, idx_v, nv], ...], "gravity": [gx, gy, gz],
          "constraints": [[type, joint1 name, joint2 name], ...],     type "3D" or "6D"
          "results": [{"M": rows, "J": rows, "gamma": [...], "tau": [...],
                       "position_error": [...], "cd": SOLUTION, "kkt": SOLUTION}, ...]}
      SOLUTION = {"ddq": [...], "lambda": [...], "Jt_lambda": [...], "dynamics_residual": x,
                  "constraint_residual": x, "iterations": n, "relative_residual": x}
      M = crba (both triangles, with the armature); J = getConstraintsJacobian (after
      computeJointJacobians and calc), all rows of every constraint in Pinocchio's order;
      position_error = -c1Mc2.translation (3D) or log6 of c2Mc1 (6D) per row of J.
      "cd": ddq and lambda = constraintDynamics(model, data, q, v, tau, models, datas,
      ProximalSettings(1e-14, 1e-12, 20)) after initConstraintDynamics (no Baumgarte terms), with
      the solver's iteration count and its relative residual (the change of lambda in the last
      iteration, its stopping test). "kkt": the minimum-norm least-squares solution of
      [M -J^T; J 0] [ddq; lambda] = [tau - nle; -gamma] over all rows (numpy.linalg.lstsq; a row
      of J that vanishes, as the row across the plane of a planar mechanism's connect does, gets
      lambda = 0; iterations 0, relative residual 0). Jt_lambda = J^T lambda;
      dynamics_residual = |M ddq + nle - tau - J^T lambda|_inf, constraint_residual =
      |J ddq + gamma|_inf. Vectors are in Pinocchio's velocity order.

Errors are {"error": message}.
"""

import json
import math
import sys
import xml.etree.ElementTree as ET


def file_data(path):
    """The gravity and the motors (name, joint, gear) of the MJCF file."""
    root = ET.parse(path).getroot()
    gravity = [0.0, 0.0, -9.81]
    for opt in root.iter("option"):
        if "gravity" in opt.attrib:
            gravity = [float(x) for x in opt.attrib["gravity"].split()]
    motors = []
    for section in root.iter("actuator"):
        for i, el in enumerate(section):
            if el.tag != "motor":
                raise ValueError(f"actuator <{el.tag}>: only <motor> is read here")
            gear = float(el.attrib.get("gear", "1").split()[0])
            motors.append((el.attrib.get("name", f"actuator{i}"), el.attrib["joint"], gear))
    return gravity, motors


def configuration(np, pin, model, motors, st):
    q = pin.neutral(model)
    v = np.zeros(model.nv)
    tau = np.zeros(model.nv)
    for i in range(1, model.njoints):
        name, iq, iv = model.names[i], model.idx_qs[i], model.idx_vs[i]
        if model.nvs[i] != 1:
            raise ValueError(f"joint {name}: {model.nvs[i]} velocities (only 1-dof joints are handled)")
        angle, rate = st["joints"][name]
        if model.nqs[i] == 2:  # unbounded revolutes: (cos, sin)
            q[iq:iq + 2] = [math.cos(angle), math.sin(angle)]
        else:
            q[iq] = angle
        v[iv] = rate
    for name, joint, gear in motors:
        tau[model.idx_vs[model.getJointId(joint)]] += gear * st["ctrl"][name]
    return q, v, tau


def dynamics(req):
    import numpy as np
    import pinocchio as pin

    gravity, motors = file_data(req["mjcf"])
    model, cms = pin.buildModelAndLegacyConstraintsFromMJCF(req["mjcf"])
    model.gravity.linear = np.array(gravity, dtype=float)
    for cm in cms:
        if cm.reference_frame != pin.ReferenceFrame.LOCAL:
            raise ValueError(f"constraint frame {cm.reference_frame}, LOCAL expected")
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
    joints = [[model.names[i], int(model.idx_vs[i]), int(model.nvs[i])] for i in range(1, model.njoints)]
    kinds = []
    for cm in cms:
        if cm.type == pin.ContactType.CONTACT_3D:
            kinds.append("3D")
        elif cm.type == pin.ContactType.CONTACT_6D:
            kinds.append("6D")
        else:
            raise ValueError(f"constraint type {cm.type}")
    constraints = [[k, model.names[cm.joint1_id], model.names[cm.joint2_id]] for k, cm in zip(kinds, cms)]
    results = []
    for st in req["states"]:
        q, v, tau = configuration(np, pin, model, motors, st)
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
        for cm, cd in zip(cms, cds2):
            cm.calc(model, data2, cd)
            if cm.type == pin.ContactType.CONTACT_3D:
                errors.extend((-cd.c1Mc2.translation).tolist())
            else:
                errors.extend(pin.log6(cd.c1Mc2.inverse()).vector.tolist())
        jac = pin.getConstraintsJacobian(model, data2, cms, cds2)
        nle = pin.nonLinearEffects(model, data2, q, v)

        def solution(ddq, lam, iterations, relative):
            return {
                "ddq": ddq.tolist(),
                "lambda": lam.tolist(),
                "Jt_lambda": (jac.T @ lam).tolist(),
                "dynamics_residual": float(np.abs(m @ ddq + nle - tau - jac.T @ lam).max()),
                "constraint_residual": float(np.abs(jac @ ddq + gamma).max()),
                "iterations": iterations,
                "relative_residual": relative,
            }

        nc = jac.shape[0]
        kkt = np.block([[m, -jac.T], [jac, np.zeros((nc, nc))]])
        rhs = np.concatenate([tau - nle, -gamma])
        z = np.linalg.lstsq(kkt, rhs, rcond=1e-12)[0]
        results.append({
            "M": m.tolist(),
            "J": jac.tolist(),
            "gamma": gamma.tolist(),
            "tau": tau.tolist(),
            "position_error": errors,
            "cd": solution(ddq, lam, int(prox.iter), float(prox.relative_residual)),
            "kkt": solution(z[:model.nv], z[model.nv:], 0, 0.0),
        })
    return {"joints": joints, "gravity": gravity, "constraints": constraints, "results": results}


def main():
    req = json.load(sys.stdin)
    try:
        text = json.dumps(dynamics(req), allow_nan=False)
    except Exception as e:  # reported to the test, which fails with it
        text = json.dumps({"error": f"{type(e).__name__}: {e}"})
    sys.stdout.write(text)


if __name__ == "__main__":
    main()
