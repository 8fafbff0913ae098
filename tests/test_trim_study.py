"""The ``trim`` study kind end to end (``krit run``), checked by a second method:

* level trims of the built-in fighter: every row converges (residual <= 1e-10); the model's own
  right-hand side re-evaluated at the CSV values vanishes (<= 1e-8, the CSV keeps 15 digits);
  theta = alpha (level flight with phi = 0: sin(gamma) = cos(beta) sin(theta - alpha));
* a trim is an equilibrium: direct simulation (DOPRI5, rtol 1e-11) from the level trim and from
  a steady level turn stays on it for 20 s (every state to 1e-6 of its scale), and in the turn
  the body rates are the turn rate about the vertical: (p, q, r) = Omega (-sin theta,
  sin phi cos theta, cos phi cos theta) to 1e-12, with the bank of a coordinated turn to 1 %;
* a demand with no trim (thrust bounded below the drag) is reported: status NO_TRIM_AT_LIMIT
  with thrust on its bound, exit status 1, the other rows kept;
* bad input (unknowns that do not match the equations, an unknown name) is refused with exit 2
  before any work, naming the file and line.
"""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest


from conftest import STUDIES, level_flight_trim_study

DEG = math.pi / 180.0


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _state_and_params(m, row):
    x = m.state_vector({q.name: float(row[q.label()]) for q in m.states})
    p = m.param_vector({q.name: float(row[q.label()]) for q in m.parameters if q.label() in row})
    return x, p


def test_level_trims_of_the_fighter(cli, tmp_path):
    from krit_cli.models import get_model

    out = tmp_path / "trims"
    r = cli("run", str(STUDIES / "fighter_trims.yaml"), "--out", str(out))
    assert r.exit_code == 0, r.output
    rows = _rows(out / "trims.csv")
    assert len(rows) == 10 and (out / "trims.png").exists()
    m = get_model("fighter_open")
    for row in rows:
        assert row["status"] == "CONVERGED" and float(row["residual"]) <= 1e-10
        x, p = _state_and_params(m, row)
        assert p[m.param_index("altitude")] == 3000.0 and float(row["speed [m/s]"]) == pytest.approx(x[5], rel=1e-15)
        assert np.max(np.abs(m.evaluate(x, p))) <= 1e-8
        assert float(row["theta [deg]"]) == pytest.approx(float(row["alpha [deg]"]), abs=1e-9)
    alpha = [float(r_["alpha [deg]"]) for r_ in rows]
    assert all(a > b for a, b in zip(alpha, alpha[1:]))  # slower flight needs more incidence


@pytest.mark.parametrize("turn_rate", [0.0, 10.0])
def test_a_trim_is_an_equilibrium_of_the_simulation(cli, tmp_path, write_study, turn_rate):
    from krit_cli.models import get_model
    from krit_cli.numerics.trajectories.integrate import integrate

    text = level_flight_trim_study(turn_rate)
    out = tmp_path / "out"
    r = cli("run", str(write_study(text)), "--out", str(out))
    assert r.exit_code == 0, r.output
    (row,) = _rows(out / "trims.csv")
    assert row["status"] == "CONVERGED"
    m = get_model("fighter_open")
    x, p = _state_and_params(m, row)
    th, ph, om = x[6], x[7], turn_rate * DEG
    np.testing.assert_allclose(x[2:5], om * np.array([-math.sin(th), math.sin(ph) * math.cos(th),
                                                      math.cos(ph) * math.cos(th)]), atol=1e-12)
    if turn_rate:  # banked about as a coordinated turn would be: tan(phi) ~ Omega V / (g cos alpha)
        g = p[m.param_index("g")]  # (exact only with zero side force; here beta = 0 and the rudder balance yaw)
        assert math.tan(ph) == pytest.approx(om * x[5] / g / math.cos(x[0]), rel=0.01)
    tr = integrate(m.funcs, x, p, (0.0, 20.0), rtol=1e-11, atol=1e-12)
    scale = np.maximum(1.0, np.abs(x))
    assert np.max(np.abs(tr.x_final - x) / scale) < 1e-6


def test_a_demand_without_trim_is_reported(cli, tmp_path, write_study):
    text = """
kind: trim
name: t
model: fighter_open
parameters: {altitude: 3000.0}
demand: {speed: [150.0, 250.0], gamma: 0.0}
trim:
  fixed: {eta: 0.0, phi: 0.0}
  guess: {alpha: 8.0, theta: 8.0, phi_s: -2.0, thrust: 10000.0}
  bounds: {thrust: [0.0, 15000.0]}
"""
    out = tmp_path / "out"
    r = cli("run", str(write_study(text)), "--out", str(out))
    assert r.exit_code == 1, r.output
    rows = _rows(out / "trims.csv")
    assert [r_["status"] for r_ in rows] == ["CONVERGED", "NO_TRIM_AT_LIMIT"]
    assert "thrust" in rows[1]["at_bounds"].split(";")
    assert float(rows[1]["thrust [N]"]) == pytest.approx(15000.0, rel=1e-9)
    assert float(rows[1]["residual"]) > 1e-6
    assert "no trim" in r.output and "row 2" in r.output


@pytest.mark.parametrize("block, message", [
    ("trim: {fixed: {eta: 0.0, da: 0.0, dr: 0.0, phi: 0.0}}", "5 unknowns"),
    ("trim: {fixed: {nonsense: 1.0}}", "unknown state or parameter 'nonsense'"),
])
def test_bad_trim_input_exit_2(cli, tmp_path, write_study, block, message):
    text = f"""
kind: trim
name: t
model: fighter_open
demand: {{speed: 150.0}}
{block}
"""
    path = write_study(text)
    r = cli("run", str(path), "--out", str(tmp_path / "out"))
    assert r.exit_code == 2
    line = path.read_text().splitlines().index(block) + 1
    assert message in r.output and f"{path}:{line}:" in r.output
    assert not (tmp_path / "out").exists()


def test_spin_trim_returns_the_controls_of_the_flat_spin(cli, tmp_path):
    """Second method: the stable left flat spin at phi_s = -25 deg, neutral aileron, found as an
    equilibrium of the full model (tests/test_aircraft_facts.py, tests/test_fighter_tuning.py), has
    alpha = 68.928 deg and a rotation of -50.442 deg/s about the vertical; trimming for that alpha
    and rate (flight path free) returns phi_s = -25 deg and da = 0 to 1e-6 deg, and the trim is
    an equilibrium of the model (stable, as the flat spin is)."""
    from krit_cli.models import get_model

    out = tmp_path / "spin"
    r = cli("run", str(STUDIES / "fighter_spin_trims.yaml"), "--out", str(out))
    assert r.exit_code == 0, r.output
    rows = _rows(out / "trims.csv")
    assert all(r_["status"] == "CONVERGED" for r_ in rows)
    (flat,) = [r_ for r_ in rows if abs(float(r_["alpha [deg]"]) - 68.92843647582538) < 1e-9]
    assert float(flat["phi_s [deg]"]) == pytest.approx(-25.0, abs=1e-6)
    assert float(flat["da [deg]"]) == pytest.approx(0.0, abs=1e-6)
    assert flat["stability"] == "stable"
    m = get_model("fighter_open")
    x, p = _state_and_params(m, flat)
    assert np.max(np.abs(m.evaluate(x, p))) <= 1e-8
    phi_s = [float(r_["phi_s [deg]"]) for r_ in rows]
    assert all(a > b for a, b in zip(phi_s, phi_s[1:]))  # a flatter spin needs more pitch-up stabilator
