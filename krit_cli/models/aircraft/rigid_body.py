"""Rigid-body rotational dynamics shared by the aircraft models (no model is registered here).

Body-axis moment equations with the product of inertia Ixz (x-z plane of symmetry) and an
engine angular momentum h_x along body x, in the c1..c9 form of Stevens & Lewis, *Aircraft
Control and Simulation*, 2nd ed., eq. (2.5-20) and Table 2.4-1.
"""

from numba import njit

from ...numerics.core import jitcache  # noqa: F401  (tree-stamped numba cache)


@njit(cache=True)
def body_rate_derivatives(P, Q, R, L, M, N, ixx, iyy, izz, ixz, hx):
    """(p', q', r') for body rates (P, Q, R), moments (L, M, N) and engine momentum hx."""
    gam = ixx * izz - ixz * ixz
    c1 = ((iyy - izz) * izz - ixz * ixz) / gam
    c2 = (ixx - iyy + izz) * ixz / gam
    c3 = izz / gam
    c4 = ixz / gam
    c5 = (izz - ixx) / iyy
    c6 = ixz / iyy
    c7 = 1.0 / iyy
    c8 = (ixx * (ixx - iyy) + ixz * ixz) / gam
    c9 = ixx / gam
    dp = (c1 * R + c2 * P) * Q + c3 * L + c4 * (N + Q * hx)
    dq = c5 * P * R - c6 * (P * P - R * R) + c7 * (M - R * hx)
    dr = (c8 * P - c2 * R) * Q + c4 * L + c9 * (N + Q * hx)
    return dp, dq, dr
