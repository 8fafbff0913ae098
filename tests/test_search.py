"""Systematic search for all equilibria in a box (numerics/equilibria/search.py, numerics/core/stability.py).

References: closed-form roots of polynomial systems, eigenvalues of hand-written analytic
Jacobians (numpy), and an independent numpy recomputation of the sign-exclusion mask.
"""

import itertools
import json
import subprocess
import sys

import numpy as np
import pytest
from numba import njit

from krit_cli.models import get_model
from krit_cli.numerics.core.derivatives import missing_jacobian
from krit_cli.numerics.core.results import Stability
from krit_cli.numerics.equilibria.search import (
    MAX_CELLS,
    N_STATS,
    active_cells,
    default_cells,
    search_equilibria,
)
from krit_cli.numerics.core.signatures import RHS_SIG, ModelFunctions
from krit_cli.numerics.core.stability import classify, stability_class

ROOT_TOL = 1e-10


# ---------------------------------------------------------------- test systems (with closed forms)


@njit(RHS_SIG, cache=True)
def _circle_hyperbola(x, p, out):
    out[0] = x[0] * x[0] + x[1] * x[1] - 4.0
    out[1] = x[0] * x[1] - 1.0


def circle_hyperbola_roots():
    r = []
    for s in (1.0, -1.0):
        for q in (2.0 + np.sqrt(3.0), 2.0 - np.sqrt(3.0)):
            x = s * np.sqrt(q)
            r.append((x, 1.0 / x))
    return np.array(r)


def circle_hyperbola_jac(x):
    return np.array([[2 * x[0], 2 * x[1]], [x[1], x[0]]])


@njit(RHS_SIG, cache=True)
def _tri8(x, p, out):
    out[0] = x[0] * x[0] - 1.0
    out[1] = x[1] * x[1] - x[0] - 3.0
    out[2] = x[2] * x[2] - x[1] * x[1] - 1.0


def tri8_roots():
    r = []
    for xs in (1.0, -1.0):
        for ys in (1.0, -1.0):
            for zs in (1.0, -1.0):
                y = ys * np.sqrt(xs + 3.0)
                r.append((xs, y, zs * np.sqrt(y * y + 1.0)))
    return np.array(r)


def tri8_jac(x):
    return np.array([[2 * x[0], 0, 0], [-1.0, 2 * x[1], 0], [0, -2 * x[1], 2 * x[2]]])


@njit(RHS_SIG, cache=True)
def _duffing_z(x, p, out):
    # x'' = x - x^3 + gamma x'  and  z' = z^2 - 1
    out[0] = x[1]
    out[1] = x[0] - x[0] ** 3 + p[0] * x[1]
    out[2] = x[2] * x[2] - 1.0


def duffing_z_roots():
    return np.array([(a, 0.0, c) for a in (-1.0, 0.0, 1.0) for c in (-1.0, 1.0)])


def duffing_z_jac(x, gamma):
    return np.array([[0, 1, 0], [1 - 3 * x[0] ** 2, gamma, 0], [0, 0, 2 * x[2]]])


@njit(RHS_SIG, cache=True)
def _close_cubic(x, p, out):
    # roots x in {-d, 0, d}, y = 0: three roots in one coarse cell
    out[0] = x[0] ** 3 - p[0] * p[0] * x[0]
    out[1] = x[1]


def fd_funcs(rhs):
    return ModelFunctions(rhs, missing_jacobian, False)


def reference_class(eigs, tol=1e-8):
    """Independent classification: unstable real / unstable complex eigenvalues."""
    re_unst = any(e.real > tol and abs(e.imag) <= tol for e in eigs)
    cx_unst = any(e.real > tol and abs(e.imag) > tol for e in eigs)
    if re_unst and cx_unst:
        return Stability.MIXED
    if re_unst:
        return Stability.APERIODIC
    if cx_unst:
        return Stability.OSCILLATORY
    return Stability.STABLE


def match_roots(found, expected, tol):
    """Each expected root matched by exactly one found root within tol (inf-norm)."""
    assert found.shape == expected.shape, (found, expected)
    used = set()
    order = []
    for e in expected:
        d = np.max(np.abs(found - e), axis=1)
        j = int(np.argmin(d))
        assert d[j] <= tol, (e, found[j], d[j])
        assert j not in used
        used.add(j)
        order.append(j)
    return order


def assert_same_spectrum(a, b, tol):
    """Equal multisets of eigenvalues (greedy matching, |a_i - b_j| <= tol)."""
    b = list(np.asarray(b, dtype=complex))
    for e in np.asarray(a, dtype=complex):
        d = [abs(e - q) for q in b]
        j = int(np.argmin(d))
        assert d[j] <= tol, (a, b)
        b.pop(j)


def assert_no_duplicates(sol):
    for i, j in itertools.combinations(range(sol.shape[0]), 2):
        assert np.max(np.abs(sol[i] - sol[j])) > 1e-3


# ---------------------------------------------------------------- tests


def test_poly_roots_six_roots_with_stability():
    m = get_model("poly_roots")
    a = 0.7
    p = m.param_vector({"a": a})
    r = search_equilibria(m.funcs, p, [-2.0, -2.0], [2.0, 2.0], 8)
    expected = np.array([(x, y) for x in (-1.0, 0.0, 1.0) for y in (-a, a)])
    order = match_roots(r.solutions, expected, ROOT_TOL)
    assert_no_duplicates(r.solutions)
    assert np.all(r.residuals < ROOT_TOL)
    assert r.inside.all()
    for e, j in zip(expected, order):
        jac = np.diag([3 * e[0] ** 2 - 1, 2 * e[1]])
        ev = np.linalg.eigvals(jac)
        assert r.stability[j] == reference_class(ev)
        assert_same_spectrum(r.eigenvalues[j], ev, 1e-8)
    # stable only at x = 0, y = -a (eigenvalues -1, -2a)
    assert sum(r.stability == Stability.STABLE) == 1
    assert r.cells_total == 64
    assert r.cells_excluded > 0
    assert r.newton_starts == r.cells_total - r.cells_excluded
    assert r.duplicates_merged == r.newton_converged - 6


@pytest.mark.parametrize("cells", [3, 5, 8, 13, (7, 4)])
def test_circle_hyperbola_four_roots(cells):
    r = search_equilibria(fd_funcs(_circle_hyperbola), np.zeros(1), [-3.0, -3.0], [3.0, 3.0], cells)
    expected = circle_hyperbola_roots()
    inside = r.solutions[r.inside]
    order = match_roots(inside, expected, ROOT_TOL)
    assert_no_duplicates(r.solutions)
    assert r.cells_excluded > 0
    for e, j in zip(expected, order):
        ev = np.linalg.eigvals(circle_hyperbola_jac(e))
        assert r.stability[r.inside][j] == reference_class(ev)


@pytest.mark.parametrize("cells", [4, 6, (5, 6, 7), 10])
def test_three_dim_eight_roots(cells):
    r = search_equilibria(fd_funcs(_tri8), np.zeros(1), [-2.0, -3.0, -3.0], [2.0, 3.0, 3.0], cells)
    expected = tri8_roots()
    order = match_roots(r.solutions, expected, ROOT_TOL)
    assert_no_duplicates(r.solutions)
    assert r.cells_excluded > 0
    for e, j in zip(expected, order):
        ev = np.linalg.eigvals(tri8_jac(e))
        assert r.stability[j] == reference_class(ev)
    # exactly one root has all eigenvalues 2x, 2y, 2z negative
    assert list(r.stability).count(Stability.STABLE) == 1


@pytest.mark.parametrize("gamma", [0.2, -0.2])
def test_all_stability_classes(gamma):
    r = search_equilibria(fd_funcs(_duffing_z), np.array([gamma]), [-2.0, -2.0, -2.0], [2.0, 2.0, 2.0], 6)
    expected = duffing_z_roots()
    order = match_roots(r.solutions, expected, ROOT_TOL)
    classes = set()
    for e, j in zip(expected, order):
        ev = np.linalg.eigvals(duffing_z_jac(e, gamma))
        assert_same_spectrum(r.eigenvalues[j], ev, 1e-7)
        assert r.stability[j] == reference_class(ev)
        classes.add(int(r.stability[j]))
    if gamma > 0:  # foci at x = +-1 unstable: z = -1 oscillatory, z = +1 mixed; x = 0 saddles
        assert classes == {Stability.APERIODIC, Stability.OSCILLATORY, Stability.MIXED}
    else:
        assert classes == {Stability.STABLE, Stability.APERIODIC}


def test_deflation_finds_roots_the_grid_misses():
    d = 0.05
    funcs = fd_funcs(_close_cubic)
    p = np.array([d])
    lo, hi = [-0.9, -1.0], [1.1, 1.0]
    plain = search_equilibria(funcs, p, lo, hi, (1, 1))
    assert plain.n_solutions == 1  # a single start in the only cell
    defl = search_equilibria(funcs, p, lo, hi, (1, 1), deflation=True)
    expected = np.array([(-d, 0.0), (0.0, 0.0), (d, 0.0)])
    match_roots(defl.solutions, expected, ROOT_TOL)
    assert defl.deflation_found == 2
    assert list(defl.origin).count(1) == 2
    assert np.all(defl.residuals < ROOT_TOL)
    # eigenvalues (3x^2 - d^2, 1): every root is unstable through y' = y, with real eigenvalues
    assert np.all(defl.stability == Stability.APERIODIC)


def test_deflation_respects_root_budget():
    funcs = fd_funcs(_close_cubic)
    r = search_equilibria(funcs, np.array([0.05]), [-0.9, -1.0], [1.1, 1.0], (1, 1), deflation=True, max_deflation_roots=1)
    assert r.n_solutions == 2 and r.deflation_found == 1
    assert any("max_deflation_roots" in msg for msg in r.messages)


def _numpy_active_mask(f, lower, upper, counts):
    """Independent sign-exclusion: evaluate f at each cell's 2^n vertices directly."""
    n = len(lower)
    mask = []
    grids = [np.linspace(lower[i], upper[i], counts[i] + 1) for i in range(n)]
    for idx in itertools.product(*[range(c) for c in counts]):
        vals = []
        for corner in itertools.product((0, 1), repeat=n):
            x = np.array([grids[i][idx[i] + corner[i]] for i in range(n)])
            out = np.empty(n)
            f(x, np.zeros(1), out)
            vals.append(out)
        vals = np.array(vals)
        excluded = np.any(np.all(vals > 0, axis=0) | np.all(vals < 0, axis=0))
        mask.append(not excluded)
    return np.array(mask)


@pytest.mark.parametrize(
    "rhs, lower, upper, counts",
    [
        (_circle_hyperbola, [-3.0, -2.5], [3.0, 3.5], [5, 7]),
        (_tri8, [-2.0, -3.0, -3.0], [2.0, 3.0, 3.0], [3, 4, 5]),
    ],
)
def test_exclusion_mask_matches_direct_vertex_check(rhs, lower, upper, counts):
    stats = np.zeros(N_STATS, dtype=np.int64)
    act = active_cells(rhs, np.zeros(1), np.array(lower), np.array(upper), np.array(counts, dtype=np.int64), stats)
    ref = _numpy_active_mask(rhs, lower, upper, counts)
    assert np.array_equal(act, ref)
    assert 0 < stats[1] < stats[0] == np.prod(counts)


def test_grid_limits_refused_clearly():
    assert default_cells(5) == (8,) * 5
    assert default_cells(13) == (2,) * 13
    assert np.prod(default_cells(7)) <= 100_000
    with pytest.raises(ValueError, match="too large"):
        search_equilibria(fd_funcs(_tri8), np.zeros(1), -np.ones(3), np.ones(3), int(round(MAX_CELLS ** (1 / 3))) + 2)
    with pytest.raises(ValueError, match="invalid search box"):
        search_equilibria(fd_funcs(_tri8), np.zeros(1), np.ones(3), np.ones(3), 4)
    with pytest.raises(ValueError, match="entries"):
        search_equilibria(fd_funcs(_tri8), np.zeros(1), -np.ones(3), np.ones(3), (4, 4))


def test_root_outside_box_is_dropped_or_flagged():
    # circle-hyperbola roots at |x| = 1.932, 0.518: the box [0.3, 1.5]^2 holds none of the
    # x = 1.932 pair; with margin 0 nothing outside the box may be returned
    r = search_equilibria(fd_funcs(_circle_hyperbola), np.zeros(1), [0.3, 0.3], [1.5, 1.5], 10, margin=0.0)
    assert r.n_solutions == 0
    r = search_equilibria(fd_funcs(_circle_hyperbola), np.zeros(1), [0.3, 0.3], [2.5, 2.5], 10, margin=0.0)
    match_roots(r.solutions, circle_hyperbola_roots()[:2], ROOT_TOL)
    assert r.inside.all()


def test_stability_class_codes():
    c = lambda *e: classify(np.array(e, dtype=complex))
    assert c(-1, -2 + 3j, -2 - 3j) == Stability.STABLE
    assert c(1e-12, -1) == Stability.STABLE  # neutral within tolerance
    assert c(0.5, -1) == Stability.APERIODIC
    assert c(0.1 + 2j, 0.1 - 2j, -3) == Stability.OSCILLATORY
    assert c(0.5, 0.1 + 2j, 0.1 - 2j) == Stability.MIXED
    assert stability_class(np.array([1e-6 + 0j]), 1e-5) == Stability.STABLE


def test_second_process_hits_cache():
    code = (
        "import json, numpy as np\n"
        "from krit_cli.models import get_model\n"
        "from krit_cli.numerics.equilibria import search\n"
        "m = get_model('poly_roots')\n"
        "search.search_equilibria(m.funcs, m.param_vector(), [-2, -2], [2, 2], 4)\n"
        "print(json.dumps({f: sum(getattr(search, f).stats.cache_hits.values()) for f in "
        "('active_cells', 'newton_search', 'eigen_stability')}))\n"
    )
    for _ in range(2):
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    hits = json.loads(out.stdout.strip().splitlines()[-1])
    assert all(v >= 1 for v in hits.values()), hits


@njit(RHS_SIG, cache=True)
def _rotated_product(x, p, out):
    # f_i(x) = prod_j (y_i - r_ij), y = Q^T x; p packs Q (3x3, row-major) then r (3x3)
    n = 3
    for i in range(n):
        y = 0.0
        for k in range(n):
            y += p[k * n + i] * x[k]
        v = 1.0
        for j in range(n):
            v *= y - p[n * n + i * n + j]
        out[i] = v


@pytest.mark.parametrize("seed", range(6))
def test_rotated_product_system_27_roots(seed):
    """The 27 roots x = Q r of a rotated product system (those inside the box); each f_i's zero set is 3 parallel planes
    0.45 apart, more than a cell diagonal (0.2 sqrt 3), so a cell holding a root always sees
    both signs of every f_i: exclusion must keep that cell."""
    rng = np.random.default_rng(seed)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    r = np.array([rng.uniform(-0.1, 0.1) + np.array([-0.45, 0.0, 0.45]) for _ in range(3)])
    r += rng.uniform(-0.03, 0.03, size=(3, 3))  # plane spacing >= 0.39 > 0.2 sqrt(3)
    p = np.concatenate([q.ravel(), r.ravel()])
    expected = np.array([q @ np.array([r[0, a], r[1, b], r[2, c]]) for a in range(3) for b in range(3) for c in range(3)])
    lo, hi = -np.ones(3), np.ones(3)
    expected = expected[np.all(np.abs(expected) < 0.999, axis=1)]
    assert expected.shape[0] >= 20
    counts = np.array([10, 10, 10], dtype=np.int64)
    stats = np.zeros(N_STATS, dtype=np.int64)
    act = active_cells(_rotated_product, p, lo, hi, counts, stats)
    for e in expected:
        idx = np.floor((e - lo) / (hi - lo) * counts).astype(int)
        assert act[np.ravel_multi_index(tuple(idx), tuple(counts))]
    assert stats[1] > 0
    res = search_equilibria(fd_funcs(_rotated_product), p, lo, hi, 10)
    match_roots(res.solutions[res.inside], expected, ROOT_TOL)
    assert_no_duplicates(res.solutions)


@njit(RHS_SIG, cache=True)
def _sqrt_system(x, p, out):
    out[0] = np.sqrt(x[0]) - 0.5  # NaN for x < 0
    out[1] = x[1] + 0.1 * x[0]


def test_nonfinite_rhs_is_survived_and_counted():
    r = search_equilibria(fd_funcs(_sqrt_system), np.zeros(1), [-1.0, -1.0], [1.0, 1.0], 6)
    match_roots(r.solutions, np.array([[0.25, -0.025]]), ROOT_TOL)
    assert r.newton_starts == r.newton_converged + r.newton_left_box + r.newton_failed
    assert r.newton_failed > 0 and r.messages  # the starts at x < 0 meet NaN
