"""poincare: symbolic multibody dynamics and nonlinear control from Python.

A front end over the Rust crates of poincare: expressions (:class:`Expr`, :class:`Matrix`),
multibody models (:func:`load_model`), control systems (:class:`System`, :func:`load_system`)
and native-code simulation (:func:`simulate`, ``Model.compile``).
"""

from . import _core
from ._core import (
    CompiledRhs,
    ControlError,
    Error,
    Expr,
    ExprError,
    InternalError,
    Matrix,
    Model,
    ModelError,
    SimulationError,
    SimulationResult,
    System,
    call,
    functions,
    designs,
    load_system,
    symbols,
)
from ._sympy import from_sympy, to_sympy

__all__ = [
    "CompiledRhs",
    "ControlError",
    "Error",
    "Expr",
    "ExprError",
    "InternalError",
    "Matrix",
    "Model",
    "ModelError",
    "SimulationError",
    "SimulationResult",
    "System",
    "call",
    "designs",
    "functions",
    "from_sympy",
    "load_model",
    "load_system",
    "parse",
    "pi",
    "E",
    "simulate",
    "symbols",
    "to_sympy",
]

#: The constant pi.
pi = _core.pi()
#: Euler's number e.
E = _core.e()


def parse(text):
    """Reads an expression in the CAS syntax: ``parse("x^2*sin(y)")``."""
    return _core.parse_expr(text)


def load_model(path):
    """Reads a multibody model: a TOML model file or a ``.urdf`` robot (fixed base)."""
    import os

    return _core.load_model_file(os.fspath(path))


def simulate(
    model,
    tf,
    x0=None,
    params=None,
    t0=0.0,
    rtol=None,
    atol=None,
    method="dopri5",
    points=None,
    law=None,
    reference=None,
    estimates=None,
    **options,
):
    """Integrates a :class:`Model` (states ``q`` then ``p``) or a :class:`System` from ``t0``
    to ``tf``.

    ``x0`` is a sequence or a dict by state name (missing states are 0); ``params`` a dict by
    symbol or name (a system's inputs too, constant, default 0, when there is no law);
    ``method`` is ``"dopri5"`` or ``"rosenbrock"``; ``points`` records at that many equal
    intervals instead of at every step.

    A system runs in closed loop under ``law`` (``"io_linearize"``, ``"adaptive_tracking"``,
    ``"approximate_adaptive_tracking"``, ``"adaptive_backstepping"``, as ``poincare simulate
    --law``) with the design options as keywords (``poles=[-2, -3]``, ``gain=10``,
    ``observer_poles``, ``step_gains``), ``reference`` one expression of ``t`` per output (a
    list, or a dict by output label; default 0) and ``estimates`` the initial parameter
    estimates by name (default 0). The estimates are recorded after the states.

    Returns a :class:`SimulationResult` with NumPy ``t`` and ``x``, ``names`` and
    ``to_pandas()``.
    """
    return _core.simulate_model(
        model, tf, x0, params, t0, rtol, atol, method, points, law, reference, estimates, options
    )


def _function(name):
    def f(*args):
        return _core.call(name, *args)

    f.__name__ = name
    f.__doc__ = f"The function ``{name}`` applied to expressions."
    return f


# One Python function per registered function of the CAS: poincare.sin(x), poincare.atan2(y, x), …
for _name in _core.functions():
    if _name.isidentifier() and _name not in globals():
        globals()[_name] = _function(_name)
        __all__.append(_name)
del _name
