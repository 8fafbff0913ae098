"""The ``interconnection`` kind (section 4): laws of a coordinated fast roll on the fifth-order
model, against an independent solve of the same demand (scipy least squares on the model's five
equations with alpha, beta, p fixed), LIM points on their limits, the fold, and bad input."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest
from scipy.optimize import least_squares

from conftest import STUDIES

DEG = math.pi / 180.0


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def fast_roll(tmp_path_factory):
    from typer.testing import CliRunner

    from krit_cli.cli import app

    out = tmp_path_factory.mktemp("roll") / "out"
    r = CliRunner().invoke(app, ["run", str(STUDIES / "fast_roll_interconnection.yaml"), "--out", str(out)])
    assert r.exit_code == 0, r.output
    return _rows(out / "laws.csv")


def test_laws_agree_with_an_independent_solve_of_each_demand(fast_roll):
    from krit_cli.models import get_model

    m = get_model("fighter_rollcoupling")
    base = m.param_vector({"eta": 0.0})
    ks = [m.param_index(k) for k in ("phi_s", "da", "dr")]
    rows = [r for r in fast_roll if r["special"] == ""]
    for r in rows[::12]:
        a, b, p = (float(r[k]) * DEG for k in ("alpha [deg]", "beta [deg]", "p [deg/s]"))
        law = np.array([float(r[k]) * DEG for k in ("q [deg/s]", "r [deg/s]", "phi_s [deg]", "da [deg]", "dr [deg]")])

        def F(y):
            pp = base.copy()
            pp[ks] = y[2:]
            return m.evaluate(np.array([a, b, p, y[0], y[1]]), pp)

        sol = least_squares(F, law + 0.02, xtol=1e-15, ftol=1e-15, gtol=1e-15, method="lm")
        assert np.max(np.abs(F(sol.x))) < 1e-12
        assert np.max(np.abs(sol.x - law)) < 1e-8, (r["p [deg/s]"], sol.x - law)


def test_fast_roll_departs_before_the_limits_and_folds(fast_roll):
    spec = {r["special"]: r for r in fast_roll if r["special"]}
    loss = float(spec["LOSS"]["p [deg/s]"])
    assert 240 < loss < 255  # the demanded roll becomes aperiodically unstable (measured 247.9 deg/s)
    for r in fast_roll:
        if r["special"] == "" and float(r["p [deg/s]"]) < 240 and abs(float(r["da [deg]"])) < 25:
            assert r["stability"] == "stable"
    lim = [r for r in fast_roll if r["special"].startswith("LIM:da")]
    assert lim and all(abs(float(r["da [deg]"]) - 21.5) < 1e-9 for r in lim)
    lim = [r for r in fast_roll if r["special"].startswith("LIM:phi_s")]
    assert lim and all(abs(float(r["phi_s [deg]"]) - 10.0) < 1e-9 for r in lim)
    assert float(spec["LP"]["p [deg/s]"]) == pytest.approx(389.59, abs=0.05)
    assert max(float(r["p [deg/s]"]) for r in fast_roll) <= float(spec["LP"]["p [deg/s]"]) + 1e-6


BASE = """\
kind: interconnection
name: bad
model: fighter_rollcoupling
demand: {alpha: 10.0, beta: 0.0, p: [0.0, 100.0]}
unknowns: [q, r, phi_s, da, dr]
guess: {phi_s: -5.0}
limits: {da: [-21.5, 21.5]}
"""


@pytest.mark.parametrize("old, new, message", [
    ("unknowns: [q, r, phi_s, da, dr]", "unknowns: [q, r, phi_s, da, rudder]", "unknown state or parameter 'rudder'"),
    ("limits: {da: [-21.5, 21.5]}", "limits: {da: [21.5, -21.5]}", "expected [min, max] with min < max"),
    ("unknowns: [q, r, phi_s, da, dr]", "unknowns: [q, r, phi_s, da]", "4 unknowns for 5 equations"),
    ("demand: {alpha: 10.0, beta: 0.0, p: [0.0, 100.0]}", "demand: {alpha: 10.0, beta: 0.0, p: 100.0}",
     "exactly one demand must be a range"),
])
def test_bad_input_is_refused_with_its_location(cli, tmp_path, write_study, old, new, message):
    path = write_study(BASE.replace(old, new))
    r = cli("run", path, "--out", tmp_path / "out")
    assert r.exit_code == 2, r.output
    line = path.read_text().splitlines().index(new) + 1
    assert message in r.output and f"{path}:{line}:" in r.output
