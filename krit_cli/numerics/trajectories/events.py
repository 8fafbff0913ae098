"""Events of a trajectory: secant-plane crossings (located on the dense output by the Illinois method),
the user region g(x, p) < 0, attractor ellipsoids, divergence."""

from numba import njit

from .common import dense_eval


# ---- event helpers ----------------------------------------------------------------------
@njit(cache=True)
def _plane_value(normal, point, x):
    s = 0.0
    for i in range(x.shape[0]):
        s += normal[i] * (x[i] - point[i])
    return s


@njit(cache=True)
def _crossed(s0, s1, direction):
    """Sign change of s over a step in the requested direction (+1: - to +, -1: + to -, 0: any)."""
    if direction >= 0 and s0 < 0.0 and s1 >= 0.0:
        return True
    if direction <= 0 and s0 > 0.0 and s1 <= 0.0:
        return True
    return False


@njit(cache=True)
def _locate_on_dense(rc, fa, fb, tol_theta, y, on_plane, normal, point, region, p):
    """Root theta in (0, 1] of s(y(theta)) by the Illinois method on the dense output; s is the
    plane function n.(y - x0) when ``on_plane``, else the region function g(y, p). The bracket
    s(0) = fa, s(1) = fb has a sign change; returns its right end (an exact plane root at once)."""
    a, b = 0.0, 1.0
    side = 0
    for _ in range(200):
        if b - a <= tol_theta:
            break
        c = (a * fb - b * fa) / (fb - fa)
        if not (c > a and c < b):
            c = 0.5 * (a + b)
        dense_eval(rc, c, y)
        fc = _plane_value(normal, point, y) if on_plane else region(y, p)
        if on_plane and fc == 0.0:
            return c
        if (fc < 0.0) == (fa < 0.0):
            a, fa = c, fc
            if side == -1:
                fb *= 0.5
            side = -1
        else:
            b, fb = c, fc
            if side == 1:
                fa *= 0.5
            side = 1
    return b


@njit(cache=True)
def _in_ellipsoid(x, c, P, level, d):
    """(x - c)^T P (x - c) < level."""
    n = x.shape[0]
    for i in range(n):
        d[i] = x[i] - c[i]
    q = 0.0
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += P[i, j] * d[j]
        q += d[i] * s
    return q < level


@njit(cache=True)
def _which_ellipsoid(x, ell_c, ell_P, ell_lvl, d):
    for k in range(ell_c.shape[0]):
        if _in_ellipsoid(x, ell_c[k], ell_P[k], ell_lvl[k], d):
            return k
    return -1


@njit(cache=True)
def _bad_state(x, bound):
    for i in range(x.shape[0]):
        if not (abs(x[i]) <= bound):  # also catches NaN
            return True
    return False
