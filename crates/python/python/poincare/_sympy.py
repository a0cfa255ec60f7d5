"""SymPy conversion (SymPy is imported only when a conversion is asked for).

``to_sympy`` reads the printed text of an expression with SymPy's parser (``^`` as power,
the CAS's function names mapped to SymPy's); ``from_sympy`` walks the SymPy tree and builds
the expression with poincare's own operations.
"""

from . import _core


def _sympy():
    try:
        import sympy
    except ImportError as e:  # pragma: no cover - exercised only without SymPy
        raise ImportError("SymPy conversion needs SymPy: pip install sympy") from e
    return sympy


def _namespace(sympy, exprs):
    ns = {
        "abs": sympy.Abs,
        "sign": sympy.sign,
        "atan2": sympy.atan2,
        "E": sympy.E,
        "pi": sympy.pi,
        "inf": sympy.oo,
    }
    for e in exprs:
        for s in e.free_symbols:
            ns[s.name] = sympy.Symbol(s.name)
    return ns


def to_sympy(obj):
    """The SymPy form of an :class:`Expr` or a :class:`Matrix`."""
    sympy = _sympy()
    from sympy.parsing.sympy_parser import convert_xor, parse_expr, standard_transformations

    transformations = standard_transformations + (convert_xor,)
    if isinstance(obj, _core.Matrix):
        rows = obj.tolist()
        ns = _namespace(sympy, [e for row in rows for e in row])
        return sympy.Matrix(
            obj.shape[0],
            obj.shape[1],
            [parse_expr(str(e), local_dict=ns, transformations=transformations) for row in rows for e in row],
        )
    if not isinstance(obj, _core.Expr):
        raise TypeError(f"to_sympy: expected an Expr or a Matrix, got {type(obj).__name__}")
    return parse_expr(str(obj), local_dict=_namespace(sympy, [obj]), transformations=transformations)


_FUNCTIONS = {"Abs": "abs"}


def from_sympy(s):
    """A poincare :class:`Expr` (or :class:`Matrix`) from a SymPy expression (or matrix)."""
    sympy = _sympy()
    if isinstance(s, sympy.MatrixBase):
        return _core.Matrix([[from_sympy(s[i, j]) for j in range(s.cols)] for i in range(s.rows)])
    s = sympy.sympify(s)
    if s.is_Symbol:
        return _core.symbols(s.name)
    if s.is_Integer:
        return _core.Expr(int(s))
    if s.is_Rational:
        return _core.Expr(int(s.p)) / int(s.q)
    if s.is_Float:
        return _core.Expr(float(s))
    if s is sympy.pi:
        return _core.pi()
    if s is sympy.E:
        return _core.e()
    if s is sympy.oo or s is sympy.zoo or s is sympy.nan or s is -sympy.oo:
        raise _core.ExprError(f"from_sympy: {s} has no poincare form")
    if s.is_Add:
        out = _core.Expr(0)
        for a in s.args:
            out = out + from_sympy(a)
        return out
    if s.is_Mul:
        out = _core.Expr(1)
        for a in s.args:
            out = out * from_sympy(a)
        return out
    if s.is_Pow:
        return from_sympy(s.base) ** from_sympy(s.exp)
    if isinstance(s, sympy.Function):
        name = type(s).__name__
        name = _FUNCTIONS.get(name, name)
        args = [from_sympy(a) for a in s.args]
        if name in _core.functions():
            return _core.call(name, *args)
        raise _core.ExprError(f"from_sympy: the function `{name}` has no poincare counterpart")
    raise _core.ExprError(f"from_sympy: cannot convert {s!r} ({type(s).__name__})")
