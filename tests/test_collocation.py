"""Orthogonal collocation for periodic orbits against closed forms and direct simulation.

References: Hopf normal form z' = (mu + i w) z + (c + i d)|z|^2 z (radius sqrt(-mu/c), period
2 pi/(w + d r^2), non-trivial multiplier exp(-2 mu T)); the quintic normal form with a fold of
cycles at mu = -c^2/4; Brusselator and Van der Pol against scipy solve_ivp (rtol 1e-12);
the condensed linear solve against a dense solve of the same system.
"""

import math

import numpy as np
import pytest
from numba import njit
from scipy.integrate import solve_ivp

from krit_cli.models import get_model
from krit_cli.numerics.orbits import collocation as col
from krit_cli.numerics.orbits import families as O
from krit_cli.numerics.core.derivatives import missing_jacobian
from krit_cli.numerics.core.signatures import RHS_SIG, ModelFunctions


@njit(RHS_SIG, cache=True)
def _quintic_hopf(x, p, out):
    """z' = (mu + i w) z + c |z|^2 z - |z|^4 z (real form); p = (mu, w, c)."""
    mu, w, c = p[0], p[1], p[2]
    r2 = x[0] * x[0] + x[1] * x[1]
    g = mu + c * r2 - r2 * r2
    out[0] = g * x[0] - w * x[1]
    out[1] = w * x[0] + g * x[1]


QUINTIC = ModelFunctions(_quintic_hopf, missing_jacobian, False)


def _hopf_nf_branch(ntst, d=0.7, max_points=25):
    m = get_model("hopf_normal_form")
    p = np.array([0.0, 1.3, -1.0, d])
    q = np.array([1.0, -1j])  # A q = i w q for A = [[0, -w], [w, 0]]
    st = O.orbit_from_hopf(m.funcs, np.zeros(2), 0.0, 1.3, q, p, 0, amplitude=0.02, ntst=ntst, ncol=4)
    s = O.OrbitSettings(ntst=ntst, max_points=max_points, ds=0.05, ds_max=0.2, param_max=0.6)
    return O.continue_orbits(m.funcs, st, p, 0, s), p


@pytest.mark.parametrize("ntst", [20, 50])
def test_hopf_normal_form_radius_period_multiplier(ntst):
    br, p = _hopf_nf_branch(ntst)
    w, c, d = p[1], p[2], p[3]
    assert br.status.ok, br.message
    assert br.n_points >= 6
    assert br.params.max() > 0.2  # the family really moved away from the Hopf point
    for o in br.orbits:
        mu = o.param
        assert mu > 0.0  # supercritical: orbits on the unstable side of the equilibrium
        r = np.sqrt(-mu / c)
        radius = np.hypot(o.x[:, 0], o.x[:, 1])
        assert np.max(np.abs(radius - r)) < 1e-8
        assert abs(o.period - 2 * np.pi / (w + d * r * r)) < 1e-8
        nontriv = o.multipliers[np.argmax(np.abs(o.multipliers - 1.0))]
        assert abs(nontriv - np.exp(-2.0 * mu * o.period)) < 1e-8
        assert o.trivial_error < 1e-8
        assert o.stable
        assert np.allclose(o.amplitude, 2 * r, atol=1e-8)


def test_quintic_fold_of_cycles_closed_form():
    """Subcritical Hopf (c = 1): unstable small orbits, a fold of cycles at mu = -c^2/4,
    r^2 = c/2, then stable large orbits."""
    p = np.array([0.0, 1.0, 1.0])
    q = np.array([1.0, -1j])
    st = O.orbit_from_hopf(QUINTIC, np.zeros(2), 0.0, 1.0, q, p, 0, amplitude=0.02, ntst=30)
    s = O.OrbitSettings(ntst=30, max_points=80, ds=0.05, ds_max=0.1, param_max=0.3, param_min=-1.0)
    br = O.continue_orbits(QUINTIC, st, p, 0, s)
    assert br.status == O.OrbitStatus.RANGE, br.message
    lpc = [sp for sp in br.special if sp.kind == O.OrbitSpecialKind.LPC]
    assert len(lpc) == 1
    sp = lpc[0]
    assert sp.located
    assert abs(sp.param + 0.25) < 1e-9
    r = np.hypot(sp.orbit.x[:, 0], sp.orbit.x[:, 1])
    assert np.max(np.abs(r - np.sqrt(0.5))) < 1e-5  # sqrt of the 1e-9 fold error
    # a second multiplier passes +1 at the fold: both multipliers are ~1 there
    assert np.max(np.abs(sp.multipliers - 1.0)) < 1e-4
    before = [o for o in br.orbits[: sp.index + 1] if np.hypot(*o.x[0]) < 0.69]
    after = [o for o in br.orbits[sp.index + 1:] if np.hypot(*o.x[0]) > 0.72]
    assert before and after
    assert not any(o.stable for o in before)
    assert all(o.stable for o in after)
    for o in br.orbits:  # radius from mu = r^4 - c r^2 on every orbit
        r2 = o.x[0, 0] ** 2 + o.x[0, 1] ** 2
        assert abs(o.param - (r2 * r2 - r2)) < 1e-8


def _events_period(model, p, x0, i_state, level, t_end):
    f = lambda t, x: model.evaluate(x, p)
    ev = lambda t, x: x[i_state] - level
    ev.direction = 1
    sol = solve_ivp(f, (0, t_end), x0, rtol=1e-12, atol=1e-12, method="DOP853", events=ev, dense_output=True)
    te = sol.t_events[0]
    T = te[-1] - te[-2]
    tt = np.linspace(te[-2], te[-1], 400001)
    xx = sol.sol(tt)
    return sol, T, xx.min(axis=1), xx.max(axis=1)


@pytest.mark.parametrize(
    "name,p,x0,level,ntst",
    [
        ("brusselator", [1.0, 2.3], [1.0, 1.5], 1.0, 80),
        ("van_der_pol", [1.0], [2.0, 0.0], 0.0, 60),
    ],
)
def test_orbit_from_simulation_vs_solve_ivp(name, p, x0, level, ntst):
    m = get_model(name)
    p = np.array(p)
    sol, T_ref, lo_ref, hi_ref = _events_period(m, p, x0, 0, level, 300.0)
    ts = np.linspace(200.0, 300.0, 50001)
    start = O.orbit_from_simulation(m.funcs, ts, sol.sol(ts).T, p, len(p) - 1, ntst=ntst)
    assert abs(start.T - T_ref) < 1e-3  # crossing-based estimate from the samples
    br = O.continue_orbits(m.funcs, start, p, len(p) - 1, O.OrbitSettings(ntst=ntst, max_points=1))
    o = br.orbits[0]
    assert o.param == p[-1]
    assert abs(o.period - T_ref) < 1e-8
    assert np.max(np.abs(o.max - hi_ref)) < 1e-6
    assert np.max(np.abs(o.min - lo_ref)) < 1e-6
    assert o.stable and o.trivial_error < 1e-8
    if name == "van_der_pol":
        assert abs(o.period - 6.663286859323130) < 1e-8  # literature value for mu = 1
        assert abs(o.max[0] - 2.008619860874843) < 1e-6


def test_brusselator_family_from_hopf_vs_simulation():
    """Hopf at b = 1 + a^2 with omega = a; the continued orbits agree with solve_ivp."""
    m = get_model("brusselator")
    a = 1.0
    bH = 1.0 + a * a
    p = np.array([a, bH])
    xH = np.array([a, bH / a])
    ev, V = np.linalg.eig(m.jacobian(xH, p))
    i = int(np.argmax(ev.imag))
    assert abs(ev[i].imag - a) < 1e-10 and abs(ev[i].real) < 1e-10
    st = O.orbit_from_hopf(m.funcs, xH, bH, ev[i].imag, V[:, i], p, 1, amplitude=1e-3, ntst=60)
    br = O.continue_orbits(m.funcs, st, p, 1, O.OrbitSettings(ntst=60, max_points=60, ds=0.05, param_max=2.4))
    assert br.status == O.OrbitStatus.RANGE, br.message
    assert abs(br.orbits[0].period - 2 * np.pi / a) < 1e-4
    o = min(br.orbits, key=lambda o: abs(o.param - 2.3))
    pp = np.array([a, o.param])
    _, T_ref, lo_ref, hi_ref = _events_period(m, pp, o.x[0], 0, 1.0, 200.0)
    assert abs(o.period - T_ref) < 1e-8
    assert np.max(np.abs(o.max - hi_ref)) < 1e-6
    assert np.max(np.abs(o.min - lo_ref)) < 1e-6


def _dense_from_blocks(E, bU, bg, br, N, m, n):
    """The full collocation Jacobian (rows: collocation, periodicity, phase, arclength)."""
    nU = (N * m + 1) * n
    A = np.zeros((nU + 2, nU + 2))
    rhs = np.zeros((nU + 2, 2))
    cT = (m + 1) * n
    for j in range(N):
        rows = slice(j * m * n, (j + 1) * m * n)
        A[rows, j * m * n: j * m * n + (m + 1) * n] = E[j][:, :cT]
        A[rows, nU:nU + 2] = E[j][:, cT:cT + 2]
        rhs[rows] = E[j][:, cT + 2:]
    r0 = N * m * n
    for a in range(n):
        A[r0 + a, a] = -1.0
        A[r0 + a, N * m * n + a] = 1.0
    A[nU:nU + 2, :nU] = bU.reshape(2, -1)
    A[nU:nU + 2, nU:] = bg
    rhs[nU:] = br
    return A, rhs


@pytest.mark.parametrize("ncol", [2, 4, 7])
def test_condensed_solve_matches_dense_solve(ncol):
    """Condensation + reduced sweep + back-substitution reproduce a dense solve of the same
    (N m + 1) n + 2 system, and the condensed monodromy matrix is the product of the
    interval transfer matrices X_{j+1} = -B_j^{-1} A_j ... read off the dense system."""
    m = get_model("lorenz")
    rng = np.random.default_rng(1)
    N, n = 12, 3
    p = np.array([20.0, 10.0, 8.0 / 3.0])
    z, w, L, D, cm = col.collocation_matrices(ncol)
    mesh = np.sort(np.concatenate([[0.0, 1.0], rng.uniform(0.02, 0.98, N - 1)]))
    U = rng.normal(size=(N * ncol + 1, n))
    U[-1] = U[0]
    Up = U + 0.01 * rng.normal(size=U.shape)
    tU = rng.normal(size=U.shape)
    mn, ncl = ncol * n, (ncol + 1) * n + 4
    E = np.zeros((N, mn, ncl))
    bU = np.zeros((2, N * ncol + 1, n))
    bg = np.zeros((2, 2))
    br = np.zeros((2, 2))
    sol = np.zeros((2, N * ncol + 1, n))
    solg = np.zeros((2, 2))
    Mon = np.zeros((n, n))
    sign = col.system_entry(m.rhs, m.jac, True, mesh, U, 2.0, p, 0, Up, Up, tU, 19.0, 0.3, 0.1, L, D, w,
                            E, bU, bg, br, sol, solg, Mon)
    assert sign != 0
    A, rhs = _dense_from_blocks(E, bU, bg, br, N, ncol, n)
    rhs[N * ncol * n: N * ncol * n + n, 0] = -(U[-1] - U[0])
    ref = np.linalg.solve(A, rhs)
    got = np.concatenate([sol.reshape(2, -1), solg], axis=1).T
    assert np.max(np.abs(got - ref)) < 1e-9 * max(1.0, np.max(np.abs(ref)))
    # monodromy: solve the collocation rows alone for X_N given X_0 = e_i (T, p fixed)
    nU = (N * ncol + 1) * n
    Acol = A[: N * ncol * n, :nU]
    Mref = np.empty((n, n))
    for i in range(n):
        # unknowns: all nodes except X_0; X_0 = e_i moved to the right-hand side
        b = -Acol[:, i]
        y = np.linalg.solve(Acol[:, n:], b)
        Mref[:, i] = y[-n:]
    assert np.max(np.abs(Mon - Mref)) < 1e-9 * max(1.0, np.max(np.abs(Mref)))


def test_collocation_matrices_are_exact():
    """Gauss weights integrate polynomials of degree 2m-1; Lagrange basis reproduces polynomials."""
    for m in range(2, 8):
        z, w, L, D, cm = col.collocation_matrices(m)
        assert abs(w.sum() - 1.0) < 1e-14
        assert abs(w @ z ** (2 * m - 1) - 1.0 / (2 * m)) < 1e-13
        s = np.linspace(0, 1, m + 1)
        assert np.allclose(L @ s**m, z**m, atol=1e-12)
        assert np.allclose(D @ s**m, m * z ** (m - 1), atol=1e-10)
        assert abs(cm @ s**m - math.factorial(m)) < 1e-8 * math.factorial(m)


def test_adapted_mesh_concentrates_where_the_profile_is_sharp():
    """Equidistribution: for x = exp(-((t - 0.5)/0.03)^2) the mesh clusters around t = 0.5."""
    m = 4
    mesh = np.linspace(0, 1, 41)
    tn = col.node_times(mesh, m)
    U = np.exp(-(((tn - 0.5) / 0.03) ** 2))[:, None].copy()
    _, _, _, _, cm = col.collocation_matrices(m)
    new = col.adapted_mesh(mesh, U, cm)
    h = np.diff(new)
    assert new[0] == 0.0 and new[-1] == 1.0 and np.all(h > 0)
    centre = h[(new[:-1] > 0.45) & (new[1:] < 0.55)]
    assert centre.size >= 8 and centre.max() < 0.2 * h.max()
    # interpolation of a smooth function onto the new mesh is accurate
    V = np.sin(2 * np.pi * tn)[:, None].copy()
    out = col._remesh(mesh, new, V, m)
    assert np.max(np.abs(out[:, 0] - np.sin(2 * np.pi * col.node_times(new, m)))) < 1e-6


@pytest.mark.parametrize("ncol", [1, 2, 4, 7])
def test_chord_step_matches_dense_solve_with_the_old_jacobian(ncol):
    """A chord step (residual at a second point, solved by replaying the recorded
    eliminations of the first point's factorization) equals the dense solve
    J(U)^{-1} (-F(U2)) with J(U) and F(U2) read off the assembled systems."""
    m = get_model("lorenz")
    rng = np.random.default_rng(2)
    N, n = 9, 3
    p = np.array([20.0, 10.0, 8.0 / 3.0])
    z, w, L, D, cm = col.collocation_matrices(ncol)
    mesh = np.sort(np.concatenate([[0.0, 1.0], rng.uniform(0.02, 0.98, N - 1)]))
    U = rng.normal(size=(N * ncol + 1, n))
    U[-1] = U[0]
    Up = U + 0.01 * rng.normal(size=U.shape)
    tU = rng.normal(size=U.shape)
    U2 = U + 0.05 * rng.normal(size=U.shape)
    p2 = p.copy()
    p2[0] = 20.3
    T, T2 = 2.0, 2.1
    mn, ncl = ncol * n, (ncol + 1) * n + 4

    def blocks(UU, TT, pp):
        E = np.zeros((N, mn, ncl))
        bU = np.zeros((2, N * ncol + 1, n))
        bg = np.zeros((2, 2))
        br = np.zeros((2, 2))
        sol = np.zeros((2, N * ncol + 1, n))
        solg = np.zeros((2, 2))
        Mon = np.zeros((n, n))
        col.system_entry(m.rhs, m.jac, True, mesh, UU, TT, pp, 0, Up, Up, tU, 19.0, 0.3, 0.1, L, D, w,
                         E, bU, bg, br, sol, solg, Mon)
        A, rhs = _dense_from_blocks(E, bU, bg, br, N, ncol, n)
        rhs[N * ncol * n: N * ncol * n + n, 0] = -(UU[-1] - UU[0])
        return A, rhs

    A1, rhs1 = blocks(U, T, p)
    A2, rhs2 = blocks(U2, T2, p2)
    assert np.max(np.abs(A1 - A2)) > 1e-2  # the two Jacobians really differ
    ref = np.linalg.solve(A1, rhs2[:, 0])
    sol = np.zeros((2, N * ncol + 1, n))
    solg = np.zeros((2, 2))
    res = col.chord_entry(m.rhs, m.jac, True, mesh, U, T, p, 0, Up, Up, tU, 19.0, 0.3, 0.1, L, D, w,
                          U2, T2, p2, sol, solg)
    assert abs(res - np.max(np.abs(rhs2[:, 0]))) < 1e-12 * max(1.0, res)
    got = np.concatenate([sol[0].ravel(), solg[0]])
    assert np.max(np.abs(got - ref)) < 1e-9 * max(1.0, np.max(np.abs(ref)))
    # the tangent of the factorization is the dense solve with the first point's Jacobian
    tref = np.linalg.solve(A1, rhs1[:, 1])
    assert np.max(np.abs(np.concatenate([sol[1].ravel(), solg[1]]) - tref)) < 1e-9 * max(1.0, np.max(np.abs(tref)))


def test_chord_newton_reproduces_plain_newton_on_the_normal_form():
    """Chord (modified) Newton and plain Newton both meet the closed-form radius, period and
    multiplier of the Hopf normal form to 1e-8, with fewer Jacobian factorizations for chord."""
    m = get_model("hopf_normal_form")
    p = np.array([0.0, 1.3, -1.0, 0.7])
    w_, c, d = p[1], p[2], p[3]
    st = O.orbit_from_hopf(m.funcs, np.zeros(2), 0.0, 1.3, np.array([1.0, -1j]), p, 0, amplitude=0.02, ntst=50)
    runs = {}
    for chord in (0.0, 0.5):
        s = O.OrbitSettings(ntst=50, max_points=25, ds=0.05, ds_max=0.2, param_max=0.6, chord_contraction=chord)
        br = O.continue_orbits(m.funcs, st, p, 0, s)
        assert br.status.ok, br.message
        for o in br.orbits:
            r = np.sqrt(-o.param / c)
            assert np.max(np.abs(np.hypot(o.x[:, 0], o.x[:, 1]) - r)) < 1e-8
            assert abs(o.period - 2 * np.pi / (w_ + d * r * r)) < 1e-8
            nontriv = o.multipliers[np.argmax(np.abs(o.multipliers - 1.0))]
            assert abs(nontriv - np.exp(-2.0 * o.param * o.period)) < 1e-8
            assert o.trivial_error < 1e-8
        runs[chord] = br
    assert runs[0.0].chord_iterations == 0 and runs[0.5].chord_iterations > 0
    assert runs[0.5].factorizations < runs[0.0].factorizations
    assert runs[0.5].params.max() > 0.2 and runs[0.0].params.max() > 0.2


@pytest.mark.parametrize("ncol", [1, 3, 4])
def test_reborder_matches_dense_solve_with_the_new_borders(ncol):
    """A factorization re-bordered with new phase / arclength rows (the previous step's
    Jacobian reused for the next step) solves exactly like a dense solve of the Jacobian at
    the factored point with the new borders: chord update J_new(U)^{-1} (-F_new(U2)) and
    tangent J_new(U)^{-1} e_arclength, to 1e-9 relative."""
    m = get_model("lorenz")
    rng = np.random.default_rng(3)
    N, n = 8, 3
    p = np.array([20.0, 10.0, 8.0 / 3.0])
    z, w, L, D, cm = col.collocation_matrices(ncol)
    mesh = np.sort(np.concatenate([[0.0, 1.0], rng.uniform(0.02, 0.98, N - 1)]))
    U = rng.normal(size=(N * ncol + 1, n))
    U[-1] = U[0]
    Up, tU = U + 0.01 * rng.normal(size=U.shape), rng.normal(size=U.shape)
    Up2, tU2 = U + 0.02 * rng.normal(size=U.shape), rng.normal(size=U.shape)
    U2 = U + 0.05 * rng.normal(size=U.shape)
    p2 = p.copy()
    p2[0] = 20.3
    T, T2 = 2.0, 2.1
    mn, ncl = ncol * n, (ncol + 1) * n + 4

    def blocks(UU, TT, pp):
        E = np.zeros((N, mn, ncl))
        bU = np.zeros((2, N * ncol + 1, n))
        bg, br = np.zeros((2, 2)), np.zeros((2, 2))
        sol, solg, Mon = np.zeros((2, N * ncol + 1, n)), np.zeros((2, 2)), np.zeros((n, n))
        col.system_entry(m.rhs, m.jac, True, mesh, UU, TT, pp, 0, Up2, Up2, tU2, 19.5, -0.4, 0.1, L, D, w,
                         E, bU, bg, br, sol, solg, Mon)
        A, rhs = _dense_from_blocks(E, bU, bg, br, N, ncol, n)
        rhs[N * ncol * n: N * ncol * n + n, 0] = -(UU[-1] - UU[0])
        return A, rhs

    A1, rhs1 = blocks(U, T, p)
    A2, rhs2 = blocks(U2, T2, p2)
    sol = np.zeros((2, N * ncol + 1, n))
    solg = np.zeros((2, 2))
    res = col.reborder_entry(m.rhs, m.jac, True, mesh, U, T, p, 0, Up, Up, tU, 19.0, 0.3, 0.1, L, D, w,
                             Up2, tU2, 19.5, -0.4, U2, T2, p2, sol, solg)
    assert abs(res - np.max(np.abs(rhs2[:, 0]))) < 1e-12 * max(1.0, res)
    ref = np.linalg.solve(A1, rhs2[:, 0])
    got = np.concatenate([sol[0].ravel(), solg[0]])
    assert np.max(np.abs(got - ref)) < 1e-9 * max(1.0, np.max(np.abs(ref)))
    tref = np.linalg.solve(A1, rhs1[:, 1])
    tgot = np.concatenate([sol[1].ravel(), solg[1]])
    assert np.max(np.abs(tgot - tref)) < 1e-9 * max(1.0, np.max(np.abs(tref)))


@pytest.mark.parametrize("settings", [dict(lag_jacobian=True), dict(quadratic_predictor=False),
                                      dict(chord_contraction=0.0)])
def test_corrector_variants_meet_the_normal_form(settings):
    """The corrector options (previous step's Jacobian re-bordered, tangent-only predictor,
    plain Newton) all meet the closed-form radius, period and multiplier to 1e-8."""
    m = get_model("hopf_normal_form")
    p = np.array([0.0, 1.3, -1.0, 0.7])
    w_, c, d = p[1], p[2], p[3]
    st = O.orbit_from_hopf(m.funcs, np.zeros(2), 0.0, 1.3, np.array([1.0, -1j]), p, 0, amplitude=0.02, ntst=50)
    s = O.OrbitSettings(ntst=50, max_points=25, ds=0.05, ds_max=0.2, param_max=0.6, **settings)
    br = O.continue_orbits(m.funcs, st, p, 0, s)
    assert br.status.ok and br.params.max() > 0.2, br.message
    for o in br.orbits:
        r = np.sqrt(-o.param / c)
        assert np.max(np.abs(np.hypot(o.x[:, 0], o.x[:, 1]) - r)) < 1e-8
        assert abs(o.period - 2 * np.pi / (w_ + d * r * r)) < 1e-8
        nontriv = o.multipliers[np.argmax(np.abs(o.multipliers - 1.0))]
        assert abs(nontriv - np.exp(-2.0 * o.param * o.period)) < 1e-8
        assert o.trivial_error < 1e-8
