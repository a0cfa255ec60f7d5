"""Control systems: relative degrees, decoupling, zero dynamics, linearization."""

import numpy as np
import pytest

import poincare as pc
from conftest import ROOT

VDP = ROOT / "crates/nlcontrol/examples/systems/vanderpol.toml"


def pendulum():
    x1, x2, u, k = pc.symbols("x1 x2 u k")
    return pc.System([x1, x2], [u], [x2, -k * pc.sin(x1)], [[0], [1]], [x1], params=[k])


def test_a_system_built_in_python():
    s = pendulum()
    x1, x2, k = pc.symbols("x1 x2 k")
    assert s.states == [x1, x2] and s.params == [k]
    assert s.relative_degree() == [2]
    d = s.decoupling()
    assert d["r"] == [2] and d["rank"] == 1
    assert d["D"] == pc.Matrix([[1]])
    assert d["c"] == pc.Matrix([-k * pc.sin(x1)])
    z = s.zero_dynamics()
    assert z["constraints"] == [x1, x2] and z["eta"] == []
    assert z["u_star"] == [k * pc.sin(x1)]


def test_a_system_file():
    s = pc.load_system(VDP)
    assert [str(v) for v in s.states] == ["x1", "x2"] and s.outputs == ["y"]
    assert s.relative_degree() == [2]
    with pytest.raises(pc.ControlError, match="omega"):
        s.linearize(numpy=True)
    A, B, C, D = s.linearize(params={"omega": 2.0, "xi": 0.1, "mu": 1.0}, numpy=True)
    np.testing.assert_allclose(A, [[0, 1], [-4, 0.4]], rtol=1e-15)
    np.testing.assert_allclose(B, [[0], [1]])
    np.testing.assert_allclose(C, [[1, 0]])
    np.testing.assert_allclose(D, [[0]])


def test_linearize_gives_a_python_control_state_space():
    try:
        import control
    except ImportError:
        from conftest import require

        require("python-control (pip install control)")
    s = pendulum()
    x1 = pc.symbols("x1")
    ss = s.linearize({x1: np.pi}, {"k": 9.0})
    assert isinstance(ss, control.StateSpace)
    np.testing.assert_allclose(ss.A, [[0, 1], [9.0, 0]], atol=1e-14)
    assert sorted(np.round(np.real(ss.poles()), 12)) == [-3.0, 3.0]


def test_bad_systems():
    x1, x2, u = pc.symbols("x1 x2 u")
    with pytest.raises(pc.ControlError):
        pc.System([x1, x2], [u], [x2], [[0], [1]], [x1])
    with pytest.raises(ValueError, match="not a symbol"):
        pc.System([x1 + 1, x2], [u], [x2, x1], [[0], [1]], [x1])
    with pytest.raises(TypeError):
        pc.System([x1, x2], [u], [x2, "x1"], [[0], [1]], [x1])
    with pytest.raises(pc.ControlError):
        pc.load_system(ROOT / "no_such_system.toml")


def driven_pendulum():
    """x1' = x2, x2' = -k sin x1 + cos(x1) u: A depends on u, B on x."""
    x1, x2, u, k = pc.symbols("x1 x2 u k")
    return pc.System([x1, x2], [u], [x2, -k * pc.sin(x1)], [[0], [pc.cos(x1)]], [x1], params=[k])


def test_linearize_takes_a_state_vector_in_state_order():
    s = driven_pendulum()
    x1, x2, u = pc.symbols("x1 x2 u")
    k = {"k": 9.0}
    # python-control's convention: linearize(sys, xeq, ueq) with arrays.
    want = s.linearize({x1: np.pi / 2, x2: 0.5, u: 2.0}, k, numpy=True)
    for xeq in (np.array([np.pi / 2, 0.5]), [np.pi / 2, 0.5], (np.pi / 2, 0.5)):
        for ueq in (np.array([2.0]), [2.0], {"u": 2.0}):
            got = s.linearize(xeq, k, numpy=True, u=ueq)
            for a, b in zip(got, want):
                np.testing.assert_array_equal(a, b)
    A, B, C, D = want
    # A[1, 0] = -k cos x1 - sin(x1) u = -2, B = (0, cos x1).
    np.testing.assert_allclose(A, [[0, 1], [-2.0, 0]], atol=1e-14)
    np.testing.assert_allclose(B, [[0], [0]], atol=1e-15)
    # The state vector alone: inputs 0.
    A0, _, _, _ = s.linearize(np.array([np.pi / 2, 0.0]), k, numpy=True)
    np.testing.assert_allclose(A0, [[0, 1], [0, 0]], atol=1e-14)
    # Integer arrays are numbers too.
    A1, _, _, _ = s.linearize(np.array([0, 0], dtype=np.int64), k, numpy=True)
    np.testing.assert_allclose(A1, [[0, 1], [-9.0, 0]], atol=1e-14)


def test_linearize_refuses_a_point_it_cannot_read():
    s = driven_pendulum()
    k = {"k": 9.0}
    with pytest.raises(ValueError, match=r"^point: expected 2 values, got 3 \(one per state, in the order x1, x2\)$"):
        s.linearize(np.zeros(3), k)
    with pytest.raises(ValueError, match=r"point: expected 2 values, got 1 \(one per state, in the order x1, x2\)"):
        s.linearize([1.0], k)
    with pytest.raises(ValueError, match=r"point: expected 2 values, got 0"):
        s.linearize([], k)
    with pytest.raises(ValueError, match="1-D"):
        s.linearize(np.zeros((2, 1)), k)
    with pytest.raises(ValueError, match="not a finite number"):
        s.linearize([np.nan, 0.0], k)
    with pytest.raises(TypeError, match="expected a number"):
        s.linearize(["a", 0.0], k)
    with pytest.raises(ValueError, match=r"u: expected 1 values, got 2 \(one per input, in the order u\)"):
        s.linearize([0.0, 0.0], k, u=[1.0, 2.0])
    with pytest.raises(ValueError, match="the input `u` is given in point too"):
        s.linearize({"x1": 0.0, "u": 1.0}, k, u=[1.0])
    with pytest.raises(ValueError, match=r"`k` is neither a state \(x1, x2\) nor an input \(u\); parameters go in params"):
        s.linearize({"k": 9.0})
    # python-control's positional ueq lands on params: said so.
    with pytest.raises(TypeError, match=r"params: expected a dict of parameter values, got ndarray; the inputs in order go in u="):
        s.linearize(np.zeros(2), np.zeros(1))


def test_design_points_take_a_state_vector():
    s = driven_pendulum()
    x1, x2 = pc.symbols("x1 x2")
    with pytest.raises(pc.ControlError) as by_dict:
        s.design("local_zero_dynamics", point={x1: 0.5, x2: 0.0})
    with pytest.raises(pc.ControlError) as by_array:
        s.design("local_zero_dynamics", point=np.array([0.5, 0.0]))
    # The same point read both ways: off the zero-output manifold x1 = 0.
    assert "not on the zero-output manifold" in str(by_array.value)
    assert str(by_array.value) == str(by_dict.value)
    with pytest.raises(ValueError, match=r"point: expected 2 values, got 3 \(one per state, in the order x1, x2\)"):
        s.design("local_zero_dynamics", point=[0.0, 0.0, 0.0])


def test_x0_of_a_system_takes_an_array_and_names_the_states_when_it_is_wrong():
    vdp = pc.load_system(VDP)
    params = {"omega": 1.0, "xi": -0.5, "mu": 1.0, "u": 0.2}
    by_array = pc.simulate(vdp, 1.0, x0=np.array([1.0, 0.0]), params=params, points=4)
    by_dict = pc.simulate(vdp, 1.0, x0={"x1": 1.0, "x2": 0.0}, params=params, points=4)
    np.testing.assert_array_equal(by_array.x, by_dict.x)
    with pytest.raises(ValueError, match=r"x0: expected 2 values, got 3 \(one per state, in the order x1, x2\)"):
        pc.simulate(vdp, 1.0, x0=np.zeros(3), params=params)
    with pytest.raises(ValueError, match=r"x0: expected 2 values, got 1 \(one per state, in the order x1, x2\)"):
        pc.sweep(vdp, [{"mu": 1.0}], 1.0, x0=[1.0], params=params)
