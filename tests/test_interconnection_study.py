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
    """On the fifth-order model with its band of lost roll damping (docs/aircraft.md, figure 3), the
    coordinated roll at alpha 10 deg departs (aperiodically) at about 38 deg/s, is stable again from
    about 86 deg/s, departs for good at about 232 deg/s, before phi_s and da reach their limits and the
    law folds (measured 37.85, 85.80, 232.24, 271.68, 364.33, 387.25 deg/s)."""
    law = [r for r in fast_roll if r["special"] == ""]
    ps = [float(r["p [deg/s]"]) for r in law]
    first_sheet = law[: int(np.argmax(ps)) + 1]  # up to the fold; the law turns back on another sheet after it
    spec = [r for r in fast_roll if r["special"]]
    changes = [(r["special"], float(r["p [deg/s]"])) for r in spec if r["special"] in ("LOSS", "GAIN")]
    loss = [p for lab, p in changes if lab == "LOSS"]
    assert 30 < min(loss) < 45 and any(225 < p < 240 for p in loss), changes
    for r in first_sheet:
        if float(r["p [deg/s]"]) < min(loss):
            assert r["stability"] == "stable"
    lim = [r for r in fast_roll if r["special"].startswith("LIM:da")]
    assert lim and all(abs(float(r["da [deg]"]) - 21.5) < 1e-9 for r in lim)
    lim = [r for r in fast_roll if r["special"].startswith("LIM:phi_s")]
    assert lim and all(abs(float(r["phi_s [deg]"]) - 10.0) < 1e-9 for r in lim)
    lp = [float(r["p [deg/s]"]) for r in spec if r["special"] == "LP"]
    assert len(lp) == 1 and lp[0] == pytest.approx(387.25, abs=0.05)
    assert max(ps) <= lp[0] + 1e-6
    assert min(loss) < min(float(r["p [deg/s]"]) for r in spec if r["special"].startswith("LIM")) < lp[0]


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


TURN_TRIM = """\
kind: trim
name: turn
model: fighter_open
parameters: {altitude: 3000.0, eta: 0.0}
demand: {speed: 150.0, gamma: 0.0, turn_rate: 10.0}
trim:
  free: [alpha, theta, phi, phi_s, da, dr, thrust]
  fixed: {eta: 0.0, beta: 0.0}
  guess: {alpha: 8.0, theta: 5.0, phi: 40.0, phi_s: -5.0, thrust: 60000.0}
"""


def test_law_at_a_trimmed_demand_equals_the_trim(cli, tmp_path, write_study):
    """A coordinated level turn trimmed by the trim kind (V = 150 m/s, 10 deg/s): its alpha, beta = 0
    and p demanded with the thrust held at the trim's value, the interconnection law at that demand
    (the first point of the continuation) has the trim's q, r, V, theta, phi and controls (1e-8)."""
    r = cli("run", write_study(TURN_TRIM, "trim.yaml"), "--out", tmp_path / "trim")
    assert r.exit_code == 0, r.output
    t = _rows(tmp_path / "trim" / "trims.csv")[0]
    v = {k.split(" [")[0]: float(x) for k, x in t.items() if k.split(" [")[0] in
         ("alpha", "beta", "p", "q", "r", "V", "theta", "phi", "phi_s", "da", "dr", "thrust")}
    text = f"""\
kind: interconnection
name: turn_law
model: fighter_open
parameters: {{altitude: 3000.0, eta: 0.0, thrust: {v['thrust']!r}}}
demand: {{alpha: {v['alpha']!r}, beta: 0.0, p: [{v['p']!r}, {v['p'] - 2.0!r}]}}
unknowns: [q, r, V, theta, phi, phi_s, da, dr]
guess: {{q: 9.0, r: 3.0, V: 148.0, theta: 7.0, phi: 70.0, phi_s: -15.0, da: 0.0, dr: 0.0}}
continuation: {{max_points: 20}}
"""
    r = cli("run", write_study(text, "law.yaml"), "--out", tmp_path / "law")
    assert r.exit_code == 0, r.output
    first = _rows(tmp_path / "law" / "laws.csv")[0]
    law = {k.split(" [")[0]: float(x) for k, x in first.items() if k.split(" [")[0] in v}
    for key in ("q", "r", "V", "theta", "phi", "phi_s", "da", "dr"):
        assert abs(law[key] - v[key]) <= 1e-8 * max(1.0, abs(v[key])), (key, law[key], v[key])
    assert abs(law["p"] - v["p"]) < 1e-12
