"""Systematic search for all equilibria f(x, p) = 0 in a box (KRIT's "set of solutions").

Method (Goman & Khramtsovsky 1997; ALGORITHMS.md, "Systematic search in a box"):

1. A grid of ``cells[i]`` cells per dimension over ``[lower, upper]``; f is evaluated once at
   every grid vertex (shared between neighbouring cells).
2. Sign-based exclusion: a cell is discarded when some equation f_i is strictly positive at
   every vertex of the cell, or strictly negative at every one. The per-vertex sign masks are
   AND-reduced one dimension at a time, so the cost is O(n * vertices), not O(2^n * cells).
   (The test is heuristic: a cell holding an even number of roots of f_i on each edge can be
   discarded; refine the grid or use deflation.)
3. Damped Newton (Armijo backtracking on ||f||^2) from the centre of every remaining cell,
   at most ``max_newton_iter`` iterations, converged when ||f||_inf <= newton_tol (then one
   polishing step). An iterate leaving the box enlarged by ``margin`` (fraction of the box
   width per side) is dropped.
4. Duplicates are merged: two roots are the same when their distance in box-scaled
   coordinates, max_i |x_i - y_i| / (upper_i - lower_i), is <= ``merge_tol`` (default 1e-6),
   or <= CLUSTER_TOL (1e-3) with ||f|| <= newton_tol along the segment between them (Newton
   end points scattered around a singular root, e.g. at a pitchfork). The representative
   with the smaller residual is kept.
5. Optional deflation (Farrell, Birkisson & Funke, SIAM J. Sci. Comput. 37 (2015) A2026):
   Newton on G(x) = M(x) f(x), M(x) = prod_r (1/||x - r||^2 + shift) over the known roots r,
   with ||.|| the 2-norm in box-scaled coordinates (x_i - r_i) / (upper_i - lower_i) and
   default shift 100 (M is then ~ constant beyond 0.1 box widths from r, so deflation stays
   local; shift 1 repelled Newton from nearby roots in our tests), from every remaining cell
   centre; each new root joins the deflation set and the same start is tried again. The
   deflated step is the Newton step dx of f scaled by 1 / (1 - grad(log M) . dx)
   (Sherman-Morrison on the Jacobian M J + f grad(M)^T of G, as in Farrell et al.).

Limits: at most :data:`MAX_CELLS` cells and :data:`MAX_VERTICES` grid vertices (each vertex
costs one evaluation of f); a request above them is refused with a ValueError naming the
counts. With ``cells=None`` the default is ``DEFAULT_CELLS_PER_DIM`` per dimension, lowered so
that the total stays within :data:`DEFAULT_CELL_BUDGET` (n = 5 -> 8^5 = 32768 cells,
n = 13 -> 2 per dimension).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from numba import njit, types

from ..core.derivatives import jacobian
from ..core.linalg import inf_norm, lu_factor, lu_solve
from ..core.signatures import C128_2D, F64_1D, F64_2D, I64_1D, JAC_TYPE, RHS_TYPE
from ..core.stability import default_stability_tol, stability_class

MAX_CELLS = 2_000_000
MAX_VERTICES = 4_000_000
MAX_DIM = 62  # sign masks are int64 bit sets
DEFAULT_CELLS_PER_DIM = 8
DEFAULT_CELL_BUDGET = 100_000
DEFAULT_MERGE_TOL = 1e-6
DEFAULT_MARGIN = 0.1
CLUSTER_TOL = 1e-3  # box-scaled radius of the singular-root cluster merge
DEFAULT_DEFLATION_SHIFT = 100.0

# Newton outcome codes
NEWTON_CONVERGED = 0
NEWTON_MAX_ITER = 1
NEWTON_LEFT_BOX = 2
NEWTON_SINGULAR = 3
NEWTON_NONFINITE = 4

# indices of the statistics vector filled by the numba kernels
ST_CELLS_TOTAL = 0
ST_CELLS_EXCLUDED = 1
ST_NEWTON_STARTS = 2
ST_NEWTON_CONVERGED = 3
ST_DUPLICATES = 4
ST_LEFT_BOX = 5
ST_FAILED = 6
ST_DEFLATION_STARTS = 7
ST_DEFLATION_FOUND = 8
ST_VERTEX_EVALS = 9
N_STATS = 10

_ARMIJO = 1e-4
_MIN_DAMPING = 1.0 / 1024.0


# ----------------------------------------------------------------------------------------
# grid and sign exclusion
# ----------------------------------------------------------------------------------------


@njit(cache=True)
def _vertex_masks(rhs, p, lower, upper, counts, pos, neg):
    """Sign bit sets of f at every grid vertex (C order, last dimension fastest)."""
    n = lower.shape[0]
    nv = pos.shape[0]
    x = np.empty(n)
    f = np.empty(n)
    idx = np.zeros(n, dtype=np.int64)
    for v in range(nv):
        for i in range(n):
            if idx[i] == counts[i]:
                x[i] = upper[i]
            else:
                x[i] = lower[i] + (upper[i] - lower[i]) * idx[i] / counts[i]
        rhs(x, p, f)
        mp = np.int64(0)
        mn = np.int64(0)
        for i in range(n):
            bit = np.int64(1) << np.int64(i)
            if f[i] > 0.0:
                mp |= bit
            elif f[i] < 0.0:
                mn |= bit
            # NaN sets neither bit: such a vertex never excludes a cell
        pos[v] = mp
        neg[v] = mn
        # advance the mixed-radix vertex index
        d = n - 1
        while d >= 0:
            idx[d] += 1
            if idx[d] <= counts[d]:
                break
            idx[d] = 0
            d -= 1


@njit(cache=True)
def _and_reduce(a, shape, d):
    """AND of neighbours along dimension ``d``: shape[d] -> shape[d] - 1."""
    outer = 1
    for i in range(d):
        outer *= shape[i]
    inner = 1
    for i in range(d + 1, shape.shape[0]):
        inner *= shape[i]
    length = shape[d]
    out = np.empty(outer * (length - 1) * inner, dtype=np.int64)
    for o in range(outer):
        for j in range(length - 1):
            src = (o * length + j) * inner
            dst = (o * (length - 1) + j) * inner
            for k in range(inner):
                out[dst + k] = a[src + k] & a[src + inner + k]
    return out


@njit(types.boolean[::1](RHS_TYPE, F64_1D, F64_1D, F64_1D, I64_1D, I64_1D), cache=True)
def active_cells(rhs, p, lower, upper, counts, stats):
    """True for every cell not excluded by the sign test (cells in C order)."""
    n = lower.shape[0]
    nv = 1
    nc = 1
    for i in range(n):
        nv *= counts[i] + 1
        nc *= counts[i]
    pos = np.empty(nv, dtype=np.int64)
    neg = np.empty(nv, dtype=np.int64)
    _vertex_masks(rhs, p, lower, upper, counts, pos, neg)
    shape = counts + 1
    for d in range(n):
        pos = _and_reduce(pos, shape, d)
        neg = _and_reduce(neg, shape, d)
        shape[d] -= 1
    active = np.empty(nc, dtype=np.bool_)
    excluded = 0
    for c in range(nc):
        keep = (pos[c] | neg[c]) == 0
        active[c] = keep
        if not keep:
            excluded += 1
    stats[ST_CELLS_TOTAL] = nc
    stats[ST_CELLS_EXCLUDED] = excluded
    stats[ST_VERTEX_EVALS] = nv
    return active


@njit(cache=True)
def _cell_centre(c, lower, upper, counts, x):
    """Centre of the cell with C-order flat index ``c``."""
    n = lower.shape[0]
    for i in range(n - 1, -1, -1):
        k = c % counts[i]
        c //= counts[i]
        x[i] = lower[i] + (upper[i] - lower[i]) * (k + 0.5) / counts[i]


# ----------------------------------------------------------------------------------------
# (deflated) damped Newton
# ----------------------------------------------------------------------------------------


@njit(cache=True)
def _log_deflation(x, roots, n_roots, shift, width, grad):
    """log M(x) for M = prod_r (1/||x-r||^2 + shift), ||.|| the 2-norm of the box-scaled
    difference (x_i - r_i) / width_i; grad <- grad(log M) with respect to x."""
    n = x.shape[0]
    logm = 0.0
    for i in range(n):
        grad[i] = 0.0
    for r in range(n_roots):
        d2 = 0.0
        for i in range(n):
            t = (x[i] - roots[r, i]) / width[i]
            d2 += t * t
        if d2 == 0.0:
            return np.inf
        m = 1.0 / d2 + shift
        logm += np.log(m)
        # d m / d x_i = -2 t_i / (width_i d2^2) ; grad log m = grad m / m
        c = -2.0 / (d2 * d2 * m)
        for i in range(n):
            grad[i] += c * (x[i] - roots[r, i]) / (width[i] * width[i])
    return logm


@njit(cache=True)
def _log_merit(rhs, x, p, f, roots, n_roots, shift, width, grad):
    """log(||G||_2^2) with G = M f (M = 1 without deflation); f <- f(x)."""
    rhs(x, p, f)
    s = 0.0
    for i in range(f.shape[0]):
        s += f[i] * f[i]
    if not np.isfinite(s):
        return np.nan
    if s == 0.0:
        return -np.inf
    logm = 0.0
    if n_roots > 0:
        logm = _log_deflation(x, roots, n_roots, shift, width, grad)
    return np.log(s) + 2.0 * logm


@njit(cache=True)
def _newton_step(rhs, jac, has_jac, x, p, f, J, piv, dx):
    """dx <- -J^{-1} f at x (f given). Returns False if J is singular or dx non-finite."""
    n = x.shape[0]
    jacobian(rhs, jac, has_jac, x, p, J)
    for i in range(n):
        dx[i] = -f[i]
    if lu_factor(J, piv) == 0:
        return False
    lu_solve(J, piv, dx)
    for i in range(n):
        if not np.isfinite(dx[i]):
            return False
    return True


@njit(cache=True)
def _newton(rhs, jac, has_jac, x, p, lo_b, hi_b, tol, max_iter, roots, n_roots, shift, width):
    """Damped (deflated if ``n_roots`` > 0) Newton from ``x`` (updated in place).

    Returns (code, ||f||_inf, iterations). Converged when ||f||_inf <= tol; one undeflated
    polishing step is then taken and kept if it lowers the residual.
    """
    n = x.shape[0]
    f = np.empty(n)
    ft = np.empty(n)
    J = np.empty((n, n))
    piv = np.empty(n, dtype=np.int64)
    dx = np.empty(n)
    xt = np.empty(n)
    grad = np.zeros(n)
    gradt = np.zeros(n)
    lphi = _log_merit(rhs, x, p, f, roots, n_roots, shift, width, grad)
    if np.isnan(lphi):
        return NEWTON_NONFINITE, np.inf, 0
    for it in range(max_iter + 1):
        res = inf_norm(f)
        if res <= tol:
            # polishing step (plain Newton)
            if res > 0.0 and _newton_step(rhs, jac, has_jac, x, p, f, J, piv, dx):
                for i in range(n):
                    xt[i] = x[i] + dx[i]
                rhs(xt, p, ft)
                rt = inf_norm(ft)
                if rt < res:
                    x[:] = xt
                    res = rt
            return NEWTON_CONVERGED, res, it
        if it == max_iter:
            break
        if not _newton_step(rhs, jac, has_jac, x, p, f, J, piv, dx):
            return NEWTON_SINGULAR, res, it
        if n_roots > 0:
            # deflated step: tau * dx, tau = 1 / (1 - grad(log M) . dx)
            gd = 0.0
            for i in range(n):
                gd += grad[i] * dx[i]
            den = 1.0 - gd
            if abs(den) < 1e-14:
                return NEWTON_SINGULAR, res, it
            tau = 1.0 / den
            for i in range(n):
                dx[i] *= tau
        # Armijo backtracking on log ||G||^2 (slope of ||G||^2 along the Newton step: -2||G||^2)
        lam = 1.0
        while True:
            for i in range(n):
                xt[i] = x[i] + lam * dx[i]
            lt = _log_merit(rhs, xt, p, ft, roots, n_roots, shift, width, gradt)
            if not np.isnan(lt) and lt <= lphi + np.log(1.0 - 2.0 * _ARMIJO * lam):
                break
            if lam <= _MIN_DAMPING:
                break  # take the smallest step anyway; the iteration budget bounds the rest
            lam *= 0.5
        if np.isnan(lt):
            return NEWTON_NONFINITE, res, it
        for i in range(n):
            x[i] = xt[i]
            f[i] = ft[i]
            grad[i] = gradt[i]
        lphi = lt
        for i in range(n):
            if x[i] < lo_b[i] or x[i] > hi_b[i]:
                return NEWTON_LEFT_BOX, inf_norm(f), it + 1
    return NEWTON_MAX_ITER, inf_norm(f), max_iter


# ----------------------------------------------------------------------------------------
# root bookkeeping
# ----------------------------------------------------------------------------------------


@njit(cache=True)
def _find_duplicate(rhs, p, x, roots, n_roots, width, merge_tol, tol):
    """Index of a stored root that is the same as x, else -1.

    Same: box-scaled inf-distance <= merge_tol, or <= CLUSTER_TOL with ||f||_inf <= tol at
    the points 1/4, 1/2, 3/4 of the segment between them (a cluster of Newton end points
    around a singular root, where Newton's accuracy is only ~ tol^(1/m) for multiplicity m).
    """
    n = x.shape[0]
    xt = np.empty(n)
    ft = np.empty(n)
    for r in range(n_roots):
        d = 0.0
        for i in range(n):
            a = abs(x[i] - roots[r, i]) / width[i]
            if a > d:
                d = a
        if d <= merge_tol:
            return r
        if d <= CLUSTER_TOL:
            same = True
            for q in range(1, 4):
                s = 0.25 * q
                for i in range(n):
                    xt[i] = x[i] + s * (roots[r, i] - x[i])
                rhs(xt, p, ft)
                if not inf_norm(ft) <= tol:
                    same = False
                    break
            if same:
                return r
    return -1


@njit(cache=True)
def _grow(roots, residuals, origin):
    m, n = roots.shape
    r2 = np.empty((2 * m, n))
    q2 = np.empty(2 * m)
    o2 = np.empty(2 * m, dtype=np.int64)
    r2[:m] = roots
    q2[:m] = residuals
    o2[:m] = origin
    return r2, q2, o2


_ROOTS_OUT = types.Tuple((F64_2D, F64_1D, I64_1D))


@njit(
    _ROOTS_OUT(
        RHS_TYPE, JAC_TYPE, types.boolean, F64_1D, F64_1D, F64_1D, I64_1D, types.boolean[::1],
        types.float64, types.int64, types.float64, types.float64, types.boolean, types.int64,
        types.float64, I64_1D,
    ),
    cache=True,
)
def newton_search(
    rhs, jac, has_jac, p, lower, upper, counts, active, tol, max_iter, margin, merge_tol,
    deflation, max_deflation_roots, shift, stats,
):
    """Newton from every active cell centre, merge duplicates, then optionally deflate.

    Returns (roots (k, n), residuals (k,), origin (k,): 0 grid Newton, 1 deflation).
    """
    n = lower.shape[0]
    width = upper - lower
    lo_b = lower - margin * width
    hi_b = upper + margin * width
    cap = 16
    roots = np.empty((cap, n))
    residuals = np.empty(cap)
    origin = np.empty(cap, dtype=np.int64)
    k = 0
    x = np.empty(n)
    nc = active.shape[0]
    starts = 0
    converged = 0
    duplicates = 0
    left = 0
    failed = 0
    for c in range(nc):
        if not active[c]:
            continue
        starts += 1
        _cell_centre(c, lower, upper, counts, x)
        code, res, its = _newton(rhs, jac, has_jac, x, p, lo_b, hi_b, tol, max_iter, roots, 0, shift, width)
        if code == NEWTON_LEFT_BOX:
            left += 1
            continue
        if code != NEWTON_CONVERGED:
            failed += 1
            continue
        converged += 1
        j = _find_duplicate(rhs, p, x, roots, k, width, merge_tol, tol)
        if j >= 0:
            duplicates += 1
            if res < residuals[j]:
                roots[j, :] = x
                residuals[j] = res
            continue
        if k == roots.shape[0]:
            roots, residuals, origin = _grow(roots, residuals, origin)
        roots[k, :] = x
        residuals[k] = res
        origin[k] = 0
        k += 1

    dstarts = 0
    found = 0
    if deflation:
        for c in range(nc):
            if found >= max_deflation_roots:
                break
            if not active[c]:
                continue
            while found < max_deflation_roots:
                dstarts += 1
                _cell_centre(c, lower, upper, counts, x)
                code, res, its = _newton(rhs, jac, has_jac, x, p, lo_b, hi_b, tol, max_iter, roots, k, shift, width)
                if code != NEWTON_CONVERGED:
                    break
                j = _find_duplicate(rhs, p, x, roots, k, width, merge_tol, tol)
                if j >= 0:
                    duplicates += 1
                    break
                if k == roots.shape[0]:
                    roots, residuals, origin = _grow(roots, residuals, origin)
                roots[k, :] = x
                residuals[k] = res
                origin[k] = 1
                k += 1
                found += 1

    stats[ST_NEWTON_STARTS] = starts
    stats[ST_NEWTON_CONVERGED] = converged
    stats[ST_DUPLICATES] = duplicates
    stats[ST_LEFT_BOX] = left
    stats[ST_FAILED] = failed
    stats[ST_DEFLATION_STARTS] = dstarts
    stats[ST_DEFLATION_FOUND] = found
    return roots[:k].copy(), residuals[:k].copy(), origin[:k].copy()


@njit(types.void(RHS_TYPE, JAC_TYPE, types.boolean, F64_2D, F64_1D, C128_2D, I64_1D), cache=True)
def eigen_stability(rhs, jac, has_jac, roots, p, eigs, stab):
    """Eigenvalues of df/dx at every root and their stability code (numerics.stability)."""
    k, n = roots.shape
    J = np.empty((n, n))
    Jc = np.empty((n, n), dtype=np.complex128)
    x = np.empty(n)
    for r in range(k):
        for i in range(n):
            x[i] = roots[r, i]
        jacobian(rhs, jac, has_jac, x, p, J)
        finite = True
        for i in range(n):
            for j in range(n):
                Jc[i, j] = J[i, j]
                if not np.isfinite(J[i, j]):
                    finite = False
        if not finite:
            for i in range(n):
                eigs[r, i] = np.nan
            stab[r] = -1
            continue
        ev = np.linalg.eigvals(Jc)
        for i in range(n):
            eigs[r, i] = ev[i]
        stab[r] = stability_class(eigs[r], default_stability_tol(eigs[r]))


# ----------------------------------------------------------------------------------------
# Python API
# ----------------------------------------------------------------------------------------


@dataclass
class SearchResult:
    """All equilibria found in a box, with their stability, and the search statistics.

    ``solutions`` (k, n) internal units, sorted lexicographically; ``eigenvalues`` (k, n)
    complex; ``stability`` (k,) codes of :class:`numerics.results.Stability` (-1 if the
    Jacobian was not finite); ``residuals`` ||f||_inf; ``inside`` False for roots in the
    margin outside the box proper; ``origin`` 0 = grid Newton, 1 = deflation.
    """

    solutions: np.ndarray
    eigenvalues: np.ndarray
    stability: np.ndarray
    residuals: np.ndarray
    inside: np.ndarray
    origin: np.ndarray
    cells: tuple[int, ...]
    cells_total: int
    cells_excluded: int
    newton_starts: int
    newton_converged: int
    duplicates_merged: int
    deflation_found: int
    elapsed: float
    newton_left_box: int = 0
    newton_failed: int = 0
    deflation_starts: int = 0
    vertex_evaluations: int = 0
    messages: list[str] = field(default_factory=list)

    @property
    def n_solutions(self) -> int:
        return self.solutions.shape[0]


def default_cells(n: int) -> tuple[int, ...]:
    """DEFAULT_CELLS_PER_DIM per dimension, lowered to fit DEFAULT_CELL_BUDGET (at least 2)."""
    per = DEFAULT_CELLS_PER_DIM
    while per > 2 and per**n > DEFAULT_CELL_BUDGET:
        per -= 1
    return (per,) * n


def _cell_counts(cells, n: int) -> np.ndarray:
    if cells is None:
        counts = np.array(default_cells(n), dtype=np.int64)
    elif np.isscalar(cells):
        counts = np.full(n, int(cells), dtype=np.int64)
    else:
        counts = np.array([int(c) for c in cells], dtype=np.int64)
        if counts.shape[0] != n:
            raise ValueError(f"cells has {counts.shape[0]} entries for {n} states")
    if np.any(counts < 1):
        raise ValueError(f"cell counts must be >= 1, got {counts.tolist()}")
    total = int(np.prod(counts.astype(object)))
    vertices = int(np.prod((counts + 1).astype(object)))
    if total > MAX_CELLS or vertices > MAX_VERTICES:
        raise ValueError(
            f"search grid too large: {total} cells ({' x '.join(map(str, counts.tolist()))}) and "
            f"{vertices} vertices; limits are {MAX_CELLS} cells and {MAX_VERTICES} vertices. "
            "Use fewer cells per dimension (e.g. 2-3 for n > 10) or a smaller box."
        )
    return counts


def search_equilibria(
    funcs,
    p,
    lower,
    upper,
    cells=None,
    *,
    newton_tol: float = 1e-10,
    max_newton_iter: int = 30,
    merge_tol: float | None = None,
    deflation: bool = False,
    max_deflation_roots: int = 50,
    deflation_shift: float = DEFAULT_DEFLATION_SHIFT,
    margin: float = DEFAULT_MARGIN,
) -> SearchResult:
    """All equilibria f(x, p) = 0 in the box [lower, upper] (internal units).

    ``funcs`` is a :class:`numerics.signatures.ModelFunctions` (rhs, jac, has_jac);
    ``cells`` an int (same count in every dimension), a per-dimension sequence, or None for
    :func:`default_cells`. ``merge_tol`` is a box-scaled distance (default 1e-6).
    Raises ValueError for an invalid box or a grid above MAX_CELLS / MAX_VERTICES.
    """
    t0 = time.perf_counter()
    rhs, jac, has_jac = funcs
    lower = np.ascontiguousarray(lower, dtype=np.float64)
    upper = np.ascontiguousarray(upper, dtype=np.float64)
    p = np.ascontiguousarray(p, dtype=np.float64)
    if lower.ndim != 1 or lower.shape != upper.shape:
        raise ValueError("lower and upper must be 1-D arrays of the same length")
    n = lower.shape[0]
    if n > MAX_DIM:
        raise ValueError(f"search supports at most {MAX_DIM} states, got {n}")
    if not (np.all(np.isfinite(lower)) and np.all(np.isfinite(upper)) and np.all(upper > lower)):
        raise ValueError(f"invalid search box: need finite lower < upper, got {lower} .. {upper}")
    counts = _cell_counts(cells, n)
    mtol = DEFAULT_MERGE_TOL if merge_tol is None else float(merge_tol)
    stats = np.zeros(N_STATS, dtype=np.int64)
    active = active_cells(rhs, p, lower, upper, counts, stats)
    roots, residuals, origin = newton_search(
        rhs, jac, bool(has_jac), p, lower, upper, counts, active, float(newton_tol), int(max_newton_iter),
        float(margin), mtol, bool(deflation), int(max_deflation_roots), float(deflation_shift), stats,
    )
    order = np.lexsort(roots.T[::-1]) if roots.shape[0] else np.zeros(0, dtype=np.int64)
    roots = np.ascontiguousarray(roots[order])
    residuals = residuals[order]
    origin = origin[order]
    k = roots.shape[0]
    eigs = np.empty((k, n), dtype=np.complex128)
    stab = np.empty(k, dtype=np.int64)
    eigen_stability(rhs, jac, bool(has_jac), roots, p, eigs, stab)
    inside = np.all((roots >= lower) & (roots <= upper), axis=1) if k else np.zeros(0, dtype=bool)
    messages = []
    if stats[ST_FAILED]:
        messages.append(f"{stats[ST_FAILED]} Newton starts did not converge in {max_newton_iter} iterations")
    if deflation and stats[ST_DEFLATION_FOUND] >= max_deflation_roots:
        messages.append(f"deflation stopped at max_deflation_roots = {max_deflation_roots}")
    return SearchResult(
        solutions=roots,
        eigenvalues=eigs,
        stability=stab,
        residuals=residuals,
        inside=inside,
        origin=origin,
        cells=tuple(int(c) for c in counts),
        cells_total=int(stats[ST_CELLS_TOTAL]),
        cells_excluded=int(stats[ST_CELLS_EXCLUDED]),
        newton_starts=int(stats[ST_NEWTON_STARTS]),
        newton_converged=int(stats[ST_NEWTON_CONVERGED]),
        duplicates_merged=int(stats[ST_DUPLICATES]),
        deflation_found=int(stats[ST_DEFLATION_FOUND]),
        elapsed=time.perf_counter() - t0,
        newton_left_box=int(stats[ST_LEFT_BOX]),
        newton_failed=int(stats[ST_FAILED]),
        deflation_starts=int(stats[ST_DEFLATION_STARTS]),
        vertex_evaluations=int(stats[ST_VERTEX_EVALS]),
        messages=messages,
    )
