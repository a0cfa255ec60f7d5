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


def test_an_open_loop_sweep_of_a_system_records_the_columns_of_simulate():
    vdp = pc.load_system(ROOT / "crates/nlcontrol/examples/systems/vanderpol.toml")
    base = {"omega": 1.0, "xi": -0.5, "mu": 1.0, "u": 0.2}
    cases = [{"x1": 0.2 * i, "mu": 0.5 + 0.1 * i, "u": 0.1 * i - 0.2} for i in range(6)]
    runs = pc.sweep(vdp, cases, 3.0, x0=[1.0, 0.0], params=base, points=15)
    for case, r in zip(cases, runs):
        values = dict(base, mu=case["mu"], u=case["u"])
        one = pc.simulate(vdp, 3.0, x0=[case["x1"], 0.0], params=values, points=15)
        assert r.output_names == one.output_names == ["y", "u"]
        np.testing.assert_array_equal(r.x, one.x)
        np.testing.assert_allclose(r.outputs, one.outputs, rtol=0, atol=1e-12)
        assert np.all(r["u"] == case["u"])
    # A model has no such columns.
    m = pc.load_model(PENDULUM)
    assert pc.sweep(m, CASES[:2], 0.1, params=PARAMS)[0].output_names == []


def bearing_cases():
    import tomllib

    path = ROOT / "examples/magbear/systems/magbear.toml"
    doc = tomllib.loads(path.read_text())
    sim, design = doc["simulate"], doc["design"]
    x0 = {k: v for k, v in sim["initial"].items() if not k.startswith("thetabar")}
    rng = np.random.default_rng(7)
    cases = []
    for p in (1e2, 1e4, 1e5):
        for _ in range(2):
            c = {f"x{i}": float(v) for i, v in zip(range(1, 6), rng.uniform(-4.5e-4, 4.5e-4, 5))}
            c.update(p=p, thetabar1=1.1 * p, thetabar2=1.1 * p * p)
            cases.append(c)
    options = dict(x0=x0, params=sim["parameters"], rtol=1e-7, atol=1e-7, law="adaptive_tracking",
                   poles=design["poles"], gain=design["gain"])
    return pc.load_system(path), cases, options


def test_the_bearings_spin_sweep_in_closed_loop_equals_one_run_per_case():
    s, cases, options = bearing_cases()
    results = pc.sweep(s, cases, 0.03, **options)
    for case, r in zip(cases, results):
        assert r.names[-2:] == ["thetabar1", "thetabar2"]
        assert max(abs(r.x[-1][:5])) < 1e-6
    c = cases[3]
    x0 = dict(options["x0"], **{k: v for k, v in c.items() if k.startswith("x")})
    one = pc.simulate(s, 0.03, **dict(options, x0=x0, params={"p": c["p"]}),
                      estimates={"thetabar1": c["thetabar1"], "thetabar2": c["thetabar2"]})
    np.testing.assert_array_equal(one.x, results[3].x)
    assert results[3].output_names == one.output_names == [f"y{i}" for i in range(1, 6)] + [f"u{i}" for i in range(1, 9)]
    np.testing.assert_array_equal(one.outputs, results[3].outputs)
    with pytest.raises(ValueError, match="need a control law"):
        pc.sweep(s, cases, 0.03, law=False, poles=[-1])


def test_dask_sweeps_on_two_worker_processes_equal_the_local_sweeps():
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        require("dask.distributed (pip install 'dask[distributed]')")
    m = pc.load_model(PENDULUM)
    s, cases, options = bearing_cases()
    local = pc.sweep(m, CASES, 3.0, params=PARAMS, points=30)
    local_loop = pc.sweep(s, cases, 0.03, **options)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            remote = pc.sweep(m, CASES, 3.0, params=PARAMS, points=30, client=client)
            remote_loop = pc.sweep(s, cases, 0.03, client=client, **options)
    for a_list, b_list in ((local, remote), (local_loop, remote_loop)):
        assert len(a_list) == len(b_list)
        for a, b in zip(a_list, b_list):
            np.testing.assert_array_equal(a.t, b.t)
            np.testing.assert_array_equal(a.x, b.x)
            assert a.names == b.names


def test_each_case_of_a_sweep_stops_at_its_own_crossing():
    h, v, g, k, floor = pc.symbols("h v g k floor")
    ball = pc.System([h, v], [], [v, -g], [], [k * h], params=[g, k, floor])
    base = {"g": 9.81, "k": 2.0, "floor": 0.0}
    tight = dict(rtol=1e-10, atol=1e-12)
    cases = [{"h": 1.0 + i, "g": 9.81 - 1.1 * i, "floor": 0.1 * i, "k": 1.0 + i} for i in range(6)]
    # A falling ball from different heights under different gravities: t = sqrt(2 h / g).
    runs = pc.sweep(ball, cases, 10.0, x0=[1.0, 0.0], params=base, stop_when="h", stop_direction="falling", **tight)
    for case, r in zip(cases, runs):
        assert r.event_time == pytest.approx((2 * case["h"] / case["g"]) ** 0.5, abs=1e-9)
        assert r.t[-1] == r.event_time and abs(r["h"][-1]) < 1e-8
    # The condition names a parameter and an output, each at the case's value: y1 = k h
    # falls to k floor where h = floor, t = sqrt(2 (h - floor) / g).
    by_stop = {}
    for stop in ("h - floor", "y1 - k*floor"):
        by_stop[stop] = runs = pc.sweep(ball, cases, 10.0, x0=[1.0, 0.0], params=base, stop_when=stop, **tight)
        for case, r in zip(cases, runs):
            exact = (2 * (case["h"] - case["floor"]) / case["g"]) ** 0.5
            assert r.event_time == pytest.approx(exact, abs=1e-9), stop
    # One run per case gives the same event.
    c = cases[3]
    one = pc.simulate(ball, 10.0, x0=[c["h"], 0.0], params=dict(base, g=c["g"], k=c["k"], floor=c["floor"]),
                      stop_when="h - floor", **tight)
    assert one.event_time == by_stop["h - floor"][3].event_time
    # A case that does not cross before tf has no event; the others keep theirs.
    runs = pc.sweep(ball, [{"h": 1.0}, {"h": 1000.0}], 1.0, params=base, stop_when="h")
    assert runs[0].event_time == pytest.approx((2 / 9.81) ** 0.5, abs=1e-6)
    assert runs[1].event_time is None and runs[1].t[-1] == 1.0
    # A name that is no state, parameter or output is raised before any case runs.
    with pytest.raises(pc.SimulationError, match="unknown symbol `height`.*the parameters g, k, floor, or the outputs y1"):
        pc.sweep(ball, cases, 1.0, params=base, stop_when="h - height")
    with pytest.raises(ValueError, match="stop_direction needs stop_when"):
        pc.sweep(ball, cases, 1.0, params=base, stop_direction="rising")


def test_a_closed_loop_sweep_stops_each_case_at_its_own_output_crossing():
    # y = k x2 with x2' = x1 u under io_linearize and pole -1: y = k a e^{-t} from x2(0) = a
    # reaches k/4 at t = ln(4 a), whatever k.
    x1, x2, u, k = pc.symbols("x1 x2 u k")
    s = pc.System([x1, x2], [u], [1, 0], [[0], [x1]], [k * x2], params=[k])
    cases = [{"x2": a, "k": kk} for a, kk in ((0.5, 1.0), (1.0, 2.0), (2.0, 3.0))]
    runs = pc.sweep(s, cases, 5.0, x0=[1.0, 0.5], law="io_linearize", poles=[-1], stop_when="y1 - k/4",
                    rtol=1e-10, atol=1e-12)
    for case, r in zip(cases, runs):
        assert isinstance(r, pc.SimulationResult), r
        assert r.event_time == pytest.approx(np.log(4 * case["x2"]), abs=1e-7)
        assert r.outputs[-1][0] == pytest.approx(case["k"] / 4, abs=1e-7)
    # In closed loop an unknown name comes back as each case's error.
    runs = pc.sweep(s, cases[:2], 1.0, x0=[1.0, 0.5], law="io_linearize", poles=[-1], stop_when="y1 - z")
    assert all(isinstance(r, pc.SimulationError) and "`z`" in str(r) for r in runs)
