"""poincare.codegen: every target of `poincare codegen`, built and run by the real tools (cc,
gfortran, GNU Octave, FMPy) and compared with poincare.simulate."""

import os
import shutil
import subprocess

import numpy as np
import pytest

import poincare as pc
from conftest import ROOT, require

PENDULUM = ROOT / "docs/examples/double_pendulum.toml"
VDP = ROOT / "crates/nlcontrol/examples/systems/vanderpol.toml"
PARAMS = {"m1": 1.0, "m2": 2.0, "l1": 1.0, "l2": 0.5, "g": 9.81}
X0 = {"theta1": 0.5, "theta2": -0.3, "w1": 0.0, "w2": 0.1}
VDP_VALUES = {"omega": 1.0, "xi": 0.5, "mu": 1.0}
LOOP = dict(law="io_linearize", poles=[-2, -3], reference={"y": "sin(t)"})


def tool(name, install):
    if shutil.which(name) is None:
        require(f"{name} ({install})")


def run(args, cwd, env=None):
    p = subprocess.run(args, cwd=cwd, capture_output=True, text=True, env=env)
    assert p.returncode == 0, f"{' '.join(map(str, args))} failed:\n{p.stdout}\n{p.stderr}"
    return p


def read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    return header, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def read_numbers(path):
    """A CSV without a header (what the Octave drivers write)."""
    return np.loadtxt(path, delimiter=",", ndmin=2)


def pendulum_reference(tf, points):
    m = pc.load_model(PENDULUM)
    return m, pc.simulate(m, tf, x0=X0, params=PARAMS, rtol=1e-10, atol=1e-12, points=points)


def loop_reference(tf, points):
    s = pc.load_system(VDP)
    r = pc.simulate(s, tf, x0=[1.0, 0.0], params=VDP_VALUES, rtol=1e-10, atol=1e-12, points=points, **LOOP)
    return s, r


def test_c_for_a_model_compiles_runs_and_equals_simulate(tmp_path):
    tool("cc", "apt-get install gcc")
    m, want = pendulum_reference(2.0, 20)
    files = pc.codegen("c", m, tmp_path, x0=X0, params=PARAMS, tf=2.0, rtol=1e-10, atol=1e-12, points=20)
    assert [f.name for f in files] == ["double_pendulum.c"]
    run(["cc", "-O2", "-Wall", "-Werror", "-std=c99", "double_pendulum.c", "-o", "model", "-lm"], tmp_path)
    run(["./model", "out=traj.csv"], tmp_path)
    header, got = read_csv(tmp_path / "traj.csv")
    assert header == ["t", *want.names]
    np.testing.assert_allclose(got[:, 0], want.t, rtol=1e-12)
    np.testing.assert_allclose(got[:, 1:], want.x, rtol=1e-7, atol=1e-8)


def test_c_for_a_closed_loop_compiles_runs_and_equals_simulate(tmp_path):
    tool("cc", "apt-get install gcc")
    s, want = loop_reference(3.0, 30)
    files = pc.codegen("c", s, tmp_path, x0=[1.0, 0.0], params=VDP_VALUES, tf=3.0, rtol=1e-10, atol=1e-12, points=30, **LOOP)
    assert sorted(f.name for f in files) == ["closed_loop.args", "closed_loop.c"]
    run(["cc", "-O2", "-std=c99", "closed_loop.c", "-o", "closed_loop", "-lm"], tmp_path)
    run(["./closed_loop", "file=closed_loop.args", "out=traj.csv"], tmp_path)
    header, got = read_csv(tmp_path / "traj.csv")
    assert header[:3] == ["t", "x1", "x2"]
    np.testing.assert_allclose(got[:, 0], want.t, rtol=1e-12)
    np.testing.assert_allclose(got[:, 1:3], want.x[:, :2], rtol=1e-7, atol=1e-8)
    # The output tracks the reference sin(t) once the error poles have acted.
    assert abs(got[-1, 1] - np.sin(3.0)) < 0.05


def test_fortran_for_a_model_and_a_closed_loop_runs_and_equals_simulate(tmp_path):
    tool("gfortran", "apt-get install gfortran")
    m, want = pendulum_reference(1.0, 10)
    files = pc.codegen("fortran", m, tmp_path / "m", x0=X0, params=PARAMS, tf=1.0, rtol=1e-10, atol=1e-12, points=10)
    src, inp = (f.name for f in files)
    run(["gfortran", "-O2", src, "-o", "model"], tmp_path / "m")
    run(["./model", inp, "out.csv"], tmp_path / "m")
    _, got = read_csv(tmp_path / "m/out.csv")
    np.testing.assert_allclose(got[:, 1:], want.x, rtol=1e-7, atol=1e-8)

    s, want = loop_reference(1.0, 10)
    files = pc.codegen("fortran", s, tmp_path / "cl", x0=[1.0, 0.0], params=VDP_VALUES, tf=1.0, rtol=1e-10, atol=1e-12, points=10, **LOOP)
    src, inp = (f.name for f in files)
    run(["gfortran", "-O2", src, "-o", "closed_loop"], tmp_path / "cl")
    run(["./closed_loop", inp, "out.csv"], tmp_path / "cl")
    _, got = read_csv(tmp_path / "cl/out.csv")
    np.testing.assert_allclose(got[:, 1:3], want.x[:, :2], rtol=1e-7, atol=1e-8)


def fmpy_or_skip():
    try:
        import fmpy
    except ImportError:
        require("FMPy (pip install fmpy)")
    return fmpy


def test_fmus_of_a_model_and_a_closed_loop_validate_and_simulate_in_fmpy(tmp_path):
    fmpy = fmpy_or_skip()
    from fmpy.validation import validate_fmu

    m, want = pendulum_reference(1.0, 10)
    (fmu,) = pc.codegen("fmu", m, tmp_path / "m", x0=X0, params=PARAMS, tf=1.0)
    assert fmu.suffix == ".fmu"
    assert validate_fmu(str(fmu)) == []
    res = fmpy.simulate_fmu(str(fmu), stop_time=1.0, output_interval=0.1, relative_tolerance=1e-10, output=["theta1", "theta2"])
    np.testing.assert_allclose(res["theta1"][-1], want["theta1"][-1], rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(res["theta2"][-1], want["theta2"][-1], rtol=1e-5, atol=1e-6)

    s, want = loop_reference(1.0, 10)
    (fmu,) = pc.codegen("fmu", s, tmp_path / "cl", x0=[1.0, 0.0], params=VDP_VALUES, tf=1.0, **LOOP)
    assert validate_fmu(str(fmu)) == []
    res = fmpy.simulate_fmu(str(fmu), stop_time=1.0, output_interval=0.1, relative_tolerance=1e-10, output=["x1", "x2"])
    np.testing.assert_allclose(res["x1"][-1], want["x1"][-1], rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(res["x2"][-1], want["x2"][-1], rtol=1e-5, atol=1e-6)


def octave(script, cwd):
    tool("octave-cli", "apt-get install octave")
    env = dict(os.environ, POINCARE_NO_PLOT="1")
    return run(["octave-cli", "--no-gui", "--quiet", "--no-window-system", "--eval", script], cwd, env)


def test_matlab_code_of_a_model_and_a_closed_loop_runs_in_octave(tmp_path):
    m, want = pendulum_reference(1.0, 10)
    files = pc.codegen("matlab", m, tmp_path / "m", x0=X0, params=PARAMS, tf=1.0, rtol=1e-10, atol=1e-12, points=10)
    assert sorted(f.name for f in files) == ["double_pendulum.m", "double_pendulum_run.m"]
    octave("double_pendulum_run", tmp_path / "m")
    got = read_numbers(tmp_path / "m/double_pendulum_traj.csv")
    assert got.shape == (11, 5)
    np.testing.assert_allclose(got[:, 1:], want.x, rtol=1e-6, atol=1e-7)

    s, want = loop_reference(1.0, 10)
    files = pc.codegen("matlab", s, tmp_path / "cl", x0=[1.0, 0.0], params=VDP_VALUES, tf=1.0, rtol=1e-10, points=10, name="vdp", **LOOP)
    assert sorted(f.name for f in files) == ["vdp.m", "vdp_run.m"]
    octave("vdp_run", tmp_path / "cl")
    got = read_numbers(tmp_path / "cl/vdp_traj.csv")
    np.testing.assert_allclose(got[:, 1:3], want.x[:, :2], rtol=1e-6, atol=1e-7)


def test_mex_gateways_of_a_model_and_a_closed_loop_build_and_run_in_octave(tmp_path):
    tool("mkoctfile", "apt-get install liboctave-dev")
    m, want = pendulum_reference(1.0, 10)
    files = pc.codegen("mex", m, tmp_path / "m", x0=X0, params=PARAMS, tf=1.0, rtol=1e-10, atol=1e-12, points=10)
    gateway, script = (f.name for f in files)
    run(["mkoctfile", "--mex", gateway], tmp_path / "m")
    octave(script.removesuffix(".m"), tmp_path / "m")
    (traj,) = [p for p in (tmp_path / "m").iterdir() if p.name.endswith("_traj.csv")]
    got = read_numbers(traj)
    np.testing.assert_allclose(got[:, 1:], want.x, rtol=1e-6, atol=1e-7)

    s, want = loop_reference(1.0, 10)
    pc.codegen("mex", s, tmp_path / "cl", x0=[1.0, 0.0], params=VDP_VALUES, tf=1.0, rtol=1e-10, atol=1e-12, **LOOP)
    run(["mkoctfile", "--mex", "closed_loop_mex.c"], tmp_path / "cl")
    octave(
        "closed_loop_values; o = odeset('RelTol', rtol, 'AbsTol', atol);"
        "[t, z] = ode45(@(t, z) closed_loop_mex(t, z, p), [t0 tf], z0, o);"
        "dlmwrite('end.csv', z(end, :), 'precision', 17)",
        tmp_path / "cl",
    )
    got = np.loadtxt(tmp_path / "cl/end.csv", delimiter=",")
    np.testing.assert_allclose(got[:2], want.x[-1, :2], rtol=1e-6, atol=1e-7)


def test_simulink_writes_the_s_function_and_its_build_script(tmp_path):
    m = pc.load_model(PENDULUM)
    names = {f.name for f in pc.codegen("simulink", m, tmp_path, x0=X0, params=PARAMS)}
    assert {"double_pendulum.m", "double_pendulum_run.m", "double_pendulum_sfun.c", "double_pendulum_build_model.m"} <= names
    s = pc.load_system(VDP)
    names = {f.name for f in pc.codegen("matlab", s, tmp_path / "cl", params=VDP_VALUES, simulink=True, **LOOP)}
    assert {"closed_loop_sfun.c", "closed_loop_build_model.m"} <= names


def test_bad_codegen_calls_raise_clear_exceptions(tmp_path):
    m = pc.load_model(PENDULUM)
    with pytest.raises(ValueError, match="`cobol` is not one of c, fortran"):
        pc.codegen("cobol", m, tmp_path, params=PARAMS)
    with pytest.raises(TypeError, match="control law needs a poincare.System"):
        pc.codegen("c", m, tmp_path, params=PARAMS, law="io_linearize")
    with pytest.raises(ValueError, match="simulink: applies to the matlab target"):
        pc.codegen("c", m, tmp_path, params=PARAMS, simulink=True)
    with pytest.raises(ValueError, match="`nope` is not a parameter of the model"):
        pc.codegen("c", m, tmp_path, params={"nope": 1.0})
    with pytest.raises(ValueError, match=r"x0: expected 4 values, got 3 \(one per state, in the order theta1, theta2, w1, w2\)"):
        pc.codegen("c", m, tmp_path, x0=np.zeros(3), params=PARAMS)
    with pytest.raises(TypeError, match="expected a poincare.Model or poincare.System"):
        pc.codegen("c", "model.toml", tmp_path)
    s = pc.load_system(VDP)
    with pytest.raises(pc.ControlError):
        pc.codegen("c", s, tmp_path, params=VDP_VALUES, law="adaptive_tracking")
    with pytest.raises(pc.CodegenError, match="rtol"):
        pc.codegen("c", m, tmp_path, params=PARAMS, rtol=-1.0)


def test_generated_names_are_valid_for_their_tool(tmp_path):
    m = pc.load_model(PENDULUM)
    mex = {f.name for f in pc.codegen("mex", m, tmp_path / "mex", x0=np.array(list(X0.values())), params=PARAMS, name="2link")}
    assert mex == {"v_2link_mex.c", "v_2link_mex_run.m"}
    (fmu,) = pc.codegen("fmu", m, tmp_path / "fmu", x0=X0, params=PARAMS, name="my-robot")
    assert fmu.name == "my_robot.fmu"
    sl = {f.name for f in pc.codegen("matlab", m, tmp_path / "sl", x0=X0, params=PARAMS, name="ode45", simulink=True)}
    assert {"v_ode45.m", "v_ode45_run.m", "v_ode45_sfun.c", "v_ode45_build_model.m"} <= sl
