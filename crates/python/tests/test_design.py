"""Registered designs from Python, against `poincare control design`'s JSON."""

import json

import pytest

import poincare as pc
from conftest import ROOT, run_cli

VDP = ROOT / "crates/nlcontrol/examples/systems/vanderpol.toml"


def cli_design(path, *args):
    """The CLI's result, `law` and `c` read with poincare's parser and the intermediates substituted back."""
    doc = json.loads(run_cli("control", "design", path, *args).stdout)
    names = {}
    for name, text in doc.get("intermediates", []):
        names[pc.symbols(name)] = pc.parse(text).subs(names)

    result = doc["result"]
    for key in ("law", "c"):
        result[key] = [pc.parse(e).subs(names) for e in result[key]]
    return result


def test_every_registered_design_is_listed():
    d = pc.designs()
    assert {"io_linearize", "zero_dynamics", "adaptive_tracking", "adaptive_backstepping"} <= set(d)
    assert all(isinstance(v, str) and v for v in d.values())


def test_io_linearize_equals_the_command_line():
    s = pc.load_system(VDP)
    r = s.design("io_linearize")
    want = cli_design(VDP, "--method", "io_linearize")
    assert r["kind"] == want["kind"] == "io_linearization"
    assert r["r"] == want["r"] == [2]
    assert isinstance(r["D"], pc.Matrix) and r["D"] == pc.Matrix([[1]])
    assert r["law"] == want["law"]
    assert r["c"] == want["c"]


def test_adaptive_tracking_with_options():
    x1, x2, u, k = pc.symbols("x1 x2 u k")
    s = pc.System([x1, x2], [u], [x2, -k * pc.sin(x1)], [[0], [1]], [x1], params=[k])
    r = s.design("adaptive_tracking", poles=[-1, -2], gain=10)
    assert r["kind"] == "adaptive_tracking"
    assert all(isinstance(e, pc.Expr) for e in r["law"])
    r2 = s.design("adaptive_tracking", poles=[complex(-1, 1), complex(-1, -1)], gain=[10.0])
    assert r2["law"] != r["law"]


def test_bad_designs():
    s = pc.load_system(VDP)
    with pytest.raises(pc.ControlError, match="unknown design method `nope`"):
        s.design("nope")
    x1, x2, u, k = pc.symbols("x1 x2 u k")
    a = pc.System([x1, x2], [u], [x2, -k * pc.sin(x1)], [[0], [1]], [x1], params=[k])
    with pytest.raises(pc.ControlError, match="needs the option `poles`"):
        a.design("adaptive_tracking")
    with pytest.raises(pc.ControlError, match="unknown field `gian`"):
        a.design("adaptive_tracking", poles=[-1, -2], gian=1)
    with pytest.raises(TypeError, match="expected numbers"):
        a.design("adaptive_tracking", poles=["minus one", -2], gain=1)
