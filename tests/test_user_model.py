"""User model files: contract, compile errors, and the README example end to end.

The example (examples/my_model.py) is a driven pendulum with closed-form folds:
sin(theta - theta0) = u, LP at u = +-1 where theta = theta0 + 90 deg, theta0 + 270 deg;
stable iff cos(theta - theta0) > 0 (lambda^2 + c lambda + cos = 0).
"""

from __future__ import annotations

import csv
import shutil
import textwrap

import numpy as np
import pytest

from conftest import EXAMPLES, needs_continuation
from krit_cli.models.user import UserModelError, load_user_model
from krit_cli.schema import StudyError, load_study


def test_example_model_loads_with_units(tmp_path):
    m = load_user_model(EXAMPLES / "my_model.py")
    assert m.name == "driven_pendulum" and m.state_names == ["theta", "omega"]
    assert m.param_names == ["u", "c", "theta0"]
    assert [q.display_unit for q in m.states] == ["deg", "deg/s"]
    assert m.has_jac
    x = np.array([0.3, -0.2])
    p = np.array([0.1, 0.5, 0.2])
    f = m.evaluate(x, p)
    np.testing.assert_allclose(f, [-0.2, -np.sin(0.1) + 0.1 + 0.1], rtol=1e-15)
    # analytic Jacobian against central differences (independent second method)
    J = m.jacobian(x, p)
    h = 1e-6
    Jfd = np.column_stack([(m.evaluate(x + h * e, p) - m.evaluate(x - h * e, p)) / (2 * h) for e in np.eye(2)])
    np.testing.assert_allclose(J, Jfd, atol=1e-9)
    # compiled with the fixed signature (one overload) and cached on disk
    compiled = m.extras["compiled"]["rhs"]  # m.rhs is its guard (models/user_guard.py)
    assert len(compiled.signatures) == 1 and compiled._cache.__class__.__name__ != "NullCache"


def test_defaults_are_interface_units(tmp_path):
    f = tmp_path / "m.py"
    f.write_text(textwrap.dedent("""
        STATES = ["a", {"name": "b", "unit": "rad", "default": 90.0}]
        PARAMETERS = [{"name": "k", "default": 2.5}]
        def rhs(x, p, out):
            out[0] = -x[0]
            out[1] = p[0] - x[1]
    """))
    m = load_user_model(f)
    assert m.states[1].default == pytest.approx(np.pi / 2, rel=1e-15)  # 90 deg -> rad inside
    assert m.parameters[0].default == 2.5 and not m.has_jac


@pytest.mark.parametrize(
    "body, fragment",
    [
        ("STATES = ['x']\ndef rhs(x, p, out):\n    out[0] = -x[0]\n", "missing PARAMETERS"),
        ("STATES = ['x']\nPARAMETERS = ['k']\n", "missing rhs"),
        ("STATES = []\nPARAMETERS = ['k']\ndef rhs(x, p, out):\n    out[0] = 0.0\n", "STATES must be a non-empty"),
        ("STATES = ['x', 'x']\nPARAMETERS = ['k']\ndef rhs(x, p, out):\n    out[0] = 0.0\n", "duplicate name 'x'"),
        ("STATES = [{'name': 'x', 'colour': 1}]\nPARAMETERS = ['k']\ndef rhs(x, p, out):\n    out[0] = 0.0\n",
         "unknown keys ['colour']"),
        ("STATES = ['x']\nPARAMETERS = ['k']\ndef rhs(x, p, out):\n    out[0] = {'a': 1}['a'] + 'text'\n",
         "numba cannot compile 'rhs': No implementation of function"),
        ("STATES = ['x']\nPARAMETERS = ['k']\ndef rhs(x, p, out):\n    out[0] = x.foo\n",
         "numba cannot compile 'rhs': Unknown attribute 'foo' of type array(float64, 1d, C) (line 4)"),
        ("STATES = ['x']\nPARAMETERS = ['k']\ndef rhs(x, p, out)\n    pass\n", "syntax error in model file"),
        ("import nonexistent_module_xyz\n", "importing the model file failed: ModuleNotFoundError"),
    ],
)
def test_user_model_errors(tmp_path, body, fragment):
    f = tmp_path / "bad.py"
    f.write_text(body)
    with pytest.raises(UserModelError) as info:
        load_user_model(f)
    assert fragment in str(info.value), str(info.value)


def test_compile_error_is_exit_2_located_at_model_file(tmp_path, cli):
    (tmp_path / "bad.py").write_text(
        "STATES = ['x']\nPARAMETERS = ['k']\ndef rhs(x, p, out):\n    out[0] = undefined_name * x[0]\n")
    study = tmp_path / "s.yaml"
    study.write_text("kind: continuation\nmodel:\n  file: bad.py\n"
                     "continuation: {parameter: k, range: [0, 1]}\nstart: {state: {x: 0}}\n")
    r = cli("run", study, "--out", tmp_path / "out", "--quiet")
    assert r.exit_code == 2
    assert f"{study}:3:9: model.file:" in r.stderr, r.stderr
    assert "numba cannot compile 'rhs': NameError: name 'undefined_name' is not defined" in r.stderr, r.stderr
    assert not (tmp_path / "out").exists()


def test_missing_model_file_is_exit_2(tmp_path):
    study = tmp_path / "s.yaml"
    study.write_text("kind: continuation\nmodel: {file: nothere.py}\n"
                     "continuation: {parameter: k, range: [0, 1]}\nstart: {state: {x: 0}}\n")
    with pytest.raises(StudyError) as info:
        load_study(study)
    (msg,) = info.value.messages
    assert msg.startswith(f"{study}:2:15: model.file:") and "no such model file" in msg, msg


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


@needs_continuation
@pytest.mark.parametrize("theta0", [0.0, 30.0])
def test_example_study_end_to_end(tmp_path, cli, theta0):
    shutil.copy(EXAMPLES / "my_model.py", tmp_path / "my_model.py")
    shutil.copy(EXAMPLES / "my_model_study.yaml", tmp_path / "study.yaml")
    out = tmp_path / "out"
    r = cli("run", tmp_path / "study.yaml", "--out", out, "--quiet", "--set", f"parameters.theta0={theta0}")
    assert r.exit_code == 0, r.stderr
    sps = _rows(out / "special_points.csv")
    assert [s["type"] for s in sps] == ["LP", "LP"]
    assert [float(s["u"]) for s in sps] == pytest.approx([1.0, -1.0], abs=1e-9)
    assert [float(s["theta [deg]"]) for s in sps] == pytest.approx([theta0 + 90.0, theta0 + 270.0], abs=1e-6)
    rows = _rows(out / "branches.csv")
    theta = np.radians([float(r["theta [deg]"]) for r in rows])
    u = np.array([float(r["u"]) for r in rows])
    # every point is an equilibrium: sin(theta - theta0) = u
    np.testing.assert_allclose(np.sin(theta - np.radians(theta0)), u, atol=1e-9)
    cosv = np.cos(theta - np.radians(theta0))
    stab = np.array([r["stability"] for r in rows])
    assert set(stab[cosv > 1e-3]) == {"stable"} and set(stab[cosv < -1e-3]) == {"aperiodic"}


def test_second_process_hits_numba_cache(tmp_path):
    """The user's rhs/jac are compiled once; a second process loads them from the disk cache."""
    import subprocess
    import sys

    shutil.copy(EXAMPLES / "my_model.py", tmp_path / "my_model.py")
    code = ("from krit_cli.models.user import load_user_model; import sys; "
            "m = load_user_model(sys.argv[1]); "
            "c = m.extras['compiled']; "
                "print(sum(c['rhs'].stats.cache_hits.values()), sum(c['jac'].stats.cache_hits.values()))")
    runs = [subprocess.run([sys.executable, "-c", code, str(tmp_path / "my_model.py")], capture_output=True,
                           text=True, check=True).stdout.split() for _ in range(2)]
    assert runs[0] == ["0", "0"]  # fresh copy: compiled
    assert runs[1] == ["1", "1"]  # second process: both loaded from the cache


def test_already_jitted_functions_are_accepted(tmp_path):
    f = tmp_path / "m.py"
    f.write_text("from numba import njit\nSTATES = ['x']\nPARAMETERS = ['k']\n"
                 "@njit\ndef rhs(x, p, out):\n    out[0] = p[0] - x[0]\n")
    m = load_user_model(f)
    assert m.evaluate(np.array([1.0]), np.array([3.0]))[0] == 2.0


@needs_continuation
def test_angle_parameter_window_in_degrees_end_to_end(tmp_path, cli):
    """Continuation in theta0 (internal rad): the window and the table are in degrees.

    With u = 0.5 the branch is theta = theta0 + 30 deg exactly (asin(0.5) = 30 deg).
    """
    shutil.copy(EXAMPLES / "my_model.py", tmp_path / "my_model.py")
    study = tmp_path / "s.yaml"
    study.write_text("kind: continuation\nmodel: {file: my_model.py}\nparameters: {u: 0.5}\n"
                     "continuation: {parameter: theta0, range: [-30, 60], start_value: 0, ds_max: 0.05}\n"
                     "start: {state: {theta: 25}}\n")
    out = tmp_path / "out"
    r = cli("run", study, "--out", out, "--quiet")
    assert r.exit_code == 0, r.stderr
    rows = _rows(out / "branches.csv")
    t0 = np.array([float(r["theta0 [deg]"]) for r in rows])
    th = np.array([float(r["theta [deg]"]) for r in rows])
    assert t0.min() == pytest.approx(-30.0, abs=1e-9) and t0.max() == pytest.approx(60.0, abs=1e-9)
    np.testing.assert_allclose(th - t0, 30.0, atol=1e-7)
    assert _rows(out / "special_points.csv") == []
