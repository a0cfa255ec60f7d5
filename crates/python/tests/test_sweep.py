"""Sweeps: local threads and Dask workers give the runs of `simulate`, in order."""

import numpy as np
import pytest

import poincare as pc
from conftest import ROOT, require

PENDULUM = ROOT / "docs/examples/double_pendulum.toml"
PARAMS = {"m1": 1.0, "m2": 0.5, "l1": 1.0, "l2": 0.8, "g": 9.81}
CASES = [{"theta1": 0.05 * i, "g": 9.0 + 0.1 * i} for i in range(24)]


def test_a_local_sweep_equals_one_run_per_case():
    m = pc.load_model(PENDULUM)
    results = pc.sweep(m, CASES, 3.0, params=PARAMS, points=30)
    assert len(results) == len(CASES)
    for case, r in zip(CASES[::5], results[::5]):
        one = pc.simulate(m, 3.0, x0={"theta1": case["theta1"]}, params=dict(PARAMS, g=case["g"]), points=30)
        np.testing.assert_array_equal(r.x, one.x)


def test_a_failed_case_is_reported_and_the_others_kept():
    x, k = pc.symbols("x k")
    s = pc.System([x], [], [k * x**2], [], [x], params=[k])
    results = pc.sweep(s, [{"k": -1.0}, {"k": 1.0}, {"k": -2.0}], 5.0, x0=[1.0])
    assert isinstance(results[1], pc.SimulationError)
    assert isinstance(results[0], pc.SimulationResult) and isinstance(results[2], pc.SimulationResult)
    assert results[0]["x"][-1] == pytest.approx(1 / 6, rel=1e-5)
    with pytest.raises(ValueError, match="neither a state nor a parameter"):
        pc.sweep(s, [{"q": 1.0}], 1.0, x0=[1.0], params={"k": 1.0})


def test_a_dask_sweep_on_two_worker_processes_equals_the_local_sweep():
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        require("dask.distributed (pip install 'dask[distributed]')")
    m = pc.load_model(PENDULUM)
    local = pc.sweep(m, CASES, 3.0, params=PARAMS, points=30)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            remote = pc.sweep(m, CASES, 3.0, params=PARAMS, points=30, client=client)
    assert len(remote) == len(local)
    for a, b in zip(local, remote):
        np.testing.assert_array_equal(a.t, b.t)
        np.testing.assert_array_equal(a.x, b.x)
        assert a.names == b.names
