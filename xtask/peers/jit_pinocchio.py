"""Pinocchio peer for `cargo xtask bench-jit`: forward dynamics (`pin.aba`) of the n-link
spatial pendulum chains of `poincare_multibody::models::pendulum_chain`.

Usage: python3 jit_pinocchio.py INPUT.json  (written by the xtask)

Each chain gives, per link, the mass, length, principal inertia about the com and the joint
axis ('x' or 'y'); joint 1 sits at the origin, joint i+1 at the end (0, 0, -l_i) of link i,
whose com is at (0, 0, -l_i/2); gravity is (0, 0, -g). With zero joint torques, `aba` at the
given (q, v) must reproduce poincare's accelerations (`ddq`) to `tol` relative before the
chain is timed; the relative difference is returned with the timing.

Times are medians over 5 batches of a Python loop of `pin.aba(model, data, q, v, tau)`,
each batch about 0.1 s; `empty_s` is the same loop around an empty Python function of the
same five arguments, the interpreter's share of each call.

Prints one JSON object {"version": ..., "numpy": ..., "chains": {n: {...}}}; a missing
package gives {"missing": "..."}.
"""

import json
import statistics
import sys
import time


def per_call(fn, *args):
    def batch(n):
        t = time.perf_counter()
        for _ in range(n):
            fn(*args)
        return time.perf_counter() - t

    n, elapsed = 16, 0.0
    while elapsed < 0.02:
        n *= 2
        elapsed = batch(n)
    calls = max(1, int(n * 0.1 / elapsed))
    return statistics.median(batch(calls) / calls for _ in range(5))


def empty(model, data, q, v, tau):
    return None


def chain_model(pin, numpy, chain):
    model = pin.Model()
    parent, offset = 0, 0.0
    for i, link in enumerate(chain["links"]):
        joint = pin.JointModelRY() if link["axis"] == "y" else pin.JointModelRX()
        placement = pin.SE3(numpy.eye(3), numpy.array([0.0, 0.0, -offset]))
        jid = model.addJoint(parent, joint, placement, f"joint{i + 1}")
        inertia = pin.Inertia(
            link["m"], numpy.array([0.0, 0.0, -link["l"] / 2]), numpy.diag(link["inertia"])
        )
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        parent, offset = jid, link["l"]
    model.gravity = pin.Motion(numpy.array([0.0, 0.0, -chain["g"], 0.0, 0.0, 0.0]))
    return model


def run_chain(pin, numpy, chain, tol):
    model = chain_model(pin, numpy, chain)
    data = model.createData()
    q = numpy.array(chain["q"], dtype=float)
    v = numpy.array(chain["v"], dtype=float)
    tau = numpy.zeros(model.nv)
    ddq = numpy.array(pin.aba(model, data, q, v, tau), dtype=float)
    ours = numpy.array(chain["ddq"], dtype=float)
    rel = float(numpy.max(numpy.abs(ddq - ours)) / max(numpy.max(numpy.abs(ours)), 1e-300))
    if not rel <= tol:  # a different system: timing it would compare nothing
        return {"ddq": [float(x) for x in ddq], "rel_diff": rel}
    return {
        "ddq": [float(x) for x in ddq],
        "rel_diff": rel,
        "aba_s": per_call(pin.aba, model, data, q, v, tau),
        "empty_s": per_call(empty, model, data, q, v, tau),
    }


def main():
    with open(sys.argv[1]) as fh:
        cfg = json.load(fh)
    try:
        import numpy
        import pinocchio as pin
    except ImportError as e:
        json.dump({"missing": str(e)}, sys.stdout)
        return
    out = {}
    for chain in cfg["chains"]:
        try:
            out[str(chain["n"])] = run_chain(pin, numpy, chain, cfg["tol"])
        except Exception as e:  # report, never invent a figure
            out[str(chain["n"])] = {"error": f"{type(e).__name__}: {e}"}
    json.dump({"version": pin.__version__, "numpy": numpy.__version__, "chains": out}, sys.stdout)


if __name__ == "__main__":
    main()
