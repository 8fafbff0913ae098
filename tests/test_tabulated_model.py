"""models/aircraft/tabulated.py: description validation, CSV reading, atmosphere, and the 6-DOF equations
against an independent vector-form Newton-Euler evaluation."""

import copy
import math
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
import yaml

from krit_cli.models.aircraft.tabulated import (
    TabulatedModelError,
    atmosphere,
    build_model,
    load_tabulated_model,
)
from krit_cli.models.aircraft.tabulated_schema import AircraftDescription, number_expression

D2R = math.pi / 180


def _desc(tmp_path):
    """A small SI aircraft: 2-D CSV table, 1-D CSV table, inline 1-D table, a 3-D stack, a derived variable."""
    (tmp_path / "cx.csv").write_text("el_deg\\alpha_deg,-10,0,10,20\n-20,-0.05,-0.04,0.01,0.06\n0,-0.03,-0.02,0.03,0.08\n20,-0.06,-0.05,0.0,0.05\n")
    (tmp_path / "cz.csv").write_text("alpha_deg,CZ\n-10,0.6\n0,-0.1\n10,-0.8\n20,-1.4\n30,-1.7\n")
    for k, dh in enumerate((-20, 0, 20)):
        (tmp_path / f"cm_{k}.csv").write_text(
            "beta_deg\\alpha_deg,-10,0,10,20\n"
            + "".join(f"{b},{','.join(str(0.01 * k - 0.002 * a * (1 + 0.01 * b) - 0.004 * dh) for a in (-10, 0, 10, 20))}\n"
                      for b in (-10, 0, 10))
        )
    return {
        "name": "toy",
        "units": "si",
        "atmosphere": "isa",
        "g": 9.80665,
        "geometry": {"S": 30.0, "b": 10.0, "cbar": 3.0},
        "mass": {"m": 9000.0, "Ixx": 12000.0, "Iyy": 70000.0, "Izz": 80000.0, "Ixz": 1500.0, "hx": 200.0,
                 "xcg": 0.3, "xcgr": 0.35},
        "controls": {"elevator": {"unit": "deg", "min": -25, "max": 25},
                     "aileron": {"unit": "deg", "min": -20, "max": 20},
                     "rudder": {"unit": "deg", "min": -30, "max": 30},
                     "throttle": {"unit": "-", "min": 0, "max": 1, "default": 0.3}},
        "altitude": 1000.0,
        "tables": {
            "CX": {"file": "cx.csv", "axes": ["elevator[deg]", "alpha[deg]"]},
            "CZ0": {"file": "cz.csv", "axes": ["alpha[deg]"], "interpolation": "spline"},
            "Cm3": {"stack": [{"at": 20, "file": "cm_2.csv"}, {"at": -20, "file": "cm_0.csv"}, {"at": 0, "file": "cm_1.csv"}],
                    "axes": ["elevator[deg]", "beta[deg]", "alpha[deg]"]},
            "Tmax": {"axes": ["mach"], "breakpoints": [[0.0, 0.5, 1.0]], "values": [50000.0, 45000.0, 42000.0]},
            "gear": {"axes": ["throttle"], "breakpoints": [[0.0, 1.0]], "values": [0.0, 1.0]},
        },
        "derived": {"power": [{"table": "gear"}]},
        "coefficients": {
            "CX": [{"table": "CX"}, {"coef": "0.5*2", "factors": ["qhat"]}],
            "CY": [{"coef": -0.9, "factors": ["beta[rad]"]}, {"coef": 0.1, "factors": ["rhat"]},
                   {"coef": 0.003, "factors": ["rudder[deg]"]}],
            "CZ": [{"table": "CZ0"}, {"coef": -20.0, "factors": ["qhat"]}],
            "Cl": [{"coef": -0.1, "factors": ["beta[rad]"]}, {"coef": -0.4, "factors": ["phat"]},
                   {"coef": -0.002, "factors": ["aileron[deg]"]}],
            "Cm": [{"table": "Cm3"}, {"coef": -8.0, "factors": ["qhat"]}],
            "Cn": [{"coef": 0.12, "factors": ["beta[rad]"]}, {"coef": -0.3, "factors": ["rhat"]},
                   {"coef": -0.001, "factors": ["rudder[deg]"]}],
        },
        "thrust": [{"table": "Tmax", "factors": ["power"]}],
    }


def _build(tmp_path, raw):
    return build_model(AircraftDescription.model_validate(raw), base_dir=tmp_path)


@pytest.fixture
def toy(tmp_path):
    return _build(tmp_path, _desc(tmp_path))


def _random_state(rng, model):
    x = np.array([rng.uniform(-0.1, 0.5), rng.uniform(-0.2, 0.2), rng.uniform(-1, 1), rng.uniform(-0.5, 0.5),
                  rng.uniform(-0.5, 0.5), rng.uniform(80, 250), rng.uniform(-0.5, 0.5), rng.uniform(-1, 1)])
    p = model.param_vector()
    p[:3] = rng.uniform(-0.3, 0.3, 3)
    p[3] = rng.uniform(0, 1)
    p[4] = rng.uniform(0, 9000)
    p[5] = rng.uniform(0.2, 0.4)
    return x, p


def _newton_euler(model, x, p):
    """Independent reference: vector Newton-Euler in body axes, then (V, alpha, beta) rates by
    differentiating the map (u, v, w) -> (V, alpha, beta) numerically, and Euler rates from
    omega = E(phi, theta) [phi_dot, theta_dot, psi_dot]."""
    td = model.extras["tabulated"]
    d = td.description
    a = td.aux(x, p)
    alpha, beta, pr, qr, rr, V, th, ph = x
    vel = V * np.array([math.cos(alpha) * math.cos(beta), math.sin(beta), math.sin(alpha) * math.cos(beta)])
    om = np.array([pr, qr, rr])
    qs = a["qbar"] * d.geometry.S
    F = qs * np.array([a["CX"], a["CY"], a["CZ"]]) + np.array([a["thrust"], 0, 0])
    gb = d.g * np.array([-math.sin(th), math.cos(th) * math.sin(ph), math.cos(th) * math.cos(ph)])
    vdot = F / d.mass.m + gb - np.cross(om, vel)
    m = d.mass
    I = np.array([[m.Ixx, 0, -m.Ixz], [0, m.Iyy, 0], [-m.Ixz, 0, m.Izz]])
    Mom = qs * np.array([d.geometry.b * a["Cl"], d.geometry.cbar * a["Cm"], d.geometry.b * a["Cn"]])
    h = np.array([m.hx, 0.0, 0.0])
    omdot = np.linalg.solve(I, Mom - np.cross(om, I @ om + h))

    def wind(uvw):
        u, v, w = uvw
        return np.array([math.atan2(w, u), math.asin(v / np.linalg.norm(uvw)), np.linalg.norm(uvw)])

    eps = 1e-6
    rates = (wind(vel + eps * vdot) - wind(vel - eps * vdot)) / (2 * eps)
    E = np.array([[1, 0, -math.sin(th)], [0, math.cos(ph), math.sin(ph) * math.cos(th)],
                  [0, -math.sin(ph), math.cos(ph) * math.cos(th)]])
    euler = np.linalg.solve(E, om)
    return np.array([rates[0], rates[1], omdot[0], omdot[1], omdot[2], rates[2], euler[1], euler[0]])


def test_rhs_matches_independent_newton_euler(toy):
    rng = np.random.default_rng(7)
    for _ in range(50):
        x, p = _random_state(rng, toy)
        f = toy.evaluate(x, p)
        ref = _newton_euler(toy, x, p)
        np.testing.assert_allclose(f, ref, rtol=1e-7, atol=1e-8)


def test_coefficients_follow_the_build_up(toy, tmp_path):
    """Moment transfer Cm += CZ (xcgr - xcg), Cn -= CY (xcgr - xcg) cbar/b; table terms and factors."""
    td = toy.extras["tabulated"]
    x = np.array([8 * D2R, 4 * D2R, 0.2, 0.1, -0.1, 150.0, 0.0, 0.0])
    p = toy.param_vector({"elevator": -5.0, "aileron": 3.0, "rudder": 2.0, "throttle": 0.6, "altitude": 3000.0, "xcg": 0.28})
    a = td.aux(x, p)
    V, b, c = 150.0, 10.0, 3.0
    qhat, phat, rhat = c * 0.1 / (2 * V), b * 0.2 / (2 * V), b * -0.1 / (2 * V)
    cx = td.table("CX", -5.0, 8.0)[0] + 1.0 * qhat
    cz = td.table("CZ0", 8.0)[0] - 20.0 * qhat
    cy = -0.9 * 4 * D2R + 0.1 * rhat + 0.003 * 2.0
    cm = td.table("Cm3", -5.0, 4.0, 8.0)[0] - 8.0 * qhat + cz * (0.35 - 0.28)
    cn = 0.12 * 4 * D2R - 0.3 * rhat - 0.001 * 2 - cy * (0.35 - 0.28) * c / b
    cl = -0.1 * 4 * D2R - 0.4 * phat - 0.002 * 3
    for k, ref in (("CX", cx), ("CY", cy), ("CZ", cz), ("Cl", cl), ("Cm", cm), ("Cn", cn)):
        assert a[k] == pytest.approx(ref, abs=1e-14), k
    # the stacked 3-D table is linear in the layers: Cm3 = 0.01 k - 0.002 a (1 + 0.01 b) - 0.004 dh, k = (dh + 20)/20
    assert td.table("Cm3", -5.0, 4.0, 8.0)[0] == pytest.approx(0.01 * 0.75 - 0.002 * 8 * 1.04 + 0.02, abs=1e-14)
    rho, snd = atmosphere(3000.0, 1, 1)
    assert a["thrust"] == pytest.approx(0.6 * np.interp(V / snd, [0, 0.5, 1], [50000, 45000, 42000]), rel=1e-14)


def test_stability_axes_equal_body_axes(tmp_path):
    """CD/CL description = the body-axis one with CX = -CD cos a + CL sin a, CZ = -CD sin a - CL cos a."""
    alphas = [-10.0, 0.0, 10.0, 20.0, 30.0]
    cd = [0.05, 0.02, 0.06, 0.15, 0.3]
    cl = [-0.6, 0.1, 0.8, 1.3, 1.5]
    body = _desc(tmp_path)
    stab = copy.deepcopy(body)
    stab["tables"]["CD"] = {"axes": ["alpha[deg]"], "breakpoints": [alphas], "values": cd}
    stab["tables"]["CL"] = {"axes": ["alpha[deg]"], "breakpoints": [alphas], "values": cl}
    stab["coefficients"]["force_axes"] = "stability"
    del stab["coefficients"]["CX"], stab["coefficients"]["CZ"]
    stab["coefficients"]["CD"] = [{"table": "CD"}]
    stab["coefficients"]["CL"] = [{"table": "CL"}]
    ms = _build(tmp_path, stab)
    rng = np.random.default_rng(3)
    for _ in range(20):
        x, p = _random_state(rng, ms)
        a = ms.extras["tabulated"].aux(x, p)
        al = x[0]
        CD = np.interp(al / D2R, alphas, cd)
        CL = np.interp(al / D2R, alphas, cl)
        assert a["CX"] == pytest.approx(-CD * math.cos(al) + CL * math.sin(al), abs=1e-14)
        assert a["CZ"] == pytest.approx(-CD * math.sin(al) - CL * math.cos(al), abs=1e-14)


def test_symmetric_flight_has_no_lateral_derivatives(toy):
    """beta = p = r = phi = 0, no lateral controls: no lateral motion (q = 0: the engine momentum hx
    couples q into p_dot and r_dot)."""
    x = np.array([0.1, 0.0, 0.0, 0.0, 0.0, 120.0, 0.1, 0.0])
    p = toy.param_vector({"elevator": -3.0, "aileron": 0.0, "rudder": 0.0})
    f = toy.evaluate(x, p)
    assert f[1] == 0.0 and f[2] == 0.0 and f[4] == 0.0 and f[7] == 0.0


def test_isa_atmosphere_against_standard_values():
    """US Standard Atmosphere 1976 table values at geometric altitudes (density kg/m^3, speed of sound m/s)."""
    for h, rho, a in ((0.0, 1.2250, 340.294), (5000.0, 0.73643, 320.545), (10000.0, 0.41351, 299.532),
                      (15000.0, 0.19476, 295.070), (20000.0, 0.088910, 295.070)):
        r, s = atmosphere(h, 1, 1)
        assert r == pytest.approx(rho, rel=2e-4)
        assert s == pytest.approx(a, rel=2e-5)
    r, s = atmosphere(10000.0 / 0.3048, 0, 1)  # english units: slug/ft^3, ft/s
    r_si, s_si = atmosphere(10000.0, 1, 1)
    assert r == pytest.approx(r_si / 515.3788183931961, rel=1e-14)
    assert s == pytest.approx(s_si / 0.3048, rel=1e-14)


def test_number_expressions():
    assert number_expression("0.021/20") == pytest.approx(0.00105, rel=1e-15)
    assert number_expression("-1/57.3**2") == pytest.approx(-1 / 57.3**2, rel=1e-15)
    assert number_expression("2*pi") == pytest.approx(2 * math.pi)
    for bad in ("__import__('os')", "x+1", "1/0*", "1e999*10"):
        with pytest.raises(ValueError):
            number_expression(bad)


@pytest.mark.parametrize(
    "edit, fragment",
    [
        (lambda d: d.update(colour="red"), "colour"),
        (lambda d: d["tables"]["CX"].update(interp="linear"), "tables.CX.interp"),
        (lambda d: d["coefficients"]["CX"].append({"table": "nope"}), "unknown table 'nope'"),
        (lambda d: d["coefficients"]["CY"].append({"factors": ["beta"]}), "give the unit of angle 'beta'"),
        (lambda d: d["coefficients"]["CY"].append({"factors": ["V[deg]"]}), "not an angle"),
        (lambda d: d["coefficients"]["CY"].append({"factors": ["gamma"]}), "unknown variable 'gamma'"),
        (lambda d: d["coefficients"]["CY"].append({"coef": "2*x"}), "not a number expression"),
        (lambda d: d["mass"].update(Ixz=1e6), "Ixx*Izz - Ixz^2"),
        (lambda d: d["controls"].update(alpha={"unit": "deg"}), "control name 'alpha'"),
        (lambda d: d.update(atmosphere="stevens_lewis"), "english"),
        (lambda d: d["tables"]["CX"].update(breakpoints=[[0, 1]]), "exactly one of"),
    ],
)
def test_invalid_descriptions_name_the_field(tmp_path, edit, fragment):
    raw = _desc(tmp_path)
    edit(raw)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(raw))
    with pytest.raises(TabulatedModelError) as exc:
        load_tabulated_model(path)
    text = str(exc.value)
    assert str(path) in text and fragment in text, text


def test_data_errors_name_the_file_and_line(tmp_path):
    raw = _desc(tmp_path)
    (tmp_path / "cx.csv").write_text("el\\alpha,0,10\n0,0.1,0.2\n10,0.3\n")
    with pytest.raises(TabulatedModelError, match=r"cx.csv:3: 2 columns, the header has 3"):
        _build(tmp_path, raw)
    (tmp_path / "cx.csv").write_text("el\\alpha,0,10\n0,0.1,abc\n")
    with pytest.raises(TabulatedModelError, match=r"cx.csv:2: expected numbers"):
        _build(tmp_path, raw)
    raw["tables"]["CX"]["file"] = "missing.csv"
    with pytest.raises(TabulatedModelError, match=r"missing.csv: cannot read table file"):
        _build(tmp_path, raw)
    (tmp_path / "cx.csv").write_text("el\\alpha,0,10\n0,0.1,0.2\n0,0.3,0.4\n")
    raw["tables"]["CX"]["file"] = "cx.csv"
    with pytest.raises(TabulatedModelError, match=r"tables.CX \(cx.csv\): axis 0: a repeated breakpoint"):
        _build(tmp_path, raw)


def test_model_interface(toy):
    assert toy.state_names == ["alpha", "beta", "p", "q", "r", "V", "theta", "phi"]
    assert toy.param_names == ["elevator", "aileron", "rudder", "throttle", "altitude", "xcg"]
    assert toy.states[5].unit == "m/s" and toy.parameters[0].unit == "rad"
    assert toy.extras["control_limits"]["elevator"] == pytest.approx((-25 * D2R, 25 * D2R))
    J = toy.jacobian(toy.state_vector({"V": 150, "alpha": 5}), toy.param_vector())
    assert J.shape == (8, 8) and np.all(np.isfinite(J))


@pytest.mark.parametrize("variant", ["body", "stability"])
def test_generated_rhs_equals_interpreter(tmp_path, variant):
    """The generated straight-line rhs (default) and the generic interpreter kernel agree."""
    raw = _desc(tmp_path)
    if variant == "stability":
        raw["tables"]["CL"] = {"axes": ["alpha[deg]"], "breakpoints": [[-10, 0, 10, 20]], "values": [-0.6, 0.1, 0.8, 1.3],
                               "interpolation": "spline"}
        raw["tables"]["CX"]["interpolation"] = "spline"  # 2-D spline in generated code
        raw["coefficients"]["force_axes"] = "stability"
        raw["coefficients"]["CD"] = raw["coefficients"].pop("CX")
        raw["coefficients"]["CL"] = [{"table": "CL"}, {"table": "CZ0", "coef": -0.1}]
        del raw["coefficients"]["CZ"]
    desc = AircraftDescription.model_validate(raw)
    mg = build_model(desc, base_dir=tmp_path, rhs_mode="generated")
    mi = build_model(desc, base_dir=tmp_path, rhs_mode="interpreted")
    assert mg.extras["tabulated"].rhs_mode == "generated" and mi.extras["tabulated"].rhs_mode == "interpreted"
    rng = np.random.default_rng(11)
    for _ in range(100):
        x, p = _random_state(rng, mg)
        x[0] = rng.uniform(-0.5, 0.9)  # also outside the tables (extrapolation)
        np.testing.assert_allclose(mg.evaluate(x, p), mi.evaluate(x, p), rtol=1e-14, atol=1e-15)


def test_generated_rhs_is_loaded_from_the_cache_by_a_second_process(tmp_path):
    raw = _desc(tmp_path)
    (tmp_path / "toy.yaml").write_text(yaml.safe_dump(raw))
    code = textwrap.dedent(
        f"""
        from krit_cli.models.aircraft.tabulated import load_tabulated_model
        m = load_tabulated_model({str(tmp_path / 'toy.yaml')!r}, rhs_mode="generated")
        m.evaluate(m.state_vector({{'V': 150}}), m.param_vector())
        print(sum(m.rhs.stats.cache_hits.values()), sum(m.rhs.stats.cache_misses.values()),
              m.extras['tabulated'].compile_seconds)
        """
    )
    env = dict(os.environ, KRIT_CACHE_DIR=str(tmp_path / "cache"))
    first = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True, env=env).stdout.split()
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True, env=env).stdout.split()
    assert int(first[0]) == 0
    assert int(out[0]) == 1 and int(out[1]) == 0
    assert float(out[2]) < float(first[2])


def test_unwritable_cache_falls_back_to_the_interpreter(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    monkeypatch.setenv("KRIT_CACHE_DIR", str(blocker))
    m = _build(tmp_path, _desc(tmp_path))
    assert m.extras["tabulated"].rhs_mode == "interpreted" and "interpreter" in m.extras["tabulated"].rhs_note
    assert np.all(np.isfinite(m.evaluate(m.state_vector({"V": 150}), m.param_vector())))


def test_second_process_hits_the_kernel_cache(tmp_path):
    raw = _desc(tmp_path)
    (tmp_path / "toy.yaml").write_text(yaml.safe_dump(raw))
    code = textwrap.dedent(
        f"""
        import time, numpy as np
        from krit_cli.models.aircraft.tabulated import load_tabulated_model, tabulated_rhs_c, tabulated_aux
        m = load_tabulated_model({str(tmp_path / 'toy.yaml')!r}, rhs_mode="interpreted")
        m.evaluate(m.state_vector({{'V': 150}}), m.param_vector())
        m.extras['tabulated'].aux(m.state_vector({{'V': 150}}), m.param_vector())
        print(tabulated_rhs_c.cache_hits, sum(tabulated_aux.stats.cache_hits.values()),
              m.extras['tabulated'].compile_seconds)
        """
    )
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout.split()
    assert int(out[0]) >= 1 and int(out[1]) >= 1
    assert float(out[2]) < 5.0  # the per-process wrapper (measured ~0.1 s)


def test_dat_format_tables(tmp_path):
    """format: dat (whitespace-separated, last axis fastest) with breakpoint files, as the NASA/UMN F-16 files."""
    raw = _desc(tmp_path)
    (tmp_path / "A.dat").write_text(" -10.0 0.0 +10.0 20.0\n")
    (tmp_path / "E.dat").write_text("-20 0 20")
    vals = np.arange(12.0).reshape(3, 4) * 0.01  # rows elevator, alpha fastest
    (tmp_path / "cx.dat").write_text("\n".join(" ".join(f"{v:+.4f}" for v in row) for row in vals))
    raw["tables"]["CX"] = {"file": "cx.dat", "format": "dat", "breakpoint_files": ["E.dat", "A.dat"],
                           "axes": ["elevator[deg]", "alpha[deg]"]}
    m = _build(tmp_path, raw)
    td = m.extras["tabulated"]
    assert td.table("CX", 0.0, 10.0)[0] == pytest.approx(vals[1, 2], abs=1e-15)
    assert td.table("CX", 10.0, 15.0)[0] == pytest.approx(0.25 * (vals[1, 2] + vals[1, 3] + vals[2, 2] + vals[2, 3]), abs=1e-15)
    (tmp_path / "cx.dat").write_text("0 1 2")
    with pytest.raises(TabulatedModelError, match=r"cx.dat: 3 values, the breakpoint files give 3 x 4"):
        _build(tmp_path, raw)
    raw["tables"]["CX"].pop("breakpoint_files")
    with pytest.raises(Exception, match="breakpoint_files"):
        _build(tmp_path, raw)


def test_auto_mode_choice(tmp_path):
    """auto: generated code for small descriptions; the interpreter (with a note) for 3-D spline tables."""
    assert _build(tmp_path, _desc(tmp_path)).extras["tabulated"].rhs_mode == "generated"
    raw = _desc(tmp_path)
    raw["tables"]["Cm3"]["interpolation"] = "spline"
    td = _build(tmp_path, raw).extras["tabulated"]
    assert td.rhs_mode == "interpreted" and "Cm3" in td.rhs_note
