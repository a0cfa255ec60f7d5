"""`poincare.lqr`: the continuous-time LQR of poincare-nlcontrol from Python."""

import numpy as np
import pytest

import poincare as pc
from conftest import require


def test_the_double_integrator_in_closed_form():
    # A = [[0, 1], [0, 0]], B = [0, 1]ᵀ, Q = I, R = 1: P = [[√3, 1], [1, √3]], K = [1, √3], and
    # A − BK has the characteristic polynomial s² + √3 s + 1.
    r3 = np.sqrt(3.0)
    K, P, E = pc.lqr([[0, 1], [0, 0]], [0, 1], np.eye(2), 1)
    assert K.shape == (1, 2) and P.shape == (2, 2) and E.dtype == complex
    np.testing.assert_allclose(K, [[1, r3]], rtol=1e-12)
    np.testing.assert_allclose(P, [[r3, 1], [1, r3]], rtol=1e-12)
    np.testing.assert_allclose(E, [-r3 / 2 - 0.5j, -r3 / 2 + 0.5j], rtol=1e-12)


def test_a_scalar_plant_in_closed_form():
    # x' = a x + b u, cost q x² + r u²: P = r (a + √(a² + b² q / r)) / b², K = b P / r.
    a, b, q, r = 2.0, 0.5, 3.0, 0.25
    p = r * (a + np.sqrt(a**2 + b**2 * q / r)) / b**2
    K, P, E = pc.lqr([[a]], [[b]], [[q]], [[r]])
    np.testing.assert_allclose(P, [[p]], rtol=1e-12)
    np.testing.assert_allclose(K, [[b * p / r]], rtol=1e-12)
    np.testing.assert_allclose(E, [a - b * b * p / r], rtol=1e-12)


def test_agrees_with_scipy_on_a_random_plant():
    try:
        import scipy.linalg
    except ImportError:
        require("SciPy (pip install scipy)")
    rng = np.random.default_rng(7)
    n, m = 6, 2
    A = rng.normal(size=(n, n))
    B = rng.normal(size=(n, m))
    L = rng.normal(size=(n, n))
    Q = L @ L.T + 0.1 * np.eye(n)
    R = np.diag([0.5, 2.0])
    want = scipy.linalg.solve_continuous_are(A, B, Q, R)
    K, P, E = pc.lqr(A, B, Q, R)
    np.testing.assert_allclose(P, want, rtol=1e-9, atol=1e-9 * np.abs(want).max())
    np.testing.assert_allclose(K, np.linalg.solve(R, B.T @ want), rtol=1e-8, atol=1e-9)
    assert (E.real < 0).all()
    np.testing.assert_allclose(np.sort_complex(E), np.sort_complex(np.linalg.eigvals(A - B @ K)), rtol=1e-9)


def test_bad_arguments():
    with pytest.raises(ValueError, match="B: expected a 2 × 1 matrix, got 3 × 1"):
        pc.lqr(np.eye(2), [0, 0, 1], np.eye(2), 1)
    with pytest.raises(ValueError, match="A: expected a 2 × 2 matrix"):
        pc.lqr(np.ones((2, 3)), [0, 1], np.eye(2), 1)
    with pytest.raises(ValueError, match="R: expected a 1 × 1 matrix"):
        pc.lqr(np.eye(2), [0, 1], np.eye(2), np.eye(2))
    with pytest.raises(ValueError, match="Q: NaN is not a finite number"):
        pc.lqr(np.eye(2), [0, 1], [[1, 0], [0, np.nan]], 1)
    with pytest.raises(ValueError, match="2-D"):
        pc.lqr(np.eye(2), [0, 1], [1, 1], 1)
    with pytest.raises(pc.ControlError, match="R is singular"):
        pc.lqr(np.eye(2), [0, 1], np.eye(2), 0)
    # An unstable mode the input does not reach: not stabilizable.
    with pytest.raises(pc.ControlError, match="lqr"):
        pc.lqr([[1, 0], [0, -1]], [0, 1], np.eye(2), 1)
