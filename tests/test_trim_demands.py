"""Trim demands of flight dynamics (issue 15 item 5), each against an independent reference:

* coordinated turn: the bank angle against the closed-form turn-coordination relation of
  Stevens, Lewis & Johnson (3rd ed., eq. 3.6-7), written out here again, to 1e-9 rad; the side
  force from the F-16's own aero tables (the physical meaning of the relation: zero lateral
  specific force) to 1e-9 of the weight; a 20 s simulation (DOPRI5, rtol 1e-11) stays in the turn
  (every state to 1e-6 of its scale);
* steady pull-up (wings level, bottom of the pull-up): the lift plus the normal thrust component
  from the F-16 tables per unit weight equals n = 1 + V q / g to 1e-9, q = (n - 1) g / V to 1e-12,
  theta' = q; a pitch-rate demand gives the same trim; the CSV's total load factor is n;
* steady roll (fighter with g = 0: the classical inertia-coupling roll, an exact equilibrium of
  the body-axis equations): the stability-axis roll rate p cos(alpha) + r sin(alpha) is the
  demand, and a 20 s simulation stays on the roll (1e-6); about the body axis p is the demand;
* per-row parameters: a demand column of xcg gives, row by row, the trim of an F-16 built with
  that xcg (to 1e-9) and the book's values (S&L 2nd ed., Table 3.6-3, 4 digits);
* bad input (two manoeuvres, an unknown per-row parameter) exits 2 before any work.

No published turn, pull-up or roll trims of the F-16 are in ../shared/reference (its README has the
tables and check cases only); the book's Table 3.6-3 (level flight, three xcg) is the published check.
"""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from conftest import ROOT

D2R = math.pi / 180.0
F16 = ROOT / "examples" / "f16" / "f16_stevens_lewis.yaml"
ALPHA_RANGE = (-10 * D2R, 45 * D2R)
# Stevens & Lewis 2nd ed., Table 3.6-3, 502 ft/s at sea level: (xcg, throttle, elevator deg, alpha rad)
BOOK_TRIMS = [(0.30, 0.1485, -1.931, 0.03936), (0.35, 0.1385, -0.7588, 0.03691), (0.38, 0.1325, -0.05590, 0.03544)]


def _sl_bank(alpha, beta, gamma, omega, V, g):
    """Stevens, Lewis & Johnson eq. 3.6-7 (the turn-coordination constraint), written independently."""
    G = omega * V / g
    a = 1.0 - G * math.tan(alpha) * math.sin(beta)
    b = math.sin(gamma) / math.cos(beta)
    c = 1.0 + G ** 2 * math.cos(beta) ** 2
    top = (a - b ** 2) + b * math.tan(alpha) * math.sqrt(c * (1.0 - b ** 2) + G ** 2 * math.sin(beta) ** 2)
    return math.atan(G * math.cos(beta) / math.cos(alpha) * top / (a ** 2 - b ** 2 * (1.0 + c * math.tan(alpha) ** 2)))


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def f16():
    from krit_cli.models.aircraft.tabulated import load_tabulated_model

    return load_tabulated_model(F16)


def _forces(model, x, p):
    """Aero + thrust force in body axes [lbf] and the weight, from the model's tables."""
    td = model.extras["tabulated"]
    d = td.description
    a = td.aux(x, p)
    qs = a["qbar"] * d.geometry.S
    return np.array([qs * a["CX"] + a["thrust"], qs * a["CY"], qs * a["CZ"]]), d.mass.m * d.g


@pytest.mark.parametrize("gamma_deg", [0.0, 5.0])
def test_coordinated_turn_obeys_the_coordination_relation(f16, gamma_deg):
    from krit_cli.models.aircraft.trim import trim_flight

    omega, V, g, gam = 0.1, 502.0, 32.17, gamma_deg * D2R
    r = trim_flight(f16, speed=V, altitude=0.0, gamma=gam, turn_rate=omega, coordinated=True,
                    bounds={"alpha": ALPHA_RANGE})
    assert r.ok, r.message
    assert np.max(np.abs(r.derivative)) < 1e-10
    al, be, th, ph = r.x[0], r.x[1], r.x[6], r.x[7]
    assert ph == pytest.approx(_sl_bank(al, be, gam, omega, V, g), abs=1e-9)
    assert abs(be) > 1e-5  # not a beta = 0 turn: the rudder and the side force are balanced, not beta
    # the meaning of the relation: no lateral specific force (aero side force / weight from the tables)
    F, W = _forces(f16, r.x, r.p)
    assert abs(F[1]) / W < 1e-9
    sg = math.cos(al) * math.cos(be) * math.sin(th) - (math.sin(ph) * math.sin(be) + math.cos(ph) * math.sin(al)
                                                      * math.cos(be)) * math.cos(th)
    assert sg == pytest.approx(math.sin(gam), abs=1e-12)
    # a beta-held turn (the default) banks differently and carries a side force
    r0 = trim_flight(f16, speed=V, altitude=0.0, gamma=gam, turn_rate=omega, fixed={"beta": 0.0},
                     bounds={"alpha": ALPHA_RANGE})
    assert r0.ok and abs(_forces(f16, r0.x, r0.p)[0][1]) / W > 1e-6


def test_coordinated_turn_study_stays_in_the_turn(cli, tmp_path, write_study):
    from krit_cli.models import get_model
    from krit_cli.numerics.trajectories.integrate import integrate

    out = tmp_path / "out"
    r = cli("run", str(write_study("""
        kind: trim
        name: coordinated
        model: fighter_open
        parameters: {altitude: 3000.0}
        demand: {speed: 150.0, gamma: 0.0, turn_rate: 10.0, coordinated: true}
        trim:
          fixed: {eta: 0.0}
          guess: {alpha: 8.0, theta: 8.0, phi_s: -2.0, thrust: 10000.0, phi: 20.0}
        """)), "--out", str(out))
    assert r.exit_code == 0, r.output
    (row,) = _rows(out / "trims.csv")
    assert row["status"] == "CONVERGED"
    m = get_model("fighter_open")
    x = m.state_vector({q.name: float(row[q.label()]) for q in m.states})
    p = m.param_vector({q.name: float(row[q.label()]) for q in m.parameters if q.label() in row})
    g = p[m.param_index("g")]
    assert x[7] == pytest.approx(_sl_bank(x[0], x[1], 0.0, 10.0 * D2R, x[5], g), abs=1e-9)
    tr = integrate(m.funcs, x, p, (0.0, 20.0), rtol=1e-11, atol=1e-12)
    scale = np.maximum(1.0, np.abs(x))
    assert np.max(np.abs(tr.x - x) / scale) < 1e-6


def test_pull_up_load_factor_and_pitch_rate(f16):
    from krit_cli.models.aircraft.trim import trim_flight

    V, g, n = 502.0, 32.17, 3.0
    r = trim_flight(f16, speed=V, altitude=0.0, gamma=0.0, load_factor=n, bounds={"alpha": ALPHA_RANGE})
    assert r.ok, r.message
    q = r.x[3]
    assert q == pytest.approx((n - 1.0) * g / V, rel=1e-12) and r.x[2] == 0.0 and r.x[4] == 0.0 and r.x[7] == 0.0
    f = r.derivative
    assert np.max(np.abs(np.delete(f, 6))) < 1e-10  # every derivative but theta' (phi' = 0 wings level)
    assert f[6] == pytest.approx(q, rel=1e-12)  # theta' = q: the instant of the pull-up
    al = r.x[0]
    F, W = _forces(f16, r.x, r.p)
    normal = -F[2] * math.cos(al) + F[0] * math.sin(al)  # lift + thrust normal to the path (gamma = 0, beta ~ 0)
    assert normal / W == pytest.approx(1.0 + V * q / g, rel=1e-9)
    assert r.x[6] == pytest.approx(al, abs=1e-9)  # level at the bottom: theta = alpha (beta ~ 0)
    rq = trim_flight(f16, speed=V, altitude=0.0, gamma=0.0, pitch_rate=q, bounds={"alpha": ALPHA_RANGE})
    assert rq.ok
    np.testing.assert_allclose(rq.x, r.x, atol=1e-9)
    np.testing.assert_allclose(rq.p, r.p, atol=1e-9)


def test_pull_up_study_writes_the_load_factor(cli, tmp_path, write_study):
    from krit_cli.models import get_model

    m = get_model("fighter_open")
    g = m.param_vector()[m.param_index("g")]
    out = tmp_path / "out"
    r = cli("run", str(write_study("""
        kind: trim
        name: pull_up
        model: fighter_open
        parameters: {altitude: 3000.0}
        demand: {speed: 150.0, gamma: 0.0, load_factor: [2.0, 4.0]}
        trim:
          fixed: {eta: 0.0}
          guess: {alpha: 8.0, theta: 8.0, phi_s: -2.0, thrust: 10000.0}
        """)), "--out", str(out))
    assert r.exit_code == 0, r.output
    for row in _rows(out / "trims.csv"):
        n = float(row["demand load_factor [-]"])
        assert row["status"] == "CONVERGED"
        assert float(row["load_factor_total [-]"]) == pytest.approx(n, rel=1e-9)
        assert float(row["q [deg/s]"]) * D2R == pytest.approx((n - 1.0) * g / 150.0, rel=1e-12)


def test_steady_roll_against_simulation(cli, tmp_path, write_study):
    from krit_cli.models import get_model
    from krit_cli.models.aircraft.trim import trim_flight
    from krit_cli.numerics.trajectories.integrate import integrate

    out = tmp_path / "out"
    r = cli("run", str(write_study("""
        kind: trim
        name: roll
        model: fighter_open
        parameters: {altitude: 3000.0, g: 0.0}
        demand: {speed: 150.0, roll_rate: 60.0}
        trim:
          fixed: {eta: 0.0, dr: 0.0, phi_s: -2.0}
          guess: {alpha: 5.0, thrust: 10000.0}
        """)), "--out", str(out))
    assert r.exit_code == 0, r.output
    (row,) = _rows(out / "trims.csv")
    assert row["status"] == "CONVERGED" and "gamma [deg]" not in row
    m = get_model("fighter_open")
    x = m.state_vector({q.name: float(row[q.label()]) for q in m.states})
    p = m.param_vector({q.name: float(row[q.label()]) for q in m.parameters if q.label() in row})
    assert x[2] * math.cos(x[0]) + x[4] * math.sin(x[0]) == pytest.approx(60.0 * D2R, rel=1e-9)
    tr = integrate(m.funcs, x, p, (0.0, 20.0), rtol=1e-11, atol=1e-12)
    body = [0, 1, 2, 3, 4, 5]  # alpha, beta, p, q, r, V (theta, phi turn with the roll)
    scale = np.maximum(1.0, np.abs(x[body]))
    assert np.max(np.abs(tr.x[:, body] - x[body]) / scale) < 1e-6
    assert abs(tr.x[-1, 7] - x[7]) > 1.0  # it does roll
    rb = trim_flight(m, speed=150.0, gamma=None, roll_rate=60.0 * D2R, roll_axis="body",
                     fixed={"eta": 0.0, "dr": 0.0, "phi_s": -2.0 * D2R, "altitude": 3000.0, "g": 0.0},
                     guess={"alpha": 5.0 * D2R, "thrust": 10000.0})
    assert rb.ok, rb.message
    assert rb.x[2] == 60.0 * D2R and np.max(np.abs(rb.derivative[:6])) < 1e-10


def test_per_row_xcg_is_the_trim_of_a_model_built_with_it(cli, tmp_path, write_study, f16):
    from krit_cli.models.aircraft.tabulated import build_model, load_description
    from krit_cli.models.aircraft.trim import trim_flight

    out = tmp_path / "out"
    xcgs = [b[0] for b in BOOK_TRIMS]
    r = cli("run", str(write_study(f"""
        kind: trim
        name: xcg
        model: {{tabulated: {F16}}}
        demand: {{speed: 502.0, altitude: 0.0, gamma: 0.0, parameters: {{xcg: {xcgs}}}}}
        trim:
          fixed: {{phi: 0.0}}
          bounds: {{alpha: [-10.0, 45.0]}}
        """)), "--out", str(out))
    assert r.exit_code == 0, r.output
    rows = _rows(out / "trims.csv")
    lab = {k: f16.parameters[f16.param_index(k)].label() for k in ("xcg", "throttle")}
    assert [float(row[f"demand {lab['xcg']}"]) for row in rows] == xcgs
    desc = load_description(F16)
    for row, (xcg, thtl, el, alpha) in zip(rows, BOOK_TRIMS):
        d = desc.model_copy(deep=True)
        d.mass.xcg = xcg
        m = build_model(d, base_dir=F16.parent, source=str(F16))
        ref = trim_flight(m, speed=502.0, altitude=0.0, gamma=0.0, fixed={"phi": 0.0}, bounds={"alpha": ALPHA_RANGE})
        assert ref.ok and float(row[lab["xcg"]]) == xcg
        assert float(row["alpha [deg]"]) * D2R == pytest.approx(ref.x[0], abs=1e-9)
        assert float(row["elevator [deg]"]) * D2R == pytest.approx(ref.p[0], abs=1e-9)
        assert float(row[lab["throttle"]]) == pytest.approx(ref.p[3], abs=1e-9)
        assert float(row["alpha [deg]"]) * D2R == pytest.approx(alpha, abs=6e-6)  # the book prints 4 digits
        assert float(row["elevator [deg]"]) == pytest.approx(el, abs=6e-4)
        assert float(row[lab["throttle"]]) == pytest.approx(thtl, abs=6e-5)


@pytest.mark.parametrize("demand, field", [
    ("{speed: 150.0, turn_rate: 5.0, load_factor: 2.0}", "demand"),
    ("{speed: 150.0, parameters: {xcgg: [0.3, 0.35]}}", "xcgg"),
    ("{speed: 150.0, roll_rate: 30.0, gamma: 0.0}", "gamma"),
])
def test_bad_demands_exit_2(cli, write_study, tmp_path, demand, field):
    path = write_study(f"""
        kind: trim
        name: bad
        model: fighter_open
        demand: {demand}
        trim: {{fixed: {{eta: 0.0}}}}
        """)
    r = cli("run", str(path), "--out", str(tmp_path / "out"))
    assert r.exit_code == 2, r.output
    assert "study.yaml:" in r.output and field in r.output
    assert not (tmp_path / "out").exists()
