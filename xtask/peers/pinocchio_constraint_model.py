"""Pinocchio's model of a closed-loop mechanism for `cargo xtask bench-robots` (the table
"constrained forward dynamics"), as plain numbers for the C++ timing harness
`pinocchio_constraint_bench.cpp`.

The model is built exactly as the closed-loop tests build it, by their peer scripts in
crates/multibody/tests/peers/ (imported from there, not copied):

- a URDF with a loops file: `pinocchio_loops.build` (pinocchio.buildModelFromUrdf, one
  RigidConstraintModel per [[loops]] table, LOCAL; point and planar are CONTACT_3D, weld is
  CONTACT_6D);
- an SDF (Cassie): `pinocchio_sdf.build` (this pip Pinocchio cannot read SDF; the tree and the
  CONTACT_3D closures of the ball joints are built by hand from the file).

Reads one JSON request on stdin and prints one JSON answer on stdout:

  {"urdf": PATH, "loops": PATH, "gravity": [gx, gy, gz]}   or   {"sdf": PATH}
      -> {"version": str, "nq": n, "nv": n, "gravity": [3],
          "joints": [{"name", "parent", "type", "axis": [3], "placement": [12], "nq", "nv",
                      "idx_q", "idx_v", "inertia": [10]}, ...],       (joints 1 .. njoints-1)
          "armature": [nv],
          "constraints": [{"name", "type": 3 | 6, "joint1", "placement1": [12],
                           "joint2", "placement2": [12]}, ...]}
      type = the joint model's shortname (JointModelRX, JointModelRevoluteUnaligned, ...);
      axis = the axis of the unaligned joints (zeros otherwise); a placement is the rotation
      (row-major) then the translation; inertia = mass, lever (3), rotational inertia about
      the centre of mass (xx, xy, yy, xz, yz, zz).

Errors are {"error": message}.
"""

import json
import os
import sys

TESTS_PEERS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "crates", "multibody", "tests",
                           "peers")


def se3(m):
    return [float(x) for x in m.rotation.reshape(-1)] + [float(x) for x in m.translation]


def describe(req):
    import numpy as np
    import pinocchio as pin

    sys.path.insert(0, TESTS_PEERS)
    if "sdf" in req:
        import pinocchio_sdf

        model, constraints = pinocchio_sdf.build(pin, np, req["sdf"])
        names = [c.name for c in constraints]
    else:
        import pinocchio_loops

        model, constraints, loops = pinocchio_loops.build(req)
        names = [l[0] for l in loops]
    joints = []
    for i in range(1, model.njoints):
        jm = model.joints[i]
        kind = jm.shortname()
        concrete = jm.extract()
        axis = [float(x) for x in concrete.axis] if hasattr(concrete, "axis") else [0.0, 0.0, 0.0]
        y = model.inertias[i]
        c = y.inertia
        joints.append({
            "name": model.names[i],
            "parent": int(model.parents[i]),
            "type": kind,
            "axis": axis,
            "placement": se3(model.jointPlacements[i]),
            "nq": int(model.nqs[i]),
            "nv": int(model.nvs[i]),
            "idx_q": int(model.idx_qs[i]),
            "idx_v": int(model.idx_vs[i]),
            "inertia": [float(y.mass)] + [float(x) for x in y.lever]
            + [float(c[0, 0]), float(c[0, 1]), float(c[1, 1]), float(c[0, 2]), float(c[1, 2]), float(c[2, 2])],
        })
    out = []
    for name, cm in zip(names, constraints):
        if cm.reference_frame != pin.ReferenceFrame.LOCAL:
            raise ValueError(f"constraint {name}: reference frame {cm.reference_frame}, not LOCAL")
        if cm.type == pin.ContactType.CONTACT_3D:
            kind = 3
        elif cm.type == pin.ContactType.CONTACT_6D:
            kind = 6
        else:
            raise ValueError(f"constraint {name}: type {cm.type}")
        out.append({
            "name": name,
            "type": kind,
            "joint1": int(cm.joint1_id),
            "placement1": se3(cm.joint1_placement),
            "joint2": int(cm.joint2_id),
            "placement2": se3(cm.joint2_placement),
        })
    return {
        "version": pin.__version__,
        "nq": int(model.nq),
        "nv": int(model.nv),
        "gravity": [float(x) for x in model.gravity.linear],
        "joints": joints,
        "armature": [float(x) for x in model.armature],
        "constraints": out,
    }


def main():
    req = json.load(sys.stdin)
    try:
        text = json.dumps(describe(req), allow_nan=False)
    except ImportError as e:
        text = json.dumps({"missing": str(e)})
    except Exception as e:  # reported in the table
        text = json.dumps({"error": f"{type(e).__name__}: {e}"})
    sys.stdout.write(text)


if __name__ == "__main__":
    main()
