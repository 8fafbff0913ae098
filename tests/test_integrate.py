"""DOPRI5 / RODAS4 integrator against closed forms, scipy's DOP853 and conservation laws."""

import math
import subprocess
import sys

import numpy as np
import pytest
from numba import njit
from scipy.integrate import solve_ivp
from scipy.linalg import expm
from scipy.optimize import brentq

from krit_cli.models import benchmarks as _bench
from krit_cli.numerics.core.derivatives import missing_jacobian
from krit_cli.numerics.trajectories.integrate import (
    DIVERGED,
    ENTERED,
    EVENT,
    MAX_STEPS,
    REGION_SIG,
    T_END,
    EllipsoidStop,
    PlaneEvent,
    RegionEvent,
    SecantStop,
    StopSet,
    integrate,
    integrate_ensemble,
)
from krit_cli.numerics.core.signatures import JAC_SIG, RHS_SIG, ModelFunctions

METHODS = ["dopri5", "rosenbrock"]


# ---- test systems ------------------------------------------------------------------------
@njit(RHS_SIG, cache=True)
def _linear3(x, p, out):
    # x' = A x with A = [[p0, p1, 0], [-p1, p0, 0], [0.3, 0, p2]]
    out[0] = p[0] * x[0] + p[1] * x[1]
    out[1] = -p[1] * x[0] + p[0] * x[1]
    out[2] = 0.3 * x[0] + p[2] * x[2]


@njit(JAC_SIG, cache=True)
def _linear3_jac(x, p, J):
    J[:, :] = 0.0
    J[0, 0] = p[0]
    J[0, 1] = p[1]
    J[1, 0] = -p[1]
    J[1, 1] = p[0]
    J[2, 0] = 0.3
    J[2, 2] = p[2]


LINEAR = ModelFunctions(_linear3, _linear3_jac, True)
LINEAR_FD = ModelFunctions(_linear3, missing_jacobian, False)


def _linear_matrix(p):
    return np.array([[p[0], p[1], 0.0], [-p[1], p[0], 0.0], [0.3, 0.0, p[2]]])


@njit(RHS_SIG, cache=True)
def _oscillator(x, p, out):
    # x'' = -w^2 x
    out[0] = x[1]
    out[1] = -p[0] * p[0] * x[0]


OSC = ModelFunctions(_oscillator, missing_jacobian, False)


@njit(RHS_SIG, cache=True)
def _logistic(x, p, out):
    out[0] = p[0] * x[0] * (1.0 - x[0] / p[1])


LOGISTIC = ModelFunctions(_logistic, missing_jacobian, False)


@njit(RHS_SIG, cache=True)
def _bistable(x, p, out):
    out[0] = x[0] - x[0] ** 3
    out[1] = -x[1]


BISTABLE = ModelFunctions(_bistable, missing_jacobian, False)


@njit(RHS_SIG, cache=True)
def _blowup(x, p, out):
    out[0] = x[0] * x[0]


BLOWUP = ModelFunctions(_blowup, missing_jacobian, False)


@njit(REGION_SIG, cache=True)
def _inside_half_ball(x, p):
    return x[0] * x[0] + x[1] * x[1] - 0.25


# ---- closed forms ------------------------------------------------------------------------
@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("funcs", [LINEAR, LINEAR_FD], ids=["analytic_jac", "fd_jac"])
def test_linear_system_matches_expm(method, funcs):
    p = np.array([-0.2, 2.0, -0.7])
    x0 = np.array([1.0, -0.5, 0.3])
    t_eval = np.linspace(0.0, 10.0, 41)
    tr = integrate(funcs, x0, p, (0.0, 10.0), method=method, rtol=1e-10, atol=1e-12, t_eval=t_eval)
    assert tr.status == T_END
    A = _linear_matrix(p)
    exact = np.array([expm(A * t) @ x0 for t in t_eval])
    assert np.allclose(tr.t, t_eval, rtol=0, atol=0)
    # global error of a tolerance-1e-10 run over 10 time units (measured 4.3e-11 dopri5, 3.6e-11 rodas4)
    assert np.max(np.abs(tr.x - exact)) < 5e-10
    assert tr.n_rhs > 0 and tr.n_steps > 0


def test_harmonic_oscillator_energy_100_periods():
    w = 2.0
    T = 2 * math.pi / w
    tr = integrate(OSC, [1.0, 0.0], [w], (0.0, 100 * T), rtol=1e-11, atol=1e-13)
    assert tr.status == T_END
    x, v = tr.x[:, 0], tr.x[:, 1]
    energy = 0.5 * v**2 + 0.5 * w**2 * x**2
    # DOPRI5 is not symplectic: the drift is bounded by the local-error tolerance times the step count
    # (measured 1.1e-9)
    assert np.max(np.abs(energy / energy[0] - 1.0)) < 1e-8
    assert abs(tr.x_final[0] - 1.0) < 1e-7 and abs(tr.x_final[1]) < 1e-6
    # every stored step against the closed form
    assert np.max(np.abs(x - np.cos(w * tr.t))) < 1e-8  # measured 5.6e-10


@pytest.mark.parametrize("method", METHODS)
def test_logistic_equation_closed_form(method):
    r, K, x0 = 1.5, 4.0, 0.1
    t_eval = np.linspace(0, 12, 25)
    tr = integrate(LOGISTIC, [x0], [r, K], (0.0, 12.0), method=method, rtol=1e-10, atol=1e-12, t_eval=t_eval)
    exact = K / (1.0 + (K / x0 - 1.0) * np.exp(-r * t_eval))
    assert np.max(np.abs(tr.x[:, 0] - exact) / exact) < 1e-8


def test_backward_integration_of_decay():
    p = np.array([-0.2, 2.0, -0.7])
    x1 = np.array([0.4, 0.1, -0.2])
    tr = integrate(LINEAR, x1, p, (3.0, 0.0), rtol=1e-11, atol=1e-13, t_eval=[3.0, 2.0, 0.0])
    A = _linear_matrix(p)
    assert tr.status == T_END and tr.t_final == 0.0
    assert np.allclose(tr.x[-1], expm(-3.0 * A) @ x1, rtol=1e-9, atol=1e-11)
    assert np.allclose(tr.x[1], expm(-1.0 * A) @ x1, rtol=1e-9, atol=1e-11)


# ---- second method: scipy DOP853 at rtol 1e-12 --------------------------------------------
def _scipy_reference(model, p, x0, t_end, t_eval):
    f = lambda t, x: model.evaluate(x, p)  # noqa: E731
    sol = solve_ivp(f, (0.0, t_end), x0, method="DOP853", rtol=1e-12, atol=1e-14, t_eval=t_eval)
    assert sol.success
    return sol.y.T


@pytest.mark.parametrize("method", METHODS)
def test_lorenz_vs_dop853(method):
    m = _bench.lorenz()
    p = np.array([28.0, 10.0, 8.0 / 3.0])
    x0 = np.array([1.0, 1.0, 1.0])
    t_eval = np.linspace(0.0, 5.0, 51)
    ref = _scipy_reference(m, p, x0, 5.0, t_eval)
    tr = integrate(m.funcs, x0, p, (0.0, 5.0), method=method, rtol=1e-11, atol=1e-12, t_eval=t_eval)
    # chaotic: errors grow ~ e^{0.9 t}; measured max |diff| 1.8e-9 dopri5, 1.1e-9 rodas4 (|x| ~ 20)
    assert np.max(np.abs(tr.x - ref)) < 5e-8


@pytest.mark.parametrize("method", METHODS)
def test_van_der_pol_vs_dop853(method):
    m = _bench.van_der_pol()
    p = np.array([2.0])
    x0 = np.array([2.0, 0.0])
    t_eval = np.linspace(0.0, 20.0, 81)
    ref = _scipy_reference(m, p, x0, 20.0, t_eval)
    tr = integrate(m.funcs, x0, p, (0.0, 20.0), method=method, rtol=1e-11, atol=1e-12, t_eval=t_eval)
    assert np.max(np.abs(tr.x - ref)) < 3e-9  # measured 1.9e-10 dopri5, 2.1e-11 rodas4


# ---- dense output -------------------------------------------------------------------------
def test_dense_output_between_steps_as_accurate_as_steps():
    w = 1.0
    steps = integrate(OSC, [1.0, 0.0], [w], (0.0, 20.0), rtol=1e-7, atol=1e-9)
    err_steps = np.max(np.abs(steps.x[:, 0] - np.cos(w * steps.t)))
    mid = 0.5 * (steps.t[1:] + steps.t[:-1])
    dense = integrate(OSC, [1.0, 0.0], [w], (0.0, 20.0), rtol=1e-7, atol=1e-9, t_eval=mid)
    err_dense = np.max(np.abs(dense.x[:, 0] - np.cos(w * mid)))
    assert dense.n_steps == steps.n_steps  # sampling does not change the steps
    assert err_dense < 2.0 * err_steps + 1e-9


@pytest.mark.parametrize("method,order", [("dopri5", 4), ("rosenbrock", 3)])
def test_dense_output_local_order(method, order):
    """One step of size h; the interpolation error at theta = 0.3, 0.7 is O(h^(order+1))."""
    errs = []
    for h in (0.2, 0.1):
        te = np.array([0.3 * h, 0.7 * h])
        tr = integrate(OSC, [1.0, 0.0], [1.0], (0.0, h), method=method, fixed_step=h, t_eval=te)
        errs.append(np.max(np.abs(tr.x[:, 0] - np.cos(te))))
    measured = math.log2(errs[0] / errs[1])
    assert measured > order + 1 - 0.4


# ---- events ------------------------------------------------------------------------------
@pytest.mark.parametrize("method", METHODS)
def test_plane_crossing_harmonic_oscillator(method):
    w = 1.7
    ev = PlaneEvent(normal=[1.0, 0.0], point=[0.0, 0.0], direction=-1)
    tr = integrate(OSC, [1.0, 0.0], [w], (0.0, 30.0), method=method, rtol=1e-12, atol=1e-14, events=[ev])
    k = np.arange(tr.t_events.size)
    exact = (math.pi / 2 + 2 * math.pi * k) / w
    assert tr.t_events.size == int((30.0 * w - math.pi / 2) // (2 * math.pi)) + 1
    assert np.max(np.abs(tr.t_events - exact)) < 1e-10  # measured 8e-14 dopri5, 2.9e-12 rodas4
    assert np.max(np.abs(tr.x_events[:, 0])) < 1e-11  # on the plane
    assert np.all(tr.x_events[:, 1] < 0)  # crossing in the requested direction


def test_hopf_orbit_period_from_crossings():
    m = _bench.hopf_normal_form()
    mu, omega, c, d = 0.5, 1.3, -2.0, 0.8
    r = math.sqrt(-mu / c)
    period = 2 * math.pi / (omega + d * r * r)
    ev = PlaneEvent(normal=[1.0, 0.0], point=[0.0, 0.0], direction=-1)
    tr = integrate(m.funcs, [r, 0.0], [mu, omega, c, d], (0.0, 40.0), rtol=1e-12, atol=1e-14, events=[ev])
    assert tr.t_events.size >= 5
    # first crossing at a quarter period, then one per period
    assert abs(tr.t_events[0] - period / 4) < 1e-10
    assert np.max(np.abs(np.diff(tr.t_events) - period)) < 1e-10


def test_terminal_plane_event_stops_run():
    ev = PlaneEvent(normal=[1.0, 0.0], point=[0.0, 0.0], direction=-1, terminal=3)
    tr = integrate(OSC, [1.0, 0.0], [1.0], (0.0, 100.0), rtol=1e-12, atol=1e-14, events=[ev])
    assert tr.status == EVENT
    assert abs(tr.t_final - (math.pi / 2 + 4 * math.pi)) < 1e-10
    assert tr.t_events.size == 3 and tr.t[-1] == tr.t_final


@pytest.mark.parametrize("method", METHODS)
def test_region_event_entering_ball(method):
    # x' = A x with A = -I (p0 = -1, p1 = 0): |x(t)| = e^{-t}; enters |x| < 0.5 at ln 2
    p = np.array([-1.0, 0.0, -1.0])
    tr = integrate(
        LINEAR, [0.6, 0.8, 0.0], p, (0.0, 5.0), method=method, rtol=1e-12, atol=1e-14,
        events=[RegionEvent(_inside_half_ball)],
    )  # fmt: skip
    assert tr.status == ENTERED and tr.attractor == 0
    assert abs(tr.t_final - math.log(2.0)) < 1e-10


# ---- stop criteria, ensembles, statuses -------------------------------------------------
BISTABLE_STOP = EllipsoidStop.balls(centers=[[1.0, 0.0], [-1.0, 0.0]], radii=[0.1, 0.1])


def test_ellipsoid_stop_picks_the_right_attractor():
    xs = np.linspace(-2.0, 2.0, 9)
    X0 = np.array([[x, 0.5] for x in xs])
    res = integrate_ensemble(BISTABLE, X0, [], 50.0, stop=BISTABLE_STOP, rtol=1e-8, atol=1e-10)
    for x, s, a, xe in zip(xs, res.status, res.attractor, res.x):
        if x == 0.0:  # the stable manifold of the saddle: never settles
            assert s == T_END and a == -1
        else:
            assert s == ENTERED and a == (0 if x > 0 else 1)
            assert np.linalg.norm(xe - [np.sign(x), 0.0]) < 0.1
    # closed form x(t) = x0 e^t / sqrt(1 - x0^2 + x0^2 e^{2t}) and y = 0.5 e^{-t}: the entry time
    # is the first step end after the exact entry time, so t_end >= t_exact
    for x, te in zip(xs, res.t):
        if x != 0.0:
            f = lambda t: (  # noqa: E731
                (abs(x) * math.exp(t) / math.sqrt(1 - x * x + x * x * math.exp(2 * t)) - 1) ** 2
                + (0.5 * math.exp(-t)) ** 2
                - 0.01
            )
            t_exact = brentq(f, 0.0, 50.0) if f(0.0) > 0 else 0.0
            assert te >= t_exact - 1e-9


def test_secant_stop_on_hopf_orbit_matches_closed_form():
    m = _bench.hopf_normal_form()
    mu, omega, c, d = 1.0, 1.0, -1.0, 0.5  # stable orbit r = 1
    r0 = 0.3
    sec = SecantStop(points=[[1.0, 0.0]], normals=[[0.0, 1.0]], radii=[0.05], directions=[1])
    stop = StopSet(ellipsoids=EllipsoidStop.balls([[5.0, 5.0]], [0.1]), secants=sec)
    tr = integrate(m.funcs, [r0, 0.0], [mu, omega, c, d], (0.0, 100.0), rtol=1e-12, atol=1e-14, stop=stop)
    assert tr.status == ENTERED and tr.attractor == 1  # after the one ellipsoid
    # closed form: r^2 = 1 / (1 + a e^{-2t}), theta = omega t + d/2 ln((e^{2t} + a) / (1 + a))
    a = 1 / r0**2 - 1
    radius = lambda t: 1 / math.sqrt(1 + a * math.exp(-2 * t))  # noqa: E731
    theta = lambda t: omega * t + 0.5 * d * math.log((math.exp(2 * t) + a) / (1 + a))  # noqa: E731
    k = 1
    while True:
        tk = brentq(lambda t: theta(t) - 2 * math.pi * k, 0.0, 200.0)
        if abs(radius(tk) - 1.0) < 0.05:
            break
        k += 1
    assert abs(tr.t_final - tk) < 1e-9
    assert abs(tr.x_final[1]) < 1e-12 and abs(tr.x_final[0] - radius(tk)) < 1e-9


@pytest.mark.parametrize("method", METHODS)
def test_ensemble_identical_to_single_runs(method):
    rng = np.random.default_rng(3)
    X0 = rng.uniform(-2.0, 2.0, size=(12, 2))
    X0[0] = [0.0, 1.0]  # never settles
    X0[1] = [30.0, 0.0]  # far out: x - x^3 pulls it back fast (many steps early on)
    res = integrate_ensemble(BISTABLE, X0, [], 20.0, method=method, stop=BISTABLE_STOP, rtol=1e-7, atol=1e-9)
    for i in range(X0.shape[0]):
        tr = integrate(BISTABLE, X0[i], [], (0.0, 20.0), method=method, stop=BISTABLE_STOP, rtol=1e-7, atol=1e-9)
        assert tr.status == res.status[i] and tr.attractor == res.attractor[i]
        assert tr.t_final == res.t[i]
        assert np.array_equal(tr.x_final, res.x[i])
        assert tr.n_rhs == res.n_rhs[i] and tr.n_steps == res.n_steps[i]
    assert res.status[0] == T_END and res.attractor[0] == -1


def test_statuses_diverged_and_max_steps():
    # x' = x^2, x(0) = 1: x = 1/(1 - t), blows up at t = 1
    tr = integrate(BLOWUP, [1.0], [], (0.0, 2.0), bound=1e6)
    assert tr.status == DIVERGED
    assert 1.0 - 1e-6 - 1e-9 < tr.t_final < 1.0 and tr.x_final[0] > 1e6
    res = integrate_ensemble(BLOWUP, [[1.0], [-1.0], [0.5]], [], 1.5, bound=1e6)
    # x(0) = -1: x = -1/(1 + t) -> reaches t_end; x(0) = 0.5 blows up at t = 2 > 1.5
    assert list(res.status) == [DIVERGED, T_END, T_END]
    assert abs(res.x[1, 0] + 1 / 2.5) < 1e-9 and abs(res.x[2, 0] - 0.5 / (1 - 0.75)) < 1e-8
    tr = integrate(OSC, [1.0, 0.0], [1.0], (0.0, 100.0), max_steps=10)
    assert tr.status == MAX_STEPS and tr.n_steps + tr.n_rejected == 10 and tr.t_final < 100.0
    assert "too many steps" in tr.message


def test_initial_point_inside_stop_region():
    res = integrate_ensemble(BISTABLE, [[1.0, 0.0], [-1.02, 0.01]], [], 10.0, stop=BISTABLE_STOP)
    assert list(res.status) == [ENTERED, ENTERED] and list(res.attractor) == [0, 1]
    assert np.all(res.t == 0.0) and np.all(res.n_steps == 0)


def test_fixed_step_convergence_order_dopri5_and_rodas4():
    """Global error at t = 1 on Lorenz with N, 2N steps: ratio 2^order (measured 4.96 and 3.99).

    (Near stable cycles, e.g. Van der Pol, both methods show higher apparent orders from error
    cancellation; Lorenz has the generic error constants. The analytic Jacobian is used: a
    Rosenbrock method is only of order 4 with the exact Jacobian.)"""
    m = _bench.lorenz()
    p = np.array([28.0, 10.0, 8.0 / 3.0])
    x0 = np.array([1.0, 1.0, 1.0])
    ref = _scipy_reference(m, p, x0, 1.0, [1.0])[-1]
    for method, order in (("dopri5", 5), ("rosenbrock", 4)):
        errs = []
        for nsteps in (320, 640):
            tr = integrate(m.funcs, x0, p, (0.0, 1.0), method=method, fixed_step=1.0 / nsteps)
            assert tr.n_steps == nsteps and tr.t_final == 1.0
            errs.append(np.max(np.abs(tr.x_final - ref)))
        measured = math.log2(errs[0] / errs[1])
        assert abs(measured - order) < 0.3, (method, errs, measured)


def test_tolerance_proportionality_dopri5():
    """Adaptive DOPRI5: the global error scales like tol^(5/5) ~ tol (within a factor 4 per decade^2)."""
    m = _bench.van_der_pol()
    p = np.array([1.0])
    x0 = np.array([2.0, 0.0])
    ref = _scipy_reference(m, p, x0, 10.0, [10.0])[-1]
    errs = []
    for tol in (1e-6, 1e-8, 1e-10):
        tr = integrate(m.funcs, x0, p, (0.0, 10.0), rtol=tol, atol=tol)
        errs.append(np.max(np.abs(tr.x_final - ref)))
    for a, b in zip(errs, errs[1:]):
        assert 25.0 < a / b < 400.0, errs


def test_second_process_hits_the_cache():
    code = (
        "import numpy as np\n"
        "from krit_cli.models.benchmarks import lorenz\n"
        "from krit_cli.numerics.trajectories import kernel as k\n"
        "from krit_cli.numerics.trajectories.integrate import integrate, integrate_ensemble\n"
        "m = lorenz()\n"
        "integrate(m.funcs, [1.0, 1.0, 1.0], [28.0, 10.0, 8/3], (0.0, 1.0))\n"
        "integrate_ensemble(m.funcs, np.ones((4, 3)), [28.0, 10.0, 8/3], 1.0)\n"
        "s, e = k.solve_single_entry.stats, k.solve_ensemble_entry.stats\n"
        "print(sum(s.cache_hits.values()), sum(s.cache_misses.values()),"
        " sum(e.cache_hits.values()), sum(e.cache_misses.values()))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    hits_s, miss_s, hits_e, miss_e = map(int, out.split())
    assert hits_s == 1 and miss_s == 0 and hits_e == 1 and miss_e == 0


@njit(RHS_SIG, cache=True)
def _sqrt_decay(x, p, out):
    # x' = -sqrt(x): x = (1 - t/2)^2 reaches 0 at t = 2; below 0 the rhs is NaN
    out[0] = -math.sqrt(x[0]) if x[0] >= 0.0 else np.nan


@pytest.mark.parametrize("method", METHODS)
def test_nonfinite_rhs_reported_as_status(method):
    from krit_cli.numerics.trajectories.integrate import NONFINITE

    tr = integrate(ModelFunctions(_sqrt_decay, missing_jacobian, False), [1.0], [], (0.0, 5.0), method=method)
    assert tr.status == NONFINITE and not tr.success
    assert "non-finite" in tr.message
    assert abs(tr.t_final - 2.0) < 0.01  # stops where the solution reaches the NaN region
    assert abs(tr.x_final[0] - max(0.0, 1.0 - tr.t_final / 2.0) ** 2) < 1e-4


def test_ensemble_region_and_secant_hits_numbering():
    m = _bench.hopf_normal_form()
    p = [1.0, 1.0, -1.0, 0.5]  # stable orbit r = 1, unstable focus at 0
    sec = SecantStop(points=[[1.0, 0.0]], normals=[[0.0, 1.0]], radii=[0.05], directions=[1], hits=2)
    ell = EllipsoidStop.balls([[3.0, 3.0]], [0.5])
    stop = StopSet(ellipsoids=ell, secants=sec, region=RegionEvent(_inside_half_ball))
    X0 = np.array([[0.3, 0.0], [3.1, 3.0], [1.0, 0.0]])
    res = integrate_ensemble(m.funcs, X0, p, 100.0, stop=stop, rtol=1e-10, atol=1e-12)
    # (0.3, 0) starts inside the region g < 0 (|x| < 0.5): index K + J = 2; (3.1, 3) inside ellipsoid 0;
    # (1, 0) on the orbit: plane crossings at theta = 2 pi k, the second one completes hits = 2
    assert list(res.status) == [ENTERED, ENTERED, ENTERED]
    assert list(res.attractor) == [2, 0, 1]
    period = 2 * math.pi / (1.0 + 0.5)
    assert abs(res.t[2] - 2 * period) < 1e-8
