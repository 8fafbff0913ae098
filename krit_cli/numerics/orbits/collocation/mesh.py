"""Mesh adaptation: equidistribution of |x^(m+1)|^(1/(m+1)) estimated from the jumps of the piecewise-constant
x^(m) (Russell & Christiansen, SIAM J. Numer. Anal. 15, 1978), and the interpolation of a profile onto a new mesh."""

import math
import numpy as np
from numba import njit

from .tables import _lagrange_into, node_times


@njit(cache=True)
def interpolate_profile(mesh, U, m, t_new, out):
    """Evaluate the collocation polynomial (mesh, U) at the normalized times ``t_new``."""
    N = mesh.shape[0] - 1
    n = U.shape[1]
    lv = np.empty(m + 1)
    j = 0
    for q in range(t_new.shape[0]):
        t = t_new[q]
        t = t - math.floor(t) if (t < 0.0 or t > 1.0) else t
        if t < mesh[j]:
            j = 0
        while j < N - 1 and t > mesh[j + 1]:
            j += 1
        h = mesh[j + 1] - mesh[j]
        _lagrange_into((t - mesh[j]) / h, m, lv)
        for a in range(n):
            v = 0.0
            for i in range(m + 1):
                v += lv[i] * U[j * m + i, a]
            out[q, a] = v


@njit(cache=True)
def adapted_mesh(mesh, U, cm):
    """New mesh (same N) equidistributing |x^(m+1)|^(1/(m+1)) (Russell & Christiansen 1978).

    x^(m) is constant on each interval (c_i / h^m weights of the nodes); x^(m+1) at the
    mesh points is estimated from its jumps, periodically wrapped."""
    N = mesh.shape[0] - 1
    n = U.shape[1]
    m = cm.shape[0] - 1
    dm = np.empty((N, n))
    for j in range(N):
        h = mesh[j + 1] - mesh[j]
        for a in range(n):
            v = 0.0
            for i in range(m + 1):
                v += cm[i] * U[j * m + i, a]
            dm[j, a] = v / h ** m
    # (m+1)-th derivative at mesh point j (between intervals j-1 and j), periodic
    dens = np.empty(N)
    dp1 = np.empty(N)
    for j in range(N):
        jm = j - 1 if j > 0 else N - 1
        hl = mesh[jm + 1] - mesh[jm]
        hr = mesh[j + 1] - mesh[j]
        v = 0.0
        for a in range(n):
            v = max(v, abs(dm[j, a] - dm[jm, a]) / (0.5 * (hl + hr)))
        dp1[j] = v
    mean = 0.0
    for j in range(N):
        jn = j + 1 if j < N - 1 else 0
        dens[j] = (0.5 * (dp1[j] + dp1[jn])) ** (1.0 / (m + 1))
        mean += dens[j] * (mesh[j + 1] - mesh[j])
    floor = 0.05 * mean if mean > 0.0 else 1.0
    cum = np.zeros(N + 1)
    for j in range(N):
        cum[j + 1] = cum[j] + max(dens[j], floor) * (mesh[j + 1] - mesh[j])
    new = np.empty(N + 1)
    new[0] = 0.0
    new[N] = 1.0
    j = 0
    for q in range(1, N):
        target = cum[N] * q / N
        while cum[j + 1] < target:
            j += 1
        frac = (target - cum[j]) / (cum[j + 1] - cum[j])
        new[q] = mesh[j] + frac * (mesh[j + 1] - mesh[j])
    return new


@njit(cache=True)
def _remesh(mesh, newmesh, A, m):
    """Values of profile A (on mesh) at the nodes of newmesh."""
    tn = node_times(newmesh, m)
    out = np.empty_like(A)
    interpolate_profile(mesh, A, m, tn, out)
    return out
