"""Shared helpers: the repository root and the `poincare` command the results are checked against."""

import os
import pathlib
import shutil
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


def require(what):
    """Skips, or fails when POINCARE_REQUIRE_PEERS=1 (as in CI), because `what` is missing."""
    if os.environ.get("POINCARE_REQUIRE_PEERS") == "1":
        pytest.fail(f"{what} is missing and POINCARE_REQUIRE_PEERS=1")
    pytest.skip(f"{what} is missing")


def cli():
    """The path of the `poincare` binary: $POINCARE_BIN, target/release, target/debug or PATH."""
    candidates = [os.environ.get("POINCARE_BIN"), ROOT / "target/release/poincare", ROOT / "target/debug/poincare"]
    for c in candidates:
        if c and pathlib.Path(c).is_file():
            return str(c)
    found = shutil.which("poincare")
    if found:
        return found
    require("the poincare command (cargo build --release -p poincare-cli)")


def run_cli(*args, ok=True):
    """Runs the command; returns the completed process."""
    p = subprocess.run([cli(), *map(str, args)], capture_output=True, text=True, cwd=ROOT)
    if ok and p.returncode != 0:
        raise AssertionError(f"poincare {' '.join(map(str, args))} failed: {p.stderr}")
    return p


@pytest.fixture
def sympy():
    try:
        import sympy
    except ImportError:
        require("SymPy (pip install sympy)")
    return sympy
