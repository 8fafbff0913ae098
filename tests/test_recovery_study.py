"""The ``recovery`` study kind end to end (``krit run``): the closed-form hysteresis study, the
figure-4b flat-spin recovery (start = the spin trim of the ``trim`` kind; path checked by a
quasi-static simulation), bad input refused with exit 2 at file:line, and numerical failures
(stall, a jump with no stable equilibrium) reported with exit 1 and the path written."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from conftest import STUDIES

DEG = math.pi / 180.0
S3 = math.sqrt(3.0)


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_hysteresis_study_reaches_the_closed_form_minimum(cli, tmp_path):
    out = tmp_path / "h"
    r = cli("run", STUDIES / "recovery_hysteresis.yaml", "--out", out)
    assert r.exit_code == 0, r.output
    rows = _rows(out / "path.csv")
    fold = [row for row in rows if row["phase"] == "fold"]
    assert len(fold) == 1 and abs(float(fold[0]["x"]) - 1 / S3) < 1e-9
    assert abs(float(rows[-1]["x"]) + 1.5) < 1e-10 and abs(float(rows[-1]["delta"]) + 15 / 8) < 1e-9
    jumps = _rows(out / "jumps.csv")
    assert len(jumps) == 1 and jumps[0]["ok"] == "True" and jumps[0]["cause"] == "fold"
    m = json.loads((out / "manifest.json").read_text())
    assert m["path"]["end"] == "minimum" and m["quasi_static_check"]["ok"]
    assert (out / "recovery.png").exists()


@pytest.fixture(scope="module")
def fig04b(tmp_path_factory):
    from typer.testing import CliRunner

    from krit_cli.cli import app

    out = tmp_path_factory.mktemp("fig04b") / "out"
    r = CliRunner().invoke(app, ["run", str(STUDIES / "fig04b_spin_recovery.yaml"), "--out", str(out)])
    return r, out


def test_flat_spin_start_is_the_spin_trim(fig04b, cli, tmp_path):
    r, out = fig04b
    assert r.exit_code == 0, r.output
    start = _rows(out / "path.csv")[0]
    t = tmp_path / "trims"
    assert cli("run", STUDIES / "fighter_spin_trims.yaml", "--out", t).exit_code == 0
    trim = [row for row in _rows(t / "trims.csv") if abs(float(row["alpha [deg]"]) - 68.92843647582538) < 1e-9][0]
    for key in ("alpha [deg]", "beta [deg]", "p [deg/s]", "q [deg/s]", "r [deg/s]", "V [m/s]", "theta [deg]",
                "phi [deg]", "phi_s [deg]"):
        assert abs(float(start[key]) - float(trim[key])) <= 1e-8 * max(1.0, abs(float(trim[key]))), key
    assert start["stability"] == "stable"


def test_flat_spin_recovery_decreases_rotation_and_alpha_and_the_simulation_follows(fig04b):
    r, out = fig04b
    assert r.exit_code == 0, r.output
    rows = _rows(out / "path.csv")
    phases = [row["phase"] for row in rows]
    assert phases.count("fold") == 1 and phases.count("jump") == 1
    i = phases.index("fold")
    alpha = np.array([float(row["alpha [deg]"]) for row in rows])
    rot = np.array([math.sqrt(sum(float(row[k]) ** 2 for k in ("p [deg/s]", "q [deg/s]", "r [deg/s]"))) for row in rows])
    W = np.array([float(row["W"]) for row in rows])
    assert np.all(np.diff(alpha[:i + 1]) < 0) and np.all(np.diff(rot[:i]) < 0)  # along the flat spin
    assert np.all(np.diff(W) < 0)
    assert alpha[0] > 68 and alpha[-1] < 15 and rot[0] > 50 and rot[-1] < 0.05  # normal flight at the end
    m = json.loads((out / "manifest.json").read_text())
    c = m["quasi_static_check"]
    assert c["ok"] and c["max_deviation"] < 1.0 and c["final_deviation"] < 0.5  # deg, deg/s


BASE = """\
kind: recovery
name: bad
model: hysteresis
start: {state: {x: 1.5}}
controls:
  delta: {min: -5, max: 5, rate: 0.05}
objective: {expression: "(x + 3/2)**2"}
"""


@pytest.mark.parametrize("old, new, message", [
    ("  delta: {min: -5, max: 5, rate: 0.05}", "  mu: {min: -5, max: 5, rate: 0.05}", "unknown parameter 'mu'"),
    ("  delta: {min: -5, max: 5, rate: 0.05}", "  delta: {min: 5, max: -5, rate: 0.05}", "expected min < max"),
    ('objective: {expression: "(x + 3/2)**2"}', 'objective: {expression: "(x + y)**2"}', "unknown name(s) y"),
    ("start: {state: {x: 1.5}}", "start: {state: {x: 1.0e+9}}", "the start is not an equilibrium"),
])
def test_bad_input_is_refused_with_its_location(cli, tmp_path, write_study, old, new, message):
    text = BASE.replace(old, new)
    path = write_study(text + "parameters: {delta: 1.875}\n")
    r = cli("run", path, "--out", tmp_path / "out")
    assert r.exit_code == 2, r.output
    line = path.read_text().splitlines().index(new) + 1
    assert message in r.output and f"{path}:{line}:" in r.output
    assert not (tmp_path / "out").exists()


def test_a_jump_without_stable_equilibrium_exits_1_with_the_path(cli, tmp_path, write_study):
    # W = -x: the descent raises delta past the upper fold of the lower sheet ... with a 5 s time
    # limit the jump cannot settle (the passage near the fold ghost is slow): failure, path written
    text = BASE.replace('"(x + 3/2)**2"', '"-x"').replace("{x: 1.5}", "{x: -1.5}")
    path = write_study(text + "parameters: {delta: -1.875}\njump: {t_max: 0.5, t_chunk: 0.25}\n")
    out = tmp_path / "out"
    r = cli("run", path, "--out", out)
    assert r.exit_code == 1, r.output
    assert "jump failed" in r.output and (out / "path.csv").exists() and (out / "jumps.csv").exists()
    jumps = _rows(out / "jumps.csv")
    assert jumps[0]["ok"] == "False" and "t_max" in jumps[0]["message"]


def test_a_stalled_descent_exits_1_with_the_path(cli, tmp_path, write_study):
    # W = |delta - 1|: not differentiable at the minimum delta = 1; eq. 5.3 oscillates and stalls there
    text = BASE.replace('"(x + 3/2)**2"', '"abs(delta - 1.0)"')
    path = write_study(text + "parameters: {delta: 1.875}\nend: {gradient_tol: 1.0e-30}\n"
                              "descent: {max_rejections: 5}\n")
    out = tmp_path / "out"
    r = cli("run", path, "--out", out)
    assert r.exit_code == 1, r.output
    assert "stalled" in r.output and (out / "path.csv").exists()


def test_fig03_rollcoupling_recovery_returns_to_zero_rotation(cli, tmp_path):
    """Figure 3 on today's data: the autorotational roll where an aileron step to -15 deg settles
    (148.2 deg/s at phi_s = 0, stable) recovers to rotation < 1 deg/s with the quasi-static check
    passed. The descent moves phi_s to about -9 deg and back, round the cusp of the fold curves, so it
    meets no fold and needs no jump (the paper's path jumps: not reproduced, the jump count is not asserted)."""
    out = tmp_path / "f3"
    r = cli("run", STUDIES / "fig03_rollcoupling_recovery.yaml", "--out", out)
    assert r.exit_code == 0, r.output
    rows = _rows(out / "path.csv")
    p = [float(row["p [deg/s]"]) for row in rows]
    assert abs(p[0] - 148.2215) < 1e-3 and abs(p[-1]) < 1.0
    m = json.loads((out / "manifest.json").read_text())
    assert m["path"]["end"] == "rotation" and m["quasi_static_check"]["ok"]
