"""Regression tests: the paper's facts (PAPER-TARGETS.md) that krit's fighter reproduces.

Independent of krit's continuation code: the symmetric equilibrium is trimmed with scipy,
eigenvalues come from a central-difference Jacobian, l1 from Kuznetsov's projection formula
with a small difference step, closed orbits from long RK4 simulations (stable orbits are
attractors). Design values (docs/aircraft.md): H1 = -20.72, H2 = -30.48, P1 = -22.13, P2 = -27.29 deg.
"""

import math

import numpy as np
import pytest
from numba import njit
from scipy.optimize import brentq, fsolve

from krit_cli.models import get_model
from krit_cli.models.aircraft.fighter import fighter_open_rhs, fighter_rhs

DEG = math.pi / 180.0
LAT = [1, 2, 4, 7]


def open_p(phi_deg, **over):
    m = get_model("fighter_open")
    p = m.param_vector({"phi_s": phi_deg, "asym_at_beta0": 0.0})
    for k, v in over.items():
        p[m.param_index(k)] = v
    return p


def f8(x, p):
    out = np.empty(8)
    fighter_open_rhs(np.ascontiguousarray(x, dtype=float), p, out)
    return out


def f13(z, p):
    out = np.empty(13)
    fighter_rhs(np.ascontiguousarray(z, dtype=float), p, out)
    return out


def trim(p):
    def res(z):
        d = f8(np.array([z[0], 0, 0, 0, 0, z[1], z[2], 0.0]), p)
        return [d[0], d[3], d[5]]

    z = fsolve(res, (0.5, 75.0, 0.4), xtol=1e-13)
    x = np.array([z[0], 0, 0, 0, 0, z[1], z[2], 0.0])
    assert np.max(np.abs(f8(x, p))) < 1e-9
    return x


def jac(f, x, p, h=1e-7):
    n = len(x)
    J = np.empty((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = h * max(1.0, abs(x[j]))
        J[:, j] = (f(x + e, p) - f(x - e, p)) / (2 * e[j])
    return J


def wing_rock_sigma(phi):
    p = open_p(phi)
    ev = np.linalg.eigvals(jac(f8, trim(p), p))
    return max(e.real for e in ev if e.imag > 0.8)


def lateral_det(phi):
    p = open_p(phi)
    J = jac(f8, trim(p), p)
    return np.linalg.det(J[np.ix_(LAT, LAT)])


@njit(cache=True)
def rk4_open(x0, p, dt, n):
    x = x0.copy()
    k1, k2, k3, k4, xt = np.empty(8), np.empty(8), np.empty(8), np.empty(8), np.empty(8)
    out = np.empty((n, 8))
    for i in range(n):
        fighter_open_rhs(x, p, k1)
        xt[:] = x + 0.5 * dt * k1
        fighter_open_rhs(xt, p, k2)
        xt[:] = x + 0.5 * dt * k2
        fighter_open_rhs(xt, p, k3)
        xt[:] = x + dt * k3
        fighter_open_rhs(xt, p, k4)
        x += dt * (k1 + 2 * k2 + 2 * k3 + k4) / 6.0
        out[i] = x
    return out


@njit(cache=True)
def rk4_closed(x0, p, dt, n):
    x = x0.copy()
    k1, k2, k3, k4, xt = np.empty(13), np.empty(13), np.empty(13), np.empty(13), np.empty(13)
    out = np.empty((n, 13))
    for i in range(n):
        fighter_rhs(x, p, k1)
        xt[:] = x + 0.5 * dt * k1
        fighter_rhs(xt, p, k2)
        xt[:] = x + 0.5 * dt * k2
        fighter_rhs(xt, p, k3)
        xt[:] = x + dt * k3
        fighter_rhs(xt, p, k4)
        x += dt * (k1 + 2 * k2 + 2 * k3 + k4) / 6.0
        out[i] = x
    return out


def beta_amplitude(tr):
    tail = tr[len(tr) * 2 // 3:, 1]
    assert np.all(np.isfinite(tail))
    return 0.5 * (tail.max() - tail.min()) / DEG


def open_attractor(phi, dbeta_deg, T=400.0, dt=0.01, x0=None):
    p = open_p(phi)
    x = trim(p) if x0 is None else x0.copy()
    x[1] += dbeta_deg * DEG
    tr = rk4_open(x, p, dt, int(T / dt))
    return beta_amplitude(tr), tr[-1]


# ------------------------------------------------------------------ figure 5: equilibria


def test_hopf_points_of_the_symmetric_equilibrium():
    h1 = brentq(wing_rock_sigma, -20.0, -21.5, xtol=1e-5)
    h2 = brentq(wing_rock_sigma, -29.5, -31.5, xtol=1e-5)
    assert h1 == pytest.approx(-20.75, abs=0.5)
    assert h2 == pytest.approx(-30.5, abs=0.5)
    # unstable in oscillatory mode between them, stable outside
    assert wing_rock_sigma(-25.0) > 0.05
    assert wing_rock_sigma(-19.5) < 0 and wing_rock_sigma(-31.5) < 0


def test_branch_points_inside_the_hopf_range():
    p1 = brentq(lateral_det, -21.5, -24.5, xtol=1e-5)
    p2 = brentq(lateral_det, -26.5, -29.5, xtol=1e-5)
    assert p1 == pytest.approx(-22.13, abs=0.5)
    assert p2 == pytest.approx(-27.29, abs=0.5)
    assert -30.5 < p2 < p1 < -20.75
    # exactly one real eigenvalue crosses zero: a simple branch point (not a fold of the trim)
    for phi, sign in ((-21.5, 1), (-25.0, -1), (-29.0, 1)):
        assert np.sign(lateral_det(phi)) == sign


def l1_small_step(phi, h=3e-4):
    """First Lyapunov coefficient (Kuznetsov 3rd ed., eq. 10.58) with a small difference step."""
    p = open_p(phi)
    x = trim(p)
    A = jac(f8, x, p)
    w, V = np.linalg.eig(A)
    i = max([k for k in range(8) if w[k].imag > 0.8], key=lambda k: w[k].real)
    om, q = w[i].imag, V[:, i] / np.linalg.norm(V[:, i])
    wl, U = np.linalg.eig(A.T)
    pv = U[:, np.argmin(np.abs(wl - np.conj(w[i])))]
    pv = pv / np.conj(np.vdot(pv, q))
    f0 = f8(x, p)

    def D2(u):
        return (f8(x + h * u, p) - 2 * f0 + f8(x - h * u, p)) / h**2

    def D3(u):
        return (f8(x + 2 * h * u, p) - 2 * f8(x + h * u, p) + 2 * f8(x - h * u, p) - f8(x - 2 * h * u, p)) / (2 * h**3)

    def Br(a, b):
        return (D2(a + b) - D2(a - b)) / 4

    def Bc(u, v):
        return Br(u.real, v.real) - Br(u.imag, v.imag) + 1j * (Br(u.real, v.imag) + Br(u.imag, v.real))

    def Cuvv(u, v):
        return (D3(u + v) + D3(u - v) - 2 * D3(u)) / 6

    a, b = q.real, q.imag
    C = D3(a) + Cuvv(a, b) + 1j * (Cuvv(b, a) + D3(b))
    t2 = np.vdot(pv, Bc(q, np.linalg.solve(A, Bc(q, np.conj(q)))))
    t3 = np.vdot(pv, Bc(np.conj(q), np.linalg.solve(2j * om * np.eye(8) - A, Bc(q, q))))
    return float(np.real(np.vdot(pv, C) - 2 * t2 + t3) / (2 * om))


def test_hopf_criticality_h1_subcritical_h2_supercritical():
    h1 = brentq(wing_rock_sigma, -20.0, -21.5, xtol=1e-6)
    h2 = brentq(wing_rock_sigma, -29.5, -31.5, xtol=1e-6)
    l1a, l1b = l1_small_step(h1), l1_small_step(h2)
    assert l1a > 1.0 and l1b < -1.0
    # the step does not change the sign or the size much (the difference formula is resolved)
    assert l1_small_step(h1, 1e-4) == pytest.approx(l1a, rel=0.05)


# ------------------------------------------------------------------ figure 6: closed orbits


@pytest.mark.slow
def test_family_one_is_born_subcritically_and_is_small():
    # -20.6 deg: equilibrium stable (between H1 and the LPC), a small perturbation decays,
    # a larger one ends on the stable orbit of family one
    a_small, _ = open_attractor(-20.6, 0.3, T=600.0)
    a_big, _ = open_attractor(-20.6, 3.0, T=600.0)
    assert a_small < 0.05
    assert 0.3 < a_big < 4.0
    # below -20.5 .. above -23.4: family one amplitudes of a few degrees (tracked from -21)
    a, x = open_attractor(-21.0, 0.5)
    for phi in (-21.5, -22.0, -22.5, -23.0):
        a, x = open_attractor(phi, 0.0, T=300.0, x0=x)
        assert 0.5 < a < 5.0, (phi, a)


@pytest.mark.slow
def test_family_two_exists_from_h2_to_about_minus_21_5_and_is_larger():
    a, x = open_attractor(-27.0, 12.0)
    amps = {}
    for phi in (-24.0, -23.0, -22.5, -22.0, -21.75):  # tracked up to the fold of cycles at -21.50 deg
        a, x = open_attractor(phi, 0.0, T=300.0, x0=x)
        amps[phi] = a
        assert 7.0 < a < 16.0, (phi, a)
    # ... and not beyond: at -21.25 the tracked state falls onto family one (paper: family two ends at
    # -21.5 deg; with the two steps this asserts an end in (-21.75, -21.25), i.e. -21.5 +- 0.25)
    a, _ = open_attractor(-21.25, 0.0, T=300.0, x0=x)
    assert 0.5 < a < 4.0, a
    # -22.5 deg: two stable orbits coexist (hysteresis): family one is smaller
    a1, _ = open_attractor(-22.5, 0.5)
    assert amps[-22.5] > 2 * a1
    # family two near H2 (supercritical): small orbit at -30.25, nothing at -31
    a, _ = open_attractor(-30.25, 1.0, T=800.0)
    assert 0.5 < a < 6.0
    a, _ = open_attractor(-31.0, 12.0)
    assert a < 0.05


# ------------------------------------------------------------------ figures 9-13: closed loop at -24 deg


def closed(kb, kw=9.0, phi=-24.0):
    m = get_model("fighter")
    p = m.param_vector({"phi_s_cmd": phi, "K_beta": kb, "K_omega": kw, "asym_at_beta0": 0.0})
    x = trim(open_p(phi))
    z0 = np.concatenate([x, [phi * DEG, 0.0, 0.0, 0.0, p[m.param_index("thrust_cmd")]]])
    return p, z0


@pytest.mark.parametrize("kb, stable", [(0.2, False), (1.0, False), (1.4, True), (1.8, True)])
def test_closed_loop_equilibrium_stability(kb, stable):
    p, z0 = closed(kb)
    assert np.max(np.abs(f13(z0, p))) < 1e-7  # smooth-clip leakage of the stabilator command (1.8e-9 rad)
    smax = max(e.real for e in np.linalg.eigvals(jac(f13, z0, p)))
    assert (smax < 0) == stable, smax


def closed_amplitude(kb, dbeta_deg, T=300.0):
    p, z0 = closed(kb)
    z = z0.copy()
    z[1] += dbeta_deg * DEG
    return beta_amplitude(rk4_closed(z, p, 0.005, int(T / 0.005)))


@pytest.mark.slow
@pytest.mark.parametrize("kb", [1.0, 1.4, 1.8])
def test_closed_loop_large_orbit_exists(kb):
    assert 7.0 < closed_amplitude(kb, 15.0) < 16.0


@pytest.mark.slow
def test_closed_loop_medium_orbit():
    # K_beta = 1.0: a medium orbit (a few degrees) coexists with the large one
    assert 0.5 < closed_amplitude(1.0, 1.0) < 4.0
    # K_beta = 1.8: small perturbations return to the (stable) equilibrium: no medium orbit
    assert closed_amplitude(1.8, 1.0, T=900.0) < 0.05


@pytest.mark.slow
def test_closed_loop_only_the_medium_orbit_at_low_k_beta():
    # K_beta = 0.2 (region B of figure 9b): the large orbit is gone, every start ends on the medium orbit
    for db in (1.0, 15.0):
        assert 0.5 < closed_amplitude(0.2, db) < 4.0


@pytest.mark.slow
def test_closed_loop_medium_orbit_survives_at_1_4():
    # K_beta = 1.4: the equilibrium is stable (test above) and the medium orbit still exists
    assert 0.3 < closed_amplitude(1.4, 1.0, T=600.0) < 4.0


# ------------------------------------------------------------------ figure 9a: closed loop at -20.9 deg


def _closed_sigma(kb, kw, phi=-20.9):
    p, z0 = closed(kb, kw, phi)
    assert np.max(np.abs(f13(z0, p))) < 1e-7
    return max(e.real for e in np.linalg.eigvals(jac(f13, z0, p)))


def test_k_beta_stabilises_the_equilibrium_at_minus_20_9():
    # figure 9a: at a fixed moderate K_omega, raising K_beta stabilises the family-one equilibrium
    # (before the mean-stabilator window W_e of C_l_eta, K_beta destabilised it: +0.0027 -> +0.0100 1/s)
    sig = [_closed_sigma(kb, 0.5) for kb in (0.0, 0.5, 1.0, 1.5, 2.0, 2.5)]
    assert np.all(np.diff(sig) < 0), sig
    assert sig[0] > 0.005 and sig[-1] < -0.005, sig


@pytest.mark.slow
def test_orbit_outlives_the_hopf_boundary_and_vanishes_at_larger_k_beta_at_minus_20_9():
    # K_omega = 1.5: at K_beta = 1.0 the equilibrium is stable and a closed orbit (family one) still
    # attracts a start 3 deg away; at K_beta = 2.5 (beyond the fold of cycles) the same start decays
    def amp(kb, T):
        p, z0 = closed(kb, 1.5, -20.9)
        z = z0.copy()
        z[1] += 3.0 * DEG
        return beta_amplitude(rk4_closed(z, p, 0.005, int(T / 0.005)))

    assert _closed_sigma(1.0, 1.5) < 0
    assert 0.8 < amp(1.0, 450.0) < 2.0
    assert amp(2.5, 900.0) < 0.05


# ------------------------------------------------------------------ figure 4: steady spins (yaw asymmetry on)
# Design values at phi_s = -25 deg (tuning.coefficient_branch in cm0 + crossings; docs/aircraft.md): per direction a white
# (aperiodically unstable, pitch saddle) spin at lower alpha and the flat spin (black: stable) at higher alpha, and
# below the white one a lower black spin (oscillatory unstable; from the pitch-up plateau cm_b W_b, figure 4a).
SPINS_25 = {  # (direction, kind): (alpha deg, p_w b/2V)
    ("left", "low"): (60.223, -0.0218),
    ("right", "low"): (60.209, +0.0131),
    ("left", "white"): (61.0649, -0.03168),
    ("left", "flat"): (68.9284, -0.06372),
    ("right", "white"): (61.4828, +0.02667),
    ("right", "flat"): (70.0031, +0.07273),
}


def spin_state(z):
    """z = (alpha, beta, Omega, V, theta, phi): body rates of a rotation Omega about the vertical."""
    a, b, om, V, th, ph = z
    return np.array([a, b, -om * np.sin(th), om * np.sin(ph) * np.cos(th), om * np.cos(ph) * np.cos(th), V, th, ph])


def coning(x):
    a = x[0]
    return ((x[2] * np.cos(a) + x[4] * np.sin(a)) * np.cos(x[1]) + x[3] * np.sin(x[1])) * 9.144 / (2 * x[5])


def wrap(x):
    y = np.array(x, dtype=float)
    y[6:8] = (y[6:8] + np.pi) % (2 * np.pi) - np.pi
    return y


def find_spins(phi, asym=1.0):
    """Own finder (scipy only): at each alpha of a 1 deg grid solve alpha', beta', p', r', V' = 0 for
    (beta, Omega, V, theta, phi) from several seeds, then all 8 equations from each of those points."""
    p = open_p(phi, asym_at_beta0=asym)
    found = []
    for a0 in np.arange(48.0, 86.0, 1.0):
        a = a0 * DEG
        for sgn in (1.0, -1.0):
            for om0 in (0.3, 0.6, 1.0, 1.5):

                def res5(w, a=a):
                    d = f8(spin_state([a, *w]), p)
                    return [d[0], d[1], d[2], d[4], d[5]]

                w, _, ier, _ = fsolve(res5, [0.0, sgn * om0, 60.0, a - np.pi / 2, 0.0], full_output=True, xtol=1e-12)
                if ier != 1 or np.max(np.abs(res5(w))) > 1e-8:
                    continue
                z, _, ier, _ = fsolve(lambda v: f8(spin_state(v), p)[:6], np.array([a, *w]), full_output=True,
                                      xtol=1e-13)
                x = wrap(spin_state(z))
                if (ier == 1 and np.max(np.abs(f8(x, p))) < 1e-9 and abs(coning(x)) > 0.005 and abs(x[1]) < 30 * DEG
                        and x[5] > 5 and not any(np.allclose(x[:6], y[:6], atol=1e-6) for y in found)):
                    found.append(x)
    return found, p


def classify(x, p):
    """'white' if a real eigenvalue is positive (aperiodic), else 'black' (stable or oscillatory)."""
    ev = np.linalg.eigvals(jac(f8, x, p))
    white = np.any((ev.real > 1e-9) & (np.abs(ev.imag) <= 1e-9))
    return ("white" if white else "black"), max(ev.real)


@pytest.fixture(scope="module")
def spins25():
    found, p = find_spins(-25.0)
    return found, p


def _match(found, alpha_deg, pwb):
    hits = [x for x in found if abs(x[0] / DEG - alpha_deg) < 0.05 and abs(coning(x) - pwb) < 5e-4]
    assert len(hits) == 1, (alpha_deg, pwb, [(x[0] / DEG, coning(x)) for x in found])
    return hits[0]


def test_flat_spin_is_the_black_point_at_the_higher_alpha(spins25):
    found, p = spins25
    # exactly the six design spins: per direction a lower black spin, one white spin and, at higher alpha, the flat spin
    assert len(found) == 6, [(x[0] / DEG, coning(x)) for x in found]
    for side in ("left", "right"):
        xw = _match(found, *SPINS_25[(side, "white")])
        xf = _match(found, *SPINS_25[(side, "flat")])
        kw, sw = classify(xw, p)
        kf, sf = classify(xf, p)
        assert kw == "white" and sw > 0.3  # pitch saddle (measured +1.166 left, +1.070 right)
        assert kf == "black" and sf < -0.03  # the flat spin is stable (measured -0.0707 left, -0.0618 right)
        assert xf[0] > xw[0] + 5 * DEG and xf[0] > 65 * DEG
        assert abs(xf[1]) < 3 * DEG and abs(xf[7]) < 12 * DEG  # small sideslip, wings nearly level
        assert np.sign(coning(xf)) == (1 if side == "right" else -1)


def test_left_and_right_spins_differ_because_of_the_yaw_asymmetry(spins25):
    found, _ = spins25
    xl, xr = _match(found, *SPINS_25[("left", "flat")]), _match(found, *SPINS_25[("right", "flat")])
    assert abs(coning(xr)) - abs(coning(xl)) > 0.005  # measured 0.0727 vs 0.0637
    assert xr[0] - xl[0] > 0.5 * DEG  # measured 70.00 vs 68.93 deg
    # without C_n_as (asym_at_beta0 = 0) the spin region is mirror symmetric: left = mirror image of right
    sym, _ = find_spins(-25.0, asym=0.0)
    assert len(sym) == 6
    mirror = np.array([1, -1, -1, 1, -1, 1, 1, -1])
    for x in sym:
        assert any(np.allclose(mirror * x, y, atol=1e-7) for y in sym if y is not x)


def test_a_lower_black_spin_per_direction_below_the_white_one(spins25):
    """Figure 4a: black points (stable or oscillatory unstable) besides the flat spin, one white point per
    direction: below each white spin a black one (no real positive eigenvalue; oscillatory unstable,
    measured max Re +0.152 left, +0.166 right) with a rotation of |p_w b/2V| > 0.01."""
    found, p = spins25
    for side in ("left", "right"):
        xl = _match(found, *SPINS_25[(side, "low")])
        xw = _match(found, *SPINS_25[(side, "white")])
        kl, sl = classify(xl, p)
        assert kl == "black" and sl < 0.3
        assert xl[0] < xw[0] and abs(coning(xl)) > 0.01
        assert np.sign(coning(xl)) == (1 if side == "right" else -1)


@pytest.mark.slow
def test_spin_enumeration_is_complete_along_the_roll_yaw_curves(spins25):
    """Second method: krit continuation in cm0 (which enters only the pitch balance) traces the
    roll/yaw-balance curves through the spins, folds included; every crossing of the nominal cm0
    with |p_w b/2V| > 0.005 and |beta| < 30 deg is one of the six spins."""
    from krit_cli.numerics.equilibria import continue_equilibrium
    from krit_cli.numerics.core.results import ContinuationSettings

    found, p = spins25
    m = get_model("fighter_open")
    k = m.param_index("cm0")
    c0 = p[k]
    seen = 0
    for x in found:
        for d in (1, -1):
            st = ContinuationSettings(ds=0.002, ds_max=0.01, max_points=4000, param_min=c0 - 0.3, param_max=c0 + 0.3,
                                      state_bound=500.0, direction=d)
            br = continue_equilibrium(m.funcs, x, p, k, st, param_name="cm0")
            P = br.points
            for i in range(len(P) - 1):
                if (P[i, -1] - c0) * (P[i + 1, -1] - c0) > 0 or P[i + 1, -1] == P[i, -1]:
                    continue
                t = (c0 - P[i, -1]) / (P[i + 1, -1] - P[i, -1])
                z = fsolve(lambda v: f8(v, p), P[i, :-1] + t * (P[i + 1, :-1] - P[i, :-1]), xtol=1e-13)
                z = wrap(z)
                if np.max(np.abs(f8(z, p))) > 1e-9 or abs(coning(z)) < 0.005 or abs(z[1]) > 30 * DEG:
                    continue
                assert any(np.allclose(z[:6], y[:6], atol=1e-6) for y in found), (z[0] / DEG, coning(z))
                seen += 1
    assert seen >= 8  # every spin is met from its own two half-branches at least


@pytest.mark.slow
def test_stable_flat_spin_attracts_and_the_white_spin_repels(spins25):
    found, p = spins25
    for side in ("left", "right"):
        xf = _match(found, *SPINS_25[(side, "flat")])
        x0 = xf.copy()
        x0[0] -= 2 * DEG
        x0[1] += 2 * DEG
        x0[2] *= 1.1
        tr = rk4_open(x0, p, 0.01, 30000)  # 300 s
        assert np.max(np.abs(wrap(tr[-1]) - xf)) < 1e-5  # measured 6.5e-11 (left), 8.5e-10 (right)
        xw = _match(found, *SPINS_25[(side, "white")])
        x0 = xw.copy()
        x0[0] += 0.01 * DEG
        tr = rk4_open(x0, p, 0.01, 3000)  # 30 s
        assert np.max(np.abs(wrap(tr[-1])[:6] - xw[:6])) > 1e-2  # measured 3.07 and 2.66 (it leaves towards the flat spin)


# ------------------------------------------------------------------ new terms: exactly zero where the other facts live


def _aero(p, ao, alpha, beta, pwb, phs, asym=0.0):
    from krit_cli.models.aircraft.fighter import aero_coefficients_entry

    out = np.empty(6)
    aero_coefficients_entry(np.array([alpha, beta, pwb, 0.0, 0.0, asym, 1.0]), np.array([phs, 0.0, 0.0, 0.0]), p, ao, out)
    return out


def test_spin_and_stabilator_terms_vanish_exactly_over_the_wing_rock_range():
    """Alpha 20..57.5 deg holds every trim and orbit of figures 5-13 (measured 22.6..42.4 deg) and the
    C_l_beta zero of figure 1 (57.1 deg): changing the spin-region (*_sw) and moderate-alpha (clp_m, cnp_m)
    coefficients, the roll-rate band of figure 3 (clp_r, rr0, rr_k) and the sideslip nonlinearity of the
    spin region (clb_swn, cnb_swn, bet_sw0, bet_sw) changes nothing there (bitwise)."""
    m = get_model("fighter_open")
    ao = m.extras["aero_offset"]
    p = m.param_vector()
    q = p.copy()
    for name, v in (("clp_sw", 0.7), ("cnp_sw", -0.4), ("cnp_sw3", 13.0), ("clb_sw", -0.3), ("cnb_sw", 0.9),
                    ("clp_m", -3.0), ("cnp_m", 2.0), ("clp_r", -1.5), ("rr0", 0.02), ("rr_k", 3.0),
                    ("clb_swn", 0.6), ("cnb_swn", 0.9), ("bet_sw0", 0.5 * DEG), ("bet_sw", 3 * DEG)):
        q[m.param_index(name)] = v
    rng = np.random.default_rng(3)
    for a_deg in np.linspace(20.0, 57.5, 376):
        for _ in range(3):
            be, pwb, phs = rng.uniform(-0.3, 0.3), rng.uniform(-0.1, 0.1), rng.uniform(-35, 0) * DEG
            assert np.array_equal(_aero(p, ao, a_deg * DEG, be, pwb, phs), _aero(q, ao, a_deg * DEG, be, pwb, phs))
    # and they do act where they are meant to (so the comparison above can fail)
    assert np.max(np.abs(_aero(p, ao, 65 * DEG, 0.05, 0.05, -0.4) - _aero(q, ao, 65 * DEG, 0.05, 0.05, -0.4))) > 1e-2
    assert np.max(np.abs(_aero(p, ao, 10 * DEG, 0.0, 0.05, 0.0) - _aero(q, ao, 10 * DEG, 0.0, 0.05, 0.0))) > 1e-2


def test_differential_stabilator_window_vanishes_exactly_outside_minus_23_5_to_minus_18_3():
    """The mean-stabilator window W_e of C_l_eta (figure 9a, tuning row 21) leaves phi_s = -24 deg
    (figures 9b-15) and -15 deg (the limit fold) bitwise unchanged, at every alpha and eta."""
    from krit_cli.models.aircraft.fighter import aero_coefficients_entry

    m = get_model("fighter")
    ao = m.extras["aero_offset"]
    p = m.param_vector()
    q = p.copy()
    q[m.param_index("cle_e")] = 0.37

    def co(par, a, be, phs, eta):
        out = np.empty(6)
        aero_coefficients_entry(np.array([a, be, 0.01, 0.0, 0.0, 0.0, 1.0]), np.array([phs, eta, 0.0, 0.0]), par, ao, out)
        return out

    rng = np.random.default_rng(5)
    for phs_deg in (-35.0, -30.0, -24.0, -23.5, -18.3, -15.0, 0.0):
        for _ in range(50):
            a, be, eta = rng.uniform(0, 80) * DEG, rng.uniform(-0.3, 0.3), rng.uniform(-5, 5) * DEG
            assert np.array_equal(co(p, a, be, phs_deg * DEG, eta), co(q, a, be, phs_deg * DEG, eta))
    d = co(q, 29 * DEG, 0.0, -20.9 * DEG, 2 * DEG) - co(p, 29 * DEG, 0.0, -20.9 * DEG, 2 * DEG)
    assert abs(d[3] - (0.37 - 0.01) * 2 * DEG) < 1e-14 and np.all(d[[0, 1, 2, 4, 5]] == 0.0)


# ------------------------------------------------------------------ C_l_pw, C_n_pw depend on the mean stabilator


def _yaml_coefficients():
    from importlib import resources

    import yaml

    data = yaml.safe_load(resources.files("krit_cli.data").joinpath("fighter_aero.yaml").read_text())["coefficients"]
    return {k: float(v["value"]) * (DEG if v.get("unit") == "rad" else 1.0) for k, v in data.items()}


@pytest.mark.parametrize("alpha_deg", [0.0, 5.92, 11.11, 16.29])
def test_rotary_derivatives_depend_on_the_mean_stabilator(alpha_deg):
    """d^2 C_(l,n) / d(p_w b/2V) d(phi_s) by central differences of aero_coefficients_entry equals
    (clp_m, cnp_m) W_m(alpha), W_m = exp(1 - 1/(1 - d^2)), d = (2 alpha - mw_lo - mw_hi)/(mw_hi - mw_lo),
    with the coefficients read from the YAML (alpha: the roll-coupling trims at phi_s = 0, -5, -10 deg)."""
    c = _yaml_coefficients()
    assert c["clp_m"] != 0.0 and c["cnp_m"] != 0.0
    m = get_model("fighter_rollcoupling")
    ao = m.extras["aero_offset"]
    p = m.param_vector()
    a = alpha_deg * DEG
    d = (2 * a - c["mw_lo"] - c["mw_hi"]) / (c["mw_hi"] - c["mw_lo"])
    W = math.exp(1 - 1 / (1 - d * d))
    h, k = 1e-3, 1e-3
    for phs in (-10 * DEG, -5 * DEG, 0.0):
        mixed = (_aero(p, ao, a, 0.0, h, phs + k) - _aero(p, ao, a, 0.0, h, phs - k)
                 - _aero(p, ao, a, 0.0, -h, phs + k) + _aero(p, ao, a, 0.0, -h, phs - k)) / (4 * h * k)
        assert mixed[3] == pytest.approx(c["clp_m"] * W, rel=1e-6, abs=1e-9)
        assert mixed[5] == pytest.approx(c["cnp_m"] * W, rel=1e-6, abs=1e-9)
    # and C_l_pw itself: clp0 + clp_m W_m (phi_s - phi_m) at moderate alpha (B_p, B_as, W_s ~ 0 here)
    pw = (_aero(p, ao, a, 0.0, h, 0.0) - _aero(p, ao, a, 0.0, -h, 0.0)) / (2 * h)
    bp = math.exp(-(((a - c["clp_c"]) / c["clp_w"]) ** 2))
    bas = math.exp(-(((a - c["as_c"]) / c["as_w"]) ** 2))
    ref = c["clp0"] + bp * (c["clp_hi"] + c["clp_ph"] * (0.0 - c["phi_ref"])) + c["clp_sp"] * bas + c["clp_m"] * W * (0.0 - c["phi_m"])
    # + the roll-rate band clp_r W_m (N4(x; rho_r) - N4(x; rr_k rho_r)) of figure 3: x N4(x) is odd, so the
    # central difference at x = h picks up clp_r W_m (N4(h; rho_r) - N4(h; rr_k rho_r))
    rho_r = c["rr0"] * math.exp(c["rr_a"] * a)
    n4 = lambda x, r: x**4 / (x**4 + r**4)  # noqa: E731
    ref += c["clp_r"] * W * (n4(h, rho_r) - n4(h, c["rr_k"] * rho_r))
    assert pw[3] == pytest.approx(ref, rel=1e-8)


def rollcoupling_roll_rate(phs_deg, da_deg, **over):
    """Steady roll rate (deg/s) of fighter_rollcoupling (eq. 4.1) at the aileron da, by Newton continued
    from da = 0 in 0.5 deg steps (own method; krit's continuation in tuning.aileron_branch)."""
    m = get_model("fighter_rollcoupling")
    p = m.param_vector({"phi_s": phs_deg})
    for kk, v in over.items():
        p[m.param_index(kk)] = v

    def f5(y, q):
        return m.evaluate(y, q)

    x = np.array([10 * DEG, 0, 0, 0, 0])
    for da in np.linspace(0.0, da_deg, int(abs(da_deg) / 0.5) + 1):
        p[m.param_index("da")] = da * DEG
        for _ in range(30):  # Newton with the central-difference Jacobian
            dx = np.linalg.solve(jac(f5, x, p), -f5(x, p))
            x = x + dx
            if np.max(np.abs(dx)) < 1e-13:
                break
        assert np.max(np.abs(f5(x, p))) < 1e-10
    return x[2] / DEG


def test_stabilator_changes_the_roll_rate_under_aileron():
    # krit continuation in da (krit_cli.tuning.fighter.aileron_branch, branch crossings corrected by Newton),
    # with the roll-rate band of figure 3 removed (clp_r = 0: it makes the roll rate fold at da = -3.9 .. -7.0 deg,
    # tests/test_fig03_rollcoupling.py), so that the stabilator term alone is measured:
    # da = -15 deg, phi_s = 0: 94.895 deg/s with the stabilator term, 73.244 without (less roll damping);
    # phi_s = -10 deg: 45.257 with, 47.099 without; at phi_s = phi_m = -5 deg the term vanishes.
    band = {"clp_r": 0.0}
    off = {"clp_m": 0.0, "cnp_m": 0.0, **band}
    assert rollcoupling_roll_rate(-5.0, -15.0, **band) == pytest.approx(rollcoupling_roll_rate(-5.0, -15.0, **off), abs=1e-9)
    assert rollcoupling_roll_rate(0.0, -15.0, **band) == pytest.approx(94.895, abs=2e-3)
    assert rollcoupling_roll_rate(0.0, -15.0, **off) == pytest.approx(73.244, abs=2e-3)
    assert rollcoupling_roll_rate(-10.0, -15.0, **band) == pytest.approx(45.257, abs=2e-3)
    assert rollcoupling_roll_rate(-10.0, -15.0, **off) == pytest.approx(47.099, abs=2e-3)
