"""The F-16 of Stevens & Lewis built from examples/f16/f16_stevens_lewis.yaml and the shared CSV tables.

Checks: the 17 DAVE-ML static check cases, the MIT test vectors of AlexS12/FlightMechanicsSimulator.jl
(3rd-ed. tables, via the SLJ2015 overrides), the book's ADC and engine routines, and level-flight,
climbing and turning trims against the book (Stevens & Lewis 2nd ed., Table 3.6-3) and against
independent identities and a second solver.
"""

import csv
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.optimize import least_squares

from krit_cli.models.aircraft.tabulated import AircraftDescription, build_model
from krit_cli.models.aircraft.trim import TrimStatus, trim_flight

ROOT = Path(__file__).resolve().parents[1]
REF = ROOT.parent / "shared" / "reference" / "f16-stevens-lewis"
EXAMPLE = ROOT / "examples" / "f16" / "f16_stevens_lewis.yaml"
D2R = math.pi / 180

pytestmark = pytest.mark.skipif(not (REF / "README.md").exists(),
                                reason=f"F-16 reference data not found at {REF}")


def _raw():
    return yaml.safe_load(EXAMPLE.read_text())


def _model(raw=None, data_dir=REF):
    return build_model(AircraftDescription.model_validate(raw or _raw()), data_dir=data_dir)


@pytest.fixture(scope="module")
def f16():
    return _model()


def _rows(name):
    with open(REF / name, newline="") as fh:
        return list(csv.DictReader(fh))


def _check_case_errors(model):
    td = model.extras["tabulated"]
    errs = []
    for row in _rows("daveml_static_checkcases.csv"):
        x = np.array([float(row["alpha_deg"]) * D2R, float(row["beta_deg"]) * D2R, float(row["p_rad_s"]),
                      float(row["q_rad_s"]), float(row["r_rad_s"]), float(row["vt_ft_s"]), 0.0, 0.0])
        p = model.param_vector({"elevator": float(row["el_deg"]), "aileron": float(row["ail_deg"]),
                                "rudder": float(row["rdr_deg"]), "xcg": float(row["xcg_frac_mac"])})
        a = td.aux(x, p)
        errs.append(max(abs(a[k] - float(row[k.lower()])) for k in ("CX", "CY", "CZ", "Cl", "Cm", "Cn")))
    return np.array(errs)


def test_daveml_check_cases_with_daveml_sideslip_convention():
    """DAVE-ML (Morelli) writes CZ0 (1 - beta^2) with beta in rad; all 17 cases to 1e-12 (measured ~3e-16)."""
    raw = _raw()
    raw["coefficients"]["CZ"][1] = {"table": "CZ0", "coef": -1.0, "factors": ["beta[rad]", "beta[rad]"]}
    errs = _check_case_errors(_model(raw))
    assert len(errs) == 17
    assert errs.max() < 1e-12, errs


def test_daveml_check_cases_with_book_convention(f16):
    """The example keeps the book's (beta/57.3)^2; that moves CZ by < 1e-6 (the check cases' own tolerance)."""
    errs = _check_case_errors(f16)
    assert errs.max() < 1e-6, errs
    assert errs.max() > 1e-8  # the two conventions do differ (sideslip cases)


@pytest.fixture(scope="module")
def f16_2015(tmp_path_factory):
    """The 3rd-edition (2015) tables: Cl0 replaced, two single entries changed (files written to tmp)."""
    tmp = tmp_path_factory.mktemp("slj2015")
    raw = _raw()
    for row in _rows("tables-SLJ2015-overrides/single_entry_overrides.csv"):
        lines = (REF / "tables-daveml" / f"{row['table']}.csv").read_text().splitlines()
        cols = [float(c) for c in lines[0].split(",")[1:]]
        out = [lines[0]]
        for line in lines[1:]:
            cells = line.split(",")
            if float(cells[0]) == float(row["beta_deg"]):
                cells[1 + cols.index(float(row["alpha_deg"]))] = row["value"]
            out.append(",".join(cells))
        (tmp / f"{row['table']}.csv").write_text("\n".join(out) + "\n")
        raw["tables"][row["table"]]["file"] = str(tmp / f"{row['table']}.csv")
    raw["tables"]["Cl0"]["file"] = "tables-SLJ2015-overrides/Cl0.csv"
    return _model(raw)


def _vec_err(rows, fn, key):
    return max(abs(fn(r) - float(r[key])) for r in rows)


def test_mit_vectors_static_tables(f16_2015):
    """FlightMechanicsSimulator.jl test vectors (book Fortran CX, CM, CZ, CY, CL/CN/DLDA/DLDR/DNDA/DNDR, DAMP)
    reproduced to 1e-13 with the 3rd-edition tables (CZ with the book's 57.3)."""
    m = f16_2015
    td = m.extras["tabulated"]

    def coeff(alpha, beta=0.0, el=0.0, ail=0.0, rdr=0.0):
        x = np.array([alpha * D2R, beta * D2R, 0, 0, 0, 500.0, 0, 0])
        return td.aux(x, m.param_vector({"elevator": el, "aileron": ail, "rudder": rdr, "xcg": 0.35}))

    t = lambda name, *a: td.table(name, *a)[0]  # noqa: E731
    errs = {
        "cx": _vec_err(_rows("test-vectors-FlightMechanicsSimulator/cx.csv"),
                       lambda r: t("CX", float(r["de"]), float(r["alpha"])), "cx"),
        "cm": _vec_err(_rows("test-vectors-FlightMechanicsSimulator/cm.csv"),
                       lambda r: coeff(float(r["alpha"]), el=float(r["de"]))["Cm"], "cm"),
        "cz": _vec_err(_rows("test-vectors-FlightMechanicsSimulator/cz.csv")[::7],
                       lambda r: coeff(float(r["alpha"]), float(r["beta"]), float(r["de"]))["CZ"], "cz"),
        "cy": _vec_err(_rows("test-vectors-FlightMechanicsSimulator/cy.csv")[::7],
                       lambda r: coeff(5.0, float(r["beta"]), ail=float(r["da"]), rdr=float(r["dr"]))["CY"], "cy"),
    }
    aero = _rows("test-vectors-FlightMechanicsSimulator/aero_coeffs.csv")
    sgn = lambda b: 1.0 if b >= 0 else -1.0  # noqa: E731
    errs["cl"] = _vec_err(aero, lambda r: sgn(float(r["beta"])) * t("Cl0", abs(float(r["beta"])), float(r["alpha"])), "cl")
    errs["cn"] = _vec_err(aero, lambda r: sgn(float(r["beta"])) * t("Cn0", abs(float(r["beta"])), float(r["alpha"])), "cn")
    for name in ("dlda", "dldr", "dnda", "dndr"):
        errs[name] = _vec_err(aero, lambda r, n=name: t(n, float(r["beta"]), float(r["alpha"])), name)
    damp = _rows("test-vectors-FlightMechanicsSimulator/damp.csv")
    for k, name in enumerate(("CXq", "CYr", "CYp", "CZq", "Clr", "Clp", "Cmq", "Cnr", "Cnp"), start=1):
        errs[name] = _vec_err(damp, lambda r, n=name: t(n, float(r["alpha"])), f"d{k}")
    assert max(errs.values()) < 1e-13, errs


def test_mit_vectors_adc_and_tgear(f16):
    """The book's ADC (Mach, qbar) and TGEAR (throttle -> power) routines."""
    td = f16.extras["tabulated"]
    worst = 0.0
    for r in _rows("test-vectors-FlightMechanicsSimulator/adc.csv"):
        vt, alt = float(r["vt"]), float(r["alt"])
        if vt == 0.0:
            continue
        a = td.aux(np.array([0.0, 0.0, 0, 0, 0, vt, 0, 0]), f16.param_vector({"altitude": alt}))
        worst = max(worst, abs(a["mach"] - float(r["mach"])) / max(1e-300, float(r["mach"])),
                    abs(a["qbar"] - float(r["qbar"])) / float(r["qbar"]))
    assert worst < 1e-12
    for r in _rows("test-vectors-FlightMechanicsSimulator/tgear.csv"):
        assert td.table("tgear", float(r["thtl"]))[0] == pytest.approx(float(r["tgear"]), abs=1e-12)


def _thrust_fortran(power, alt, mach):
    """Independent transcription of the book's THRUST function (index arithmetic, 2nd ed. sec. 3.4)."""
    def load(name):
        rows = list(csv.reader(open(REF / "engine" / f"thrust_{name}_lbf.csv")))
        return np.array([[float(c) for c in row[1:]] for row in rows[1:]])  # [mach, alt]

    A, B, C = load("idle"), load("mil"), load("max")
    h = 1e-4 * alt
    i = min(int(h), 4)
    dh = h - i
    rm = 5.0 * mach
    m = min(int(rm), 4)
    dm = rm - m
    cdh = 1.0 - dh

    def interp(T):
        s = T[m, i] * cdh + T[m, i + 1] * dh
        t = T[m + 1, i] * cdh + T[m + 1, i + 1] * dh
        return s + (t - s) * dm

    tmil = interp(B)
    if power < 50.0:
        tidl = interp(A)
        return tidl + (tmil - tidl) * power * 0.02
    tmax = interp(C)
    return tmil + (tmax - tmil) * (power - 50.0) * 0.02


def test_engine_against_book_thrust_function(f16):
    td = f16.extras["tabulated"]
    rng = np.random.default_rng(5)
    for _ in range(200):
        thtl, alt, vt = rng.uniform(0, 1), rng.uniform(0, 49000), rng.uniform(100, 1000)
        a = td.aux(np.array([0.0, 0.0, 0, 0, 0, vt, 0, 0]), f16.param_vector({"throttle": thtl, "altitude": alt}))
        power = 64.94 * thtl if thtl <= 0.77 else 217.38 * thtl - 117.38
        assert a["thrust"] == pytest.approx(_thrust_fortran(power, alt, a["mach"]), abs=1e-9)


# ---- trims ------------------------------------------------------------------------------------
# Stevens & Lewis, Aircraft Control and Simulation, 2nd ed. (1992), Table 3.6-3: steady wings-level
# flight at VT = 502 ft/s, h = 0 for three c.g. positions: (xcg, throttle, elevator deg, alpha rad).
BOOK_TRIMS = [(0.30, 0.1485, -1.931, 0.03936), (0.35, 0.1385, -0.7588, 0.03691), (0.38, 0.1325, -0.05590, 0.03544)]
ALPHA_RANGE = (-10 * D2R, 45 * D2R)


def _forces(model, r):
    """(lift, drag, thrust, weight) at a trim, from the aero coefficients."""
    td = model.extras["tabulated"]
    d = td.description
    a = td.aux(r.x, r.p)
    qs = a["qbar"] * d.geometry.S
    al = r.x[0]
    X, Z = qs * a["CX"], qs * a["CZ"]
    lift = X * math.sin(al) - Z * math.cos(al)
    drag = -(X * math.cos(al) + Z * math.sin(al))
    return lift, drag, a["thrust"], d.mass.m * d.g


@pytest.mark.parametrize("xcg, thtl, el, alpha", BOOK_TRIMS)
def test_trim_502_fts_matches_the_book(f16, xcg, thtl, el, alpha):
    r = trim_flight(f16, speed=502.0, altitude=0.0, gamma=0.0, fixed={"xcg": xcg, "phi": 0.0},
                    bounds={"alpha": ALPHA_RANGE})
    assert r.status == TrimStatus.CONVERGED, r.message
    assert np.max(np.abs(r.derivative)) < 1e-10
    # the book prints 4 significant digits
    assert r.x[0] == pytest.approx(alpha, abs=6e-6)
    assert r.p[0] / D2R == pytest.approx(el, abs=6e-4)
    assert r.p[3] == pytest.approx(thtl, abs=6e-5)
    assert r.x[6] == pytest.approx(r.x[0], abs=1e-12)  # gamma = 0, beta = 0: theta = alpha


@pytest.mark.parametrize("speed, alt", [(300.0, 0.0), (500.0, 0.0), (700.0, 0.0), (900.0, 0.0),
                                        (400.0, 20000.0), (600.0, 30000.0), (800.0, 40000.0)])
def test_level_trims_are_physically_consistent(f16, speed, alt):
    r = trim_flight(f16, speed=speed, altitude=alt, gamma=0.0, fixed={"phi": 0.0}, bounds={"alpha": ALPHA_RANGE})
    assert r.status == TrimStatus.CONVERGED, r.message
    assert np.max(np.abs(r.derivative)) < 1e-10
    lift, drag, thrust, weight = _forces(f16, r)
    al = r.x[0]
    # force balance along and normal to the flight path (gamma = 0, beta = 0)
    assert thrust * math.cos(al) - drag == pytest.approx(0.0, abs=1e-9 * weight)
    assert lift + thrust * math.sin(al) == pytest.approx(weight, rel=1e-10)
    assert ALPHA_RANGE[0] < al < ALPHA_RANGE[1] and abs(r.p[0]) < 25 * D2R and 0.0 <= r.p[3] <= 1.0
    assert abs(r.x[1]) < 1e-10 and abs(r.p[1]) < 1e-9 and abs(r.p[2]) < 1e-9


def test_level_trim_agrees_with_a_second_solver(f16):
    """scipy least_squares on all 8 state derivatives (unknowns alpha, theta, elevator, throttle),
    from another start, finds the same trim."""
    r = trim_flight(f16, speed=600.0, altitude=10000.0, gamma=0.0, fixed={"phi": 0.0})
    x = f16.state_vector({"V": 600.0})
    p = f16.param_vector({"altitude": 10000.0})

    def F(z):
        xx, pp = x.copy(), p.copy()
        xx[0], xx[6], pp[0], pp[3] = z
        return np.append(f16.evaluate(xx, pp), xx[6] - xx[0])  # gamma = theta - alpha = 0

    sol = least_squares(F, [0.2, 0.2, -0.1, 0.6], xtol=1e-15, ftol=1e-15, gtol=1e-15)
    assert np.max(np.abs(F(sol.x))) < 1e-10
    np.testing.assert_allclose(sol.x, [r.x[0], r.x[6], r.p[0], r.p[3]], atol=1e-9)


@pytest.mark.parametrize("gamma_deg", [-5.0, 3.0, 10.0])
def test_climb_trim_energy_rate(f16, gamma_deg):
    """Steady climb: specific excess power (T cos a - D) V / W equals the climb rate V sin(gamma)."""
    g = gamma_deg * D2R
    r = trim_flight(f16, speed=500.0, altitude=5000.0, gamma=g, fixed={"phi": 0.0}, bounds={"alpha": ALPHA_RANGE})
    assert r.status == TrimStatus.CONVERGED, r.message
    assert np.max(np.abs(r.derivative)) < 1e-10
    lift, drag, thrust, weight = _forces(f16, r)
    al, V = r.x[0], r.x[5]
    assert (thrust * math.cos(al) - drag) * V / weight == pytest.approx(V * math.sin(g), rel=1e-9, abs=1e-9)
    assert lift + thrust * math.sin(al) == pytest.approx(weight * math.cos(g), rel=1e-9)
    assert r.x[6] - r.x[0] == pytest.approx(g, abs=1e-10)  # theta = alpha + gamma (beta = phi = 0)


def _inertial_balance(model, r, omega):
    """Net force (aero + thrust + gravity) in NED = m * (omega_z x v) for a steady rotation about the vertical."""
    td = model.extras["tabulated"]
    d = td.description
    a = td.aux(r.x, r.p)
    al, be, V, th, ph = r.x[0], r.x[1], r.x[5], r.x[6], r.x[7]
    qs = a["qbar"] * d.geometry.S
    Fb = np.array([qs * a["CX"] + a["thrust"], qs * a["CY"], qs * a["CZ"]])
    vb = V * np.array([math.cos(al) * math.cos(be), math.sin(be), math.sin(al) * math.cos(be)])
    cph, sph, cth, sth = math.cos(ph), math.sin(ph), math.cos(th), math.sin(th)
    # body -> NED (psi = 0): C = Rz(0) Ry(theta) Rx(phi)
    C = np.array([[cth, sph * sth, cph * sth], [0, cph, -sph], [-sth, sph * cth, cph * cth]])
    F = C @ Fb + np.array([0, 0, d.mass.m * d.g])
    acc = np.cross([0, 0, omega], C @ vb)
    return F, d.mass.m * acc


def test_level_turn_trim(f16):
    omega = 0.15  # rad/s (8.6 deg/s) at 502 ft/s
    r = trim_flight(f16, speed=502.0, altitude=0.0, gamma=0.0, turn_rate=omega, fixed={"beta": 0.0},
                    bounds={"alpha": ALPHA_RANGE})
    assert r.status == TrimStatus.CONVERGED, r.message
    assert np.max(np.abs(r.derivative)) < 1e-10
    th, ph = r.x[6], r.x[7]
    np.testing.assert_allclose(r.x[2:5], omega * np.array([-math.sin(th), math.sin(ph) * math.cos(th),
                                                          math.cos(ph) * math.cos(th)]), atol=1e-15)
    F, ma = _inertial_balance(f16, r, omega)
    np.testing.assert_allclose(F, ma, atol=1e-8 * np.linalg.norm(ma))
    # close to the coordinated-turn bank tan(phi) = omega V / (g cos alpha) (exact for zero side force)
    G = omega * 502.0 / 32.17
    assert math.tan(ph) == pytest.approx(G / math.cos(r.x[0]), rel=0.02)


def test_steady_spiral_descent_at_demanded_alpha(f16):
    """A steady-spin-type trim: alpha and coning rate demanded, V, beta, theta, phi, aileron, rudder free."""
    omega = 0.5
    r = trim_flight(f16, alpha=40 * D2R, turn_rate=omega, gamma=None,
                    free=["V", "beta", "theta", "phi", "aileron", "rudder"],
                    fixed={"throttle": 0.0, "elevator": -1.58 * D2R},
                    guess={"V": 300.0, "theta": -30 * D2R, "phi": 20 * D2R}, bounds={"V": (50.0, 2000.0)})
    assert r.status == TrimStatus.CONVERGED, r.message
    assert np.max(np.abs(r.derivative)) < 1e-10
    F, ma = _inertial_balance(f16, r, omega)
    np.testing.assert_allclose(F, ma, atol=1e-8 * np.linalg.norm(ma))


def test_no_trim_below_stall_speed(f16):
    r = trim_flight(f16, speed=130.0, altitude=0.0, gamma=0.0, fixed={"phi": 0.0}, bounds={"alpha": ALPHA_RANGE})
    assert r.status == TrimStatus.NO_TRIM_AT_LIMIT
    assert not r.ok and "alpha" in r.at_bounds and r.residual > 1e-4
    assert "no trim" in r.message and "alpha" in r.message


def test_no_trim_when_throttle_is_limited(f16):
    r = trim_flight(f16, speed=700.0, altitude=0.0, gamma=0.0, fixed={"phi": 0.0},
                    bounds={"alpha": ALPHA_RANGE, "throttle": (0.0, 0.2)})
    assert r.status == TrimStatus.NO_TRIM_AT_LIMIT and "throttle" in r.at_bounds, r.message


def test_smooth_variant_has_a_continuous_jacobian():
    """default_interpolation: spline gives a C2 model: df/dx is continuous across the alpha breakpoints,
    where the linear tables make it jump; the spline model still trims."""
    raw = _raw()
    raw["default_interpolation"] = "spline"
    smooth, linear = _model(raw), _model()
    def jump(m, a_deg, d_deg):
        p = m.param_vector({"elevator": -2.0})
        J = [m.jacobian(m.state_vector({"alpha": a_deg + s, "V": 400.0, "theta": a_deg}), p) for s in (-d_deg, d_deg)]
        return np.max(np.abs(J[1] - J[0]))

    for a_deg in (5.0, 10.0, 15.0, 20.0, 25.0):
        lin = [jump(linear, a_deg, d) for d in (1e-4, 1e-3)]
        spl = [jump(smooth, a_deg, d) for d in (1e-4, 1e-3)]
        assert min(lin) > 1.0  # a jump that does not shrink with the distance
        assert spl[1] < 0.1 and 5.0 < spl[1] / spl[0] < 20.0, (a_deg, spl)  # shrinks like the distance
    r = trim_flight(smooth, speed=502.0, altitude=0.0, gamma=0.0, fixed={"phi": 0.0}, bounds={"alpha": ALPHA_RANGE})
    assert r.ok and np.max(np.abs(r.derivative)) < 1e-10
    assert r.x[0] == pytest.approx(0.0369, abs=5e-4)  # close to the linear-table trim (the data are the same)
