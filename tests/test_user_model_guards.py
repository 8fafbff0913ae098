"""Guards around user model files (issue 14, items 1, 2, 6).

A user model is imported and probed in a child process before krit uses it: outputs are
pre-filled (NaN and a second sentinel), every entry must be written and finite at the
defaults, bounds are checked, and an import that calls ``sys.exit`` / ``os._exit`` or a
function that raises is reported as an invalid model (exit 2) naming the file, the
function and the entry. A model that raises part way through a run is a reported model
failure (exit 1) with everything computed written.

The cases that crashed krit before (out-of-bounds writes: rc 134 / 139; ``os._exit``:
silent rc 0..n) run the CLI in a subprocess, so a crash fails the test instead of pytest.
"""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT
from krit_cli.models.user import UserModelError, load_user_model

HEAD = 'STATES = ["x", "y"]\nPARAMETERS = [{"name": "mu", "default": 0.1}]\n'
GOOD_RHS = "def rhs(x, p, out):\n    out[0] = p[0] - x[0] * x[0]\n    out[1] = -x[1]\n"

STUDY = """\
kind: continuation
model: {file: m.py}
parameters: {mu: 0.1}
continuation:
  parameter: mu
  range: [0.0, 1.0]
  start_value: 0.1
  ds: 0.02
  max_points: 400
branch_switching: {enabled: false}
start:
  state: {x: 0.316, y: 0}
"""


def _files(tmp_path: Path, model_body: str) -> Path:
    (tmp_path / "m.py").write_text(textwrap.dedent(model_body))
    study = tmp_path / "s.yaml"
    study.write_text(STUDY)
    return study


def _krit(*args, cwd=ROOT, timeout=600):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "krit_cli.cli", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, env=env, timeout=timeout)


def _no_crash(r):
    assert r.returncode in (0, 1, 2), (r.returncode, r.stderr[-2000:])
    assert "Traceback" not in r.stderr, r.stderr[-2000:]


# --------------------------------------------------------------------------- probes at validation (exit 2)

BAD_MODELS = {
    # name: (model text, fragments that must all be in the message)
    "unwritten_out": (HEAD + "def rhs(x, p, out):\n    out[0] = -x[0]\n",
                      ["'rhs'", "out[1]", "not written"]),
    "nan_out": (HEAD + "def rhs(x, p, out):\n    out[0] = -x[0]\n    out[1] = np.sqrt(x[1] - 1.0)\n",
                ["'rhs'", "out[1]", "not finite"]),
    "inf_out": (HEAD + "def rhs(x, p, out):\n    out[0] = np.inf\n    out[1] = 0.0\n",
                ["'rhs'", "out[0]", "not finite"]),
    "long_out": (HEAD + "def rhs(x, p, out):\n    out[0] = 1.0\n    out[1] = 1.0\n    out[3] = 1.0\n",
                 ["'rhs'", "out of bounds"]),
    "long_out_far": (HEAD + "def rhs(x, p, out):\n    out[0] = 1.0\n    out[1] = 1.0\n    out[100000] = 1.0\n",
                     ["'rhs'", "out of bounds"]),
    "reads_past_p": (HEAD + "def rhs(x, p, out):\n    out[0] = p[4]\n    out[1] = 1.0\n",
                     ["'rhs'", "out of bounds"]),
    "raises": (HEAD + "def rhs(x, p, out):\n    raise ValueError('bad mu')\n",
               ["'rhs'", "ValueError", "bad mu", "line 5"]),
    "divides_by_zero": (HEAD + "def rhs(x, p, out):\n    out[0] = 1.0 / x[0]\n    out[1] = 0.0\n",
                        ["'rhs'", "ZeroDivisionError"]),
    "jac_unwritten": (HEAD + GOOD_RHS + "def jac(x, p, J):\n    J[0, 0] = 1.0\n",
                      ["'jac'", "J[0, 1]", "not written"]),
    "jac_out_of_bounds": (HEAD + GOOD_RHS + "def jac(x, p, J):\n    J[:, :] = 0.0\n    J[5, 5] = 1.0\n",
                          ["'jac'", "out of bounds"]),
    "jac_nan": (HEAD + GOOD_RHS + "def jac(x, p, J):\n    J[:, :] = 0.0\n    J[1, 0] = np.nan\n",
                ["'jac'", "J[1, 0]", "not finite"]),
    "mutates_x": (HEAD + "def rhs(x, p, out):\n    x[0] = 5.0\n    out[0] = 1.0\n    out[1] = 1.0\n",
                  ["'rhs'", "changes its input x[0]"]),
    "wrong_signature": (HEAD + "def rhs(x, p):\n    return x\n", ["'rhs'", "numba cannot compile"]),
    "sys_exit_import": (HEAD + GOOD_RHS + "import sys\nsys.exit(0)\n", ["sys.exit(0)", "import"]),
    "sys_exit_3_import": (HEAD + GOOD_RHS + "raise SystemExit(3)\n", ["sys.exit(3)", "import"]),
    "os_exit_import": (HEAD + GOOD_RHS + "import os\nos._exit(0)\n", ["ended the process", "import"]),
    "abort_import": (HEAD + GOOD_RHS + "import os\nos.abort()\n", ["ended the process", "SIGABRT"]),
    "keyboard_import": (HEAD + GOOD_RHS + "raise KeyboardInterrupt\n", ["KeyboardInterrupt", "import"]),
    "folder_not_file": (None, ["is a directory"]),
}


def _write_bad(tmp_path, name):
    text, fragments = BAD_MODELS[name]
    study = tmp_path / "s.yaml"
    study.write_text(STUDY)
    if text is None:
        (tmp_path / "m.py").mkdir()
    else:
        (tmp_path / "m.py").write_text("import numpy as np\n" + text)
    return study, fragments


@pytest.mark.parametrize("name", sorted(BAD_MODELS))
def test_bad_model_validate_exit_2(tmp_path, name):
    study, fragments = _write_bad(tmp_path, name)
    r = _krit("validate", study)
    _no_crash(r)
    assert r.returncode == 2, (name, r.returncode, r.stdout, r.stderr)
    assert f"{study}:2:" in r.stderr and "model.file" in r.stderr, r.stderr
    assert str(tmp_path / "m.py") in r.stderr, r.stderr
    for frag in fragments:
        assert frag in r.stderr, (name, frag, r.stderr)


@pytest.mark.parametrize("name", ["unwritten_out", "long_out", "jac_out_of_bounds", "os_exit_import"])
def test_bad_model_run_exit_2_nothing_written(tmp_path, name):
    study, fragments = _write_bad(tmp_path, name)
    out = tmp_path / "out"
    r = _krit("run", study, "--out", out, "--quiet")
    _no_crash(r)
    assert r.returncode == 2, (name, r.returncode, r.stderr)
    assert not out.exists()
    for frag in fragments:
        assert frag in r.stderr


def test_unwritten_entry_named_with_state(tmp_path):
    (tmp_path / "m.py").write_text(HEAD + "def rhs(x, p, out):\n    out[0] = -x[0]\n")
    with pytest.raises(UserModelError) as info:
        load_user_model(tmp_path / "m.py")
    text = str(info.value)
    assert "out[1]" in text and "d y/dt" in text and "mu = 0.1" in text


def test_good_model_still_loads_and_is_guarded(tmp_path):
    (tmp_path / "m.py").write_text(HEAD + GOOD_RHS)
    m = load_user_model(tmp_path / "m.py")
    np.testing.assert_array_equal(m.evaluate(np.array([0.5, 2.0]), np.array([0.3])), [0.3 - 0.25, -2.0])


# --------------------------------------------------------------------------- raising part way through a run (exit 1)

RAISES_LATE = HEAD + """\
def rhs(x, p, out):
    if p[0] > 0.5:
        raise ValueError("mu above 0.5")
    out[0] = p[0] - x[0] * x[0]
    out[1] = -x[1]
"""


def test_model_raising_part_way_is_a_reported_model_failure(tmp_path):
    study = _files(tmp_path, RAISES_LATE)
    out = tmp_path / "out"
    r = _krit("run", study, "--out", out, "--quiet")
    _no_crash(r)
    assert r.returncode == 1, r.stderr
    assert "internal error" not in r.stderr
    assert "model failure" in r.stderr and str(tmp_path / "m.py") in r.stderr
    assert "ValueError: mu above 0.5" in r.stderr and "'rhs'" in r.stderr
    # the state and parameters at which it raised: mu just above 0.5, x = sqrt(mu) near 0.71
    assert "mu = 0.5" in r.stderr
    manifest = json.loads((out / "manifest.json").read_text())
    assert not manifest["ok"] and any("model failure" in f for f in manifest["failures"])
    with open(out / "branches.csv") as fh:
        rows = list(csv.DictReader(fh))
    mu = np.array([float(row["mu"]) for row in rows])
    x = np.array([float(row["x"]) for row in rows])
    assert len(rows) > 10 and mu.max() <= 0.5 + 1e-12 and mu.max() > 0.4  # the branch up to the failure is kept
    np.testing.assert_allclose(x[x > 0], np.sqrt(mu[x > 0]), atol=1e-8)  # and it is the right branch


def test_sys_exit_inside_rhs_does_not_end_krit(tmp_path):
    # sys.exit cannot be compiled by numba: reported as a compile problem, never a silent exit
    study = _files(tmp_path, HEAD + "import sys\ndef rhs(x, p, out):\n    sys.exit(0)\n")
    r = _krit("validate", study)
    _no_crash(r)
    assert r.returncode == 2 and "'rhs'" in r.stderr, r.stderr


# --------------------------------------------------------------------------- non-finite diagnosis (item 13)

NAN_LATE = HEAD + """\
def rhs(x, p, out):
    out[0] = p[0] - x[0] * x[0]
    out[1] = -x[1]
    if p[0] > 0.5:
        out[0] = np.nan
"""


def test_nonfinite_model_values_end_a_branch_as_nonfinite(tmp_path):
    study = _files(tmp_path, "import numpy as np\n" + NAN_LATE)
    out = tmp_path / "out"
    r = _krit("run", study, "--out", out, "--quiet")
    _no_crash(r)
    assert r.returncode == 1
    assert "NONFINITE" in r.stderr and "STEP_TOO_SMALL" not in r.stderr, r.stderr


def test_model_raising_part_way_ends_branch_nonfinite(tmp_path):
    study = _files(tmp_path, RAISES_LATE)
    r = _krit("run", study, "--out", tmp_path / "out", "--quiet")
    assert r.returncode == 1 and "NONFINITE" in r.stderr and "STEP_TOO_SMALL" not in r.stderr, r.stderr


def test_trim_at_absurd_altitude_is_reported_not_internal_error(tmp_path):
    from conftest import STUDIES

    out = tmp_path / "tr"
    r = _krit("run", STUDIES / "fighter_trims.yaml", "--out", out, "--quiet", "--set", "demand.altitude=1e30")
    _no_crash(r)
    assert r.returncode == 1 and "internal error" not in r.stderr, r.stderr
    assert "non-finite" in r.stderr
    assert (out / "trims.csv").is_file()


# ------------------------------------------------------------- probes at the study's own points (item 3)

# in bounds at the default mu = 0.1 (and at the start mu = 0.1), out of bounds once mu > 0.5
PARAM_DEPENDENT = HEAD + """\
def rhs(x, p, out):
    out[0] = p[0] - x[0] * x[0]
    out[1] = -x[1]
    if p[0] > 0.5:
        out[7] = 1.0
"""


def test_model_out_of_bounds_only_at_the_range_end_is_refused(tmp_path):
    study = _files(tmp_path, "import numpy as np\n" + PARAM_DEPENDENT)
    r = _krit("validate", study)
    _no_crash(r)
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert f"{study}:2:" in r.stderr and "model.file" in r.stderr and "out of bounds" in r.stderr, r.stderr
    assert "upper end of continuation.range, mu = 1" in r.stderr, r.stderr
    # the same model with a range that stays below 0.5 is valid
    r = _krit("validate", study, "--set", "continuation.range=[0.0,0.4]")
    assert r.returncode == 0, r.stderr


def test_model_out_of_bounds_at_the_overridden_start_is_refused(tmp_path):
    """--set continuation.start_value=0.7 moves the start (the defaults and mu = 0.1 are fine)."""
    study = _files(tmp_path, "import numpy as np\n" + PARAM_DEPENDENT.replace("p[0] > 0.5", "p[0] > 0.65"))
    assert _krit("validate", study, "--set", "continuation.range=[0.0,0.6]").returncode == 0
    r = _krit("validate", study, "--set", "continuation.range=[0.0,0.8]", "--set", "continuation.start_value=0.7")
    assert r.returncode == 2 and "the study's start" in r.stderr, r.stderr


def test_study_points_are_the_start_and_range_ends():
    from krit_cli.models.user_probe import study_points
    from krit_cli.schema import load_study

    from conftest import STUDIES

    loaded = load_study(STUDIES / "lorenz.yaml", [])
    pts = study_points(loaded.study, loaded.model)
    k = loaded.model.param_index(loaded.study.continuation.parameter)
    lo, hi = loaded.study.continuation.range
    assert [p[k] for _, _, p in pts] == [loaded.study.start_parameter_value(loaded.model), lo, hi]
