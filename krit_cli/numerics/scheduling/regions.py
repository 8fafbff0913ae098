"""Regions of a plane of two states for gain schedules: polygons (rings), their signed distance,
and the boundary of a labelled grid's domain traced as rings.

A region S is a list of closed rings (vertex arrays (m, 2), the first vertex not repeated) in
the coordinates (u, v) = (x_i, x_j) of two states. A point is inside S by the even-odd rule
(so a traced domain with holes is one region). The signed distance

    d(u, v) = -dist((u, v), boundary)  inside S,   +dist((u, v), boundary)  outside

is continuous, zero exactly on the boundary, and is what the switching events locate.

Packed form (:func:`pack_region`), read by the compiled :func:`region_value` from the tail of
the parameter vector handed to the integrator (the model's rhs reads only its own leading
parameters, so the rhs stays the compiled model function):

    data = [i, j, sign, shift, n_rings, m_1, u_1, v_1, ..., u_m1, v_m1, m_2, ...]

and ``p[-1]`` holds the offset of ``data`` in ``p``. The region function is
g(x, p) = sign * d(x_i, x_j) + shift, negative when the switch is due.

Tracing (:func:`trace_domain`): marching squares of the indicator label == k (zero padded) at
level 1/2; every boundary segment joins mid-points of grid edges whose end nodes differ, so a
ray along a grid line from a node crosses the boundary exactly where the indicator changes:
every node inside the traced rings has the label, every node outside has not (Lorensen &
Cline 1987; the saddle cells cut off each labelled corner).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, types

from ..core.signatures import F64_1D

REGION_FUNC_SIG = types.float64(F64_1D, F64_1D)


# ------------------------------------------------------------------------------------------
# Packing and the compiled signed distance
# ------------------------------------------------------------------------------------------
def pack_region(rings, i: int, j: int, sign: float = 1.0, shift: float = 0.0) -> np.ndarray:
    """The packed data block of ``rings`` over states (i, j) (see module docstring)."""
    out = [float(i), float(j), float(sign), float(shift), float(len(rings))]
    for r in rings:
        r = np.asarray(r, dtype=np.float64)
        out.append(float(r.shape[0]))
        out.extend(r.ravel().tolist())
    return np.asarray(out, dtype=np.float64)


def with_region(p, data) -> np.ndarray:
    """Parameter vector p followed by the packed region and its offset (last entry)."""
    p = np.asarray(p, dtype=np.float64).ravel()
    return np.ascontiguousarray(np.concatenate([p, data, [float(p.size)]]))


@njit(cache=True)
def signed_distance_packed(u, v, p, o):
    """Signed distance of (u, v) to the region packed at p[o:] (even-odd rule over rings)."""
    n_rings = int(p[o + 4])
    k = o + 5
    best = np.inf
    inside = False
    for _ in range(n_rings):
        m = int(p[k])
        k += 1
        for a in range(m):
            b = a + 1 if a + 1 < m else 0
            ax = p[k + 2 * a]
            ay = p[k + 2 * a + 1]
            bx = p[k + 2 * b]
            by = p[k + 2 * b + 1]
            # crossing number: edge straddles the horizontal line through v, crossing right of u
            if (ay > v) != (by > v):
                xc = ax + (v - ay) * (bx - ax) / (by - ay)
                if xc > u:
                    inside = not inside
            ex = bx - ax
            ey = by - ay
            ll = ex * ex + ey * ey
            t = 0.0
            if ll > 0.0:
                t = ((u - ax) * ex + (v - ay) * ey) / ll
                t = min(1.0, max(0.0, t))
            dx = ax + t * ex - u
            dy = ay + t * ey - v
            dd = dx * dx + dy * dy
            if dd < best:
                best = dd
        k += 2 * m
    d = math.sqrt(best)
    return -d if inside else d


@njit(REGION_FUNC_SIG, cache=True)
def region_value(x, p):
    """g(x, p) = sign * d(x_i, x_j) + shift of the region packed in the tail of p (p[-1] = offset)."""
    o = int(p[p.shape[0] - 1])
    i = int(p[o])
    j = int(p[o + 1])
    return p[o + 2] * signed_distance_packed(x[i], x[j], p, o) + p[o + 3]


@njit(cache=True)
def _signed_distances(U, V, p, o, out):
    for k in range(U.shape[0]):
        out[k] = signed_distance_packed(U[k], V[k], p, o)


def signed_distance(rings, u, v) -> np.ndarray:
    """Signed distance (negative inside) of the points (u, v) (arrays, same shape) to ``rings``."""
    U = np.ascontiguousarray(np.asarray(u, dtype=np.float64).ravel())
    V = np.ascontiguousarray(np.broadcast_to(np.asarray(v, dtype=np.float64), np.shape(u)).ravel())
    data = pack_region(rings, 0, 1)
    out = np.empty(U.shape[0])
    _signed_distances(U, V, data, 0, out)
    return out.reshape(np.shape(u))


# ------------------------------------------------------------------------------------------
# Geometry checks
# ------------------------------------------------------------------------------------------
def _segments_cross(p1, p2, q1, q2) -> bool:
    """Proper or touching intersection of segments p1p2 and q1q2 (collinear overlap included)."""

    def orient(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    def on_seg(a, b, c):
        return min(a[0], b[0]) <= c[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= c[1] <= max(a[1], b[1])

    d1, d2 = orient(q1, q2, p1), orient(q1, q2, p2)
    d3, d4 = orient(p1, p2, q1), orient(p1, p2, q2)
    if ((d1 > 0 > d2) or (d1 < 0 < d2)) and ((d3 > 0 > d4) or (d3 < 0 < d4)):
        return True
    return ((d1 == 0 and on_seg(q1, q2, p1)) or (d2 == 0 and on_seg(q1, q2, p2))
            or (d3 == 0 and on_seg(p1, p2, q1)) or (d4 == 0 and on_seg(p1, p2, q2)))


def self_crossing(ring) -> tuple[int, int] | None:
    """The first pair of non-adjacent edges (a, b) of a closed ring that meet, or None."""
    r = np.asarray(ring, dtype=np.float64)
    m = r.shape[0]
    for a in range(m):
        for b in range(a + 1, m):
            if b == a + 1 or (a == 0 and b == m - 1):
                continue
            if _segments_cross(r[a], r[(a + 1) % m], r[b], r[(b + 1) % m]):
                return a, b
    return None


def ring_area(ring) -> float:
    """Signed area (shoelace; positive counter-clockwise)."""
    r = np.asarray(ring, dtype=np.float64)
    x, y = r[:, 0], r[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def region_area(rings) -> float:
    """Area of the even-odd region of non-crossing rings (nested rings alternate in sign)."""
    # depth of each ring = number of other rings containing its first vertex
    tot = 0.0
    for a, r in enumerate(rings):
        depth = 0
        for b, q in enumerate(rings):
            if a != b and signed_distance([q], np.asarray(r)[0, 0], np.asarray(r)[0, 1]) < 0:
                depth += 1
        tot += (-1) ** depth * abs(ring_area(r))
    return tot


def bounding_box(rings) -> np.ndarray:
    """[[u_min, v_min], [u_max, v_max]] of the rings."""
    allv = np.vstack([np.asarray(r, dtype=np.float64) for r in rings])
    return np.array([allv.min(axis=0), allv.max(axis=0)])


# ------------------------------------------------------------------------------------------
# Tracing a labelled grid
# ------------------------------------------------------------------------------------------
def _connected_component(mask: np.ndarray, seed) -> np.ndarray:
    from scipy import ndimage

    lab, _ = ndimage.label(mask)  # 4-connectivity
    k = lab[seed]
    if k == 0:
        return np.zeros_like(mask)
    return lab == k


def trace_domain(labels, u, v, label: int, *, seed=None, fill_holes: bool = False):
    """Rings bounding the nodes of ``labels`` (n2, n1) equal to ``label`` on the grid u (n1,),
    v (n2,) (uniformly spaced). ``seed``: (row, col) of a node; only its 4-connected component
    is kept (default: every labelled node). ``fill_holes``: drop the inner rings.

    Returns a list of (m, 2) vertex arrays in (u, v) (marching squares at level 1/2, see the
    module docstring); empty when no node has the label."""
    lab = np.asarray(labels)
    mask = lab == label
    if seed is not None:
        mask = _connected_component(mask, tuple(seed))
    if fill_holes:
        from scipy import ndimage

        mask = ndimage.binary_fill_holes(mask)
    if not mask.any():
        return []
    n2, n1 = mask.shape
    du = (u[-1] - u[0]) / (n1 - 1)
    dv = (v[-1] - v[0]) / (n2 - 1)
    B = np.zeros((n2 + 2, n1 + 2), dtype=bool)
    B[1:-1, 1:-1] = mask

    def uu(c):  # padded column index -> u
        return u[0] + (c - 1) * du

    def vv(r):
        return v[0] + (r - 1) * dv

    # mid-point keys: ("h", r, c) edge (r, c)-(r, c+1); ("v", r, c) edge (r, c)-(r+1, c)
    adj: dict = {}

    def link(a, b):
        adj.setdefault(a, []).append(b)
        adj.setdefault(b, []).append(a)

    for r in range(n2 + 1):
        for c in range(n1 + 1):
            c00, c01, c10, c11 = B[r, c], B[r, c + 1], B[r + 1, c], B[r + 1, c + 1]
            bottom, top = ("h", r, c), ("h", r + 1, c)
            left, right = ("v", r, c), ("v", r, c + 1)
            cross = [e for e, (a, b) in ((bottom, (c00, c01)), (top, (c10, c11)), (left, (c00, c10)),
                                         (right, (c01, c11))) if a != b]
            if not cross:
                continue
            if len(cross) == 2:
                link(cross[0], cross[1])
            elif c00 and c11:  # saddle: cut off each labelled corner
                link(bottom, left)
                link(right, top)
            else:
                link(bottom, right)
                link(left, top)

    def coord(key):
        kind, r, c = key
        if kind == "h":
            return (uu(c + 0.5), vv(r))
        return (uu(c), vv(r + 0.5))

    rings = []
    seen = set()
    for start in adj:
        if start in seen:
            continue
        ring = [start]
        seen.add(start)
        prev, cur = start, adj[start][0]
        while cur != start:  # every mid-point has exactly two neighbours
            ring.append(cur)
            seen.add(cur)
            a, b = adj[cur]
            prev, cur = cur, (b if a == prev else a)
        rings.append(_drop_collinear(np.array([coord(k) for k in ring])))
    return rings


def _drop_collinear(r: np.ndarray) -> np.ndarray:
    m = r.shape[0]
    keep = []
    for a in range(m):
        p0, p1, p2 = r[a - 1], r[a], r[(a + 1) % m]
        cr = (p1[0] - p0[0]) * (p2[1] - p0[1]) - (p1[1] - p0[1]) * (p2[0] - p0[0])
        scale = np.abs(p2 - p0).max() ** 2 + 1e-300
        if abs(cr) > 1e-12 * scale:
            keep.append(a)
    return r[keep] if len(keep) >= 3 else r


def simplify_ring(ring, tol_u: float, tol_v: float) -> np.ndarray:
    """Douglas-Peucker simplification of a closed ring, distances measured in (u/tol_u, v/tol_v)
    (a vertex is dropped when it lies within one tolerance unit of the simplified chord)."""
    r = np.asarray(ring, dtype=np.float64)
    m = r.shape[0]
    if m <= 4:
        return r
    s = r / np.array([tol_u, tol_v])
    far = int(np.argmax(np.sum((s - s[0]) ** 2, axis=1)))
    keep = np.zeros(m, dtype=bool)
    keep[0] = keep[far] = True

    def dp(a, b):  # indices a < b along the closed ring, a..b inclusive (b may be m -> 0)
        stack = [(a, b)]
        while stack:
            a, b = stack.pop()
            if b - a < 2:
                continue
            idx = np.arange(a + 1, b)
            pa, pb = s[a % m], s[b % m]
            e = pb - pa
            ll = float(e @ e)
            w = s[idx % m] - pa
            if ll > 0:
                t = np.clip(w @ e / ll, 0.0, 1.0)
                dist = np.linalg.norm(w - t[:, None] * e, axis=1)
            else:
                dist = np.linalg.norm(w, axis=1)
            k = int(np.argmax(dist))
            if dist[k] > 1.0:
                c = int(idx[k])
                keep[c % m] = True
                stack.append((a, c))
                stack.append((c, b))

    dp(0, far)
    dp(far, m)
    out = r[keep]
    return out if out.shape[0] >= 3 else r


def simplify_region(rings, tol_u: float, tol_v: float):
    """Each ring simplified (:func:`simplify_ring`); a ring that would cross itself or another is
    kept as it was. Returns (rings, number of rings kept unsimplified)."""
    out = []
    kept = 0
    for r in rings:
        s = simplify_ring(r, tol_u, tol_v)
        if s.shape[0] < r.shape[0] and self_crossing(s) is not None:
            s = np.asarray(r)
            kept += 1
        out.append(s)
    return out, kept
