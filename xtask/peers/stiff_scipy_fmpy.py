"""Peers of `cargo xtask bench-stiff`: SciPy `solve_ivp` (BDF, Radau) and FMPy's CVode.

Usage: python3 stiff_scipy_fmpy.py INPUT.json  (written by the xtask)

INPUT holds one entry per problem: `name`, `fmu` (the FMU poincare built for the model),
`x0`, `tf`, `rtol`, `atol`, `reps`, and `rhs`: `"numpy"` for the problems written out below
with their analytic Jacobians (robertson, hires), or `"fmu"` to evaluate the right-hand side
through the FMU's `fmi2GetDerivatives` (SciPy then forms its Jacobian by finite differences).

FMPy runs `simulate_fmu(..., solver="CVode")` (BDF, dense LU, its own finite-difference
Jacobian, absolute tolerance rtol times the state nominals, which are 1, largest step
tf/50 or `max_step`), with `output_interval`; the CVODE counters come from the SUNDIALS
library FMPy loads. `max_step` (or null) bounds SciPy's steps too.

Prints one JSON object {"versions": {...}, "problems": {name: {solver: {...}}}} where each
solver entry is {"wall_s": median seconds, "steps", "nfev", "njev", "nlu", "x": final state}
or {"error": message}; a missing package gives {"missing": "..."}.
"""

import ctypes
import json
import statistics
import sys
import time


def robertson(np):
    def f(t, y):
        return np.array(
            [
                -0.04 * y[0] + 1e4 * y[1] * y[2],
                0.04 * y[0] - 1e4 * y[1] * y[2] - 3e7 * y[1] ** 2,
                3e7 * y[1] ** 2,
            ]
        )

    def jac(t, y):
        return np.array(
            [
                [-0.04, 1e4 * y[2], 1e4 * y[1]],
                [0.04, -1e4 * y[2] - 6e7 * y[1], -1e4 * y[1]],
                [0.0, 6e7 * y[1], 0.0],
            ]
        )

    return f, jac


def hires(np):
    def f(t, y):
        return np.array(
            [
                -1.71 * y[0] + 0.43 * y[1] + 8.32 * y[2] + 0.0007,
                1.71 * y[0] - 8.75 * y[1],
                -10.03 * y[2] + 0.43 * y[3] + 0.035 * y[4],
                8.32 * y[1] + 1.71 * y[2] - 1.12 * y[3],
                -1.745 * y[4] + 0.43 * y[5] + 0.43 * y[6],
                -280.0 * y[5] * y[7] + 0.69 * y[3] + 1.71 * y[4] - 0.43 * y[5] + 0.69 * y[6],
                280.0 * y[5] * y[7] - 1.81 * y[6],
                -280.0 * y[5] * y[7] + 1.81 * y[6],
            ]
        )

    def jac(t, y):
        j = np.zeros((8, 8))
        j[0, 0:3] = [-1.71, 0.43, 8.32]
        j[1, 0:2] = [1.71, -8.75]
        j[2, 2:5] = [-10.03, 0.43, 0.035]
        j[3, 1:4] = [8.32, 1.71, -1.12]
        j[4, 4:7] = [-1.745, 0.43, 0.43]
        j[5, 3:8] = [0.69, 1.71, -0.43 - 280.0 * y[7], 0.69, -280.0 * y[5]]
        j[6, 5:8] = [280.0 * y[7], -1.81, 280.0 * y[5]]
        j[7, 5:8] = [-280.0 * y[7], 1.81, -280.0 * y[5]]
        return j

    return f, jac


class FmuRhs:
    """The FMU's derivatives as a SciPy right-hand side (one instance, continuous-time mode)."""

    def __init__(self, path, fmpy, np):
        from fmpy import read_model_description, extract
        from fmpy.fmi2 import FMU2Model

        md = read_model_description(path)
        self.dir = extract(path)
        self.fmu = FMU2Model(
            guid=md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=md.modelExchange.modelIdentifier,
            instanceName="rhs",
        )
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.fmu.newDiscreteStates()
        self.fmu.enterContinuousTimeMode()
        self.n = md.numberOfContinuousStates
        self.x = np.zeros(self.n)
        self.dx = np.zeros(self.n)
        self.px = self.x.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
        self.pdx = self.dx.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
        self.np = np

    def __call__(self, t, y):
        self.x[:] = y
        self.fmu.setTime(t)
        self.fmu.setContinuousStates(self.px, self.n)
        self.fmu.getDerivatives(self.pdx, self.n)
        return self.dx.copy()


def scipy_runs(cfg, solve_ivp, np, fmpy):
    if cfg["rhs"] == "numpy":
        f, jac = {"robertson": robertson, "hires": hires}[cfg["name"]](np)
    else:
        f, jac = FmuRhs(cfg["fmu"], fmpy, np), None
    out = {}
    for method in ["BDF", "Radau"]:
        times, sol = [], None
        try:
            for _ in range(cfg["reps"]):
                t = time.perf_counter()
                sol = solve_ivp(
                    f,
                    (0.0, cfg["tf"]),
                    cfg["x0"],
                    method=method,
                    rtol=cfg["rtol"],
                    atol=cfg["atol"],
                    jac=jac,
                    max_step=cfg["max_step"] or float("inf"),
                )
                times.append(time.perf_counter() - t)
            if not sol.success:
                out[method] = {"error": sol.message}
                continue
            out[method] = {
                "wall_s": statistics.median(times),
                "steps": int(sol.t.size - 1),
                "nfev": int(sol.nfev),
                "njev": int(sol.njev),
                "nlu": int(sol.nlu),
                "x": [float(v) for v in sol.y[:, -1]],
                "jacobian": "analytic (numpy)" if jac is not None else "finite differences",
            }
        except Exception as e:  # a failed peer is a table cell, not a crash
            out[method] = {"error": str(e).splitlines()[0] if str(e) else type(e).__name__}
    return out


def cvode_counters():
    """Binds the CVODE counters of the library FMPy loaded."""
    from fmpy.sundials.libraries import sundials_cvode

    names = ["CVodeGetNumSteps", "CVodeGetNumRhsEvals", "CVodeGetNumJacEvals", "CVodeGetNumLinSolvSetups"]
    fns = []
    for n in names:
        fn = getattr(sundials_cvode, n)
        fn.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_long)]
        fn.restype = ctypes.c_int
        fns.append(fn)

    def read(mem):
        vals = []
        for fn in fns:
            v = ctypes.c_long(0)
            fn(mem, ctypes.byref(v))
            vals.append(v.value)
        return vals

    return read


def fmpy_run(cfg, fmpy):
    import fmpy.sundials as fs

    read = cvode_counters()
    seen = {}

    class Counted(fs.CVodeSolver):
        def __init__(self, *args, **kwargs):
            if cfg["max_step"]:
                kwargs["maxStep"] = cfg["max_step"]
            super().__init__(*args, **kwargs)

        def step(self, t, t_next):
            r = super().step(t, t_next)
            seen["c"] = read(self.cvode_mem)
            return r

    original = fs.CVodeSolver
    fs.CVodeSolver = Counted
    try:
        times, res = [], None
        for _ in range(cfg["reps"]):
            t = time.perf_counter()
            res = fmpy.simulate_fmu(
                cfg["fmu"],
                stop_time=cfg["tf"],
                solver="CVode",
                relative_tolerance=cfg["rtol"],
                output_interval=cfg["output_interval"],
                output=cfg["states"],
            )
            times.append(time.perf_counter() - t)
        steps, nfev, njev, nlu = seen.get("c", [0, 0, 0, 0])
        return {
            "wall_s": statistics.median(times),
            "steps": steps,
            "nfev": nfev,
            "njev": njev,
            "nlu": nlu,
            "x": [float(res[n][-1]) for n in cfg["states"]],
            "jacobian": "finite differences (CVODE dense)",
        }
    except Exception as e:
        return {"error": str(e).splitlines()[0] if str(e) else type(e).__name__}
    finally:
        fs.CVodeSolver = original


def main():
    with open(sys.argv[1]) as fh:
        problems = json.load(fh)
    try:
        import numpy as np
        import scipy
        from scipy.integrate import solve_ivp
        import fmpy
    except ImportError as e:
        print(json.dumps({"missing": str(e)}))
        return
    out = {"versions": {"scipy": scipy.__version__, "fmpy": fmpy.__version__, "numpy": np.__version__}}
    out["problems"] = {}
    for cfg in problems:
        r = scipy_runs(cfg, solve_ivp, np, fmpy)
        r["CVode"] = fmpy_run(cfg, fmpy)
        out["problems"][cfg["name"]] = r
    print(json.dumps(out))


if __name__ == "__main__":
    main()
