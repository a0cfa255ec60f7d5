"""Benchmark of the Python front end (run by hand: python3 crates/python/bench/bench.py).

1. A compiled right-hand side called from Python on an 18-element NumPy array (the bearing's
   open-loop plant) against the same function called from Rust (the example
   `bench_bearing` of this crate, run in the same command).
2. The bearing's 1 s closed-loop run (adaptive tracking, the file's [design] and [simulate]
   values; design, compilation and integration) from Python against the same run with the
   Rust library (`bench_bearing`) and against `poincare simulate` on the same file (which also
   reads the file and writes its CSV).
3. A 180-case pendulum sweep and the bearing's spin sweep (9 speeds from 10 to 1e5 x 20
   random initial gaps within 0.45 mm, 0.05 s each, adaptive tracking) on local threads and on
   a Dask LocalCluster with 1 and 2 worker processes (cases per second).
"""

import pathlib
import subprocess
import sys
import time
import tomllib

import numpy as np

import poincare as pc

ROOT = pathlib.Path(__file__).resolve().parents[3]
BEARING = ROOT / "examples/magbear/systems/magbear.toml"
CLI = ROOT / "target/release/poincare"


def rust_figures():
    """The Rust side: `bench_bearing` (a prebuilt binary from $POINCARE_BENCH_RUST, else built
    and run by cargo): nanoseconds per rhs call, and the closed loop's milliseconds and steps."""
    import os

    binary = os.environ.get("POINCARE_BENCH_RUST")
    cmd = [binary] if binary else ["cargo", "run", "-q", "--release", "-p", "poincare-python", "--example", "bench_bearing"]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True, cwd=ROOT).stdout
    fields = {line.split()[0]: line.split()[1:] for line in out.splitlines() if line.strip()}
    return float(fields["rhs_ns"][0]) * 1e-9, float(fields["closed_loop_ms"][0]) * 1e-3, int(fields["closed_loop_ms"][1])


def best(f, repeat=5):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return min(times)


def main():
    doc = tomllib.loads(BEARING.read_text())
    sim = doc["simulate"]
    s = pc.load_system(BEARING)
    params = dict(sim["parameters"])
    initial = dict(sim["initial"])
    x0 = {k: v for k, v in initial.items() if not k.startswith("thetabar")}
    estimates = {k: v for k, v in initial.items() if k.startswith("thetabar")}

    rust_rhs, rust_loop, rust_steps = rust_figures()
    f = s.compile(params)
    x = np.array([x0.get(str(v), 0.0) for v in s.states])
    n = 100_000

    def calls():
        for _ in range(n):  # each result is dropped at once, as a solver step would use it
            f(0.0, x)

    per_call = best(calls, 5) / n
    print(f"compiled rhs, 18 states: {per_call * 1e6:.2f} us per call from Python, {rust_rhs * 1e6:.3f} us from Rust, "
          f"{(per_call - rust_rhs) * 1e6:.2f} us above the Rust call")

    design = doc["design"]

    def run():
        return pc.simulate(s, sim["tf"], x0=x0, params=params, rtol=sim["rtol"], atol=sim["atol"],
                           law=sim["law"], estimates=estimates, poles=design["poles"], gain=design["gain"])

    py_time = best(lambda: run())
    r = run()
    cli_time = best(lambda: subprocess.run([CLI, "simulate", BEARING, "--out", "/tmp/bench_bearing.csv"],
                                           check=True, capture_output=True))
    print(f"bearing 1 s closed loop: Python {py_time * 1e3:.2f} ms, Rust library {rust_loop * 1e3:.2f} ms "
          f"(ratio {py_time / rust_loop:.2f}; {r.stats['steps']} and {rust_steps} steps), poincare simulate "
          f"{cli_time * 1e3:.1f} ms, |x1(1)| = {abs(r['x1'][-1]):.3g}")

    m = pc.load_model(ROOT / "docs/examples/double_pendulum.toml")
    P = {"m1": 1.0, "m2": 0.5, "l1": 1.0, "l2": 0.8, "g": 9.81}
    rng = np.random.default_rng(1)
    cases = [{"theta1": float(a), "theta2": float(b), "g": g}
             for g in np.linspace(9.0, 10.0, 9) for a, b in rng.uniform(-1.5, 1.5, (20, 2))]
    local = best(lambda: pc.sweep(m, cases, 10.0, params=P, rtol=1e-8, atol=1e-10), 3)
    print(f"pendulum sweep, {len(cases)} cases of 10 s, local threads: {len(cases) / local:.0f} cases/s")
    spin = []
    for p in [10.0 ** (1 + k / 2) for k in range(9)]:
        for _ in range(20):
            c = {f"x{i}": float(v) for i, v in zip(range(1, 6), rng.uniform(-4.5e-4, 4.5e-4, 5))}
            c.update(p=p, thetabar1=1.1 * p, thetabar2=1.1 * p * p)
            spin.append(c)
    loop = dict(x0=x0, params=params, rtol=sim["rtol"], atol=sim["atol"], law=sim["law"],
                poles=design["poles"], gain=design["gain"])
    res = []
    t_spin = best(lambda: res.append(pc.sweep(s, spin, 0.05, **loop)), 1)
    worst = max(max(abs(r.x[-1][:5])) for r in res[0])
    print(f"bearing spin sweep, {len(spin)} cases of 0.05 s, local threads: {len(spin) / t_spin:.0f} cases/s "
          f"(largest final gap {worst:.2g} m)")
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        print("dask.distributed not installed: pip install 'dask[distributed]'")
        return
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None) as c:
            with Client(c) as client:
                pc.sweep(m, cases[:4], 1.0, params=P, client=client)  # workers import poincare
                t = best(lambda: pc.sweep(m, cases, 10.0, params=P, rtol=1e-8, atol=1e-10, client=client), 3)
                print(f"pendulum sweep on Dask, {workers} worker process(es): {len(cases) / t:.0f} cases/s")
                t = best(lambda: pc.sweep(s, spin, 0.05, client=client, **loop), 1)
                print(f"bearing spin sweep on Dask, {workers} worker process(es): {len(spin) / t:.0f} cases/s")


if __name__ == "__main__":
    sys.exit(main())
