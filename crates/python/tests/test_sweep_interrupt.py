"""Sweeps that are stopped: Ctrl-C in a local sweep (open and closed loop), and a Dask worker
killed while it runs a case."""

import _thread
import os
import signal
import threading
import time

import numpy as np
import pytest

import poincare as pc
from conftest import ROOT, require

PENDULUM = ROOT / "docs/examples/double_pendulum.toml"
BEARING = ROOT / "examples/magbear/systems/magbear.toml"
PARAMS = {"m1": 1.0, "m2": 0.5, "l1": 1.0, "l2": 0.8, "g": 9.81}


def interrupted_after(seconds, run):
    """Runs `run()` with Ctrl-C sent after `seconds`; returns how long it took to stop."""
    threading.Timer(seconds, _thread.interrupt_main).start()
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        run()
    return time.monotonic() - start


def test_ctrl_c_stops_a_local_sweep_and_the_next_one_runs():
    x, v = pc.symbols("x v")
    fast = pc.System([x, v], [], [v, -1e6 * x], [], [x])
    cases = [{"x": 1.0 + 0.1 * i} for i in range(8)]
    took = interrupted_after(0.3, lambda: pc.sweep(fast, cases, 1e5, x0=[1.0, 0.0], rtol=1e-12, atol=1e-14, points=10))
    assert took < 10.0
    done = pc.sweep(fast, cases, 1e-3, x0=[1.0, 0.0])
    assert all(isinstance(r, pc.SimulationResult) for r in done)


def test_ctrl_c_stops_a_closed_loop_sweep():
    s = pc.load_system(BEARING)
    cases = [{"p": p, "thetabar1": 1.1 * p, "thetabar2": 1.1 * p * p} for p in (1e2, 1e3, 1e4, 1e5)]
    took = interrupted_after(0.5, lambda: pc.sweep(s, cases, 1e4))
    assert took < 10.0


def test_ctrl_c_in_a_closed_loop_sweep_starts_no_more_cases():
    # Many short cases: the time goes to each case's design and compilation, before its first
    # right-hand-side evaluation, so only a check before each case stops the sweep early.
    s = pc.load_system(BEARING)
    cases = [{"p": 1e3 * (1 + 1e-4 * i), "thetabar1": 1.1e3, "thetabar2": 1.1e6} for i in range(2000)]
    start = time.monotonic()
    full = pc.sweep(s, cases, 1e-3)
    whole = time.monotonic() - start
    assert all(isinstance(r, pc.SimulationResult) for r in full)
    # Interrupted a tenth of the way in, the sweep ends well before the full sweep's time
    # (without the check it takes about as long).
    took = interrupted_after(whole / 10, lambda: pc.sweep(s, cases, 1e-3))
    assert took < whole / 2, f"interrupted after {whole / 10:.2f} s, took {took:.2f} s of {whole:.2f} s"


def test_a_dask_worker_killed_mid_sweep_fails_its_cases_and_the_others_are_kept():
    try:
        import dask
        from dask.distributed import Client, LocalCluster
    except ImportError:
        require("dask.distributed (pip install 'dask[distributed]')")
    m = pc.load_model(PENDULUM)
    # The first chunk is stiff (g = 1e11 takes many seconds); the other chunks take milliseconds.
    slow = [{"theta1": 0.1, "g": 1e11}] * 2
    fast = [{"theta1": 0.05 * i, "g": 9.0 + 0.1 * i} for i in range(6)]
    cases = slow + fast
    local = pc.sweep(m, fast, 3.0, params=PARAMS, points=30)
    killed = {}

    def kill_the_busy_worker(client):
        # Once the fast chunks are done (the idle worker steals those queued behind the slow
        # one) only the slow chunk is left, on one worker: kill that worker.
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            time.sleep(0.2)
            busy = [w for w, tasks in client.processing().items() if tasks]
            if len(busy) == 1 and len(client.processing()[busy[0]]) == 1:
                pid = client.run(os.getpid, workers=busy)[busy[0]]
                os.kill(pid, signal.SIGKILL)
                killed["worker"] = busy[0]
                return

    # A task whose worker dies is not retried on another worker: the sweep reports it.
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
            with Client(cluster) as client:
                killer = threading.Thread(target=kill_the_busy_worker, args=(client,))
                killer.start()
                start = time.monotonic()
                results = pc.sweep(m, cases, 3.0, params=PARAMS, points=30, client=client, chunks=4)
                took = time.monotonic() - start
                killer.join()
    assert killed, "no worker was busy alone"
    assert took < 30.0
    assert len(results) == len(cases)
    for r in results[:2]:
        assert isinstance(r, pc.Error)
        assert "the sweep chunk failed on its worker" in str(r)
    for r, want in zip(results[2:], local):
        assert isinstance(r, pc.SimulationResult), r
        np.testing.assert_array_equal(r.x, want.x)
