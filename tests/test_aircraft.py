"""Tests of the built-in hypothetical fighter (krit_cli/models/aircraft/fighter.py).

Identities the equations must satisfy, checked against independent formulations:
energy balance, wind-body rate rotation, body-axis velocity derivatives, lateral mirror
symmetry, saturation limits, consistency of the 5-, 8- and 13-state models, a pure-Python
re-implementation of the aerodynamic forms of fighter_aero.yaml.
"""

import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest
import yaml

from krit_cli.models import get_model
from krit_cli.models.aircraft import fighter as ac

DEG = math.pi / 180.0
RNG = np.random.default_rng(1998)


def random_state8(rng):
    return np.array([
        rng.uniform(-10, 70) * DEG, rng.uniform(-25, 25) * DEG, rng.uniform(-1.5, 1.5), rng.uniform(-0.8, 0.8),
        rng.uniform(-0.8, 0.8), rng.uniform(40, 250), rng.uniform(-60, 60) * DEG, rng.uniform(-120, 120) * DEG,
    ])


def open_params(rng, **over):
    m = get_model("fighter_open")
    p = m.param_vector()
    p[m.param_index("phi_s")] = rng.uniform(-30, 10) * DEG
    p[m.param_index("eta")] = rng.uniform(-5, 5) * DEG
    p[m.param_index("da")] = rng.uniform(-20, 20) * DEG
    p[m.param_index("dr")] = rng.uniform(-25, 25) * DEG
    p[m.param_index("thrust")] = rng.uniform(0, 80000)
    for k, v in over.items():
        p[m.param_index(k)] = v
    return m, p


def coeffs(m, x8, p, controls):
    """(C_X, C_Y, C_Z, C_l, C_m, C_n) from the model's own coefficient entry."""
    ao = m.extras["aero_offset"]
    po = m.extras["phys_offset"]
    b, cbar = p[po + 7], p[po + 8]
    a, be, P, Q, R, V = x8[:6]
    pw, qw, rw = ac.wind_body_rates(a, be, P, Q, R)
    st = np.array([a, be, pw * b / (2 * V), Q * cbar / (2 * V), rw * b / (2 * V), p[po + 10], p[po + 11]])
    out = np.empty(6)
    ac.aero_coefficients_entry(st, np.ascontiguousarray(controls, dtype=float), p, ao, out)
    return out


# ------------------------------------------------------------------ registry and data


def test_models_registered_with_expected_layout():
    f13, f8, f5 = get_model("fighter"), get_model("fighter_open"), get_model("fighter_rollcoupling")
    assert (f13.n_states, f8.n_states, f5.n_states) == (13, 8, 5)
    assert f8.state_names == ["alpha", "beta", "p", "q", "r", "V", "theta", "phi"]
    assert f13.state_names[8:] == ["phi_s", "eta", "da", "dr", "T"]
    assert f5.state_names == ["alpha", "beta", "p", "q", "r"]
    for m in (f13, f8, f5):
        aero = [q for q in m.parameters if q.group == "aero"]
        assert [q.name for q in aero] == list(ac.AERO_NAMES)
        assert m.parameters[m.extras["aero_offset"]].name == ac.AERO_NAMES[0]
        assert m.parameters[m.extras["phys_offset"]].name == "altitude"
    assert {q.name for q in f13.parameters if q.group == "gain"} >= {"K_beta", "K_omega", "eta_lim", "eta_rate", "sat_width"}


def test_yaml_values_are_the_parameter_defaults():
    from importlib import resources

    data = yaml.safe_load(resources.files("krit_cli.data").joinpath("fighter_aero.yaml").read_text())["coefficients"]
    assert set(data) == set(ac.AERO_NAMES)
    m = get_model("fighter")
    for name, entry in data.items():
        q = m.parameters[m.param_index(name)]
        scale = DEG if entry.get("unit", "-") == "rad" else 1.0
        assert q.default == pytest.approx(float(entry["value"]) * scale, rel=1e-15, abs=0)


# ------------------------------------------------------------------ aerodynamics vs an independent re-implementation


def _bump(a, c, w):
    return math.exp(-(((a - c) / w) ** 2))


def _window_ref(a, lo, hi):
    """exp(1 - 1/(1 - d^2)) for |d| < 1, d = (2a - lo - hi)/(hi - lo); 0 outside (YAML comments)."""
    d = (2 * a - lo - hi) / (hi - lo)
    return math.exp(1 - 1 / (1 - d * d)) if d * d < 1 else 0.0


def _plateau_ref(a, lo, hi, r):
    """S((a - lo)/r) S((hi - a)/r), S(t) = e(t)/(e(t) + e(1 - t)) on (0, 1), e(t) = exp(-1/t) (YAML comments)."""
    def S(t):
        if t <= 0:
            return 0.0
        if t >= 1:
            return 1.0
        return math.exp(-1 / t) / (math.exp(-1 / t) + math.exp(-1 / (1 - t)))

    return S((a - lo) / r) * S((hi - a) / r)


def aero_reference(c, a, beta, pwb, qb, rwb, phs, eta, da, dr, asym, basym):
    """Eq. (2.5) with the forms documented in fighter_aero.yaml, written from the YAML comments."""
    sa, ca = math.sin(a), math.cos(a)
    T = math.tanh((a - c["alpha_ref"]) / c["alpha_w"])
    N1 = lambda x, r: x * x / (x * x + r * r)  # noqa: E731
    N4 = lambda x, r: x**4 / (x**4 + r**4)  # noqa: E731
    CX = c["cx0"] + c["cx_a"] * a + c["cx_a2"] * a * a + c["cx_ph2"] * phs * phs
    CZ = -(c["cz_sc"] * sa * ca + c["cz_ss"] * sa * sa) + c["cz_ph"] * phs
    Cm = (c["cm0"] + c["cm_a"] * a + c["cm_a2"] * a * a + c["cm_ph"] * phs + c["cm_sp"] * _bump(a, c["as_c"], c["as_w"])
          + (c["cmq0"] + c["cmq_a"] * a) * qb)
    Cm += c["cm_b"] * _plateau_ref(a, c["mb_lo"], c["mb_hi"], c["mb_r"])  # pitch-up plateau (figure 4a)
    fa, fr = 1 - c["k_da"] * da * da, 1 - c["k_dr"] * dr * dr
    CY = c["cy_b"] * beta + c["cy_rw"] * rwb + c["cy_da"] * fa * da + c["cy_dr"] * fr * dr
    Bl = _bump(a, c["clb_c"], c["clb_w"])
    clbeta = c["clb0"] + c["clb_a"] * a + Bl * (c["clb_hi"] + basym * c["clb_b1"] * beta + c["clb_b2"] * beta**2)
    Bn = _bump(a, c["cnb_c"], c["cnb_w"])
    cnbeta = c["cnb0"] + c["cnb_a"] * a + Bn * (c["cnb_hi"] + basym * c["cnb_b1"] * beta + c["cnb_b2"] * beta**2)
    cnbeta += (c["cnbn1"] + c["cnbn1_a"] * T) * N1(beta, c["bet1"])
    for k in (2, 3, 4):
        cnbeta += (c[f"cnbn{k}"] + c[f"cnbn{k}_a"] * T) * N4(beta, c[f"bet{k}"])
    Ws = _plateau_ref(a, c["sw_lo"], c["sw_hi"], c["sw_r"])
    # spin region nonlinear in beta beyond a dead zone (figure 1): M = S((|beta| - bet_sw0)/bet_sw)
    t = (abs(beta) - c["bet_sw0"]) / c["bet_sw"]
    M = 0.0 if t <= 0 else 1.0 if t >= 1 else math.exp(-1 / t) / (math.exp(-1 / t) + math.exp(-1 / (1 - t)))
    clbeta = (1 - Ws) * clbeta + Ws * (c["clb_sw"] + c["clb_swn"] * M)
    cnbeta = (1 - Ws) * cnbeta + Ws * (c["cnb_sw"] + c["cnb_swn"] * M)
    Bp = _bump(a, c["clp_c"], c["clp_w"])
    Bsp = _bump(a, c["as_c"], c["as_w"])
    Wm = _window_ref(a, c["mw_lo"], c["mw_hi"]) * (phs - c["phi_m"])
    clpw = c["clp0"] + Bp * (c["clp_hi"] + c["clp_ph"] * (phs - c["phi_ref"])) + c["clp_sp"] * Bsp
    cnpw = c["cnp0"] + Bp * (c["cnp_hi"] + c["cnp_ph"] * (phs - c["phi_ref"])) + c["cnp_sp"] * Bsp
    clpw = (1 - Ws) * clpw + Ws * c["clp_sw"] + c["clp_m"] * Wm
    rho_r = c["rr0"] * math.exp(c["rr_a"] * a)  # roll-rate band of the damping loss (figure 3)
    clpw += c["clp_r"] * _window_ref(a, c["mw_lo"], c["mw_hi"]) * (N4(pwb, rho_r) - N4(pwb, c["rr_k"] * rho_r))
    cnpw = (1 - Ws) * cnpw + Ws * (c["cnp_sw"] + c["cnp_sw3"] * pwb * pwb) + c["cnp_m"] * Wm
    clrw = c["clr0"] + c["clr_a"] * a + c["clr_hi"] * Bp
    cnrw = c["cnr0"] + c["cnr_a"] * a + c["cnr_hi"] * Bp
    Bas = asym * _bump(a, c["as_c"], c["as_w"])
    cleta = c["cle0"] + c["cle_a"] * a + c["cle_ph"] * phs + c["cle_e"] * _window_ref(phs, c["pe_lo"], c["pe_hi"])
    cneta = c["cne0"] + c["cne_a"] * a + c["cne_ph"] * phs
    Cl = (c["cl_as"] * Bas + clbeta * beta + (c["clda0"] + c["clda_a"] * a) * fa * da
          + (c["cldr0"] + c["cldr_a"] * a) * fr * dr + cleta * eta + clpw * pwb + clrw * rwb)
    Cn = (c["cn_as"] * Bas + cnbeta * beta + (c["cnda0"] + c["cnda_a"] * a) * fa * da
          + (c["cndr0"] + c["cndr_a"] * a) * fr * dr + cneta * eta + cnpw * pwb + cnrw * rwb)
    return np.array([CX, CY, CZ, Cl, Cm, Cn])


def unsteady_roll_reference(c, a, x):
    """C_l_betadot(a, |x|) x of the YAML comments, x = beta' b/2V."""
    T = math.tanh((a - c["alpha_ref"]) / c["alpha_w"])
    cd = (c["cld1"] + c["cld1_a"] * T) * x * x / (x * x + c["rho1"] ** 2)
    for k in (2, 3, 4):
        cd += (c[f"cld{k}"] + c[f"cld{k}_a"] * T) * x**4 / (x**4 + c[f"rho{k}"] ** 4)
    return cd * x


def test_aero_coefficients_match_reference_implementation():
    m = get_model("fighter_open")
    ao = m.extras["aero_offset"]
    p = m.param_vector()
    # perturb every coefficient so that a wrong index cannot hide behind a zero
    rng = np.random.default_rng(7)
    for i in range(ao, m.n_params):
        p[i] = p[i] * (1 + 0.2 * rng.uniform(-1, 1)) + (0.01 if p[i] == 0 else 0.0)
    c = {name: p[ao + i] for i, name in enumerate(ac.AERO_NAMES)}
    worst = 0.0
    for _ in range(200):
        a, be = rng.uniform(-10, 80) * DEG, rng.uniform(-30, 30) * DEG
        pwb, qb, rwb = rng.uniform(-0.1, 0.1, 3)
        ctrl = rng.uniform(-25, 25, 4) * DEG
        asym, basym = rng.integers(0, 2), rng.integers(0, 2)
        out = np.empty(6)
        ac.aero_coefficients_entry(np.array([a, be, pwb, qb, rwb, asym, basym], dtype=float), ctrl, p, ao, out)
        ref = aero_reference(c, a, be, pwb, qb, rwb, *ctrl, asym, basym)
        worst = max(worst, np.max(np.abs(out - ref)))
    assert worst < 1e-12
    worst = 0.0
    for _ in range(200):
        a, x = rng.uniform(-10, 80) * DEG, rng.uniform(-0.05, 0.05)
        worst = max(worst, abs(ac.unsteady_roll(a, x, p, ao) - unsteady_roll_reference(c, a, x)))
    assert worst < 1e-14


# ------------------------------------------------------------------ kinematics and energy


def test_wind_body_rates_are_a_rotation():
    for _ in range(50):
        a, b = RNG.uniform(-1.5, 1.5, 2)
        w = RNG.normal(size=3)
        pw, qw, rw = ac.wind_body_rates(a, b, *w)
        # independent construction: rotate body -> stability axes (about y by alpha), then about z by beta
        Ry = np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])
        Rz = np.array([[math.cos(b), math.sin(b), 0], [-math.sin(b), math.cos(b), 0], [0, 0, 1]])
        np.testing.assert_allclose([pw, qw, rw], Rz @ Ry @ w, rtol=0, atol=1e-14)
        assert pw * pw + qw * qw + rw * rw == pytest.approx(float(w @ w), rel=1e-13)


def test_energy_rate_equals_thrust_power_minus_drag_power():
    """d/dt (m V^2/2 + m g h) = T V cos(a) cos(b) - D V, h' from the Euler-angle kinematics."""
    for _ in range(100):
        m, p = open_params(RNG)
        x = random_state8(RNG)
        f = m.evaluate(x, p)
        po = m.extras["phys_offset"]
        mass, S, g = p[po + 1], p[po + 6], p[po + 9]
        a, b, V, th, ph = x[0], x[1], x[5], x[6], x[7]
        u, v, w = V * math.cos(a) * math.cos(b), V * math.sin(b), V * math.sin(a) * math.cos(b)
        hdot = u * math.sin(th) - v * math.sin(ph) * math.cos(th) - w * math.cos(ph) * math.cos(th)
        C = coeffs(m, x, p, p[:4])
        qbar = 0.5 * 1.225 * (1 - 0.0065 * p[po] / 288.15) ** 4.2559 * V * V
        drag = -qbar * S * (C[0] * math.cos(a) * math.cos(b) + C[1] * math.sin(b) + C[2] * math.sin(a) * math.cos(b))
        thrust = p[m.param_index("thrust")]
        lhs = mass * V * f[5] + mass * g * hdot
        rhs = thrust * V * math.cos(a) * math.cos(b) - drag * V
        assert lhs == pytest.approx(rhs, rel=1e-11, abs=1e-6)


def test_alpha_beta_rates_match_body_axis_velocity_equations():
    """alpha', beta' of the wind-axis equations equal those from u', v', w' (body axes)."""
    for _ in range(100):
        m, p = open_params(RNG)
        x = random_state8(RNG)
        f = m.evaluate(x, p)
        po = m.extras["phys_offset"]
        mass, S, g = p[po + 1], p[po + 6], p[po + 9]
        a, b, P, Q, R, V, th, ph = x
        C = coeffs(m, x, p, p[:4])
        qbar = 0.5 * 1.225 * (1 - 0.0065 * p[po] / 288.15) ** 4.2559 * V * V
        X = qbar * S * C[0] + p[m.param_index("thrust")]
        Y, Z = qbar * S * C[1], qbar * S * C[2]
        u, v, w = V * math.cos(a) * math.cos(b), V * math.sin(b), V * math.sin(a) * math.cos(b)
        ud = R * v - Q * w + X / mass - g * math.sin(th)
        vd = P * w - R * u + Y / mass + g * math.sin(ph) * math.cos(th)
        wd = Q * u - P * v + Z / mass + g * math.cos(ph) * math.cos(th)
        Vd = (u * ud + v * vd + w * wd) / V
        ad = (u * wd - w * ud) / (u * u + w * w)
        bd = (V * vd - v * Vd) / (V * V * math.cos(b))
        np.testing.assert_allclose(f[[0, 1, 5]], [ad, bd, Vd], rtol=1e-10, atol=1e-11)
        # section 2(a): alpha' = (q_w - q_wsp)/cos(b), beta' = -r_w + r_wsp with q_wsp, r_wsp the force terms
        pw, qw, rw = ac.wind_body_rates(a, b, P, Q, R)
        qwsp = -((Z / mass + g * math.cos(ph) * math.cos(th)) * math.cos(a)
                 - (X / mass - g * math.sin(th)) * math.sin(a)) / V
        assert f[0] == pytest.approx((qw - qwsp) / math.cos(b), rel=1e-10, abs=1e-11)
        assert f[1] + rw == pytest.approx(bd + rw, rel=1e-10, abs=1e-11)


def test_moment_equations_match_inertia_matrix_form():
    """p', q', r' equal I^-1 (M - omega x I omega) with the full inertia matrix (Ixz)."""
    for _ in range(50):
        m, p = open_params(RNG)
        k = m.extras["aero_offset"] + ac.AERO_CLD1
        p[k:k + 12:3] = RNG.uniform(-0.3, 0.3, 4)  # non-zero unsteady terms cld1..cld4
        x = random_state8(RNG)
        f = m.evaluate(x, p)
        po = m.extras["phys_offset"]
        ixx, iyy, izz, ixz = p[po + 2: po + 6]
        S, b, cbar = p[po + 6], p[po + 7], p[po + 8]
        I = np.array([[ixx, 0, -ixz], [0, iyy, 0], [-ixz, 0, izz]])
        C = coeffs(m, x, p, p[:4])
        V = x[5]
        qs = 0.5 * 1.225 * (1 - 0.0065 * p[po] / 288.15) ** 4.2559 * V * V * S
        c = {name: p[m.extras["aero_offset"] + i] for i, name in enumerate(ac.AERO_NAMES)}
        cl = C[3] + unsteady_roll_reference(c, x[0], f[1] * b / (2 * V))  # beta' from the (tested) force equations
        Mom = np.array([qs * b * cl, qs * cbar * C[4], qs * b * C[5]])
        om = x[2:5]
        np.testing.assert_allclose(f[2:5], np.linalg.solve(I, Mom - np.cross(om, I @ om)), rtol=1e-10, atol=1e-10)


# ------------------------------------------------------------------ symmetry


def _mirror8(x):
    y = x.copy()
    y[[1, 2, 4, 7]] *= -1
    return y


def test_lateral_mirror_symmetry_without_asymmetries():
    m8 = get_model("fighter_open")
    for _ in range(50):
        m, p = open_params(RNG, asym_at_beta0=0.0, beta_asymmetry=0.0)
        x = random_state8(RNG)
        pm = p.copy()
        pm[1:4] *= -1  # eta, da, dr
        np.testing.assert_allclose(m8.evaluate(_mirror8(x), pm), _mirror8(m8.evaluate(x, p)), rtol=1e-12, atol=1e-12)
    # with the asymmetries on, the symmetry is broken (so the test above can fail)
    m, p = open_params(RNG, asym_at_beta0=1.0, beta_asymmetry=1.0)
    x = random_state8(RNG)
    x[0], x[1] = 35 * DEG, 8 * DEG
    pm = p.copy()
    pm[1:4] *= -1
    assert np.max(np.abs(m8.evaluate(_mirror8(x), pm) - _mirror8(m8.evaluate(x, p)))) > 1e-3

    f13 = get_model("fighter")
    p = f13.param_vector({"K_beta": 1.3, "K_omega": 7.0, "asym_at_beta0": 0, "beta_asymmetry": 0,
                          "eta_cmd": 1.0, "da_cmd": 3.0, "dr_cmd": -4.0})
    pm = p.copy()
    for k in ("eta_cmd", "da_cmd", "dr_cmd"):
        pm[f13.param_index(k)] *= -1
    for _ in range(30):
        z = np.concatenate([random_state8(RNG), RNG.uniform(-20, 5, 1) * DEG, RNG.uniform(-5, 5, 3) * DEG, [4e4]])
        mz = z.copy()
        mz[[1, 2, 4, 7, 9, 10, 11]] *= -1
        fz = f13.evaluate(z, p)
        fz[[1, 2, 4, 7, 9, 10, 11]] *= -1
        np.testing.assert_allclose(f13.evaluate(mz, pm), fz, rtol=1e-12, atol=1e-12)


# ------------------------------------------------------------------ control system


def test_smooth_clip_converges_to_hard_limit():
    u = np.linspace(-3, 3, 2001)
    prev = np.inf
    for w in (0.3, 0.1, 0.03, 0.01, 0.001):
        err = max(abs(ac.smooth_clip(v, -1.0, 1.5, w) - min(max(v, -1.0), 1.5)) for v in u)
        assert err <= w * math.log(2) * (1 + 1e-12)
        assert err < prev
        prev = err
    assert all(ac.smooth_clip(v, -1.0, 1.5, 0.0) == min(max(v, -1.0), 1.5) for v in u)
    # away from the corners the smooth clip is the identity / the limit to machine precision
    assert ac.smooth_clip(0.3, -1.0, 1.5, 0.01) == pytest.approx(0.3, abs=1e-15)
    assert ac.smooth_clip(5.0, -1.0, 1.5, 0.01) == pytest.approx(1.5, abs=1e-15)


def test_actuator_limits_and_rate_saturation():
    f13 = get_model("fighter")
    z = f13.state_vector()
    for w in (0.0, 1e-4):
        p = f13.param_vector({"phi_s_cmd": -80.0, "K_beta": 10.0, "sat_width": w})  # far beyond the limits
        z[1] = 0.1  # K_beta beta = 1 rad of eta command: clipped to 5 deg
        z[8], z[9] = 0.0, 0.0
        f = f13.evaluate(z, p)
        lim = 1 + 2 * w * math.log(2)
        # stabilator: target -35 deg, far away: rate saturated at 60 deg/s
        assert f[8] == pytest.approx(-60 * DEG, rel=1e-3 * lim if w else 1e-15)
        # eta: target +5 deg, (5 deg)/tau = 101 deg/s > 60 deg/s: rate limited
        assert f[9] == pytest.approx(60 * DEG, rel=1e-3 * lim if w else 1e-15)
        # near the target the actuator is first order: eta' = (5 deg - eta)/tau
        z2 = z.copy()
        z2[9] = 4.0 * DEG
        assert f13.evaluate(z2, p)[9] == pytest.approx(1.0 * DEG / p[f13.param_index("tau_s")], rel=1e-3 if w else 1e-12)


def test_open_and_closed_loop_agree_at_actuator_equilibrium():
    f8, f13 = get_model("fighter_open"), get_model("fighter")
    for _ in range(30):
        x = random_state8(RNG)
        # inside the limits by more than 15 smoothing widths (the smooth clip is then exact to 1e-9)
        ctrl = np.array([RNG.uniform(-25, 10) * DEG, RNG.uniform(-3, 3) * DEG, RNG.uniform(-15, 15) * DEG,
                         RNG.uniform(-20, 20) * DEG, RNG.uniform(2e4, 9e4)])
        p8 = f8.param_vector()
        p8[:5] = ctrl
        p13 = f13.param_vector()
        p13[:5] = ctrl
        z = np.concatenate([x, ctrl])
        f = f13.evaluate(z, p13)
        np.testing.assert_allclose(f[:8], f8.evaluate(x, p8), rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose(f[8:12], 0.0, atol=1e-7)  # rad/s; smoothing error <= w exp(-d/w)/tau
        assert abs(f[12]) < 1e-3  # N/s: smoothing of the thrust limits, w = 1200 N, >= 16 w inside
    # with feedback: eta at K_beta beta - K_omega r_w b/2V is again an equilibrium of the eta actuator
    p13 = f13.param_vector({"K_beta": 0.8, "K_omega": 9.0})
    x = random_state8(RNG)
    x[1], x[2], x[4] = 1.0 * DEG, 0.05, 0.02
    a = x[0]
    rwb = (x[4] * math.cos(a) - x[2] * math.sin(a)) * 9.144 / (2 * x[5])
    eta = min(max(0.8 * x[1] - 9.0 * rwb, -5 * DEG), 5 * DEG)
    z = np.concatenate([x, [p13[0], eta, 0.0, 0.0, p13[4]]])
    assert abs(eta) < 4 * DEG
    assert abs(f13.evaluate(z, p13)[9]) < 1e-9
    z[9] += 0.1 * DEG
    assert f13.evaluate(z, p13)[9] == pytest.approx(-0.1 * DEG / p13[f13.param_index("tau_s")], rel=1e-9)


def test_rollcoupling_is_the_zero_gravity_open_loop_model():
    f5, f8 = get_model("fighter_rollcoupling"), get_model("fighter_open")
    for _ in range(30):
        x = random_state8(RNG)
        m, p8 = open_params(RNG, g=0.0, thrust=0.0)
        p5 = f5.param_vector()
        p5[:4] = p8[:4]
        p5[4] = x[5]
        po5, po8 = f5.extras["phys_offset"], f8.extras["phys_offset"]
        p5[po5:] = p8[po8:]
        np.testing.assert_allclose(f5.evaluate(x[:5], p5), f8.evaluate(x, p8)[:5], rtol=1e-14, atol=1e-14)


# ------------------------------------------------------------------ numba cache and speed


def test_second_process_loads_the_compiled_rhs_from_cache():
    code = textwrap.dedent(
        """
        from krit_cli.models import get_model
        from krit_cli.models.aircraft import fighter as ac
        for n in ("fighter", "fighter_open", "fighter_rollcoupling"):
            m = get_model(n)
            m.evaluate(m.state_vector(), m.param_vector())
        print(sum(sum(f.stats.cache_hits.values()) for f in (ac.fighter_rhs, ac.fighter_open_rhs, ac.fighter_rollcoupling_rhs)),
              sum(sum(f.stats.cache_misses.values()) for f in (ac.fighter_rhs, ac.fighter_open_rhs, ac.fighter_rollcoupling_rhs)))
        """
    )
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)  # warm the cache
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout.split()
    assert int(out[0]) == 3 and int(out[1]) == 0


def test_rhs_evaluation_is_fast():
    """13-state rhs in a numba loop (about 0.5-0.9 us per call idle; bound 3 us for a loaded shared machine)."""
    import time

    from numba import njit

    @njit
    def loop(x, p, n):
        out = np.empty(13)
        s = 0.0
        for i in range(n):
            x[1] = 1e-9 * i
            ac.fighter_rhs(x, p, out)
            s += out[0]
        return s

    f13 = get_model("fighter")
    x, p = f13.state_vector(), f13.param_vector()
    loop(x, p, 10)
    n = 100_000
    best = np.inf
    for _ in range(5):  # best of 5: the machine is shared
        t0 = time.perf_counter()
        loop(x, p, n)
        best = min(best, (time.perf_counter() - t0) / n)
    assert best < 3e-6, f"{best * 1e9:.0f} ns per call"
