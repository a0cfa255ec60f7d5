"""Matrices: algebra, Jacobians, determinants, inverses and NumPy values."""

import numpy as np
import pytest

import poincare as pc

x, y = pc.symbols("x y")


def test_shape_indexing_and_products():
    m = pc.Matrix([[x, y], [1, x * y]])
    assert m.shape == (2, 2)
    assert m[0, 1] == y and m[-1, -1] == x * y
    assert m[1] == [pc.Expr(1), x * y]
    v = pc.Matrix([x, y])
    assert v.shape == (2, 1) and v[1] == y
    assert (m @ v)[0] == x**2 + y**2
    assert (2 * m)[0, 0] == 2 * x
    assert m.T[0, 1] == pc.Expr(1)
    assert m + m == 2 * m
    with pytest.raises(IndexError):
        m[2, 0]
    with pytest.raises(pc.ExprError):
        m @ pc.Matrix([[1, 2, 3]])
    with pytest.raises(TypeError):
        pc.Matrix("x")


def test_jacobian_det_inv_and_numpy():
    f = pc.Matrix([x**2 * y, pc.sin(x) + y])
    j = f.jacobian([x, y])
    assert j == pc.Matrix([[2 * x * y, x**2], [pc.cos(x), 1]])
    d = j.det()
    vals = {x: 0.3, y: -1.2}
    jn = j.to_numpy(vals)
    assert jn.shape == (2, 2) and jn.dtype == np.float64
    assert abs(d.evaluate(vals) - np.linalg.det(jn)) < 1e-12
    np.testing.assert_allclose(j.inv().to_numpy(vals), np.linalg.inv(jn), rtol=1e-12)
    with pytest.raises(pc.ExprError, match="no value for y"):
        j.to_numpy({x: 1.0})


def test_matrix_sympy_round_trip(sympy):
    m = pc.Matrix([[x, pc.exp(y)], [1, x * y]])
    s = m.to_sympy()
    assert s.shape == (2, 2)
    assert pc.from_sympy(s) == m
    assert pc.from_sympy(s.det()).evaluate({x: 0.5, y: 0.25}) == pytest.approx(m.det().evaluate({x: 0.5, y: 0.25}))
