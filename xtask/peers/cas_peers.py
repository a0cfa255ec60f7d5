"""CAS peers for `cargo xtask bench-cas`: the workloads W1-W4 in SymPy and SymEngine.

Usage: python3 cas_peers.py INPUT.json  (written by the xtask; expressions in plain syntax)
Prints one JSON object {"sympy": {...}, "symengine": {...}}; a missing package gives
{"missing": "..."} for that peer. Times are medians over `reps` runs and exclude parsing.
SymPy's cache is cleared before every timed run, so each run starts cold.
"""

import json
import statistics
import sys
import time
import timeit


def median_time(reps, fn, before=None):
    times = []
    result = None
    for _ in range(reps):
        if before is not None:
            before()
        t = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), result


def lie(hs, v, xs, diff, add):
    return [add(*[diff(h, x) * vk for x, vk in zip(xs, v) if vk != 0]) for h in hs]


def workloads(lib, cfg, parse, symbol, diff, add, jacobian, expand, zero, before=None):
    names = cfg["symbols"]
    syms = {n: symbol(n) for n in names}
    rhs = [parse(s, syms) for s in cfg["rhs"]]
    states = [syms[n] for n in cfg["states"]]
    inputs = [syms[n] for n in cfg["inputs"]]
    outputs = [syms[n] for n in cfg["outputs"]]
    point_syms = [syms[n] for n in cfg["point_names"]]
    point = cfg["point_values"]
    reps = cfg["reps"]
    out = {}

    def values(exprs, args, vals):
        if hasattr(exprs, "tolist"):
            exprs = [e for row in exprs.tolist() for e in row]
        return lib["values"](args, exprs, vals)

    def guarded(name, fn):
        try:
            out[name] = fn()
        except Exception as e:  # one failing workload must not hide the others
            out[name] = {"error": f"{type(e).__name__}: {e}"}

    def w1():
        t, jac = median_time(reps, lambda: jacobian(rhs, states), before)
        return {"median_s": t, "reps": reps, "values": values(jac, point_syms, point)}

    guarded("W1", w1)

    def w2():
        f = [e.xreplace({u: zero for u in inputs}) for e in rhs]
        lf1 = lie(outputs, f, states, diff, add)
        lf2 = lie(lf1, f, states, diff, add)
        lf3 = lie(lf2, f, states, diff, add)
        lg = [lie(lf2, [diff(e, u) for e in rhs], states, diff, add) for u in inputs]
        return lf1 + lf2 + lf3 + [lg[i][j] for j in range(len(outputs)) for i in range(len(inputs))]

    lie_results = []

    def w2_timed():
        t, results = median_time(reps, w2, before)
        lie_results.extend(results)
        return {"median_s": t, "reps": reps, "values": values(results, point_syms, point)}

    guarded("W2", w2_timed)

    base = parse(cfg["w3_base"], syms)
    x = syms[cfg["w3_var"]]
    power = cfg["w3_power"]

    def w3():
        e = expand(base ** power)
        return [e, diff(e, x)]

    def w3_timed():
        t, w3_results = median_time(reps, w3, before)
        w3_syms = [syms[n] for n in cfg["w3_point_names"]]
        return {"median_s": t, "reps": reps, "values": values(w3_results, w3_syms, cfg["w3_point_values"])}

    guarded("W3", w3_timed)

    def w4():
        if not lie_results:
            raise RuntimeError("W2 failed")
        tape_syms = [syms[n] for n in cfg["tape_inputs"]]
        f, backend = lib["fast_lambdify"](tape_syms, lie_results)
        vals = lib["pack"](cfg["tape_values"])
        calls = cfg["w4_calls"]
        per_call = [timeit.timeit(lambda: f(vals), number=calls) / calls for _ in range(reps)]
        return {
            "median_s": statistics.median(per_call),
            "reps": reps,
            "calls": calls,
            "backend": backend,
            "values": [float(v) for v in lib["unpack"](f(vals))],
        }

    guarded("W4", w4)
    return out


def run_sympy(cfg):
    try:
        import sympy
        from sympy.core.cache import clear_cache
        from sympy.parsing.sympy_parser import convert_xor, parse_expr, standard_transformations
    except ImportError as e:
        return {"missing": str(e)}
    transformations = standard_transformations + (convert_xor,)

    def parse(s, syms):
        return parse_expr(s, local_dict=dict(syms), transformations=transformations)

    def values(args, exprs, vals):
        # Substitution, not lambdify: the code lambdify writes for a 3876-term sum is too deep
        # for Python's compiler.
        point = {a: sympy.Float(v, 17) for a, v in zip(args, vals)}
        return [float(e.xreplace(point)) for e in exprs]

    def fast_lambdify(args, exprs):
        f = sympy.lambdify(args, exprs, modules="math", cse=True)
        return (lambda vals: f(*vals)), "lambdify(cse=True, modules='math')"

    lib = {"fast_lambdify": fast_lambdify, "pack": list, "unpack": list, "values": values}
    out = workloads(
        lib,
        cfg,
        parse,
        sympy.Symbol,
        sympy.diff,
        sympy.Add,
        lambda fs, xs: sympy.Matrix(fs).jacobian(xs),
        sympy.expand,
        sympy.Integer(0),
        before=clear_cache,
    )
    out["version"] = sympy.__version__
    return out


def run_symengine(cfg):
    try:
        import numpy
        import symengine
    except ImportError as e:
        return {"missing": str(e)}

    def parse(s, syms):
        return symengine.sympify(s).xreplace({symengine.Symbol(n): v for n, v in syms.items()})

    def values(args, exprs, vals):
        f = symengine.Lambdify(args, list(exprs))
        return [float(v) for v in numpy.asarray(f(numpy.array(vals, dtype=float))).ravel()]

    def fast_lambdify(args, exprs):
        for backend in ("llvm", "lambda"):
            try:
                return symengine.Lambdify(args, list(exprs), cse=True, backend=backend), (
                    f"Lambdify(cse=True, backend='{backend}')"
                )
            except (ValueError, RuntimeError, TypeError):
                continue
        raise RuntimeError("no symengine Lambdify backend")

    lib = {
        "fast_lambdify": fast_lambdify,
        "pack": lambda v: numpy.array(v, dtype=float),
        "unpack": lambda r: numpy.asarray(r).ravel(),
        "values": values,
    }
    out = workloads(
        lib,
        cfg,
        parse,
        symengine.Symbol,
        symengine.diff,
        symengine.Add,
        lambda fs, xs: symengine.Matrix(fs).jacobian(symengine.Matrix(xs)),
        symengine.expand,
        symengine.Integer(0),
    )
    out["version"] = symengine.__version__
    return out


def main():
    with open(sys.argv[1]) as fh:
        cfg = json.load(fh)
    result = {}
    for name, runner in (("sympy", run_sympy), ("symengine", run_symengine)):
        try:
            result[name] = runner(cfg)
        except Exception as e:  # report, never invent a figure
            result[name] = {"error": f"{type(e).__name__}: {e}"}
    json.dump(result, sys.stdout)


if __name__ == "__main__":
    main()
