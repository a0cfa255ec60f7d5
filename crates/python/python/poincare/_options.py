"""Design options as the JSON that the Rust side reads (AdaptiveOptions)."""

import json
import numbers


def _plain(v):
    if isinstance(v, bool):
        raise TypeError("design options: expected numbers, got a bool")
    if isinstance(v, complex):
        return f"{v.real!r}{v.imag:+}i" if v.imag else v.real
    if isinstance(v, numbers.Real):
        return float(v)
    if isinstance(v, str):
        raise TypeError(f"design options: expected numbers, got the text {v!r}")
    try:
        return [_plain(x) for x in v]
    except TypeError as e:
        if "not iterable" in str(e):
            raise TypeError(f"design options: expected numbers or lists of numbers, got {type(v).__name__}") from None
        raise


def adaptive_json(options):
    """JSON of `poles`, `observer_poles`, `gain` and `step_gains` (unknown keys are kept, so
    that the Rust side names them)."""
    return json.dumps({k: _plain(v) for k, v in options.items()})
