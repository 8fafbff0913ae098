"""Points where a control surface reaches its deflection limit (numerics/equilibria/limits.py, LIM points).

* A closed-form system: x1' = mu - x1 - x1^3, x2' = -x2 with the limits -1/2 <= x1 <= 1; the
  located points must be mu = 2 (x1 = 1) and mu = -5/8 (x1 = -1/2) to 1e-10.
* The built-in closed-loop fighter through ``krit run``: the mean-stabilator limit, a margin
  that depends on the parameter only, is met exactly at phi_s_cmd = -35 deg; under rudder
  (sideslip) with K_beta = 3 the differential stabilator limit (eta command = K_beta beta -
  K_omega r_w b/2V = 5 deg, which depends on the state) is located where an independent Newton
  solve of the 13 equilibrium equations at that rudder gives a zero margin, between the two
  branch rows that bracket it, with the smoothed actuator at 5 deg - w ln 2.
"""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest
from numba import njit

from conftest import needs_continuation
from krit_cli.numerics.core.signatures import RHS_SIG, ModelFunctions

DEG = math.pi / 180.0


@njit(RHS_SIG, cache=True)
def cubic_rhs(x, p, out):
    out[0] = p[0] - x[0] - x[0] ** 3
    out[1] = -x[1]


@njit(RHS_SIG, cache=True)
def cubic_margins(x, p, out):
    out[0] = x[0] + 0.5  # lower limit x1 >= -1/2
    out[1] = 1.0 - x[0]  # upper limit x1 <= 1


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


@needs_continuation
def test_limit_points_of_a_closed_form_branch():
    from krit_cli.numerics.core.derivatives import missing_jacobian
    from krit_cli.numerics.equilibria import continue_equilibrium
    from krit_cli.numerics.equilibria.limits import branch_margins, find_limit_crossings
    from krit_cli.numerics.core.results import ContinuationSettings

    funcs = ModelFunctions(cubic_rhs, missing_jacobian, False)
    p = np.array([-2.0])
    x0 = np.array([-1.0, 0.0])  # mu = -2 -> x1 = -1
    settings = ContinuationSettings(ds=0.05, ds_max=0.2, param_min=-3.0, param_max=3.0, max_points=500)
    b = continue_equilibrium(funcs, x0, p, 0, settings)
    assert b.status.ok
    values = branch_margins(cubic_margins, 2, b.points, p, 0)
    assert np.allclose(values[:, 0], b.points[:, 0] + 0.5, atol=0, rtol=1e-15)
    found = find_limit_crossings(funcs, cubic_margins, 2, b.points, p, 0, values, tol=1e-12)
    assert [c.margin_index for c in found] == [0, 1]
    lower, upper = found
    assert lower.located and upper.located
    assert lower.u[2] == pytest.approx(-0.625, abs=1e-10) and lower.u[0] == pytest.approx(-0.5, abs=1e-10)
    assert upper.u[2] == pytest.approx(2.0, abs=1e-10) and upper.u[0] == pytest.approx(1.0, abs=1e-10)
    assert abs(upper.u[1]) < 1e-10
    for c in found:  # bracketed by the rows it was found between
        lo, hi = sorted((b.points[c.index, 2], b.points[c.index + 1, 2]))
        assert lo <= c.u[2] <= hi


CLOSED_LOOP = """
kind: continuation
name: {name}
model: fighter
parameters: {{phi_s_cmd: {phi_s}, K_beta: {k_beta}, K_omega: 9.0, asym_at_beta0: 0.0}}
continuation:
  parameter: {param}
  range: [{lo}, {hi}]
  direction: {direction}
  ds: 0.01
  ds_max: 0.05
  max_points: 2000
branch_switching: {{enabled: false}}
start:
  state: {{alpha: 24.0, beta: 0.0, p: 0.0, q: 0.0, r: 0.0, V: 80.0, theta: 10.0, phi: 0.0,
          phi_s: {phi_s}, eta: 0.0, da: 0.0, dr: 0.0, T: 40000.0}}
"""


@needs_continuation
@pytest.mark.parametrize("case", ["stabilator", "eta"])
def test_fighter_limit_points_through_the_cli(cli, tmp_path, write_study, case):
    from krit_cli.models import get_model
    from krit_cli.numerics.core.newton import newton_equilibrium

    if case == "stabilator":
        text = CLOSED_LOOP.format(name="lim_phis", phi_s=-30.0, k_beta=1.0, param="phi_s_cmd", lo=-37.0, hi=-30.0,
                                  direction="down")
    else:  # rudder -> sideslip; with K_beta = 3 the feedback drives eta to its +5 deg limit
        text = CLOSED_LOOP.format(name="lim_eta", phi_s=-15.0, k_beta=3.0, param="dr_cmd", lo=0.0, hi=28.0,
                                  direction="up")
    out = tmp_path / "out"
    r = cli("run", str(write_study(text)), "--out", str(out))
    assert r.exit_code == 0, r.output
    sps = [s for s in _rows(out / "special_points.csv") if s["type"] == "LIM"]
    rows = _rows(out / "branches.csv")
    m = get_model("fighter")
    if case == "stabilator":
        assert [s["limit"] for s in sps] == ["phi_s_cmd-"]
        assert float(sps[0]["phi_s_cmd [deg]"]) == pytest.approx(-35.0, abs=1e-9)
        g = np.array([float(r["margin_phi_s_cmd- [deg]"]) for r in rows])
        prm = np.array([float(r["phi_s_cmd [deg]"]) for r in rows])
        assert np.allclose(g, prm + 35.0, atol=1e-9)  # margin = phi_s_cmd + phi_s_lim
        assert all(("phi_s_cmd-" in r["at_limit"]) == (float(r["phi_s_cmd [deg]"]) <= -35.0) for r in rows)
        return
    assert [s["limit"] for s in sps] == ["eta+"], sps
    sp = sps[0]
    assert sp["located"] == "true"
    dr_at = float(sp["dr_cmd [deg]"])
    assert 0.0 < dr_at < 28.0
    i = int(sp["index"])
    g0, g1 = float(rows[i]["margin_eta+ [deg]"]), float(rows[i + 1]["margin_eta+ [deg]"])
    assert g0 > 0.0 >= g1
    lo, hi = sorted((float(rows[i]["dr_cmd [deg]"]), float(rows[i + 1]["dr_cmd [deg]"])))
    assert lo <= dr_at <= hi
    # the smoothed actuator sits w ln 2 inside the limit there (w = sat_width * eta_lim = 0.1 deg)
    assert float(sp["eta [deg]"]) == pytest.approx(5.0 - 0.1 * math.log(2.0), abs=1e-9)
    # independent: Newton on the 13 equilibrium equations at the located dr_cmd, from the CSV row
    p = m.param_vector({"phi_s_cmd": -15.0, "K_beta": 3.0, "K_omega": 9.0, "asym_at_beta0": 0.0,
                        "dr_cmd": dr_at})
    x0 = m.state_vector({q.name: float(rows[i][q.label()]) for q in m.states})
    nr = newton_equilibrium(m.funcs, x0, p, tol=1e-12)
    assert nr.converged
    margin = m.margins(nr.x, p)[m.limits.index(next(q for q in m.limits if q.name == "eta+"))]
    assert abs(margin) < 1e-9  # rad: the located point is where eta's command reaches +eta_lim
    x_csv = m.state_vector({q.name: float(sp[q.label()]) for q in m.states})
    assert np.max(np.abs(x_csv - nr.x) / np.maximum(1.0, np.abs(nr.x))) < 1e-9
