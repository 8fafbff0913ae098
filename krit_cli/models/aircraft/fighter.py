"""krit's hypothetical high-incidence fighter (Goman & Khramtsovsky 1998, section 2).

Three registered models share one numba core:

* ``fighter_open``        eq. (2.1): 8 states x = (alpha, beta, p, q, r, V, theta, phi); controls
                          (phi_s, eta, da, dr, thrust) are parameters.
* ``fighter``             eqs. (2.1)+(2.2): 13 states z = x + (phi_s, eta, da, dr, T); first-order
                          actuators with deflection and rate saturation, feedback
                          eta_cmd = eta_trim + K_beta beta - K_omega r_w b/2V, |eta| <= eta_lim.
* ``fighter_rollcoupling`` eq. (4.1): 5 states (alpha, beta, p, q, r); V constant, gravity and
                          spiral motion (theta, phi) neglected.

Equations: rigid body, constant mass, flat Earth, body-axis moment equations with Ixz
(Stevens & Lewis, *Aircraft Control and Simulation*, 2nd ed., eq. 2.5-20 coefficients c1..c9),
wind-axis force equations for V, alpha, beta (ibid. eq. 2.5-30 with thrust along the body x axis).
Density: ISA troposphere rho = 1.225 (1 - 0.0065 h / 288.15)^4.2559 at the altitude parameter
(frozen: h is not a state, the usual assumption of the 8th-order model).
Aerodynamics: eq. (2.5) with the analytic forms of ``krit_cli/data/fighter_aero.yaml``, plus the
unsteady sideslip term of eq. (2.4), C_l += C_l_betadot(alpha, |x|) x with x = beta' b/2V
(:func:`unsteady_roll`; zero at every equilibrium, it shapes the wing-rock orbit families); the
coefficients are parameters of group "aero" appended to each model's parameter vector
(``Model.extras["aero_offset"]``; the physical block starts at ``extras["phys_offset"]``).
Tuning log and the paper facts that hold: docs/aircraft.md.
Mass/inertia/geometry: the public F-16 numbers of NASA TP-1538 / Stevens & Lewis
(W = 20 500 lbf, S = 300 ft^2, b = 30 ft, cbar = 11.32 ft, Ixx = 9496, Iyy = 55 814,
Izz = 63 100, Ixz = 982 slug ft^2), converted to SI.
"""

from __future__ import annotations

import math
from importlib import resources

import yaml
from numba import njit, types

from ...numerics.core.signatures import F64_1D, RHS_SIG
from .. import register_model
from ..base import Model, Quantity, to_internal
from .rigid_body import body_rate_derivatives

_DEG = math.pi / 180.0

# ---------------------------------------------------------------------------------------------
# Aerodynamic coefficient names, in parameter-vector order (the YAML must define exactly these).
AERO_NAMES = (
    "cx0", "cx_a", "cx_a2", "cx_ph2",
    "cz_sc", "cz_ss", "cz_ph",
    "cm0", "cm_a", "cm_a2", "cm_ph", "cmq0", "cmq_a",
    "cy_b", "cy_rw", "cy_da", "cy_dr",
    "clb0", "clb_a", "clb_hi", "clb_c", "clb_w", "clb_b1", "clb_b2",
    "cnb0", "cnb_a", "cnb_hi", "cnb_c", "cnb_w", "cnb_b1", "cnb_b2",
    "cnbn1", "cnbn1_a", "bet1", "cnbn2", "cnbn2_a", "bet2", "cnbn3", "cnbn3_a", "bet3", "cnbn4", "cnbn4_a", "bet4",
    "clp0", "clp_hi", "clp_ph", "clp_c", "clp_w", "cnp0", "cnp_hi", "cnp_ph", "phi_ref",
    "clr0", "clr_a", "clr_hi", "cnr0", "cnr_a", "cnr_hi",
    "cld1", "cld1_a", "rho1", "cld2", "cld2_a", "rho2", "cld3", "cld3_a", "rho3", "cld4", "cld4_a", "rho4",
    "alpha_ref", "alpha_w",
    "cl_as", "cn_as", "as_c", "as_w",
    "cle0", "cle_a", "cle_ph", "cne0", "cne_a", "cne_ph",
    "clda0", "clda_a", "cnda0", "cnda_a", "k_da", "cldr0", "cldr_a", "cndr0", "cndr_a", "k_dr",
    "clp_sp", "cnp_sp", "cm_sp",
    "sw_lo", "sw_hi", "sw_r", "clp_sw", "cnp_sw", "cnp_sw3", "clb_sw", "cnb_sw",
    "mw_lo", "mw_hi", "clp_m", "cnp_m", "phi_m",
    "clp_r", "rr0", "rr_a", "rr_k",
    "clb_swn", "cnb_swn", "bet_sw0", "bet_sw",
    "cm_b", "mb_lo", "mb_hi", "mb_r",
    "cle_e", "pe_lo", "pe_hi",
)
N_AERO = len(AERO_NAMES)
AERO_CLD1 = AERO_NAMES.index("cld1")  # start of the unsteady block (cld1 .. rho4, alpha_ref, alpha_w)

# Physical block (same order in every model; offset differs).
PHYS = (
    Quantity("altitude", "m", "altitude of the (frozen) ISA density", 3000.0, "flight"),
    Quantity("mass", "kg", "aircraft mass (F-16 class: 20 500 lbf)", 9295.44, "mass"),
    Quantity("Ixx", "kg m^2", "roll inertia (9496 slug ft^2)", 12874.8, "mass"),
    Quantity("Iyy", "kg m^2", "pitch inertia (55 814 slug ft^2)", 75673.6, "mass"),
    Quantity("Izz", "kg m^2", "yaw inertia (63 100 slug ft^2)", 85552.1, "mass"),
    Quantity("Ixz", "kg m^2", "product of inertia (982 slug ft^2)", 1331.4, "mass"),
    Quantity("S", "m^2", "wing area (300 ft^2)", 27.87, "geometry"),
    Quantity("b", "m", "wing span (30 ft)", 9.144, "geometry"),
    Quantity("cbar", "m", "mean aerodynamic chord (11.32 ft)", 3.450, "geometry"),
    Quantity("g", "m/s^2", "gravity", 9.80665, "flight"),
    Quantity("asym_at_beta0", "-", "1: include C_l_as, C_n_as; 0: asymmetry at beta = 0 removed", 1.0, "switch"),
    Quantity("beta_asymmetry", "-", "1: C_l_beta, C_n_beta asymmetric in beta (data); 0: symmetric", 1.0, "switch"),
)
N_PHYS = len(PHYS)
# indices inside the physical block
_H, _M, _IXX, _IYY, _IZZ, _IXZ, _S, _B, _C, _G, _ASYM, _BASYM = range(N_PHYS)


def load_aero(path=None) -> tuple[Quantity, ...]:
    """The aerodynamic coefficients of ``fighter_aero.yaml`` as parameters (group "aero").

    Angles (``unit: rad``) are read in degrees and stored in radians.
    """
    if path is None:
        text = resources.files("krit_cli.data").joinpath("fighter_aero.yaml").read_text()
    else:
        with open(path) as fh:
            text = fh.read()
    data = yaml.safe_load(text)["coefficients"]
    missing = [n for n in AERO_NAMES if n not in data]
    extra = [n for n in data if n not in AERO_NAMES]
    if missing or extra:
        raise ValueError(f"fighter_aero.yaml: missing {missing}, unknown {extra}")
    out = []
    for name in AERO_NAMES:
        entry = data[name]
        unit = entry.get("unit", "-")
        out.append(Quantity(name, unit, entry.get("description", ""), float(to_internal(float(entry["value"]), unit)), "aero"))
    return tuple(out)


# ---------------------------------------------------------------------------------------------
# numba helpers


@njit(cache=True)
def isa_density(h):
    """ISA troposphere density [kg/m^3] at altitude h [m] (valid below 11 km)."""
    return 1.225 * (1.0 - 0.0065 * h / 288.15) ** 4.2559


@njit(cache=True)
def softplus(z):
    """log(1 + exp(z)) without overflow."""
    return max(z, 0.0) + math.log1p(math.exp(-abs(z)))


@njit(cache=True)
def smooth_clip(u, lo, hi, w):
    """C-infinity clip of u to [lo, hi] with corner width w (w <= 0: the hard clip).

    clip_w(u) = u - w sp((u - hi)/w) + w sp((lo - u)/w), sp = softplus; |clip_w - clip| <= w ln 2.
    """
    if w <= 0.0:
        return min(max(u, lo), hi)
    zh = (u - hi) / w
    zl = (lo - u) / w
    out = u
    # softplus(z) < 1e-16 for z < -37: skip the transcendental calls far from the corners
    if zh > -37.0:
        out -= w * softplus(zh)
    if zl > -37.0:
        out += w * softplus(zl)
    return out


@njit(cache=True)
def _bump(a, c, w):
    d = (a - c) / w
    return math.exp(-d * d)


@njit(cache=True)
def _nsat(x, rho):
    """N(x; rho) = x^2/(x^2 + rho^2): an even function of |x| rising from 0 to 1."""
    x2 = x * x
    return x2 / (x2 + rho * rho)


@njit(cache=True)
def _nsat4(x, rho):
    """N4(x; rho) = x^4/(x^4 + rho^4): a sharper even step of |x| from 0 to 1."""
    x4 = (x * x) * (x * x)
    r2 = rho * rho
    return x4 / (x4 + r2 * r2)


@njit(cache=True)
def _rate_band(x, rho, k):
    """N4(x; rho) - N4(x; k rho): 0 at x = 0, about 1 for rho << |x| << k rho, 0 again for |x| >> k rho."""
    if rho == 0.0:
        return 0.0
    return _nsat4(x, rho) - _nsat4(x, k * rho)


@njit(cache=True)
def _aero_block(p, ao):
    """The N_AERO aerodynamic coefficients p[ao:ao+N_AERO] as a tuple (order of AERO_NAMES)."""
    return (
        p[ao + 0], p[ao + 1], p[ao + 2], p[ao + 3], p[ao + 4], p[ao + 5], p[ao + 6], p[ao + 7],
        p[ao + 8], p[ao + 9], p[ao + 10], p[ao + 11], p[ao + 12], p[ao + 13], p[ao + 14], p[ao + 15],
        p[ao + 16], p[ao + 17], p[ao + 18], p[ao + 19], p[ao + 20], p[ao + 21], p[ao + 22], p[ao + 23],
        p[ao + 24], p[ao + 25], p[ao + 26], p[ao + 27], p[ao + 28], p[ao + 29], p[ao + 30], p[ao + 31],
        p[ao + 32], p[ao + 33], p[ao + 34], p[ao + 35], p[ao + 36], p[ao + 37], p[ao + 38], p[ao + 39],
        p[ao + 40], p[ao + 41], p[ao + 42], p[ao + 43], p[ao + 44], p[ao + 45], p[ao + 46], p[ao + 47],
        p[ao + 48], p[ao + 49], p[ao + 50], p[ao + 51], p[ao + 52], p[ao + 53], p[ao + 54], p[ao + 55],
        p[ao + 56], p[ao + 57], p[ao + 58], p[ao + 59], p[ao + 60], p[ao + 61], p[ao + 62], p[ao + 63],
        p[ao + 64], p[ao + 65], p[ao + 66], p[ao + 67], p[ao + 68], p[ao + 69], p[ao + 70], p[ao + 71],
        p[ao + 72], p[ao + 73], p[ao + 74], p[ao + 75], p[ao + 76], p[ao + 77], p[ao + 78], p[ao + 79],
        p[ao + 80], p[ao + 81], p[ao + 82], p[ao + 83], p[ao + 84], p[ao + 85], p[ao + 86], p[ao + 87],
        p[ao + 88], p[ao + 89], p[ao + 90], p[ao + 91], p[ao + 92], p[ao + 93], p[ao + 94], p[ao + 95],
        p[ao + 96], p[ao + 97], p[ao + 98], p[ao + 99], p[ao + 100], p[ao + 101], p[ao + 102], p[ao + 103],
        p[ao + 104], p[ao + 105], p[ao + 106], p[ao + 107], p[ao + 108], p[ao + 109], p[ao + 110], p[ao + 111],
        p[ao + 112], p[ao + 113], p[ao + 114], p[ao + 115], p[ao + 116], p[ao + 117], p[ao + 118], p[ao + 119],
        p[ao + 120], p[ao + 121], p[ao + 122],
    )


@njit(cache=True)
def _window(a, lo, hi):
    """Compact C-infinity bump exp(1 - 1/(1 - d^2)) for |d| < 1, d = (2a - lo - hi)/(hi - lo);
    exactly 0 outside (lo, hi), 1 at the centre (the standard mollifier)."""
    d = (2.0 * a - lo - hi) / (hi - lo)
    d2 = d * d
    if d2 >= 1.0:
        return 0.0
    return math.exp(1.0 - 1.0 / (1.0 - d2))


@njit(cache=True)
def _smooth_step(t):
    """C-infinity step: 0 for t <= 0, 1 for t >= 1, e(t)/(e(t) + e(1 - t)) between, e(t) = exp(-1/t)."""
    if t <= 0.0:
        return 0.0
    if t >= 1.0:
        return 1.0
    e0 = math.exp(-1.0 / t)
    e1 = math.exp(-1.0 / (1.0 - t))
    return e0 / (e0 + e1)


@njit(cache=True)
def _plateau(a, lo, hi, ramp):
    """C-infinity plateau: exactly 0 outside (lo, hi), exactly 1 on [lo + ramp, hi - ramp]."""
    return _smooth_step((a - lo) / ramp) * _smooth_step((hi - a) / ramp)


@njit(cache=True)
def aero_coefficients(alpha, beta, pwb, qb, rwb, phs, eta, da, dr, p, ao, asym, basym):
    """Eq. (2.5): returns (C_X, C_Y, C_Z, C_l, C_m, C_n).

    pwb = p_w b/2V, qb = q cbar/2V (body pitch rate), rwb = r_w b/2V; ``p[ao:]`` the aero block;
    ``asym`` multiplies C_l_as, C_n_as; ``basym`` the beta-asymmetric terms of C_l_beta, C_n_beta.
    """
    a = alpha
    sa = math.sin(a)
    ca = math.cos(a)
    (cx0, cx_a, cx_a2, cx_ph2, cz_sc, cz_ss, cz_ph, cm0, cm_a, cm_a2, cm_ph, cmq0, cmq_a,
     cy_b, cy_rw, cy_da, cy_dr,
     clb0, clb_a, clb_hi, clb_c, clb_w, clb_b1, clb_b2,
     cnb0, cnb_a, cnb_hi, cnb_c, cnb_w, cnb_b1, cnb_b2,
     cnbn1, cnbn1_a, bet1, cnbn2, cnbn2_a, bet2, cnbn3, cnbn3_a, bet3, cnbn4, cnbn4_a, bet4,
     clp0, clp_hi, clp_ph, clp_c, clp_w, cnp0, cnp_hi, cnp_ph, phi_ref,
     clr0, clr_a, clr_hi, cnr0, cnr_a, cnr_hi,
     cld1, cld1_a, rho1, cld2, cld2_a, rho2, cld3, cld3_a, rho3, cld4, cld4_a, rho4,
     alpha_ref, alpha_w,
     cl_as, cn_as, as_c, as_w,
     cle0, cle_a, cle_ph, cne0, cne_a, cne_ph,
     clda0, clda_a, cnda0, cnda_a, k_da, cldr0, cldr_a, cndr0, cndr_a, k_dr,
     clp_sp, cnp_sp, cm_sp,
     sw_lo, sw_hi, sw_r, clp_sw, cnp_sw, cnp_sw3, clb_sw, cnb_sw,
     mw_lo, mw_hi, clp_m, cnp_m, phi_m,
     clp_r, rr0, rr_a, rr_k,
     clb_swn, cnb_swn, bet_sw0, bet_sw,
     cm_b, mb_lo, mb_hi, mb_r,
     cle_e, pe_lo, pe_hi) = _aero_block(p, ao)

    # longitudinal
    cx = cx0 + cx_a * a + cx_a2 * a * a + cx_ph2 * phs * phs
    cz = -(cz_sc * sa * ca + cz_ss * sa * sa) + cz_ph * phs
    bsp = _bump(a, as_c, as_w)  # spin region (same bump as the asymmetry, not switched)
    # flat-spin region: plateau W_s, exactly zero outside (sw_lo, sw_hi), exactly one between the ramps
    wsp = _plateau(a, sw_lo, sw_hi, sw_r)
    cm = cm0 + cm_a * a + cm_a2 * a * a + cm_ph * phs + cm_sp * bsp + (cmq0 + cmq_a * a) * qb
    if cm_b != 0.0:  # pitch-up plateau below the white spins (figure 4a lower black spin)
        cm += cm_b * _plateau(a, mb_lo, mb_hi, mb_r)

    # controls with power loss at large deflection
    fa = 1.0 - k_da * da * da
    fr = 1.0 - k_dr * dr * dr
    cy = cy_b * beta + cy_rw * rwb + cy_da * fa * da + cy_dr * fr * dr

    # static lateral, nonlinear and asymmetric in beta
    bl = _bump(a, clb_c, clb_w)
    tstep = math.tanh((a - alpha_ref) / alpha_w)
    clbeta = clb0 + clb_a * a + bl * (clb_hi + basym * clb_b1 * beta + clb_b2 * beta * beta)
    bn = _bump(a, cnb_c, cnb_w)
    cnbeta = (cnb0 + cnb_a * a + bn * (cnb_hi + basym * cnb_b1 * beta + cnb_b2 * beta * beta)
              + (cnbn1 + cnbn1_a * tstep) * _nsat(beta, bet1) + (cnbn2 + cnbn2_a * tstep) * _nsat4(beta, bet2)
              + (cnbn3 + cnbn3_a * tstep) * _nsat4(beta, bet3) + (cnbn4 + cnbn4_a * tstep) * _nsat4(beta, bet4))
    # spin region: the static lateral derivatives blend into clb_sw, cnb_sw
    # (nonlinear in beta there: exactly linear for |beta| <= bet_sw0, changed by clb_swn, cnb_swn for
    # |beta| >= bet_sw0 + bet_sw, C-infinity step between)
    if wsp != 0.0:
        nsw = _smooth_step((abs(beta) - bet_sw0) / bet_sw)
        clbeta = (1.0 - wsp) * clbeta + wsp * (clb_sw + clb_swn * nsw)
        cnbeta = (1.0 - wsp) * cnbeta + wsp * (cnb_sw + cnb_swn * nsw)

    # rotary (coning) derivatives, depending on the mean stabilator (moderate-alpha window wm,
    # exactly zero outside (mw_lo, mw_hi)) and, in the spin window, on |p_w b/2V| (rotary balance)
    bp = _bump(a, clp_c, clp_w)
    wmw = _window(a, mw_lo, mw_hi)
    wm = wmw * (phs - phi_m)
    # (in the spin region the rotary-balance values clp_sw, cnp_sw + cnp_sw3 pwb^2 are blended in with W_s)
    clpw = ((1.0 - wsp) * (clp0 + bp * (clp_hi + clp_ph * (phs - phi_ref)) + clp_sp * bsp) + wsp * clp_sw
            + clp_m * wm + clp_r * wmw * _rate_band(pwb, rr0 * math.exp(rr_a * a), rr_k))
    cnpw = ((1.0 - wsp) * (cnp0 + bp * (cnp_hi + cnp_ph * (phs - phi_ref)) + cnp_sp * bsp)
            + wsp * (cnp_sw + cnp_sw3 * pwb * pwb) + cnp_m * wm)

    # wind-body yaw-rate derivatives, nonlinear in |r_w|
    clrw = clr0 + clr_a * a + clr_hi * bp
    cnrw = cnr0 + cnr_a * a + cnr_hi * bp

    bas = asym * _bump(a, as_c, as_w)
    cleta = cle0 + cle_a * a + cle_ph * phs
    if cle_e != 0.0:  # roll power of the differential stabilator near phi_s = -20.9 deg (figure 9a)
        cleta += cle_e * _window(phs, pe_lo, pe_hi)
    cneta = cne0 + cne_a * a + cne_ph * phs

    cl = (cl_as * bas + clbeta * beta + (clda0 + clda_a * a) * fa * da + (cldr0 + cldr_a * a) * fr * dr
              + cleta * eta + clpw * pwb + clrw * rwb)
    cn = (cn_as * bas + cnbeta * beta + (cnda0 + cnda_a * a) * fa * da + (cndr0 + cndr_a * a) * fr * dr
              + cneta * eta + cnpw * pwb + cnrw * rwb)
    return cx, cy, cz, cl, cm, cn


@njit(cache=True)
def unsteady_roll(alpha, bdb, p, ao):
    """Unsteady sideslip term of eq. (2.4): C_l += C_l_betadot(alpha, |x|) x, x = beta' b/2V, with
    C_l_betadot = (cld1 + cld1_a T) N(x; rho1) + sum_k=2..4 (cld_k + cld_k_a T) N4(x; rho_k),
    T = tanh((alpha - alpha_ref)/alpha_w). It vanishes (with its first derivatives) at every
    equilibrium and shapes the amplitudes of the closed orbits (section 2(a) of the paper)."""
    k = ao + AERO_CLD1
    c1, c1a, r1, c2, c2a, r2 = p[k], p[k + 1], p[k + 2], p[k + 3], p[k + 4], p[k + 5]
    c3, c3a, r3, c4, c4a, r4 = p[k + 6], p[k + 7], p[k + 8], p[k + 9], p[k + 10], p[k + 11]
    t = math.tanh((alpha - p[k + 12]) / p[k + 13])
    cd = ((c1 + c1a * t) * _nsat(bdb, r1) + (c2 + c2a * t) * _nsat4(bdb, r2)
          + (c3 + c3a * t) * _nsat4(bdb, r3) + (c4 + c4a * t) * _nsat4(bdb, r4))
    return cd * bdb


@njit(cache=True)
def wind_body_rates(alpha, beta, P, Q, R):
    """Section 2(a): p_w = (p cos a + r sin a) cos b + q sin b, q_w = -(p cos a + r sin a) sin b + q cos b,
    r_w = r cos a - p sin a (angular velocity in wind-body axes)."""
    sa, ca = math.sin(alpha), math.cos(alpha)
    sb, cb = math.sin(beta), math.cos(beta)
    pc = P * ca + R * sa
    return pc * cb + Q * sb, -pc * sb + Q * cb, R * ca - P * sa


@njit(cache=True)
def rigid_body(alpha, beta, P, Q, R, V, theta, phi, phs, eta, da, dr, thrust, p, po, ao, gravity):
    """Eq. (2.1): returns (alpha', beta', p', q', r', V', theta', phi').

    ``gravity`` = 0 drops the weight (the fifth-order model (4.1) then ignores the last three).
    """
    h = p[po + _H]
    m = p[po + _M]
    ixx, iyy, izz, ixz = p[po + _IXX], p[po + _IYY], p[po + _IZZ], p[po + _IXZ]
    S, b, cbar, g = p[po + _S], p[po + _B], p[po + _C], p[po + _G] * gravity
    asym, basym = p[po + _ASYM], p[po + _BASYM]

    sa, ca = math.sin(alpha), math.cos(alpha)
    sb, cb = math.sin(beta), math.cos(beta)
    pc = P * ca + R * sa
    pw, qw, rw = wind_body_rates(alpha, beta, P, Q, R)
    inv2v = 1.0 / (2.0 * V)
    c = aero_coefficients(alpha, beta, pw * b * inv2v, Q * cbar * inv2v, rw * b * inv2v, phs, eta, da, dr,
                          p, ao, asym, basym)
    qbar = 0.5 * isa_density(h) * V * V
    qs = qbar * S
    # specific forces (aero + thrust), body axes
    ax = (qs * c[0] + thrust) / m
    ay = qs * c[1] / m
    az = qs * c[2] / m
    # gravity, body axes
    st, ct = math.sin(theta), math.cos(theta)
    sp, cp = math.sin(phi), math.cos(phi)
    gx = -g * st
    gy = g * sp * ct
    gz = g * cp * ct
    fx = ax + gx
    fy = ay + gy
    fz = az + gz
    dV = fx * ca * cb + fy * sb + fz * sa * cb
    dalpha = Q - pc * sb / cb + (fz * ca - fx * sa) / (V * cb)
    dbeta = -rw + (-fx * ca * sb + fy * cb - fz * sa * sb) / V
    # moments, body axes (Stevens & Lewis c1..c9)
    L = qs * b * (c[3] + unsteady_roll(alpha, dbeta * b * inv2v, p, ao))
    M = qs * cbar * c[4]
    N = qs * b * c[5]
    dp, dq, dr_ = body_rate_derivatives(P, Q, R, L, M, N, ixx, iyy, izz, ixz, 0.0)
    # Euler-angle kinematics
    dtheta = Q * cp - R * sp
    dphi = P + (st / ct) * (Q * sp + R * cp)
    return dalpha, dbeta, dp, dq, dr_, dV, dtheta, dphi


# ---------------------------------------------------------------------------------------------
# fighter_open: 8 states, controls as parameters
OPEN_CONTROLS = (
    Quantity("phi_s", "rad", "mean stabilator deflection", -20.0 * _DEG, "control"),
    Quantity("eta", "rad", "differential stabilator deflection", 0.0, "control"),
    Quantity("da", "rad", "aileron deflection", 0.0, "control"),
    Quantity("dr", "rad", "rudder deflection", 0.0, "control"),
    Quantity("thrust", "N", "thrust along the body x axis", 40000.0, "control"),
)
OPEN_PO = len(OPEN_CONTROLS)
OPEN_AO = OPEN_PO + N_PHYS


@njit(RHS_SIG, cache=True)
def fighter_open_rhs(x, p, out):
    """Eq. (2.1) with the controls p[0:5] = (phi_s, eta, da, dr, thrust)."""
    d = rigid_body(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], p[0], p[1], p[2], p[3], p[4],
                   p, OPEN_PO, OPEN_AO, 1.0)
    for i in range(8):
        out[i] = d[i]


# ---------------------------------------------------------------------------------------------
# fighter: 13 states, actuators + feedback law (eq. 2.2)
CLOSED_PARAMS = (
    Quantity("phi_s_cmd", "rad", "mean stabilator command (stick)", -20.0 * _DEG, "control"),
    Quantity("eta_cmd", "rad", "differential stabilator trim command", 0.0, "control"),
    Quantity("da_cmd", "rad", "aileron command (stick)", 0.0, "control"),
    Quantity("dr_cmd", "rad", "rudder command (pedals)", 0.0, "control"),
    Quantity("thrust_cmd", "N", "thrust command (throttle)", 40000.0, "control"),
    Quantity("K_beta", "-", "sideslip feedback gain: eta += K_beta beta", 0.0, "gain"),
    Quantity("K_omega", "-", "yaw-rate feedback gain: eta -= K_omega r_w b/2V", 0.0, "gain"),
    Quantity("phi_s_lim", "rad", "mean stabilator deflection limit |phi_s|", 35.0 * _DEG, "gain"),
    Quantity("eta_lim", "rad", "differential stabilator limit |eta|", 5.0 * _DEG, "gain"),
    Quantity("da_lim", "rad", "aileron limit |da|", 21.5 * _DEG, "gain"),
    Quantity("dr_lim", "rad", "rudder limit |dr|", 30.0 * _DEG, "gain"),
    Quantity("thrust_max", "N", "maximum thrust (thrust in [0, thrust_max])", 120000.0, "gain"),
    Quantity("phi_s_rate", "rad/s", "mean stabilator rate limit", 60.0 * _DEG, "gain"),
    Quantity("eta_rate", "rad/s", "differential stabilator rate limit", 60.0 * _DEG, "gain"),
    Quantity("da_rate", "rad/s", "aileron rate limit", 80.0 * _DEG, "gain"),
    Quantity("dr_rate", "rad/s", "rudder rate limit", 120.0 * _DEG, "gain"),
    Quantity("tau_s", "s", "stabilator actuator time constant (both phi_s and eta)", 1.0 / 20.2, "gain"),
    Quantity("tau_a", "s", "aileron actuator time constant", 1.0 / 20.2, "gain"),
    Quantity("tau_r", "s", "rudder actuator time constant", 1.0 / 20.2, "gain"),
    Quantity("tau_T", "s", "engine time constant", 1.0, "gain"),
    Quantity("sat_width", "-", "smoothing width of all saturations, as a fraction of the limit (0: hard)", 0.02, "gain"),
)
(_PCMD, _ECMD, _ACMD, _RCMD, _TCMD, _KB, _KW, _LS, _LE, _LA, _LR, _TMAX,
 _RS, _RE, _RA, _RR, _TAUS, _TAUA, _TAUR, _TAUT, _SW) = range(len(CLOSED_PARAMS))
CLOSED_PO = len(CLOSED_PARAMS)
CLOSED_AO = CLOSED_PO + N_PHYS


@njit(cache=True)
def _actuator(cmd, pos, lim, rate, tau, w):
    """Eq. (2.2) channel: pos' = sat_rate((sat_lim(cmd) - pos)/tau), smooth saturations of width w*limit."""
    target = smooth_clip(cmd, -lim, lim, w * lim)
    return smooth_clip((target - pos) / tau, -rate, rate, w * rate)


@njit(cache=True)
def eta_command(beta, rwb, p):
    """Feedback law of section 6: eta_cmd + K_beta beta - K_omega r_w b/2V (before the limit)."""
    return p[_ECMD] + p[_KB] * beta - p[_KW] * rwb


@njit(RHS_SIG, cache=True)
def fighter_rhs(x, p, out):
    """Eqs. (2.1)+(2.2): x = (alpha, beta, p, q, r, V, theta, phi, phi_s, eta, da, dr, T)."""
    d = rigid_body(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8], x[9], x[10], x[11], x[12],
                   p, CLOSED_PO, CLOSED_AO, 1.0)
    for i in range(8):
        out[i] = d[i]
    w = p[_SW]
    rwb = (x[4] * math.cos(x[0]) - x[2] * math.sin(x[0])) * p[CLOSED_PO + _B] / (2.0 * x[5])
    out[8] = _actuator(p[_PCMD], x[8], p[_LS], p[_RS], p[_TAUS], w)
    out[9] = _actuator(eta_command(x[1], rwb, p), x[9], p[_LE], p[_RE], p[_TAUS], w)
    out[10] = _actuator(p[_ACMD], x[10], p[_LA], p[_RA], p[_TAUA], w)
    out[11] = _actuator(p[_RCMD], x[11], p[_LR], p[_RR], p[_TAUR], w)
    tmax = p[_TMAX]
    out[12] = (smooth_clip(p[_TCMD], 0.0, tmax, w * 0.5 * tmax) - x[12]) / p[_TAUT]


FIGHTER_LIMITS = (
    Quantity("phi_s_cmd-", "rad", "mean stabilator at its lower limit: phi_s_cmd + phi_s_lim"),
    Quantity("phi_s_cmd+", "rad", "mean stabilator at its upper limit: phi_s_lim - phi_s_cmd"),
    Quantity("eta-", "rad", "differential stabilator at -eta_lim: eta command + eta_lim"),
    Quantity("eta+", "rad", "differential stabilator at +eta_lim: eta_lim - eta command"),
    Quantity("da-", "rad", "aileron at -da_lim: da_cmd + da_lim"),
    Quantity("da+", "rad", "aileron at +da_lim: da_lim - da_cmd"),
    Quantity("dr-", "rad", "rudder at -dr_lim: dr_cmd + dr_lim"),
    Quantity("dr+", "rad", "rudder at +dr_lim: dr_lim - dr_cmd"),
    Quantity("thrust-", "N", "thrust command at idle: thrust_cmd"),
    Quantity("thrust+", "N", "thrust command at maximum: thrust_max - thrust_cmd"),
)


@njit(RHS_SIG, cache=True)
def fighter_limit_margins(x, p, out):
    """Margins of the deflection limits of eq. (2.2) (positive inside; see FIGHTER_LIMITS), on the
    commands before saturation: a zero is where a surface reaches its limit (a 'sharp' fold)."""
    rwb = (x[4] * math.cos(x[0]) - x[2] * math.sin(x[0])) * p[CLOSED_PO + _B] / (2.0 * x[5])
    cmds = (p[_PCMD], eta_command(x[1], rwb, p), p[_ACMD], p[_RCMD])
    lims = (p[_LS], p[_LE], p[_LA], p[_LR])
    for i in range(4):
        out[2 * i] = cmds[i] + lims[i]
        out[2 * i + 1] = lims[i] - cmds[i]
    out[8] = p[_TCMD]
    out[9] = p[_TMAX] - p[_TCMD]


# ---------------------------------------------------------------------------------------------
# fighter_rollcoupling: fifth-order model (4.1)
RC_PARAMS = (
    Quantity("phi_s", "rad", "mean stabilator deflection", -5.0 * _DEG, "control"),
    Quantity("eta", "rad", "differential stabilator deflection", 0.0, "control"),
    Quantity("da", "rad", "aileron deflection", 0.0, "control"),
    Quantity("dr", "rad", "rudder deflection", 0.0, "control"),
    Quantity("V", "m/s", "constant airspeed", 200.0, "flight"),
)
RC_PO = len(RC_PARAMS)
RC_AO = RC_PO + N_PHYS


@njit(RHS_SIG, cache=True)
def fighter_rollcoupling_rhs(x, p, out):
    """Eq. (4.1): (alpha, beta, p, q, r)' at constant V, no gravity, no thrust, no spiral motion."""
    d = rigid_body(x[0], x[1], x[2], x[3], x[4], p[4], 0.0, 0.0, p[0], p[1], p[2], p[3], 0.0,
                   p, RC_PO, RC_AO, 0.0)
    for i in range(5):
        out[i] = d[i]


# Python-callable coefficient evaluation (explicit signature so that it is cached).
@njit(types.void(F64_1D, F64_1D, F64_1D, types.int64, F64_1D), cache=True)
def aero_coefficients_entry(state, controls, p, ao, out):
    """Eq. (2.5) at state = (alpha, beta, p_w b/2V, q cbar/2V, r_w b/2V, asym, basym),
    controls = (phi_s, eta, da, dr), aero block p[ao:]; out = (C_X, C_Y, C_Z, C_l, C_m, C_n)
    (without the unsteady term :func:`unsteady_roll`, i.e. at beta' = 0, as in figure 1)."""
    c = aero_coefficients(state[0], state[1], state[2], state[3], state[4], controls[0], controls[1],
                          controls[2], controls[3], p, ao, state[5], state[6])
    for i in range(6):
        out[i] = c[i]


# Named model outputs for ``sweep`` studies (Model.extras["outputs"], contract in runners/sweep.py):
# the coefficients of eq. (2.5) at beta' = 0 (no unsteady term, as in figure 1) as functions of the
# non-dimensional inputs below and the controls (parameters, or actuator states in the closed loop).
_ASYM_I = [q.name for q in PHYS].index("asym_at_beta0")
_BASYM_I = [q.name for q in PHYS].index("beta_asymmetry")
COEFFICIENT_NAMES = ("C_X", "C_Y", "C_Z", "C_l", "C_m", "C_n")
COEFFICIENT_INPUTS = (
    Quantity("alpha", "rad", "angle of attack", 25.0 * _DEG),
    Quantity("beta", "rad", "sideslip", 0.0),
    Quantity("pw_hat", "-", "non-dimensional wind-body roll rate p_w b/2V", 0.0),
    Quantity("q_hat", "-", "non-dimensional pitch rate q cbar/2V", 0.0),
    Quantity("rw_hat", "-", "non-dimensional wind-body yaw rate r_w b/2V", 0.0),
)


@njit(RHS_SIG, cache=True)
def fighter_open_coefficients(u, p, out):
    """Eq. (2.5), fighter_open: u = (alpha, beta, pw_hat, q_hat, rw_hat), controls p[0:4]."""
    c = aero_coefficients(u[0], u[1], u[2], u[3], u[4], p[0], p[1], p[2], p[3], p, OPEN_AO,
                          p[OPEN_PO + _ASYM_I], p[OPEN_PO + _BASYM_I])
    for i in range(6):
        out[i] = c[i]


@njit(RHS_SIG, cache=True)
def fighter_closed_coefficients(u, p, out):
    """Eq. (2.5), fighter: u = (alpha, beta, pw_hat, q_hat, rw_hat, phi_s, eta, da, dr) (actuator states)."""
    c = aero_coefficients(u[0], u[1], u[2], u[3], u[4], u[5], u[6], u[7], u[8], p, CLOSED_AO,
                          p[CLOSED_PO + _ASYM_I], p[CLOSED_PO + _BASYM_I])
    for i in range(6):
        out[i] = c[i]


@njit(RHS_SIG, cache=True)
def fighter_rc_coefficients(u, p, out):
    """Eq. (2.5), fighter_rollcoupling: u = (alpha, beta, pw_hat, q_hat, rw_hat), controls p[0:4]."""
    c = aero_coefficients(u[0], u[1], u[2], u[3], u[4], p[0], p[1], p[2], p[3], p, RC_AO,
                          p[RC_PO + _ASYM_I], p[RC_PO + _BASYM_I])
    for i in range(6):
        out[i] = c[i]


def _coefficient_outputs(function, inputs=COEFFICIENT_INPUTS) -> dict:
    return {"names": COEFFICIENT_NAMES, "units": ("-",) * 6, "function": function, "inputs": inputs}


# ---------------------------------------------------------------------------------------------
STATES8 = (
    Quantity("alpha", "rad", "angle of attack", 25.0 * _DEG),
    Quantity("beta", "rad", "sideslip", 0.0),
    Quantity("p", "rad/s", "body roll rate", 0.0),
    Quantity("q", "rad/s", "body pitch rate", 0.0),
    Quantity("r", "rad/s", "body yaw rate", 0.0),
    Quantity("V", "m/s", "airspeed", 80.0),
    Quantity("theta", "rad", "pitch angle", 10.0 * _DEG),
    Quantity("phi", "rad", "bank angle", 0.0),
)
ACTUATOR_STATES = (
    Quantity("phi_s", "rad", "mean stabilator deflection", -20.0 * _DEG),
    Quantity("eta", "rad", "differential stabilator deflection", 0.0),
    Quantity("da", "rad", "aileron deflection", 0.0),
    Quantity("dr", "rad", "rudder deflection", 0.0),
    Quantity("T", "N", "thrust", 40000.0),
)
_REFS = (
    "M. G. Goman, A. V. Khramtsovsky, Phil. Trans. R. Soc. Lond. A 356 (1998) 2277-2295, section 2",
    "B. L. Stevens, F. L. Lewis, Aircraft Control and Simulation (Wiley), chapter 2 (equations of motion)",
    "L. T. Nguyen et al., NASA TP-1538 (1979): F-16 mass and geometry",
)


@register_model("fighter_open")
def fighter_open() -> Model:
    return Model(
        name="fighter_open",
        description="Hypothetical high-incidence fighter, open loop, eq. (2.1): 8 states, controls as parameters.",
        states=STATES8,
        parameters=OPEN_CONTROLS + PHYS + load_aero(),
        rhs=fighter_open_rhs,
        references=_REFS,
        extras={"aero_offset": OPEN_AO, "phys_offset": OPEN_PO,
                "outputs": _coefficient_outputs(fighter_open_coefficients)},
    )


@register_model("fighter")
def fighter() -> Model:
    return Model(
        name="fighter",
        description=(
            "Hypothetical high-incidence fighter, closed loop, eqs. (2.1)+(2.2): 13 states with actuators "
            "(limits, rate saturation) and eta = K_beta beta - K_omega r_w b/2V, |eta| <= eta_lim."
        ),
        states=STATES8 + ACTUATOR_STATES,
        parameters=CLOSED_PARAMS + PHYS + load_aero(),
        rhs=fighter_rhs,
        references=_REFS,
        extras={"aero_offset": CLOSED_AO, "phys_offset": CLOSED_PO,
                "outputs": _coefficient_outputs(fighter_closed_coefficients,
                                                COEFFICIENT_INPUTS + ACTUATOR_STATES[:4])},
        limits=FIGHTER_LIMITS,
        limit_margins=fighter_limit_margins,
    )


@register_model("fighter_rollcoupling")
def fighter_rollcoupling() -> Model:
    states = tuple(s for s in STATES8[:5])
    return Model(
        name="fighter_rollcoupling",
        description=(
            "Fifth-order roll-coupling reduction, eq. (4.1): states alpha, beta, p, q, r; V constant, "
            "gravity and spiral motion neglected; controls as parameters."
        ),
        states=states,
        parameters=RC_PARAMS + PHYS + load_aero(),
        rhs=fighter_rollcoupling_rhs,
        references=_REFS + ("M. G. Goman et al., Prog. Aerospace Sci. 33 (1997) 539-586",),
        extras={"aero_offset": RC_AO, "phys_offset": RC_PO,
                "outputs": _coefficient_outputs(fighter_rc_coefficients)},
    )
