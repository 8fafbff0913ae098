"""Pseudo-arclength continuation with detection/location (numerics.equilibria).

References are closed forms derived independently of the code (stated in each test).
"""

import numpy as np
import pytest
from numba import njit
from scipy.optimize import brentq

from krit_cli.models import get_model
from krit_cli.numerics.core.derivatives import missing_jacobian
from krit_cli.numerics.equilibria import continue_equilibrium, continue_with_branch_switching
from krit_cli.numerics.core.results import BranchStatus, ContinuationSettings, SpecialKind, Stability
from krit_cli.numerics.core.signatures import RHS_SIG, ModelFunctions


def kinds(br, kind):
    return [s for s in br.special if s.kind == kind]


def fd_funcs(model):
    return ModelFunctions(model.rhs, missing_jacobian, False)


def test_saddle_node_fold_at_zero():
    m = get_model("saddle_node")
    s = ContinuationSettings(param_min=-1.0, param_max=2.0, direction=-1, max_points=500)
    br = continue_equilibrium(m.funcs, [1.0, 0.0], m.param_vector({"mu": 1.0}), 0, s)
    assert br.status == BranchStatus.RANGE
    lps = kinds(br, SpecialKind.LP)
    assert len(lps) == 1 and not kinds(br, SpecialKind.BP) and not kinds(br, SpecialKind.HB)
    lp = lps[0]
    assert lp.located
    assert abs(lp.param) <= 1e-10 and abs(lp.x[0]) <= 1e-8
    assert lp.residual <= 1e-10 and abs(lp.test_value) <= 1e-8
    # branch: mu = x^2 exactly on every point; ends exactly on mu = 2 (lower half, x = -sqrt 2)
    P = br.points
    np.testing.assert_allclose(P[:, 2], P[:, 0] ** 2, atol=1e-10)
    assert P[-1, 2] == 2.0 and P[-1, 0] == pytest.approx(-np.sqrt(2.0), abs=1e-12)
    # stability: x > 0 stable, x < 0 aperiodic (eigenvalue -2x)
    assert np.all(br.stability[P[:, 0] > 1e-3] == Stability.STABLE)
    assert np.all(br.stability[P[:, 0] < -1e-3] == Stability.APERIODIC)


def test_transcritical_is_bp_not_lp():
    m = get_model("transcritical")
    s = ContinuationSettings(param_min=-1.0, param_max=1.0)
    br = continue_equilibrium(m.funcs, [0.0, 0.0], m.param_vector({"mu": -1.0}), 0, s)
    bps = kinds(br, SpecialKind.BP)
    assert len(bps) == 1 and not kinds(br, SpecialKind.LP)
    assert bps[0].located and abs(bps[0].param) <= 1e-10


def test_pitchfork_branch_switching_closed_form():
    m = get_model("pitchfork")
    s = ContinuationSettings(param_min=-1.0, param_max=1.0)
    branches = continue_with_branch_switching(m.funcs, [np.array([0.0, 0.0, -1.0])], m.param_vector({"mu": -1.0}), 0, s)
    trivial = branches[0]
    bps = kinds(trivial, SpecialKind.BP)
    assert len(bps) == 1 and not kinds(trivial, SpecialKind.LP)
    assert abs(bps[0].param) <= 1e-10
    new = [b for b in branches if b.parent == trivial.id]
    assert len(new) == 2
    signs = sorted(np.sign(b.points[-1, 0]) for b in new)
    assert signs == [-1.0, 1.0]
    for b in new:
        assert b.origin == f"BP of branch {trivial.id}"
        assert b.status == BranchStatus.RANGE and b.points[-1, 2] == 1.0
        P = b.points[1:]  # after the prepended BP
        np.testing.assert_allclose(P[:, 2], P[:, 0] ** 2, atol=1e-10)
        far = P[:, 2] > 1e-4
        np.testing.assert_allclose(np.abs(P[far, 0]), np.sqrt(P[far, 2]), rtol=1e-8)
        # supercritical pitchfork: the nontrivial branches are stable
        assert np.all(b.stability[1:][far] == Stability.STABLE)
    # no duplicate branches: exactly trivial (2 directions) + 2 new
    assert len(branches) == 4


@pytest.mark.parametrize("c", [-1.0, 0.7])
def test_hopf_normal_form_l1(c):
    m = get_model("hopf_normal_form")
    omega = 2.0
    p = np.array([-1.0, omega, c, 0.5])
    br = continue_equilibrium(m.funcs, [0.0, 0.0], p, 0, ContinuationSettings(param_min=-1.0, param_max=1.0))
    hbs = kinds(br, SpecialKind.HB)
    assert len(hbs) == 1
    hb = hbs[0]
    # FD Jacobian (no analytic one): location limited by its truncation error ~ c h^2, h ~ 6e-6
    assert hb.located and abs(hb.param) <= 1e-10
    assert hb.omega == pytest.approx(omega, rel=1e-9)
    # normalisation <q, q> = 1/2 gives l1 = c / omega for this normal form
    assert hb.l1 == pytest.approx(c / omega, rel=1e-6)
    assert hb.criticality == ("supercritical" if c < 0 else "subcritical")
    A = m.jacobian(hb.x, np.r_[hb.param, p[1:]])
    np.testing.assert_allclose(A @ hb.eigvec, 1j * hb.omega * hb.eigvec, atol=1e-8)
    # stability: stable focus below, oscillatory unstable above
    assert br.stability[0] == Stability.STABLE and br.stability[-1] == Stability.OSCILLATORY


@pytest.mark.parametrize("analytic", [True, False])
def test_lorenz_bp_and_subcritical_hopf(analytic):
    m = get_model("lorenz")
    funcs = m.funcs if analytic else fd_funcs(m)
    s = ContinuationSettings(param_min=0.0, param_max=30.0, ds_max=0.5)
    branches = continue_with_branch_switching(funcs, [np.array([0.0, 0.0, 0.0, 0.5])], m.param_vector({"r": 0.5}), 0, s)
    trivial = branches[0]
    bps = kinds(trivial, SpecialKind.BP)
    assert len(bps) == 1 and bps[0].param == pytest.approx(1.0, rel=1e-10)
    # the trivial branch has a neutral saddle (real pair +-mu) that must not be a Hopf point
    assert not kinds(trivial, SpecialKind.HB)
    new = [b for b in branches if b.parent == trivial.id]
    assert len(new) == 2
    b_ = 8.0 / 3.0
    r_h = 470.0 / 19.0
    for br in new:
        P = br.points
        np.testing.assert_allclose(np.abs(P[:, 0]), np.sqrt(b_ * (P[:, 3] - 1.0)), rtol=1e-7, atol=1e-9)
        hbs = kinds(br, SpecialKind.HB)
        assert len(hbs) == 1
        hb = hbs[0]
        assert hb.located and hb.param == pytest.approx(r_h, rel=1e-8)
        c = np.sqrt(b_ * (r_h - 1.0))
        np.testing.assert_allclose(np.abs(hb.x), [c, c, r_h - 1.0], rtol=1e-8)
        # characteristic polynomial l^3 + (s+b+1) l^2 + b(s+r) l + 2 b s (r-1): omega^2 = b (s + r_H)
        assert hb.omega == pytest.approx(np.sqrt(b_ * (10.0 + r_h)), rel=1e-8)
        assert hb.l1 > 0 and hb.criticality == "subcritical"


# -------- A -> B reaction: closed forms along the curve parametrised by s = u2
# equilibrium: u1 = (1 + p3) s / p2, E = p1 exp(s) = u1 / (1 - u1), p1 = E exp(-s)
# Jacobian: [[-1 - E, u1], [-p2 E, -1 + p2 u1 - p3]]
# det(s) = (1 + E)(1 + p3 - p2 u1) + p2 u1 E,  trace(s) = -2 - E + p2 u1 - p3


def _ab_closed_forms(p2, p3):
    def u1(s):
        return (1 + p3) * s / p2

    def E(s):
        return u1(s) / (1 - u1(s))

    def det(s):
        return (1 + E(s)) * (1 + p3 - p2 * u1(s)) + p2 * u1(s) * E(s)

    def tr(s):
        return -2 - E(s) + p2 * u1(s) - p3

    smax = p2 / (1 + p3) * (1 - 1e-9)
    grid = np.linspace(1e-6, smax, 20001)

    def roots(f):
        v = np.array([f(g) for g in grid])
        idx = np.nonzero(np.sign(v[:-1]) != np.sign(v[1:]))[0]
        return [brentq(f, grid[i], grid[i + 1], xtol=1e-15, rtol=1e-15) for i in idx]

    folds = [(E(s) * np.exp(-s), u1(s), s) for s in roots(det)]
    hopfs = [(E(s) * np.exp(-s), u1(s), s) for s in roots(tr) if det(s) > 0]
    return folds, hopfs


@pytest.mark.parametrize("p3", [2.0, 1.5])
def test_ab_reaction_closed_form_folds_and_hopf(p3):
    p2 = 14.0
    m = get_model("ab_reaction")
    p = m.param_vector({"p1": 0.0, "p2": p2, "p3": p3})
    s = ContinuationSettings(param_min=0.0, param_max=0.3, max_points=3000, ds_max=0.05)
    br = continue_equilibrium(m.funcs, [0.0, 0.0], p, 0, s)
    folds, hopfs = _ab_closed_forms(p2, p3)
    # the window p1 <= 0.3 covers u2 up to where p1(s) leaves it; keep references inside
    folds = [f for f in folds if f[0] <= 0.3]
    hopfs = [h for h in hopfs if h[0] <= 0.3 and h[2] <= br.points[:, 1].max()]
    assert len(folds) == 2
    lps = kinds(br, SpecialKind.LP)
    hbs = kinds(br, SpecialKind.HB)
    assert len(lps) == len(folds) and len(hbs) == len(hopfs) >= 1
    for ref, sp in zip(sorted(folds, key=lambda f: f[2]), sorted(lps, key=lambda s_: s_.x[1])):
        assert sp.located
        assert sp.param == pytest.approx(ref[0], rel=1e-8)
        np.testing.assert_allclose(sp.x, ref[1:], rtol=1e-8)
    for ref, sp in zip(sorted(hopfs, key=lambda h: h[2]), sorted(hbs, key=lambda s_: s_.x[1])):
        assert sp.located
        assert sp.param == pytest.approx(ref[0], rel=1e-8)
        np.testing.assert_allclose(sp.x, ref[1:], rtol=1e-8)
        assert np.isfinite(sp.l1)
    # every branch point satisfies the closed form u1 = (1 + p3) u2 / p2
    np.testing.assert_allclose(br.points[:, 0], (1 + p3) * br.points[:, 1] / p2, rtol=1e-9, atol=1e-12)


def test_ab_reaction_l1_fd_vs_analytic_jacobian():
    """The Lyapunov coefficient by the analytic-Jacobian and the FD-Jacobian paths agree."""
    m = get_model("ab_reaction")
    p = m.param_vector({"p1": 0.0, "p2": 14.0, "p3": 2.0})
    s = ContinuationSettings(param_min=0.0, param_max=0.3, max_points=3000, ds_max=0.05)
    a = continue_equilibrium(m.funcs, [0.0, 0.0], p, 0, s)
    f = continue_equilibrium(fd_funcs(m), [0.0, 0.0], p, 0, s)
    assert [sp.kind for sp in a.special] == [sp.kind for sp in f.special]
    for sa, sf in zip(a.special, f.special):
        assert sf.param == pytest.approx(sa.param, rel=1e-8)
        if sa.kind == SpecialKind.HB:
            assert sf.l1 == pytest.approx(sa.l1, rel=1e-5)
    assert a.n_points == f.n_points
    np.testing.assert_allclose(f.points, a.points, rtol=1e-7, atol=1e-9)


@njit(RHS_SIG, cache=True)
def _neutral_saddle(x, p, out):
    # eigenvalues at x = 0: mu - 1, 1, -1 +- 2i; (mu - 1) + 1 = 0 at mu = 0 with a real pair
    out[0] = (p[0] - 1.0) * x[0] + x[1] * x[1]
    out[1] = x[1] + x[0] * x[0]
    out[2] = -x[2] + 2.0 * x[3] + x[0] * x[2]
    out[3] = -2.0 * x[2] - x[3]


def test_neutral_saddle_rejected():
    funcs = ModelFunctions(_neutral_saddle, missing_jacobian, False)
    s = ContinuationSettings(param_min=-0.5, param_max=0.5)
    br = continue_equilibrium(funcs, np.zeros(4), np.array([-0.5]), 0, s)
    assert br.status == BranchStatus.RANGE
    assert not kinds(br, SpecialKind.HB)
    ns = kinds(br, SpecialKind.NS)
    assert len(ns) == 1 and abs(ns[0].param) <= 1e-8
    assert np.all(br.stability == Stability.APERIODIC)


def test_start_failed():
    m = get_model("saddle_node")
    br = continue_equilibrium(m.funcs, [0.5, 0.0], m.param_vector({"mu": -1.0}), 0, ContinuationSettings())
    assert br.status == BranchStatus.START_FAILED and not br.status.ok
    assert br.n_points == 0 and "did not converge" in br.message


@njit(RHS_SIG, cache=True)
def _circle(x, p, out):
    out[0] = x[0] * x[0] + p[0] * p[0] - 1.0
    out[1] = -x[1]


def test_circle_closes():
    funcs = ModelFunctions(_circle, missing_jacobian, False)
    s = ContinuationSettings(ds=0.05, ds_max=0.1, max_points=2000)
    br = continue_equilibrium(funcs, [1.0, 0.0], np.array([0.0]), 0, s)
    assert br.status == BranchStatus.CLOSED
    P = br.points
    np.testing.assert_allclose(P[:, 0] ** 2 + P[:, 2] ** 2, 1.0, atol=1e-10)
    np.testing.assert_array_equal(P[-1], P[0])
    # went once around: arclength 2 pi
    L = np.sum(np.linalg.norm(np.diff(P, axis=0), axis=1))
    assert L == pytest.approx(2 * np.pi, rel=2e-3)
    assert len(kinds(br, SpecialKind.LP)) == 2  # folds at mu = +-1
    for lp in kinds(br, SpecialKind.LP):
        assert abs(abs(lp.param) - 1.0) <= 1e-10


def test_point_budget_and_range_end():
    m = get_model("saddle_node")
    p = m.param_vector({"mu": 1.0})
    s = ContinuationSettings(max_points=17, param_max=100.0)
    br = continue_equilibrium(m.funcs, [1.0, 0.0], p, 0, s)
    assert br.status == BranchStatus.MAX_POINTS and br.n_points == 17
    s = ContinuationSettings(param_max=1.234567, ds_max=0.05)
    br = continue_equilibrium(m.funcs, [1.0, 0.0], p, 0, s)
    assert br.status == BranchStatus.RANGE and br.points[-1, 2] == 1.234567
    assert br.points[-1, 0] == pytest.approx(np.sqrt(1.234567), rel=1e-12)


def test_branch_switching_deduplicates_transcritical():
    """Starts on both branches of x' = mu x - x^2: the BP is seen from both, no branch twice."""
    m = get_model("transcritical")
    p = m.param_vector({"mu": -1.0})
    s = ContinuationSettings(param_min=-2.0, param_max=2.0)
    starts = [np.array([0.0, 0.0, -1.0]), np.array([-1.0, 0.0, -1.0])]
    branches = continue_with_branch_switching(m.funcs, starts, p, 0, s)
    assert len(branches) == 4 and all(b.origin == "start" for b in branches)
    one = continue_with_branch_switching(m.funcs, starts[:1], p, 0, s)
    assert len(one) == 4
    new = [b for b in one if b.parent is not None]
    assert len(new) == 2
    for b in new:
        np.testing.assert_allclose(b.points[:, 0], b.points[:, 2], atol=1e-10)  # x = mu
        assert abs(b.points[-1, 2]) == 2.0
    assert len(continue_with_branch_switching(m.funcs, starts[:1], p, 0, s, max_branches=3)) == 3


@njit(RHS_SIG, cache=True)
def _pitchfork_loop(x, p, out):
    """x' = x (1 - mu^2 - x^2), y' = -y: the trivial branch x = 0 and the circle x^2 + mu^2 = 1,
    which meet in two pitchforks at mu = -1 and mu = +1."""
    out[0] = x[0] * (1.0 - p[0] * p[0] - x[0] * x[0])
    out[1] = -x[1]


def test_loop_between_two_branch_points_is_traced_once():
    """Each half of the circle leaves the BP at mu = -1, reaches the BP at mu = +1 (already
    switched at from the trivial branch) and stops there (JOINED); the directions queued at
    mu = +1 are then on computed branches and skipped: 1 trivial + 2 half circles, however
    large the budget, each on x^2 + mu^2 = 1 to 1e-10 and ending at mu = +1 to 1e-10."""
    funcs = ModelFunctions(_pitchfork_loop, missing_jacobian, False)
    s = ContinuationSettings(param_min=-2.0, param_max=2.0, ds=0.01, ds_max=0.05, max_points=5000)
    branches = continue_with_branch_switching(funcs, [np.array([0.0, 0.0, -2.0])], np.array([-2.0]), 0, s,
                                              both_directions=False, max_branches=20)
    trivial = branches[0]
    assert sorted(round(sp.param, 9) for sp in kinds(trivial, SpecialKind.BP)) == [-1.0, 1.0]
    halves = branches[1:]
    assert len(halves) == 2
    assert sorted(np.sign(b.points[len(b.points) // 2, 0]) for b in halves) == [-1.0, 1.0]
    for b in halves:
        assert b.status == BranchStatus.JOINED and b.status.ok
        P = b.points
        np.testing.assert_allclose(P[:, 0] ** 2 + P[:, 2] ** 2, 1.0, atol=1e-10)
        assert abs(P[0, 2] + 1.0) < 1e-10 and abs(P[-1, 2] - 1.0) < 1e-10 and abs(P[-1, 0]) < 1e-10
        assert np.all(np.abs(P[:, 2]) <= 1.0 + 1e-10)  # no point beyond the joined branch point


def test_start_exactly_on_branch_point_with_tangent():
    from krit_cli.numerics.equilibria import branch_directions

    m = get_model("pitchfork")
    s = ContinuationSettings(param_min=-1.0, param_max=1.0)
    br = continue_equilibrium(m.funcs, [0.0, 0.0], m.param_vector({"mu": -1.0}), 0, s)
    bp = [sp for sp in br.special if sp.kind == SpecialKind.BP][0]
    starts = branch_directions(m.funcs, bp, m.param_vector(), 0)
    assert len(starts) == 2
    t2 = starts[0][1]
    assert abs(t2[2]) <= 1e-6 and abs(abs(t2[0]) - 1.0) <= 1e-6  # new branch leaves along x
    b = continue_equilibrium(m.funcs, starts[0][0][:2], np.array([starts[0][0][2]]), 0, s, tangent=t2)
    assert b.status == BranchStatus.RANGE and "singular start" in b.message
    np.testing.assert_allclose(b.points[:, 2], b.points[:, 0] ** 2, atol=1e-10)


def test_second_process_loads_entries_from_cache():
    """The numba entry points are cached on disk: a fresh process loads them (no compilation)."""
    import subprocess
    import sys

    # make sure this process compiled/loaded everything once
    m = get_model("ab_reaction")
    continue_equilibrium(m.funcs, [0.0, 0.0], m.param_vector({"p1": 0.0}), 0,
                         ContinuationSettings(param_min=0.0, param_max=0.2, ds_max=0.05))
    code = (
        "from krit_cli.numerics.equilibria import kernel as e, locate as l, detect as b\n"
        "from krit_cli.numerics.core import newton as n\n"
        "ds = [e.continue_entry, l.locate_entry, l.augmented_jacobian_entry, n.newton_entry, b.lyapunov_entry]\n"
        "print(sum(sum(d.stats.cache_hits.values()) for d in ds), sum(sum(d.stats.cache_misses.values()) for d in ds))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=600)
    hits, misses = map(int, out.stdout.split())
    assert hits == 5 and misses == 0


@njit(RHS_SIG, cache=True)
def _two_hopf(x, p, out):
    """Two uncoupled Hopf normal forms, z_k' = (mu - d_k + i w_k) z_k - |z_k|^2 z_k with
    d = (0, 1e-3), w = (1, 2.5): Hopf points at mu = 0 and mu = 1e-3, closer than one step."""
    mu = p[0]
    for k, (d, w) in enumerate(((0.0, 1.0), (1e-3, 2.5))):
        a, b = x[2 * k], x[2 * k + 1]
        r2 = a * a + b * b
        out[2 * k] = (mu - d) * a - w * b - r2 * a
        out[2 * k + 1] = w * a + (mu - d) * b - r2 * b


def test_two_hopf_points_inside_one_step_are_both_found():
    """With ds_max = 0.05 both pairs cross the imaginary axis inside one step and the Hopf test's
    sign is unchanged across it; the eigenvalue count catches it, the step is refined, and both
    Hopf points are located (mu = 0 and 1e-3 to 1e-10, frequencies 1 and 2.5)."""
    funcs = ModelFunctions(_two_hopf, missing_jacobian, False)
    s = ContinuationSettings(param_min=-0.5, param_max=0.5, ds=0.05, ds_max=0.05)
    b = continue_equilibrium(funcs, np.zeros(4), np.array([-0.5]), 0, s)
    hb = sorted(kinds(b, SpecialKind.HB), key=lambda sp: sp.param)
    assert [round(sp.param, 10) for sp in hb] == [0.0, 1e-3]
    assert [sp.omega for sp in hb] == pytest.approx([1.0, 2.5], rel=1e-8)
    assert all(sp.l1 < 0 for sp in hb)


@njit(RHS_SIG, cache=True)
def _slow_hopf(x, p, out):
    """x' = mu - x and a pair with Re = 3e-8 mu, Im = 1 (Hopf at mu = 0): its real part enters
    the band |Re| <= 1e-8 of numerics.stability at mu = -1/3, crosses 0 at mu = 0 and leaves the
    band at mu = +1/3, in three different steps."""
    mu = p[0]
    out[0] = mu - x[0]
    out[1] = 3e-8 * mu * x[1] - x[2]
    out[2] = x[1] + 3e-8 * mu * x[2]


def test_a_slow_crossing_through_the_neutral_band_does_not_refine_steps():
    """The event-count check counts an eigenvalue only when it passes the whole band |Re| <= tol
    within one step, so leaving the band one step after the Hopf test changed sign is not taken
    for a missed event: mu in [-1, 1] at ds = ds_max = 0.1 (mu is the only moving coordinate,
    with x = mu: arclength 2 sqrt 2, 29 steps), one Hopf point at mu = 0."""
    funcs = ModelFunctions(_slow_hopf, missing_jacobian, False)
    s = ContinuationSettings(param_min=-1.0, param_max=1.0, ds=0.1, ds_max=0.1)
    b = continue_equilibrium(funcs, np.array([-1.0, 0.0, 0.0]), np.array([-1.0]), 0, s)
    assert b.status == BranchStatus.RANGE and b.points[-1, 3] == 1.0
    assert b.n_points <= 32
    hb = kinds(b, SpecialKind.HB)
    assert len(hb) == 1 and abs(hb[0].param) < 1e-8
