"""Pinocchio reference for the SDF import tests (crates/multibody/tests/multibody/sdf.rs).

This pip build of Pinocchio cannot read SDF (pinocchio.WITH_SDFORMAT is False), so the model
is built here by hand from the SDF, with xml.etree, independently of the Rust reader:

- SDF 1.5/1.6 poses: a link's <pose> is its frame in the model frame, a joint's <pose> its frame
  in the child link frame, <axis><xyz> is in the joint frame; "x y z roll pitch yaw" with
  R = Rz(yaw) Ry(pitch) Rx(roll). <inertial><pose> is the com frame in the link frame and
  <inertia> is about the com in that frame's axes.
- The spanning tree is breadth-first from the root link (the one link that is no joint's
  child), joints in file order; a joint whose child is already reached closes a loop. The tree
  is then added to the Pinocchio model depth-first (crba needs every subtree's velocities to
  be contiguous, which breadth-first joint ids do not give). Tree joints: revolute / continuous (JointModelRevoluteUnaligned), prismatic
  (JointModelPrismaticUnaligned), fixed (the child's inertia is appended to the parent's joint).
- Pinocchio's universe is the root link's frame (the Rust base frame), so gravity (0, 0, -9.81)
  is in that frame.
- A ball loop joint is a RigidConstraintModel(CONTACT_3D, joint1 = the parent link's joint,
  placement1 = the joint frame on it, joint2 = the child link's joint, placement2 = the joint
  frame on it, LOCAL): J v = R1^T (p1' - p2').

Reads one JSON request on stdin and prints one JSON answer on stdout:

  {"action": "dynamics", "sdf": PATH, "states": [{"joints": {name: [q, v]}}, ...]}
      -> {"joints": [[name, idx_v], ...], "loops": [name, ...],
          "results": [{"M": rows, "bias": [...], "J": rows}, ...]}
      M = crba (both triangles), bias = rnea(q, v, 0), J = getConstraintsJacobian (3 rows per
      loop, in the order of "loops"), all in Pinocchio's velocity order.

  {"action": "constrained", "sdf": PATH,
   "states": [{"joints": {name: [q, v, tau]}, "dropped": [[loop, axis], ...]}, ...]}
      -> {"joints": [[name, idx_v], ...], "loops": [name, ...],
          "results": [{"J": rows, "gamma": [...], "position_error": [...],
                       "velocity_error": [...], "solutions": {NAME: SOLUTION, ...}}, ...]}
      SOLUTION = {"ddq": [...], "lambda": [...], "Jt_lambda": [...], "dynamics_residual": x,
                  "iterations": n}
      Solutions: "prox(1e-12)" and "prox(1e-8)" = constraintDynamics(model, data, q, v, tau,
      constraints, datas, ProximalSettings(1e-14, mu, 20)) after initConstraintDynamics (no
      Baumgarte terms) with mu = 1e-12 and 1e-8; "kkt" = the KKT solve written here,
      [M -Js^T; Js 0] [ddq; lambda_s] = [tau - nle; -gamma_s] on the rows of J not listed in
      "dropped" (loop = the SDF joint name with every character but letters, digits and `_`
      made `_`, axis 0, 1, 2 for x, y, z), lambda 0 on the dropped rows, iterations 0.
      gamma = the loops' acceleration drift that constraintDynamics computes
      (contact1_acceleration_drift - contact2_acceleration_drift, linear parts: the relative
      classical acceleration of the two points at ddq = 0, in c1's axes), so that
      J ddq + gamma = 0; Jt_lambda = J^T lambda; position_error = -c1Mc2.translation and
      velocity_error = J v per loop; dynamics_residual = |M ddq + nle - tau - J^T lambda|_inf.
      A row that depends on the others only nearly (the right plantar loop of Cassie's file is
      not quite planar) is enforced by the proximal iterations in part, the more so the smaller
      mu and the more iterations: the solutions then differ by that much.

Errors are {"error": message}.
"""

import json
import sys
import xml.etree.ElementTree as ET
from collections import deque


def pose(pin, np, elem):
    """The SE3 of an optional <pose> child of elem (identity when absent or empty)."""
    text = elem.findtext("pose") if elem is not None else None
    v = [float(s) for s in (text or "").split()] or [0.0] * 6
    return pin.SE3(pin.rpy.rpyToMatrix(v[3], v[4], v[5]), np.array(v[:3]))


def read(pin, np, path):
    root = ET.parse(path).getroot()
    if root.tag != "sdf" or root.get("version") not in ("1.5", "1.6"):
        raise ValueError(f"not an SDF 1.5/1.6 file: <{root.tag} version={root.get('version')}>")
    model = root.find("model")
    links, joints = {}, []
    for link in model.findall("link"):
        inertial = link.find("inertial")
        if inertial is None:
            y = pin.Inertia(1.0, np.zeros(3), np.eye(3))
        else:
            i = inertial.find("inertia")

            def get(tag, default):
                return float(i.findtext(tag, str(default))) if i is not None else default

            ic = np.array([[get("ixx", 1), get("ixy", 0), get("ixz", 0)],
                           [get("ixy", 0), get("iyy", 1), get("iyz", 0)],
                           [get("ixz", 0), get("iyz", 0), get("izz", 1)]])
            com = pose(pin, np, inertial)
            r = com.rotation
            y = pin.Inertia(float(inertial.findtext("mass", "1")), com.translation, r @ ic @ r.T)
        links[link.get("name")] = {"X": pose(pin, np, link), "Y": y}
    for j in model.findall("joint"):
        axis = j.find("axis")
        xyz = np.array([0.0, 0.0, 1.0])
        if axis is not None:
            if axis.findtext("use_parent_model_frame", "0").strip() in ("1", "true"):
                raise ValueError("use_parent_model_frame is not handled")
            if axis.find("xyz") is not None:
                xyz = np.array([float(s) for s in axis.findtext("xyz").split()])
        joints.append({"name": j.get("name"), "type": j.get("type"), "parent": j.findtext("parent").strip(),
                       "child": j.findtext("child").strip(), "X_CJ": pose(pin, np, j),
                       "axis": xyz / np.linalg.norm(xyz)})
    return links, joints


def build(pin, np, path):
    links, joints = read(pin, np, path)
    children = {name: [] for name in links}
    is_child = set()
    for j in joints:
        children[j["parent"]].append(j)
        is_child.add(j["child"])
    roots = [name for name in links if name not in is_child]
    if len(roots) != 1:
        raise ValueError(f"root links: {roots}")
    root = roots[0]
    # Everything in the root link's frame, which is Pinocchio's universe.
    to_root = links[root]["X"].inverse()
    for v in links.values():
        v["X"] = to_root * v["X"]
    # The spanning tree breadth-first; the loop joints are those whose child is already reached.
    reached, queue, tree, loops = {root}, deque([root]), {name: [] for name in links}, []
    while queue:
        parent = queue.popleft()
        for j in children[parent]:
            if j["child"] in reached:
                loops.append(j)
            else:
                reached.add(j["child"])
                queue.append(j["child"])
                tree[parent].append(j)
    model = pin.Model()
    # Per link: its joint and its frame in that joint's frame; per joint: its frame at q = 0.
    link_joint, link_in_joint, joint_frame = {root: 0}, {root: links[root]["X"]}, {0: pin.SE3.Identity()}
    model.appendBodyToJoint(0, links[root]["Y"], link_in_joint[root])
    # Joints are added depth-first (Pinocchio's crba needs each subtree's velocities contiguous).
    stack = list(reversed(tree[root]))
    while stack:
        j = stack.pop()
        parent, c = j["parent"], j["child"]
        pj = link_joint[parent]
        x_mj = links[c]["X"] * j["X_CJ"]
        if j["type"] == "fixed":
            link_joint[c], link_in_joint[c] = pj, joint_frame[pj].inverse() * links[c]["X"]
        else:
            if j["type"] in ("revolute", "continuous"):
                jm = pin.JointModelRevoluteUnaligned(j["axis"])
            elif j["type"] == "prismatic":
                jm = pin.JointModelPrismaticUnaligned(j["axis"])
            else:
                raise ValueError(f"tree joint {j['name']} of type {j['type']}")
            jid = model.addJoint(pj, jm, joint_frame[pj].inverse() * x_mj, j["name"])
            joint_frame[jid] = x_mj
            link_joint[c], link_in_joint[c] = jid, j["X_CJ"].inverse()
        model.appendBodyToJoint(link_joint[c], links[c]["Y"], link_in_joint[c])
        stack.extend(reversed(tree[c]))
    if reached != set(links):
        raise ValueError(f"links not reached: {set(links) - reached}")
    constraints = []
    for j in loops:
        if j["type"] != "ball":
            raise ValueError(f"loop joint {j['name']} of type {j['type']}")
        x_mj = links[j["child"]]["X"] * j["X_CJ"]
        j1, j2 = link_joint[j["parent"]], link_joint[j["child"]]
        c = pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, model, j1, joint_frame[j1].inverse() * x_mj, j2,
                                     joint_frame[j2].inverse() * x_mj, pin.ReferenceFrame.LOCAL)
        c.name = j["name"]
        constraints.append(c)
    return model, constraints


def dynamics(req):
    import numpy as np
    import pinocchio as pin

    model, constraints = build(pin, np, req["sdf"])
    data = model.createData()
    datas = [c.createData() for c in constraints]
    joints = [[model.names[i], model.idx_vs[i]] for i in range(1, model.njoints)]
    results = []
    for st in req["states"]:
        q = pin.neutral(model)
        v = np.zeros(model.nv)
        for i in range(1, model.njoints):
            angle, rate = st["joints"][model.names[i]]
            q[model.idx_qs[i]] = angle
            v[model.idx_vs[i]] = rate
        m = pin.crba(model, data, q)
        m = np.triu(m) + np.triu(m, 1).T
        bias = pin.rnea(model, data, q, v, np.zeros(model.nv))
        pin.computeJointJacobians(model, data, q)
        for c, d in zip(constraints, datas):
            c.calc(model, data, d)
        jac = pin.getConstraintsJacobian(model, data, constraints, datas)
        results.append({"M": m.tolist(), "bias": bias.tolist(), "J": jac.tolist()})
    return {"joints": joints, "loops": [c.name for c in constraints], "results": results}


def constrained(req):
    import re

    import numpy as np
    import pinocchio as pin

    model, constraints = build(pin, np, req["sdf"])
    cms = pin.StdVec_RigidConstraintModel()
    cds = pin.StdVec_RigidConstraintData()
    for c in constraints:
        cms.append(c)
        cds.append(c.createData())
    data = model.createData()
    # A second data set for crba, the Jacobians and the residuals, so that nothing
    # constraintDynamics left in `data` is read back by mistake.
    data2 = model.createData()
    cds2 = [c.createData() for c in constraints]
    pin.initConstraintDynamics(model, data, cms, cds)
    joints = [[model.names[i], model.idx_vs[i]] for i in range(1, model.njoints)]
    stems = [re.sub(r"[^A-Za-z0-9_]", "_", c.name) for c in constraints]
    results = []
    for st in req["states"]:
        q = pin.neutral(model)
        v = np.zeros(model.nv)
        tau = np.zeros(model.nv)
        for i in range(1, model.njoints):
            angle, rate, torque = st["joints"][model.names[i]]
            q[model.idx_qs[i]] = angle
            v[model.idx_vs[i]] = rate
            tau[model.idx_vs[i]] = torque
        m = pin.crba(model, data2, q)
        m = np.triu(m) + np.triu(m, 1).T
        pin.computeJointJacobians(model, data2, q)
        errors = []
        for c, d in zip(constraints, cds2):
            c.calc(model, data2, d)
            errors.extend((-d.c1Mc2.translation).tolist())
        jac = pin.getConstraintsJacobian(model, data2, constraints, cds2)
        nle = pin.nonLinearEffects(model, data2, q, v)

        def solution(ddq, lam, iterations):
            return {
                "ddq": ddq.tolist(),
                "lambda": lam.tolist(),
                "Jt_lambda": (jac.T @ lam).tolist(),
                "dynamics_residual": float(np.abs(m @ ddq + nle - tau - jac.T @ lam).max()),
                "iterations": iterations,
            }

        solutions = {}
        for mu in (1e-12, 1e-8):
            prox = pin.ProximalSettings(1e-14, mu, 20)
            ddq = pin.constraintDynamics(model, data, q, v, tau, cms, cds, prox).copy()
            solutions[f"prox({mu:.0e})".replace("e-0", "e-")] = solution(ddq, data.lambda_c.copy(), int(prox.iter))
        gamma = np.concatenate([(d.contact1_acceleration_drift - d.contact2_acceleration_drift).linear for d in cds])
        dropped = set()
        for stem, axis in st["dropped"]:
            if stem not in stems:
                raise ValueError(f"dropped row of an unknown loop {stem}")
            dropped.add(3 * stems.index(stem) + axis)
        used = [r for r in range(jac.shape[0]) if r not in dropped]
        js, nc = jac[used], len(used)
        kkt = np.block([[m, -js.T], [js, np.zeros((nc, nc))]])
        z = np.linalg.solve(kkt, np.concatenate([tau - nle, -gamma[used]]))
        lam = np.zeros(jac.shape[0])
        lam[used] = z[model.nv:]
        solutions["kkt"] = solution(z[:model.nv], lam, 0)
        results.append({
            "J": jac.tolist(),
            "gamma": gamma.tolist(),
            "position_error": errors,
            "velocity_error": (jac @ v).tolist(),
            "solutions": solutions,
        })
    return {"joints": joints, "loops": [c.name for c in constraints], "results": results}


def main():
    req = json.load(sys.stdin)
    try:
        actions = {"dynamics": dynamics, "constrained": constrained}
        if req["action"] not in actions:
            raise ValueError(f"unknown action {req['action']}")
        text = json.dumps(actions[req["action"]](req), allow_nan=False)
    except Exception as e:  # reported to the test, which fails with it
        text = json.dumps({"error": f"{type(e).__name__}: {e}"})
    sys.stdout.write(text)


if __name__ == "__main__":
    main()
