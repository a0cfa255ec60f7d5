"""LQR balance of Gymnasium's inverted double pendulum, simulated by poincare and by MuJoCo.

    python3 docs/examples/inverted_double_pendulum_lqr.py [--tf 6] [--tilt 0.1] [--dt 1e-3]
                                                          [--plot inverted_double_pendulum_lqr.png]

Needs the ``poincare`` package (``pip install ./crates/python``), ``mujoco``, ``gymnasium``
(for its ``inverted_double_pendulum.xml``) and ``matplotlib`` (the plot; ``--plot ""`` skips it).

1. The plant is Gymnasium's MJCF file, read by poincare as the dynamics of a control system
   (docs/system-format.md, "Systems from equations of motion"): states ``q_slider, q_hinge,
   q_hinge2`` (MuJoCo's qpos) and ``p_slider, p_hinge, p_hinge2`` (qvel), the input
   ``u_slide`` of the motor (force ``500 u_slide`` on the cart), output the cart position.
2. The upright equilibrium ``(x*, u*)`` is solved by Newton steps on ``f(x) + g(x) u = 0`` with
   the cart at 0 and at rest. It is not exactly ``x = 0``: the file's gravity has a 1e-5 m/s²
   x-component, which tilts the upright poles by about 1e-6 rad and needs ``u* ≈ −4e-7``.
3. ``System.linearize`` gives ``(A, B)`` there and ``poincare.lqr`` the gain ``K`` for
   ``Q = diag(1, 1, 1, 0.1, 0.1, 0.1)``, ``R = 1``: from a 0.1 rad tilt the law stays within the
   actuator's ``ctrlrange`` of ±1.
4. poincare integrates the nonlinear closed loop ``u = u* − K (x − x*)`` (a system without
   inputs built from ``f`` and ``g`` with poincare's expressions; DOPRI5, rtol 1e-10). The
   same loop from the command line is printed (``poincare simulate MODEL.xml --input ...``).
5. MuJoCo runs the same law with ``mj_step``, contacts and constraints disabled (the slider's
   ``range`` would otherwise act) and the control not clamped (poincare does not clamp inputs),
   with RK4 and a timestep of ``--dt`` (Gymnasium's file says RK4 at 0.01 s). Two loops:
   the law set from ``mjcb_control``, which MuJoCo calls at every RK4 stage, so both programs
   integrate the same continuous-time loop and their difference measures the models (RK4's
   error falls as dt⁴: 1e-9 rad at dt = 1e-3); and the law set once per ``mj_step`` and held
   over the step, as an agent acts, whose difference is the O(dt) of sampling.
6. The open loop (``u = 0``) from the same tilt falls, for contrast.

The gains are for the continuous-time plant. Held for Gymnasium's environment step (frame_skip
5 × 0.01 s = 0.05 s) the loop is unstable (the fast closed-loop pole is near −48 1/s; held for
0.02 or 0.03 s it still balances): acting at that rate needs a discrete-time design.
"""

import argparse
import os
import pathlib
import shlex
import tempfile

import numpy as np

import poincare as pc

#: The cost of the LQR design: x = (q_slider, q_hinge, q_hinge2, p_slider, p_hinge, p_hinge2).
Q = np.diag([1.0, 1.0, 1.0, 0.1, 0.1, 0.1])
R = np.array([[1.0]])


def gymnasium_xml():
    """The path of Gymnasium's ``inverted_double_pendulum.xml``."""
    import gymnasium

    path = pathlib.Path(gymnasium.__file__).parent / "envs/mujoco/assets/inverted_double_pendulum.xml"
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing from the installed Gymnasium")
    return path


def plant(xml):
    """The control system of the MJCF file: input ``u_slide``, output ``q_slider``."""
    with tempfile.TemporaryDirectory() as d:
        path = pathlib.Path(d) / "inverted_double_pendulum.toml"
        path.write_text(f'dynamics = "{pathlib.Path(xml).resolve().as_posix()}"\n'
                        'inputs = ["u_slide"]\nh = ["q_slider"]\n')
        return pc.load_system(path)


def residual(sys, x, u):
    """``f(x) + g(x) u`` at a numeric state ``x`` and input ``u``."""
    at = dict(zip(sys.states, map(float, x)))
    return sys.f.to_numpy(at).ravel() + sys.g.to_numpy(at) @ np.atleast_1d(u)


def equilibrium(sys, iterations=3):
    """The upright equilibrium ``(x*, u*)`` with the cart at 0 and at rest: Newton steps on the
    accelerations in the pendulum angles and the input, with poincare's linearization."""
    names = [str(s) for s in sys.states]
    n = len(names) // 2
    angles = [names.index("q_hinge"), names.index("q_hinge2")]
    x, u = np.zeros(len(names)), np.zeros(1)
    for _ in range(iterations):
        point = {**dict(zip(sys.states, x)), sys.inputs[0]: u[0]}
        A, B, _, _ = sys.linearize(point, numpy=True)
        J = np.column_stack([A[n:, angles], B[n:]])
        step = np.linalg.solve(J, -residual(sys, x, u)[n:])
        x[angles] += step[:2]
        u += step[2:]
    return x, u


def design(sys, xs, us):
    """LQR on the linearization at ``(x*, u*)``: ``(A, B, K, P, poles)``."""
    point = {**dict(zip(sys.states, xs)), sys.inputs[0]: float(us[0])}
    A, B, _, _ = sys.linearize(point, numpy=True)
    K, P, poles = pc.lqr(A, B, Q, R)
    return A, B, K, P, poles


def law_expr(sys, K, xs, us):
    """The law ``u = u* − K (x − x*)`` as a poincare expression of the states."""
    u = float(us[0])
    for k, x, v in zip(K[0], sys.states, xs):
        u = u - float(k) * (x - float(v))
    return u


def closed_loop(sys, law):
    """The closed loop as a system without inputs, ``x' = f(x) + g(x) law(x)``, whose output
    is the input it applies (recorded as ``SimulationResult.outputs``)."""
    f, g = sys.f, sys.g
    rhs = [f[i, 0] + g[i, 0] * law for i in range(len(sys.states))]
    return pc.System(sys.states, [], rhs, [], [law])


def command_line(xml, law, tf, tilt):
    """The same closed loop as a ``poincare simulate`` command (argument list)."""
    return ["poincare", "simulate", str(xml), "--tf", str(tf), "--rtol", "1e-10", "--atol", "1e-12",
            "--set", f"q_hinge={tilt!r}", "--input", f"u_slide={law}"]


def mujoco_model(xml, dt):
    """MuJoCo's model of the file with contacts, constraints and control clamping disabled and
    RK4 at the timestep ``dt``."""
    import mujoco

    m = mujoco.MjModel.from_xml_path(str(xml))
    bits = mujoco.mjtDisableBit
    m.opt.disableflags |= int(bits.mjDSBL_CONTACT | bits.mjDSBL_CONSTRAINT | bits.mjDSBL_CLAMPCTRL)
    m.opt.integrator = int(mujoco.mjtIntegrator.mjINT_RK4)
    m.opt.timestep = dt
    return m


def simulate_mujoco(m, names, x0, K, xs, us, steps, every, per_stage):
    """Runs the law with ``mj_step`` for ``steps`` steps and records ``(qpos, qvel)``, in the
    order of poincare's ``names``, every ``every`` steps. ``per_stage``: the law is set from
    ``mjcb_control`` (every RK4 stage); otherwise once before each ``mj_step``."""
    import mujoco

    d = mujoco.MjData(m)
    # poincare's q_<joint> is the joint's qpos entry, p_<joint> its qvel entry.
    joints = {m.joint(j).name: (m.jnt_qposadr[j], m.jnt_dofadr[j]) for j in range(m.njnt)}
    qpos = [joints[s[2:]][0] for s in names if s.startswith("q_")]
    qvel = [joints[s[2:]][1] for s in names if s.startswith("p_")]
    nq = len(qpos)
    d.qpos[qpos], d.qvel[qvel] = x0[:nq], x0[nq:]
    mujoco.mj_forward(m, d)

    def state(d):
        return np.concatenate([d.qpos[qpos], d.qvel[qvel]])

    def law(m, d):
        d.ctrl[0] = us[0] - K[0] @ (state(d) - xs)

    out, u = [state(d)], [us[0] - K[0] @ (state(d) - xs)]
    if per_stage:
        mujoco.set_mjcb_control(law)
    try:
        for k in range(steps):
            if not per_stage:
                law(m, d)
            mujoco.mj_step(m, d)
            if (k + 1) % every == 0:
                out.append(state(d))
                u.append(us[0] - K[0] @ (state(d) - xs))
    finally:
        if per_stage:
            mujoco.set_mjcb_control(None)
    return np.array(out), np.array(u)


def plot(path, t, r, mj, mj_step, names):
    """poincare's and MuJoCo's trajectories and their differences, to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    for i, c in zip(range(3), ["C0", "C1", "C2"]):
        a = ax[0, 0] if i == 0 else ax[0, 1]
        a.plot(t, r["x"][:, i], c, label=f"{names[i]} poincare")
        a.plot(t[::10], mj["x"][::10, i], c + "o", ms=4, mfc="none", label=f"{names[i]} MuJoCo")
    ax[0, 0].set_ylabel("cart position (m)")
    ax[0, 1].set_ylabel("pole angles (rad)")
    ax[1, 0].plot(t, r["u"], "C3", label="poincare")
    ax[1, 0].plot(t[::10], mj["u"][::10], "C3o", ms=4, mfc="none", label="MuJoCo")
    ax[1, 0].set_ylabel("u_slide (force / 500 N)")
    for x, label, c in [(mj["x"], "MuJoCo, law at every RK4 stage", "C4"),
                        (mj_step["x"], "MuJoCo, law held over each step", "C5")]:
        # From the first recorded step: at t = 0 both start from the same state.
        ax[1, 1].semilogy(t[1:], np.abs(x - r["x"])[1:, :3].max(axis=1), c, label=label)
    ax[1, 1].set_ylabel("max |q_MuJoCo − q_poincare| (m, rad)")
    ax[1, 1].set_ylim(1e-14, 1.0)
    for a in ax.flat:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8)
    for a in ax[1]:
        a.set_xlabel("t (s)")
    fig.suptitle("Gymnasium's inverted double pendulum under LQR: poincare and MuJoCo")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None):
    """Designs, simulates, compares and plots; prints the figures and returns them in a dict."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tf", type=float, default=6.0, help="horizon (s), default 6")
    ap.add_argument("--tilt", type=float, default=0.1, help="initial q_hinge (rad), default 0.1")
    ap.add_argument("--dt", type=float, default=1e-3, help="MuJoCo's RK4 timestep (s), default 1e-3")
    ap.add_argument("--record", type=float, default=0.01, help="recording interval (s), default 0.01")
    ap.add_argument("--plot", default="inverted_double_pendulum_lqr.png", help='PNG to write ("" for none)')
    a = ap.parse_args(argv)

    xml = gymnasium_xml()
    sys = plant(xml)
    names = [str(s) for s in sys.states]
    xs, us = equilibrium(sys)
    A, B, K, P, poles = design(sys, xs, us)
    law = law_expr(sys, K, xs, us)

    every = max(1, round(a.record / a.dt))
    points = max(1, round(a.tf / (every * a.dt)))
    steps = points * every
    tf = steps * a.dt
    x0 = xs.copy()
    x0[names.index("q_hinge")] += a.tilt

    tol = dict(rtol=1e-10, atol=1e-12)
    run = pc.simulate(closed_loop(sys, law), tf, x0=x0, points=points, **tol)
    r = {"x": run.x, "u": run.outputs[:, 0]}
    t = run.t
    fall = pc.simulate(sys, tf, x0=x0, params={"u_slide": 0.0}, points=points, **tol)

    m = mujoco_model(xml, a.dt)
    mj = dict(zip(["x", "u"], simulate_mujoco(m, names, x0, K, xs, us, steps, every, per_stage=True)))
    mj_step = dict(zip(["x", "u"], simulate_mujoco(m, names, x0, K, xs, us, steps, every, per_stage=False)))

    i1, i2 = names.index("q_hinge"), names.index("q_hinge2")
    out = {
        "names": names, "t": t, "x_star": xs, "u_star": float(us[0]), "A": A, "B": B, "K": K, "P": P,
        "poles": poles, "dt": a.dt, "tf": tf, "poincare": r, "mujoco": mj, "mujoco_step": mj_step,
        "open_loop": fall.x,
        "max_diff": np.abs(mj["x"] - r["x"]).max(axis=0),
        "max_diff_step": np.abs(mj_step["x"] - r["x"]).max(axis=0),
        "final_angles": np.abs(r["x"][-1, [i1, i2]]),
        "max_u": float(np.abs(r["u"]).max()),
        "open_loop_max_angle": float(np.abs(fall.x[:, [i1, i2]]).max()),
        "command": command_line(xml, law, tf, float(x0[i1])),
    }

    np.set_printoptions(precision=4, linewidth=110)

    def fmt(v):
        return "  ".join(f"{n}={x:.3g}" for n, x in zip(names, v))

    print(f"model: {xml}")
    print(f"equilibrium: {fmt(xs)}  u_slide*={us[0]:.3g}")
    print(f"LQR, Q = diag({', '.join(f'{q:g}' for q in np.diag(Q))}), R = {R[0, 0]:g}:")
    print("  K =", "  ".join(f"{x:.6g}" for x in K[0]))
    print("  closed-loop poles:", "  ".join(f"{z.real:.4g}{z.imag:+.4g}j" if z.imag else f"{z.real:.4g}"
                                            for z in poles))
    print(f"poincare closed loop from q_hinge = {x0[i1]:.3g} rad, {tf:g} s: "
          f"|q_hinge(T)| = {out['final_angles'][0]:.2e}, |q_hinge2(T)| = {out['final_angles'][1]:.2e} rad, "
          f"max |u_slide| = {out['max_u']:.3f} (ctrlrange ±1)")
    print(f"open loop (u = 0): max |angle| = {out['open_loop_max_angle']:.3g} rad: it falls")
    print(f"MuJoCo mj_step, RK4, dt = {a.dt:g} s (Gymnasium's file: {_gym_option(xml)}):")
    print(f"  law at every RK4 stage, max |MuJoCo − poincare|: {fmt(out['max_diff'])}")
    print(f"  law held over each step, max |MuJoCo − poincare|: {fmt(out['max_diff_step'])}")
    print("the same loop from the command line:")
    print("  " + shlex.join(out["command"]))
    if a.plot:
        plot(a.plot, t, r, mj, mj_step, names)
        print(f"plot: {os.path.abspath(a.plot)}")
    return out


def _gym_option(xml):
    """Gymnasium's integrator and timestep, as its file gives them."""
    import mujoco

    m = mujoco.MjModel.from_xml_path(str(xml))
    return f"{mujoco.mjtIntegrator(m.opt.integrator).name[6:]} at {m.opt.timestep:g} s"


if __name__ == "__main__":
    main()
