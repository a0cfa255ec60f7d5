"""Multibody models: equations, evaluation against `poincare dynamics --at`, compiled right-hand sides."""

import json

import numpy as np
import pytest

import poincare as pc
from conftest import ROOT, run_cli

PENDULUM = ROOT / "docs/examples/double_pendulum.toml"
URDF = ROOT / "crates/python/tests/data/two_link.urdf"
PARAMS = {"m1": 1.0, "m2": 2.0, "l1": 1.0, "l2": 0.5, "g": 9.81}


def cli_at(path, at, params):
    args = ["dynamics", path, "--at", ",".join(f"{k}={v!r}" for k, v in at.items())]
    for k, v in params.items():
        args += ["--set", f"{k}={v!r}"]
    return json.loads(run_cli(*args).stdout)


def test_equations_are_matrices():
    m = pc.load_model(PENDULUM)
    assert [str(s) for s in m.q] == ["theta1", "theta2"]
    assert [str(s) for s in m.p] == ["w1", "w2"]
    assert {str(s) for s in m.parameters} == set(PARAMS)
    eq = m.equations()
    assert set(eq) == {"M", "C", "Cp", "F", "Q", "V"}
    assert eq["M"].shape == (2, 2) and eq["V"].shape == (2, 2) and eq["Cp"].shape == (2, 1)
    assert all(isinstance(v, pc.Matrix) for v in eq.values())
    # M is symmetric and C p is the product of C and p
    assert (eq["M"] - eq["M"].T).simplify() == pc.Matrix([[0, 0], [0, 0]])
    p = pc.Matrix(m.p)
    assert ((eq["C"] @ p) - eq["Cp"]).expand().simplify() == pc.Matrix([0, 0])


@pytest.mark.parametrize("point", [(0.1, 0.2, 0.0, 0.0), (0.7, -1.1, 0.3, -2.0), (-2.5, 3.0, 1.5, 0.25)])
def test_evaluate_matches_the_command_line(point):
    m = pc.load_model(PENDULUM)
    q, p = point[:2], point[2:]
    got = m.evaluate(np.array(q), list(p), PARAMS)
    want = cli_at(PENDULUM, dict(zip(["theta1", "theta2", "w1", "w2"], point)), PARAMS)
    for key in ("M", "Cp", "F", "Q", "pdot"):
        assert isinstance(got[key], np.ndarray)
        np.testing.assert_allclose(got[key], np.array(want[key]), rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(m.forward_dynamics(q, p, PARAMS), want["pdot"], rtol=1e-14)
    # the equations evaluated symbolically agree too
    values = dict(PARAMS, theta1=q[0], theta2=q[1], w1=p[0], w2=p[1])
    np.testing.assert_allclose(m.equations()["M"].to_numpy(values), want["M"], rtol=1e-13)


def test_urdf_models_evaluate_as_the_command_line():
    m = pc.load_model(URDF)
    assert [str(s) for s in m.q] == ["q_shoulder", "q_elbow"]
    at = {"q_shoulder": 0.4, "q_elbow": -0.9, "p_shoulder": 0.5, "p_elbow": 1.5}
    tau = {"tau_shoulder": 0.2, "tau_elbow": -0.1}
    got = m.evaluate({"q_shoulder": 0.4, "q_elbow": -0.9}, [0.5, 1.5], tau)
    want = cli_at(URDF, at, tau)
    for key in ("M", "Cp", "F", "Q", "pdot"):
        np.testing.assert_allclose(got[key], np.array(want[key]), rtol=1e-14, atol=1e-14)


def test_compiled_right_hand_side_is_the_forward_dynamics():
    m = pc.load_model(PENDULUM)
    f = m.compile(PARAMS)
    assert f.state_names == ["theta1", "theta2", "w1", "w2"]
    x = np.array([0.7, -1.1, 0.3, -2.0])
    dx = f(0.0, x)
    assert dx.shape == (4,)
    np.testing.assert_allclose(dx[:2], x[2:], rtol=1e-15)
    np.testing.assert_allclose(dx[2:], m.forward_dynamics(x[:2], x[2:], PARAMS), rtol=1e-12)


def test_bad_input_to_models():
    m = pc.load_model(PENDULUM)
    with pytest.raises(ValueError, match=r"q: expected 2 values, got 3 \(one per state, in the order theta1, theta2\)"):
        m.evaluate([0.1, 0.2, 0.3], [0, 0], PARAMS)
    with pytest.raises(ValueError, match="1-D"):
        m.evaluate(np.zeros((2, 1)), [0, 0], PARAMS)
    with pytest.raises(TypeError, match=r"q\[1\]: expected a number, got str"):
        m.evaluate([0.1, "a"], [0, 0], PARAMS)
    with pytest.raises(TypeError):
        m.evaluate("ab", [0, 0], PARAMS)
    with pytest.raises(TypeError, match="expected a number"):
        m.evaluate(np.array([1j, 0]), [0, 0], PARAMS)
    with pytest.raises(TypeError, match="expected a number"):
        m.evaluate(np.array(["0.1", "0.2"]), [0, 0], PARAMS)
    with pytest.raises(TypeError, match="got complex"):
        m.evaluate([np.complex128(1j), 0.0], [0, 0], PARAMS)
    # other real dtypes are read as numbers
    np.testing.assert_array_equal(
        m.evaluate(np.array([1, 2], dtype=np.int32), [0, 0], PARAMS)["M"],
        m.evaluate([1.0, 2.0], [0, 0], PARAMS)["M"],
    )
    with pytest.raises(ValueError, match="not a finite number"):
        m.evaluate([float("nan"), 0.0], [0, 0], PARAMS)
    with pytest.raises(pc.ModelError, match="g"):
        m.evaluate([0.1, 0.2], [0, 0], {k: v for k, v in PARAMS.items() if k != "g"})
    with pytest.raises(TypeError, match="not a number"):
        m.evaluate([0.1, 0.2], [0, 0], dict(PARAMS, g="heavy"))
    with pytest.raises(ValueError, match="not one of"):
        m.evaluate({"theta9": 1.0}, [0, 0], PARAMS)
    with pytest.raises(pc.ModelError, match="no value for parameter"):
        m.compile({"g": 9.81})
    with pytest.raises(ValueError, match="not a parameter of the model"):
        m.compile(dict(PARAMS, k=1.0))
    f = m.compile(PARAMS)
    with pytest.raises(ValueError, match="expected 4 values"):
        f(0.0, [1.0, 2.0])


def test_model_file_errors_carry_the_command_lines_message(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(PENDULUM.read_text().replace('kind = "revolute"', 'kind = "revolut"', 1))
    with pytest.raises(pc.ModelError) as err:
        pc.load_model(bad)
    message = str(err.value)
    assert "\n" not in message and "revolut" in message
    cli = run_cli("dynamics", bad, ok=False)
    assert cli.returncode == 2
    assert message.split(": ", 1)[1] in cli.stderr
    with pytest.raises(pc.ModelError, match="cannot read|No such file"):
        pc.load_model(tmp_path / "missing.toml")
