"""poincare: symbolic multibody dynamics and nonlinear control from Python.

A front end over the Rust crates of poincare: expressions (:class:`Expr`, :class:`Matrix`),
multibody models and ODE model files (:func:`load_model`), control systems (:class:`System`, :func:`load_system`)
and native-code simulation (:func:`simulate`, ``Model.compile``).
"""

from . import _core, _defaults
from ._core import (
    CodegenError,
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
    "CodegenError",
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
    "codegen",
    "designs",
    "functions",
    "from_sympy",
    "load_model",
    "load_system",
    "lqr",
    "parse",
    "pi",
    "E",
    "simulate",
    "sweep",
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


def lqr(A, B, Q, R):
    """The continuous-time linear-quadratic regulator of ``x' = A x + B u`` with the cost
    ``∫ xᵀ Q x + uᵀ R u dt``, solved by ``poincare-nlcontrol`` (the stable invariant subspace
    of the Hamiltonian matrix by the matrix sign function, checked by the Riccati residual).

    Returns ``(K, P, E)`` as python-control's ``lqr`` does: the gain ``K = R⁻¹ Bᵀ P`` of the
    law ``u = −K x`` (``m × n``), the stabilizing solution ``P`` of
    ``Aᵀ P + P A − P B R⁻¹ Bᵀ P + Q = 0`` and the closed-loop eigenvalues ``E`` of ``A − B K``
    (complex, sorted by real part). The matrices are anything NumPy reads as 2-D arrays of
    floats (such as the ``A, B`` of ``System.linearize(numpy=True)``); a 1-D ``B`` is a
    column (one input) and a number ``R`` a 1 × 1 matrix. Wrong shapes and values that are not
    finite raise ``ValueError``; a singular ``R`` or a pair that is not stabilizable (or
    ``(Q, A)`` not detectable) raises :class:`ControlError`.
    """
    import numpy as np

    def rows(m, what, column=False):
        a = np.asarray(m, dtype=float)
        if a.ndim == 0 or (a.ndim == 1 and column):
            a = a.reshape(-1, 1)
        if a.ndim != 2:
            raise ValueError(f"{what}: expected a 2-D matrix, got an array of shape {a.shape}")
        return a.tolist()

    return _core.lqr(rows(A, "A"), rows(B, "B", column=True), rows(Q, "Q"), rows(R, "R"))


def load_model(path, loops=None):
    """Reads a model file: a multibody model (a TOML model file, or a ``.urdf`` or ``.sdf``
    robot with a fixed base, whose loops a loops file ``loops`` may close: ``[[loops]]`` tables
    naming links, docs/model-format.md) or an ODE model file (``[[state]]`` tables,
    docs/simulate-format.md).

    A model with constraints (loops, rolling) simulates in the multiplier form: ``simulate``
    holds the ``x0`` values given (a dict holds its keys) where the constraints allow and solves
    the others, and its result has the multipliers ``lambda_<row>`` and the residuals
    ``phi_norm`` and ``Ap_norm`` after the states.

    An ODE model file gives a :class:`Model` whose states are its ``[[state]]`` names, with
    their ``initial`` values as the default ``x0`` (``Model.initial_state``); its ``[inputs]``
    are held constant as parameters after its ``[parameters]``, so ``params`` replaces either
    and ``stop_when`` may name both. It has no multibody equations (``q``, ``p``,
    ``equations``, ``evaluate`` and ``forward_dynamics`` raise ``TypeError``). A file that does not read raises :class:`ModelError` naming the file and
    the key (``ball.toml: rhs of v: ...``).
    """
    import os

    return _core.load_model_file(os.fspath(path), None if loops is None else os.fspath(loops))


def simulate(
    model,
    tf=None,
    x0=None,
    params=None,
    t0=None,
    rtol=None,
    atol=None,
    method=None,
    points=None,
    law=None,
    reference=None,
    estimates=None,
    stop_when=None,
    stop_direction=None,
    **options,
):
    """Integrates a :class:`Model` (states ``q`` then ``p``, or an ODE model file's states) or
    a :class:`System` from ``t0`` to ``tf``.

    ``x0`` is a sequence or a dict by state name (missing states are 0); ``params`` a dict by
    symbol or name (a system's inputs too, constant, default 0, when there is no law);
    ``method`` is ``"dopri5"``, ``"rosenbrock"``, ``"bdf"`` or ``"sdirk"``; ``points`` records
    at that many equal intervals instead of at every step. ``stop_when`` ends the run at the
    zero crossing of an expression of ``t``, the states, the parameters (at their values) and
    a system's outputs (by label);
    ``stop_direction`` is ``"rising"``, ``"falling"`` or ``"either"`` (the default), and the
    result's ``event_time`` is the located time.

    A system runs in closed loop under ``law`` (``"io_linearize"``, ``"adaptive_tracking"``,
    ``"approximate_adaptive_tracking"``, ``"adaptive_backstepping"``,
    ``"approximate_adaptive_regulation"``, as ``poincare simulate --law``) with the design options as keywords (``poles=[-2, -3]``, ``gain=10``,
    ``observer_poles``, ``step_gains``), ``reference`` one expression of ``t`` per output (a
    list, or a dict by output label; default 0) and ``estimates`` the initial parameter
    estimates by name (default 0). The estimates are recorded after the states.

    A model or system read from a file takes its ``[simulate]`` table as defaults, as
    ``poincare simulate`` does: ``tf``, ``t0``, ``rtol``, ``atol``, ``method``, ``points``,
    ``law``, ``poles`` (before the ``[design]`` table's), ``initial`` (states; for a closed
    loop also the estimates; an ODE model file's come from its ``[[state]]`` entries),
    ``parameters``, constant ``inputs`` and ``reference``; a system file's ``[design]``
    options are the design's defaults. Keywords replace the table's values (dicts name by
    name); ``law=False`` runs the open loop of a file whose table names a law.

    Returns a :class:`SimulationResult` with NumPy ``t`` and ``x``, ``names``,
    ``to_pandas()`` and ``plot()``.
    """
    a = _defaults.apply(model, dict(
        tf=tf, x0=x0, params=params, t0=t0, rtol=rtol, atol=atol, method=method, points=points,
        law=law, reference=reference, estimates=estimates, options=options,
        stop_when=stop_when, stop_direction=stop_direction,
    ))
    if a["tf"] is None:
        raise TypeError("simulate: tf is not given and the model has no [simulate] tf")
    return _core.simulate_model(
        model, a["tf"], a["x0"], a["params"], a["t0"], a["rtol"], a["atol"], a["method"], a["points"],
        a["law"], a["reference"], a["estimates"], a["options"] or None, a["stop_when"],
        a["stop_direction"],
    )


def sweep(
    model,
    cases,
    tf=None,
    x0=None,
    params=None,
    t0=None,
    rtol=None,
    atol=None,
    method=None,
    points=None,
    client=None,
    chunks=None,
    law=None,
    reference=None,
    estimates=None,
    stop_when=None,
    stop_direction=None,
    **options,
):
    """Simulates ``model`` (a :class:`Model` or an open-loop :class:`System`) once per case.

    ``cases`` is a list of dicts giving states and parameters by name over ``x0`` and
    ``params``. Without ``client`` the cases run on all local cores in Rust threads (the GIL
    released, one compilation of the equations). With ``client=dask.distributed.Client(...)``
    they are split into ``chunks`` (default: twice the number of workers) sent to the workers
    with the model pickled as its file text or JSON, never compiled code; each worker compiles
    once per chunk. With ``law`` (and the design options as keywords, ``reference`` and
    ``estimates`` as in :func:`simulate`) a system runs in closed loop; each case then designs
    and compiles its own loop, since the plant's parameter values enter it, and a case may also
    give initial estimates (``thetabar1``, ...). ``stop_when`` and ``stop_direction`` are those
    of :func:`simulate`: each case stops at the zero crossing of the condition with its own
    states and parameter values, and its result's ``event_time`` is that time (``None`` for a
    case that does not cross before ``tf``). A system's results carry the columns of
    :func:`simulate` of that system with the case's values (``outputs``, ``output_names``): in
    open loop its outputs and inputs, in closed loop also the references given. Ctrl-C stops a
    local sweep (the cases running stop at their next right-hand-side evaluation, in closed
    loop once the design or compilation under way is done; the others do not start) and raises
    ``KeyboardInterrupt``. Results come back in the order of ``cases``: a
    :class:`SimulationResult`, or the :class:`Error` of a case that failed (returned, not
    raised; a chunk whose worker died gives that error for each of its cases, and the other
    cases are kept). A stop condition naming an unknown symbol is raised before a local
    open-loop sweep runs; in closed loop and on Dask workers each case returns that error. The
    file's ``[simulate]`` table gives the defaults as in :func:`simulate`, ``stop_when`` and
    ``stop_direction`` included.
    """
    a = _defaults.apply(model, dict(
        tf=tf, x0=x0, params=params, t0=t0, rtol=rtol, atol=atol, method=method, points=points,
        law=law, reference=reference, estimates=estimates, options=options,
        stop_when=stop_when, stop_direction=stop_direction,
    ))
    if a["law"] is None and (a["options"] or a["reference"] is not None or a["estimates"] is not None):
        raise ValueError("reference, estimates and design options need a control law (law=...)")
    if a["tf"] is None:
        raise TypeError("sweep: tf is not given and the model has no [simulate] tf")
    cases = [dict(c) for c in cases]
    tf = a.pop("tf")
    a["options"] = a["options"] or None
    options = a
    if client is None:
        return _core.sweep_cases(model, cases, tf, **options)
    n = chunks or max(1, 2 * len(client.scheduler_info().get("workers", {})))
    size = max(1, -(-len(cases) // n))
    parts = [cases[i : i + size] for i in range(0, len(cases), size)]
    futures = client.map(_sweep_chunk, [model] * len(parts), parts, [tf] * len(parts), [options] * len(parts), pure=False)
    out = []
    for part, future in zip(parts, futures):
        try:
            out.extend(future.result())
        except Exception as e:  # a worker that died or a chunk that could not run
            error = e if isinstance(e, Error) else Error(f"the sweep chunk failed on its worker: {type(e).__name__}: {e}")
            out.extend([error] * len(part))
    return out


def codegen(
    target,
    model,
    out,
    x0=None,
    params=None,
    law=None,
    reference=None,
    estimates=None,
    tf=None,
    rtol=None,
    atol=None,
    points=None,
    max_ops=2000,
    simulink=False,
    name=None,
    **options,
):
    """Writes code for ``model`` into the directory ``out`` (created when missing), as
    ``poincare codegen`` does, and returns the paths written (``pathlib.Path``).

    ``target`` is ``"c"`` (a C99 file with a Dormand-Prince driver writing CSV),
    ``"fortran"`` (a Fortran 90 module and driver, with its input file), ``"mex"`` (a MATLAB
    MEX gateway and a script), ``"fmu"`` (an FMI 2.0 Model Exchange FMU built for this
    platform), ``"matlab"`` (a MATLAB/Octave function for ``ode45`` and a driver script) or
    ``"simulink"`` (``"matlab"`` plus a level-2 C S-function and a model-building script;
    also ``simulink=True``).

    ``model`` is a :class:`Model` (an ODE model file's ``[inputs]`` stay inputs of the generated
    code, at their values or those ``params`` gives, as ``poincare codegen`` writes them), an
    open-loop :class:`System` (its inputs become parameters, 0 unless given) or, with ``law`` and the design options as keywords (``poles``, ``gain``,
    ...), ``reference`` and ``estimates`` as in :func:`simulate`, a system's closed loop. ``x0``
    and ``params`` are the defaults of the generated drivers; ``tf``, ``rtol``, ``atol`` and
    ``points`` (output intervals) their settings; ``max_ops`` splits large tapes into several
    functions; ``name`` names the generated files (default: the model's name, or
    ``closed_loop``). The file's ``[simulate]`` table gives the defaults as in
    :func:`simulate`, its ``tf``, ``rtol``, ``atol`` and ``points`` those of the drivers.
    """
    import os
    import pathlib

    a = _defaults.apply(model, dict(
        tf=tf, x0=x0, params=params, t0=None, rtol=rtol, atol=atol, method=None, points=points,
        law=law, reference=reference, estimates=estimates, options=options,
    ))
    if a["t0"] != 0.0:
        raise ValueError(f"[simulate] t0 = {a['t0']}: the generated drivers start at t = 0")
    written = _core.codegen(
        target, model, os.fspath(out), a["x0"], a["params"], a["law"], a["reference"], a["estimates"],
        a["options"] or None, a["tf"], a["rtol"], a["atol"], a["points"], max_ops, simulink, name,
    )
    return [pathlib.Path(p) for p in written]


def _sweep_chunk(model, cases, tf, options):
    return _core.sweep_cases(model, cases, tf, **options)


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


def _derivatives(self, q, v, tau, params=None, tangent=False):
    """The derivatives of the articulated-body forward dynamics ``p' = f(q, p, τ)`` at
    ``(q, v, tau)``: ``(dpdot_dq, dpdot_dv, dpdot_dtau)`` as 2-D NumPy arrays (Fortran order),
    ``∂p'/∂q`` (``n × n_q``), ``∂p'/∂p`` (``n × n``) and ``∂p'/∂τ = M⁻¹`` (``n × n``).

    ``q`` and ``v`` are the model's coordinates and quasi-velocities (``Model.q``,
    ``Model.p``), ``tau`` generalized forces on the quasi-velocities added to the model's own
    (sequences in that order, or dicts by name); the model's inputs are 0 unless ``params``
    gives them, its declared parameters must be given. ``∂/∂q`` is taken in the coordinates
    (for a free joint its Euler angles and position); with ``tangent=True`` it is
    ``∂p'/∂q · V(q)`` (``n × n``), the tangent space of Pinocchio's ``computeABADerivatives``
    (a free joint displaced by a twist in its own frame). Derived and compiled to native code
    on the first call, then kept with the model. Values of the wrong length or not finite
    raise ``ValueError``; a state where the inertia matrix is singular (a massless subtree)
    raises :class:`ModelError`.
    """
    return _core._model_derivatives(self, q, v, tau, params, tangent)


def _inverse_dynamics(self, q, v, a, params=None):
    """The recursive Newton–Euler inverse dynamics at ``(q, v, a)``: the generalized forces
    ``τ = M a + C p + F − Q`` (a 1-D NumPy array) that, added to the model's own forces (its
    inputs 0 unless ``params`` gives them), make ``p' = a``. Arguments and errors as
    ``Model.derivatives``.
    """
    return _core._model_inverse_dynamics(self, q, v, a, params)


def _inverse_dynamics_derivatives(self, q, v, a, params=None, tangent=False):
    """The derivatives of the recursive Newton–Euler inverse dynamics at ``(q, v, a)``:
    ``(dtau_dq, dtau_dv, dtau_da)`` as 2-D NumPy arrays (Fortran order), ``∂τ/∂q``
    (``n × n_q``; ``n × n`` as ``∂τ/∂q · V(q)`` with ``tangent=True``, the tangent space of
    Pinocchio's ``computeRNEADerivatives``), ``∂τ/∂p`` and ``∂τ/∂a = M`` (``n × n``). Arguments
    and errors as ``Model.derivatives``.
    """
    return _core._model_inverse_dynamics_derivatives(self, q, v, a, params, tangent)


Model.derivatives = _derivatives
Model.inverse_dynamics = _inverse_dynamics
Model.inverse_dynamics_derivatives = _inverse_dynamics_derivatives
