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
