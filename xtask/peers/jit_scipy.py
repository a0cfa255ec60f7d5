"""SciPy peer for `cargo xtask bench-jit`: the whole-simulation rows by `solve_ivp` (RK45)
on a SymPy-lambdified right-hand side of the same expressions.

Usage: python3 jit_scipy.py INPUT.json  (written by the xtask; expressions in plain syntax)

Each model gives its time, state, input and parameter names, right-hand sides, an optional
mass block `M x'[start:start+size] = rhs[start:start+size]` (entries row-major), the values
of x0, inputs and parameters, and tf, rtol, atol and the number of output intervals.
The mass block is solved by `numpy.linalg.solve` at every call.

Prints one JSON object {"versions": {...}, "models": {name: {...}}}; a missing package
gives {"missing": "..."}. `lambdify_s` is the time of lambdify alone (parsing excluded),
`run_s` the median over `reps` runs of `solve_ivp`.
"""

import json
import statistics
import sys
import time


def simulate(cfg, reps, sympy, numpy, solve_ivp, transformations, parse_expr):
    names = [cfg["time"]] + cfg["states"] + cfg["inputs"] + cfg["params"]
    syms = {n: sympy.Symbol(n) for n in names}

    def parse(s):
        return parse_expr(s, local_dict=dict(syms), transformations=transformations)

    rhs = [parse(s) for s in cfg["rhs"]]
    mass = cfg.get("mass")
    mass_entries = [parse(s) for s in mass["entries"]] if mass else []
    args = [syms[n] for n in names]
    t0 = time.perf_counter()
    f = sympy.lambdify(args, rhs, modules="math", cse=True)
    fm = sympy.lambdify(args, mass_entries, modules="math", cse=True) if mass else None
    lambdify_s = time.perf_counter() - t0
    consts = list(cfg["input_values"]) + list(cfg["param_values"])

    if fm is None:

        def fun(t, y):
            return f(t, *y, *consts)
    else:
        start, size = mass["start"], mass["size"]

        def fun(t, y):
            dy = numpy.array(f(t, *y, *consts))
            m = numpy.array(fm(t, *y, *consts)).reshape(size, size)
            dy[start : start + size] = numpy.linalg.solve(m, dy[start : start + size])
            return dy

    tf = cfg["tf"]
    t_eval = numpy.linspace(0.0, tf, cfg["n_output"] + 1)
    times, sol = [], None
    for _ in range(reps):
        t = time.perf_counter()
        sol = solve_ivp(
            fun, (0.0, tf), cfg["x0"], method="RK45", rtol=cfg["rtol"], atol=cfg["atol"], t_eval=t_eval
        )
        times.append(time.perf_counter() - t)
        if times[-1] > 5.0:  # one long run is measurement enough
            break
    if not sol.success:
        return {"error": f"solve_ivp: {sol.message}"}
    return {
        "lambdify_s": lambdify_s,
        "run_s": statistics.median(times),
        "runs": len(times),
        "nfev": int(sol.nfev),
        "final": [float(v) for v in sol.y[:, -1]],
    }


def main():
    with open(sys.argv[1]) as fh:
        cfg = json.load(fh)
    try:
        import numpy
        import scipy
        import sympy
        from scipy.integrate import solve_ivp
        from sympy.parsing.sympy_parser import convert_xor, parse_expr, standard_transformations
    except ImportError as e:
        json.dump({"missing": str(e)}, sys.stdout)
        return
    transformations = standard_transformations + (convert_xor,)
    out = {}
    for m in cfg["models"]:
        try:
            out[m["name"]] = simulate(
                m, cfg["reps"], sympy, numpy, solve_ivp, transformations, parse_expr
            )
        except Exception as e:  # report, never invent a figure
            out[m["name"]] = {"error": f"{type(e).__name__}: {e}"}
    versions = {"scipy": scipy.__version__, "sympy": sympy.__version__, "numpy": numpy.__version__}
    json.dump({"versions": versions, "models": out}, sys.stdout)


if __name__ == "__main__":
    main()
