"""Peer of `cargo xtask bench-dynamics`: SymPy mechanics (Kane's method) deriving the n-link
spatial pendulum chain of poincare_multibody::models::pendulum_chain: joint i a revolute about
y (i odd) or x (i even) of link i-1, link i with mass mi, length li, com at -li/2 along its z,
inertia diag(Ixi, Iyi, Izi), gravity -g along the inertial z.

Usage: dynamics_sympy.py N. Prints one JSON object: {"version", "seconds"}, or
{"missing": ...} when SymPy is absent."""
import json
import sys
import time

try:
    import sympy as sp
    from sympy.physics import mechanics as me
except ImportError as e:  # pragma: no cover
    print(json.dumps({"missing": str(e)}))
    sys.exit(0)


def derive(n):
    q = me.dynamicsymbols(f"q1:{n + 1}")
    u = me.dynamicsymbols(f"w1:{n + 1}")
    g = sp.Symbol("g")
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    frame, joint = N, O
    bodies, loads = [], []
    for i in range(1, n + 1):
        axis = frame.y if i % 2 == 1 else frame.x
        B = frame.orientnew(f"B{i}", "Axis", [q[i - 1], axis])
        B.set_ang_vel(frame, u[i - 1] * axis)
        m, l = sp.symbols(f"m{i} l{i}")
        Ix, Iy, Iz = sp.symbols(f"Ix{i} Iy{i} Iz{i}")
        com = joint.locatenew(f"G{i}", -l / 2 * B.z)
        com.v2pt_theory(joint, N, B)
        end = joint.locatenew(f"P{i}", -l * B.z)
        end.v2pt_theory(joint, N, B)
        body = me.RigidBody(f"L{i}", com, B, m, (me.inertia(B, Ix, Iy, Iz), com))
        bodies.append(body)
        loads.append((com, -m * g * N.z))
        frame, joint = B, end
    kd = [qi.diff() - ui for qi, ui in zip(q, u)]
    km = me.KanesMethod(N, q_ind=q, u_ind=u, kd_eqs=kd)
    fr, frstar = km.kanes_equations(bodies, loads)
    return km.mass_matrix, km.forcing


def main():
    n = int(sys.argv[1])
    t0 = time.perf_counter()
    derive(n)
    seconds = time.perf_counter() - t0
    print(json.dumps({"version": sp.__version__, "seconds": seconds}))


if __name__ == "__main__":
    main()
