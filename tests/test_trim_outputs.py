"""Derived outputs in trims.csv and branches.csv of aircraft models (issue 15 item 8): flight-path
angle, load factors, thrust and thrust power; no duplicate columns.

Independent references: a level turn at rate Omega and speed V (gamma = 0) has the centripetal
acceleration Omega V horizontal, so the total load factor is sqrt(1 + (Omega V / g)^2) (inertial
frame, not the body-frame formula of the code); the built-in fighter's thrust is its parameter;
the F-16's normal load factor at a steady point equals -(qbar S CZ) / (m g) from its aerodynamic
tables (thrust along body x).
"""

from __future__ import annotations

import csv
import math

import pytest

from conftest import EXAMPLES, STUDIES, level_flight_trim_study

DEG = math.pi / 180


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.reader(fh))


def _dicts(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_spin_trims_have_unique_columns_and_derived_outputs(cli, tmp_path):
    out = tmp_path / "spin"
    r = cli("run", STUDIES / "fighter_spin_trims.yaml", "--out", out, "--quiet")
    assert r.exit_code == 0, r.output
    header = _rows(out / "trims.csv")[0]
    assert len(header) == len(set(header)), [h for h in header if header.count(h) > 1]
    assert "demand alpha [deg]" in header and "alpha [deg]" in header
    for row in _dicts(out / "trims.csv"):
        assert float(row["demand alpha [deg]"]) == pytest.approx(float(row["alpha [deg]"]), abs=1e-9)
        assert float(row["thrust [N]"]) == 40000.0
        assert float(row["thrust_power [W]"]) == pytest.approx(40000.0 * float(row["V [m/s]"]), rel=1e-14)


@pytest.mark.parametrize("turn_rate", [0.0, 10.0])
def test_level_turn_load_factor_and_flight_path(cli, tmp_path, write_study, turn_rate):
    text = level_flight_trim_study(turn_rate)
    out = tmp_path / "out"
    r = cli("run", str(write_study(text)), "--out", str(out))
    assert r.exit_code == 0, r.output
    (row,) = _dicts(out / "trims.csv")
    assert row["status"] == "CONVERGED"
    g = 9.80665
    assert float(row["flight_path [deg]"]) == pytest.approx(0.0, abs=1e-8)
    n_total = math.sqrt(1.0 + (turn_rate * DEG * 150.0 / g) ** 2)
    assert float(row["load_factor_total [-]"]) == pytest.approx(n_total, rel=1e-9)
    if turn_rate == 0.0:  # wings level: n_z = cos(theta)
        assert float(row["load_factor [-]"]) == pytest.approx(math.cos(float(row["theta [deg]"]) * DEG), rel=1e-9)
    assert float(row["thrust_power [W]"]) == pytest.approx(float(row["thrust [N]"]) * 150.0, rel=1e-12)


def test_f16_branch_load_factor_matches_aerodynamic_tables(cli, tmp_path):
    import numpy as np

    from krit_cli.models.aircraft.tabulated import load_tabulated_model

    out = tmp_path / "f16"
    r = cli("run", EXAMPLES / "f16" / "f16_elevator_continuation.yaml", "--out", out, "--quiet",
            "--set", "continuation.max_points=40", "--set", "continuation.direction=up")
    assert r.exit_code in (0, 1), r.output
    header = _rows(out / "branches.csv")[0]
    assert len(header) == len(set(header))
    m = load_tabulated_model(EXAMPLES / "f16" / "f16_stevens_lewis.yaml")
    desc = m.extras["tabulated"].description
    p = m.param_vector({"elevator": -0.7588, "throttle": 0.1385, "altitude": 0.0, "xcg": 0.35})
    rows = [x for x in _dicts(out / "branches.csv") if x["branch"] == "0"][:10]
    assert rows
    for row in rows:
        x = np.array([float(row[q.label()]) for q in m.states])
        x = np.array([v * DEG if q.unit == "rad" else (v * DEG if q.unit == "rad/s" else v)
                      for v, q in zip(x, m.states)])
        pp = p.copy()
        pp[m.param_index("elevator")] = float(row["elevator [deg]"]) * DEG
        aux = m.extras["tabulated"].aux(x, pp)
        nz_aero = -aux["qbar"] * desc.geometry.S * aux["CZ"] / (desc.mass.m * desc.g)
        assert float(row["load_factor [-]"]) == pytest.approx(nz_aero, rel=1e-7)
        assert float(row["thrust [lbf]"]) == pytest.approx(aux["thrust"], rel=1e-12)
