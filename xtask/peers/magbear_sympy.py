"""Peer of `cargo xtask bench-magbear`: the bearing's adaptive tracking design with SymPy,
lambdify, and the closed-loop run with SciPy's solve_ivp (RK45, rtol = atol = 1e-7).

Prints one JSON object; {"missing": ...} when SymPy, NumPy or SciPy is absent."""
import json
import sys
import time

try:
    import numpy as np
    import scipy
    import sympy as sp
    from scipy.integrate import solve_ivp
except ImportError as e:  # pragma: no cover
    print(json.dumps({"missing": str(e)}))
    sys.exit(0)

from magbear_plant import plant


def model():
    x = sp.symbols("x1:19")
    u = sp.symbols("u1:9")
    p = sp.Symbol("p")
    f = plant(x, p, u)
    return x, u, p, f


def lyap_last_row(a):
    """Last row of P with AᵀP + PA = −I for the companion matrix of (s + a)^3."""
    k = [a**3, 3 * a**2, 3 * a]
    A = np.array([[0, 1, 0], [0, 0, 1], [-k[0], -k[1], -k[2]]], dtype=float)
    from scipy.linalg import solve_continuous_lyapunov
    P = solve_continuous_lyapunov(A.T, -np.eye(3))
    return k, P[2]


def derive():
    x, u, p, full = model()
    full = [sp.expand(e) for e in full]
    g = sp.Matrix([[e.coeff(uj) for uj in u] for e in full])
    f = [sp.expand(e - sum(g[i, j] * u[j] for j in range(8))) for i, e in enumerate(full)]
    X = sp.Matrix(x)
    lie = lambda phi: (sp.Matrix([phi]).jacobian(X) * sp.Matrix(f))[0]
    th1, th2 = sp.symbols("thetabar1 thetabar2")
    kk, prow = lyap_last_row(1000.0)
    D, c, W, errs = [], [], [], []
    for i in range(5):
        y0 = x[i]
        y1 = lie(y0)
        y2 = sp.expand(lie(y1))
        y3 = sp.expand(lie(y2))
        D.append([sp.expand((sp.Matrix([y2]).jacobian(X) * g[:, j])[0]) for j in range(8)])
        poly = sp.Poly(y3, p)
        cp = {m[0]: cf.as_expr() for m, cf in zip(poly.monoms(), poly.coeffs())}
        W.append([cp.get(1, 0), cp.get(2, 0)])
        c.append(cp.get(0, 0) + cp.get(1, 0) * th1 + cp.get(2, 0) * th2)
        y2h = y2.subs(p, th1)
        errs.append([y0, y1, y2h])
    v = [-sum(kk[j] * errs[i][j] for j in range(3)) for i in range(5)]
    s = [sum(prow[j] * errs[i][j] for j in range(3)) for i in range(5)]
    upd = [1e4 * sum(W[i][kq] * s[i] for i in range(5)) for kq in range(2)]
    return x, u, p, (th1, th2), f, g, D, c, v, upd


def main():
    t0 = time.perf_counter()
    x, u, p, th, f, g, D, c, v, upd = derive()
    t_derive = time.perf_counter() - t0
    args = list(x) + list(th)
    t0 = time.perf_counter()
    law = sp.lambdify(args, [sp.Matrix(D), sp.Matrix(c), sp.Matrix(v), sp.Matrix(upd)], "numpy")
    plant = sp.lambdify(list(x) + list(u) + [p], sp.Matrix(f) + g * sp.Matrix(u), "numpy")
    t_lambdify = time.perf_counter() - t0
    ptrue = 1e4

    def rhs(t, z):
        Dm, cm, vm, um = law(*z)
        uu = np.linalg.pinv(np.asarray(Dm, dtype=float)) @ (np.asarray(vm, dtype=float) - np.asarray(cm, dtype=float)).ravel()
        dx = np.asarray(plant(*z[:18], *uu, ptrue), dtype=float).ravel()
        return np.concatenate([dx, np.asarray(um, dtype=float).ravel()])

    rng = np.random.default_rng(1)
    z0 = np.concatenate([rng.uniform(-1e-4, 1e-4, 5), np.zeros(5),
                         [0.002061, 0.002105, 0.002061, 0.002105, 0.002105, 0.002105, 0.002105, 0.002105],
                         [1.1 * ptrue, 1.1 * ptrue**2]])
    n = 2000
    t0 = time.perf_counter()
    for _ in range(n):
        rhs(0.0, z0)
    t_rhs = (time.perf_counter() - t0) / n
    t0 = time.perf_counter()
    sol = solve_ivp(rhs, (0.0, 1.0), z0, method="RK45", rtol=1e-7, atol=1e-7)
    t_sim = time.perf_counter() - t0
    ymax = float(np.max(np.abs(sol.y[:5, sol.t >= 0.05]))) if sol.success else float("nan")
    print(json.dumps({
        "version": f"sympy {sp.__version__}, scipy {scipy.__version__}",
        "derive_s": t_derive, "lambdify_s": t_lambdify, "rhs_s": t_rhs, "sim_s": t_sim,
        "sim_ok": bool(sol.success), "nfev": int(sol.nfev), "ymax_after": ymax,
    }))


if __name__ == "__main__":
    try:
        main()
    except Exception as e:  # pragma: no cover
        print(json.dumps({"error": repr(e)}))
