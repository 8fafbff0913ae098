"""Evaluation of stored orbit profiles: a point at a time, and the extrema of each state over an orbit."""

import math
import numpy as np
from numba import njit, types

from ...core.signatures import F64_1D, F64_2D
from .common import F64_3D
from .tables import node_times


@njit(cache=True)
def _eval_point(mesh, U, m, t, a):
    """Component a of the collocation polynomial at normalized time t (no allocation)."""
    N = mesh.shape[0] - 1
    t = t - math.floor(t)
    lo = 0
    hi = N - 1
    while lo < hi:  # bisection for the interval containing t
        mid = (lo + hi + 1) // 2
        if mesh[mid] <= t:
            lo = mid
        else:
            hi = mid - 1
    j = lo
    h = mesh[j + 1] - mesh[j]
    s = (t - mesh[j]) / h
    v = 0.0
    for i in range(m + 1):
        li = 1.0
        for q in range(m + 1):
            if q != i:
                li *= (s * m - q) / (i - q)
        v += li * U[j * m + i, a]
    return v


@njit(cache=True)
def _eval_near(mesh, U, m, t, a, j0, lw):
    """:func:`_eval_point` with the interval searched from ``j0`` (a neighbour of t) and the
    Lagrange weights lw[i] = 1 / prod_{q != i} (i - q) precomputed."""
    N = mesh.shape[0] - 1
    t = t - math.floor(t)
    j = min(max(j0, 0), N - 1)
    while j > 0 and t < mesh[j]:
        j -= 1
    while j < N - 1 and t > mesh[j + 1]:
        j += 1
    sm = (t - mesh[j]) / (mesh[j + 1] - mesh[j]) * m
    v = 0.0
    for i in range(m + 1):
        li = lw[i]
        for q in range(m + 1):
            if q != i:
                li *= sm - q
        v += li * U[j * m + i, a]
    return v


@njit(types.void(F64_1D, F64_2D, types.int64, F64_1D, F64_1D), cache=True)
def profile_extrema(mesh, U, m, lo, hi):
    """Min and max over one period of each component of the collocation polynomial: the
    extreme node, refined by golden-section search over its two neighbouring node gaps."""
    n = U.shape[1]
    tn = node_times(mesh, m)
    nn = tn.shape[0] - 1
    gr = 0.5 * (math.sqrt(5.0) - 1.0)
    lw = np.empty(m + 1)
    for i in range(m + 1):
        d = 1.0
        for q in range(m + 1):
            if q != i:
                d *= i - q
        lw[i] = 1.0 / d
    for a in range(n):
        for sgn in (-1.0, 1.0):
            best = -np.inf
            qb = 0
            for q in range(nn):
                v = sgn * U[q, a]
                if v > best:
                    best = v
                    qb = q
            x0 = tn[qb - 1] - 1.0 if qb == 0 else tn[qb - 1]
            x1 = tn[qb + 1]
            j0 = qb // m
            c = x1 - gr * (x1 - x0)
            d = x0 + gr * (x1 - x0)
            fc = sgn * _eval_near(mesh, U, m, c, a, j0, lw)
            fd = sgn * _eval_near(mesh, U, m, d, a, j0, lw)
            for _ in range(24):  # bracket 0.618^24 ~ 1e-5 of two node gaps: value error ~1e-13 relative
                if fc > fd:
                    x1 = d
                    d = c
                    fd = fc
                    c = x1 - gr * (x1 - x0)
                    fc = sgn * _eval_near(mesh, U, m, c, a, j0, lw)
                else:
                    x0 = c
                    c = d
                    fc = fd
                    d = x0 + gr * (x1 - x0)
                    fd = sgn * _eval_near(mesh, U, m, d, a, j0, lw)
            best = max(best, fc, fd)
            if sgn > 0.0:
                hi[a] = best
            else:
                lo[a] = -best


@njit(types.void(F64_2D, F64_3D, types.int64, types.int64, F64_2D, F64_2D, F64_2D), cache=True)
def branch_profiles(o_mesh, o_U, m, npts, lo, hi, times):
    """Per stored orbit: extrema of every component (:func:`profile_extrema`) and the
    normalized node times."""
    for i in range(npts):
        profile_extrema(o_mesh[i], o_U[i], m, lo[i], hi[i])
        times[i, :] = node_times(o_mesh[i], m)
