"""Peer of `cargo xtask bench-magbear`: CasADi builds the SX graph of the bearing's drift terms
c (with θ̂ = (p, p²)) and decoupling matrix D by Lie derivatives, generates C, which is compiled
with `cc -O2` and timed in a C loop.

Prints one JSON object; {"missing": ...} when CasADi is absent."""
import json
import os
import subprocess
import sys
import tempfile
import time

try:
    import casadi as ca
    import numpy as np
except ImportError as e:  # pragma: no cover
    print(json.dumps({"missing": str(e)}))
    sys.exit(0)

from magbear_plant import INPUT_GAIN, plant


def build():
    x = ca.SX.sym("x", 18)
    # th = (p̂, p̂²); CasADi forms p·p itself, so the second entry is unused by the graph.
    th = ca.SX.sym("th", 2)
    p = th[0]
    f = plant([x[i] for i in range(18)], p)
    f = ca.vertcat(*f)
    G = ca.SX.zeros(18, 8)
    for i in range(8):
        G[10 + i, i] = INPUT_GAIN
    rows_c, rows_D = [], []
    for i in range(5):
        phi = x[i]
        for _ in range(2):
            phi = ca.mtimes(ca.jacobian(phi, x), f)
        grad = ca.jacobian(phi, x)
        rows_D.append(ca.mtimes(grad, G))
        rows_c.append(ca.mtimes(grad, f))
    c = ca.vertcat(*rows_c)
    D = ca.vertcat(*rows_D)
    return ca.Function("magbear_cD", [x, th], [c, D], ["x", "th"], ["c", "D"])


HARNESS = r"""
#include <stdio.h>
#include <time.h>
int magbear_cD(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int main(void) {
  double x[18] = {1e-5, -2e-5, 3e-5, -1e-5, 2e-5, 0, 0, 0, 0, 0,
                  0.002061, 0.002105, 0.002061, 0.002105, 0.002105, 0.002105, 0.002105, 0.002105};
  double th[2] = {1.1e4, 1.21e8}, c[5], D[40], w[4096];
  const double* arg[2] = {x, th}; double* res[2] = {c, D};
  long n = 2000000; double acc = 0;
  struct timespec a, b;
  clock_gettime(CLOCK_MONOTONIC, &a);
  for (long i = 0; i < n; i++) { x[0] = 1e-5 + 1e-12 * (double)(i & 7); magbear_cD(arg, res, 0, w, 0); acc += c[0] + D[0]; }
  clock_gettime(CLOCK_MONOTONIC, &b);
  double s = (b.tv_sec - a.tv_sec) + 1e-9 * (b.tv_nsec - a.tv_nsec);
  printf("%.9e %.17e\n", s / n, acc);
  return 0;
}
"""


def main():
    t0 = time.perf_counter()
    fn = build()
    t_graph = time.perf_counter() - t0
    d = tempfile.mkdtemp(prefix="magbear_casadi_")
    cwd = os.getcwd()
    os.chdir(d)
    try:
        t0 = time.perf_counter()
        cg = ca.CodeGenerator("magbear_cD.c", {"with_header": True})
        cg.add(fn)
        cg.generate()
        t_gen = time.perf_counter() - t0
        with open("harness.c", "w") as fh:
            fh.write('#include "magbear_cD.h"\n' + HARNESS.replace("int magbear_cD(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);", ""))
        t0 = time.perf_counter()
        subprocess.run(["cc", "-O2", "-o", "bench", "harness.c", "magbear_cD.c", "-lm"], check=True, capture_output=True)
        t_cc = time.perf_counter() - t0
        out = subprocess.run(["./bench"], check=True, capture_output=True, text=True).stdout.split()
        per_call = float(out[0])
    finally:
        os.chdir(cwd)
    print(json.dumps({"version": f"casadi {ca.__version__}", "graph_s": t_graph, "codegen_s": t_gen,
                      "cc_s": t_cc, "cD_call_s": per_call, "nodes": int(fn.n_nodes())}))


if __name__ == "__main__":
    try:
        main()
    except Exception as e:  # pragma: no cover
        print(json.dumps({"error": repr(e)}))
