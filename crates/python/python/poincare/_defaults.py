"""The defaults of a model or system file's ``[simulate]`` table, as ``poincare simulate`` reads
them (docs/simulate-format.md, docs/system-format.md); keyword arguments override them."""

import numbers

# Solver settings of the table: the value used when neither the call nor the table gives one.
_SETTINGS = {"tf": None, "t0": 0.0, "rtol": None, "atol": None, "method": "dopri5", "points": None}


def _names(d):
    return {str(k): v for k, v in d.items()}


def _state_names(model):
    names = getattr(model, "state_names", None)
    if names is None:
        names = [str(s) for s in model.states]
    return set(names)


def apply(model, call):
    """Fills the arguments of ``call`` (a dict of ``simulate``'s keywords, ``None`` where not
    given) from ``model.simulate_table`` and returns the completed dict. ``law=False`` asks
    for the open loop of a file whose table names a law."""
    from . import _core

    out = dict(call)
    known = isinstance(model, (_core.Model, _core.System))  # others are refused by the native call
    table = (model.simulate_table if known else None) or {}
    for key, fallback in _SETTINGS.items():
        if out.get(key) is None:
            out[key] = table.get(key, fallback)
    # A stop condition given in the call replaces the table's, direction included.
    if "stop_when" in out and out["stop_when"] is None:
        out["stop_when"] = table.get("stop_when")
        if out.get("stop_direction") is None:
            out["stop_direction"] = table.get("stop_direction")
    if not known:
        return out
    if out.get("law") is None:
        out["law"] = table.get("law")
    if out["law"] is False:
        out["law"] = None
    law = out["law"]

    # An ODE model file's [[state]] initial values, under the table's (a multibody model's
    # table gives them).
    initial = _names(getattr(model, "initial_state", None) or {})
    initial.update(_names(table.get("initial", {})))
    states = _state_names(model)
    x0 = out.get("x0")
    if x0 is None or isinstance(x0, dict):
        # Names that are no states are a closed loop's estimates; in the open loop of a file
        # whose table names no law they are passed on, and refused naming them.
        keep_all = law is None and table.get("law") is None
        given = {k: v for k, v in initial.items() if keep_all or k in states}
        given.update(_names(x0 or {}))
        out["x0"] = given or None
    if law is not None:
        estimates = {k: v for k, v in initial.items() if k not in states}
        estimates.update(_names(out.get("estimates") or {}))
        out["estimates"] = estimates or None

    params = _names(table.get("parameters", {}))
    for k, v in table.get("inputs", {}).items():
        if not isinstance(v, numbers.Real):
            try:
                v = float(v)
            except (TypeError, ValueError):
                raise ValueError(
                    f"[simulate.inputs] {k} = {v!r}: inputs as expressions are read by `poincare simulate`, "
                    "not here; give a constant in params"
                ) from None
        params[k] = v
    params.update(_names(out.get("params") or {}))
    out["params"] = params or None

    if law is not None:
        reference = out.get("reference")
        if reference is None or isinstance(reference, dict):
            merged = _names(table.get("reference", {}))
            merged.update(_names(reference or {}))
            out["reference"] = merged or None
        options = dict(out.get("options") or {})
        if "poles" not in options and "poles" in table:
            options["poles"] = table["poles"]
        out["options"] = options
    return out
