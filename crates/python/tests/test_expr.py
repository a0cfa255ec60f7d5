"""Expressions: operators, calculus, printing, identity, and agreement with SymPy."""

import math
import pickle
import random

import pytest

import poincare as pc

x, y, z = pc.symbols("x y z")


def close(a, b, tol=1e-9):
    return abs(a - b) <= tol * max(1.0, abs(a), abs(b))


def test_symbols_and_parse_are_the_same_nodes():
    assert pc.parse("x") == x
    assert hash(pc.parse("x*y + 1")) == hash(x * y + 1)
    assert pc.parse("x*y + 1") == x * y + 1
    assert pc.symbols("w") == pc.parse("w")
    assert pc.symbols("a, b") == pc.symbols("a b")
    assert {x, pc.parse("x"), y} == {x, y}
    assert x != y
    assert (x == 1) is False


def test_operators_with_ints_and_floats_and_reflected():
    assert 1 + x == x + 1
    assert 2 - x == -(x - 2)
    assert 3 * x == x * 3
    assert (1 / x) * x == pc.Expr(1)
    assert (x**2).diff(x) == 2 * x
    assert 2**x == pc.parse("2^x")
    assert -x == pc.parse("-x")
    assert +x == x
    assert float(pc.Expr(1) / 3 * 3) == 1.0
    assert close(float(x.subs({x: 0.5}) * 2.5), 1.25)
    big = 10**30
    assert pc.Expr(big) == pc.parse(str(big))
    assert float(pc.Expr(big) + 1) == float(big + 1)


def test_calculus_and_rewriting():
    e = x**3 * pc.sin(y)
    assert e.diff(x) == 3 * x**2 * pc.sin(y)
    assert e.diff(x, 2) == 6 * x * pc.sin(y)
    assert e.subs({x: 2, "y": 0}) == pc.Expr(0)
    assert e.subs([(y, z)]) == x**3 * pc.sin(z)
    a, t = pc.symbols("a t")
    assert (a * pc.sin(t) ** 2 + a * pc.cos(t) ** 2).simplify() == a
    assert ((x + y) ** 2).expand() == x**2 + 2 * x * y + y**2
    s = pc.exp(x).series([x], [0], 3)
    assert s == 1 + x + x**2 / 2 + x**3 / 6
    assert pc.sin(x).series(x, 0, 4) == x - x**3 / 6
    assert (pc.exp(x) * pc.cos(y)).series([x, y], [0, 0], 2) == 1 + x + x**2 / 2 - y**2 / 2
    assert e.free_symbols == {x, y}
    assert float(pc.parse("2^(1/2)")) == math.sqrt(2)
    assert close(float(pc.pi), math.pi)
    assert close(e.evaluate({x: 2.0, "y": 1.0}), 8 * math.sin(1.0))


def test_printing():
    e = pc.sin(x) / x
    assert str(e) == repr(e)
    assert pc.parse(str(e)) == e
    assert e._repr_latex_().startswith("$") and "\\sin" in e._repr_latex_()
    assert pickle.loads(pickle.dumps(e)) == e


def test_bad_input_raises_clear_exceptions():
    with pytest.raises(pc.ExprError, match="parse error at column"):
        pc.parse("x +* 2")
    with pytest.raises(TypeError):
        x + "y"
    with pytest.raises(TypeError):
        pc.Expr([1, 2])
    with pytest.raises(TypeError, match="symbols"):
        float(x + 1)
    with pytest.raises(pc.ExprError):
        x / 0
    with pytest.raises(ValueError, match="finite"):
        x + float("nan")
    with pytest.raises(pc.ExprError, match="no value for y"):
        (x + y).evaluate({x: 1.0})
    with pytest.raises(ValueError, match="not a symbol"):
        (x * y).diff(x + 1)
    with pytest.raises(pc.ExprError):
        pc.call("no_such_function", x)
    with pytest.raises(TypeError):
        x.subs(3)
    assert issubclass(pc.ExprError, pc.Error) and issubclass(pc.Error, Exception)


def test_a_panic_becomes_an_exception():
    with pytest.raises(pc.InternalError, match="internal error: checked"):
        pc._core._check_panic_guard("checked")
    # the interpreter is still fine
    assert x + 1 == 1 + x


# Random expressions over the CAS's function set, each with a domain where it is smooth.
UNARY = {
    "sin": lambda a: a,
    "cos": lambda a: a,
    "tan": lambda a: pc.tanh(a),
    "asin": lambda a: pc.tanh(a) / 2,
    "acos": lambda a: pc.tanh(a) / 2,
    "atan": lambda a: a,
    "exp": lambda a: a / 2,
    "log": lambda a: 2 + a * a,
    "sqrt": lambda a: 1 + a * a,
    "abs": lambda a: 1 + a * a,
    "sign": lambda a: 1 + a * a,
    "sinh": lambda a: a / 2,
    "cosh": lambda a: a / 2,
    "tanh": lambda a: a,
}


def random_expr(rng, depth):
    if depth == 0:
        return rng.choice([x, y, z, pc.Expr(rng.randint(1, 5)), pc.Expr(rng.randint(1, 7)) / 3, pc.Expr(0.25)])
    k = rng.randrange(7)
    a = random_expr(rng, depth - 1)
    b = random_expr(rng, depth - 1)
    if k == 0:
        return a + b
    if k == 1:
        return a - 2 * b
    if k == 2:
        return a * b
    if k == 3:
        return a / (2 + b * b)
    if k == 4:
        return a ** rng.randint(2, 3)
    if k == 5:
        return pc.atan2(a, 2 + b * b)
    name = rng.choice(sorted(UNARY))
    return getattr(pc, name)(UNARY[name](a))


def test_the_function_set_is_covered():
    assert set(UNARY) | {"atan2"} <= set(pc.functions())


def test_random_expressions_agree_with_sympy_at_random_points(sympy):
    rng = random.Random(12)
    sx, sy, sz = sympy.symbols("x y z", real=True)
    real = {sympy.Symbol(n): sympy.Symbol(n, real=True) for n in "xyz"}
    for _ in range(60):
        e = random_expr(rng, 3)
        s = e.to_sympy().xreplace(real)
        back = pc.from_sympy(s)
        de = e.diff(x)
        ds = sympy.diff(s, sx)
        for _ in range(3):
            p = {x: rng.uniform(-0.9, 0.9), y: rng.uniform(-0.9, 0.9), z: rng.uniform(-0.9, 0.9)}
            sp = {sx: p[x], sy: p[y], sz: p[z]}
            v = e.evaluate(p)
            sv = s.evalf(30, subs=sp)
            assert sv.is_real, (e, s, sv)
            assert close(v, float(sv)), (e, s)
            assert close(back.evaluate(p), v), (e, back)
            assert close(de.evaluate(p), float(ds.evalf(30, subs=sp)), 1e-8), (e, de, ds)


def test_from_sympy_reads_each_function(sympy):
    sx = sympy.Symbol("x")
    for name in sorted(UNARY) + ["atan2"]:
        f = {"abs": sympy.Abs}.get(name) or getattr(sympy, name)
        arg = sympy.Rational(1, 3) + sx / 5
        s = f(arg, 2 + sx**2) if name == "atan2" else f(arg)
        e = pc.from_sympy(s)
        assert close(e.evaluate({x: 0.3}), float(s.subs(sx, 0.3).evalf(30))), name
        assert pc.from_sympy(e.to_sympy()) == e, name
    assert pc.from_sympy(sympy.pi * sympy.E) == pc.pi * pc.E
    assert pc.from_sympy(sympy.Rational(2, 7) * sx) == pc.Expr(2) / 7 * x
    with pytest.raises(pc.ExprError, match="no poincare form"):
        pc.from_sympy(sympy.oo)
