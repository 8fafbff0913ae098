"""Recovery descent (eq. 5.3), fold location and dynamic jump against closed forms and
independent computations (issue 11)."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from krit_cli.models import get_model
from krit_cli.numerics.core.newton import newton_equilibrium
from krit_cli.numerics.recovery.descent import DescentSettings, descend, reduced_gradient
from krit_cli.numerics.recovery.objective import ObjectiveError, compile_objective, energy_expression

DEG = math.pi / 180
S3 = math.sqrt(3.0)
RATE = 0.05


@pytest.fixture(scope="module")
def cubic_path():
    m = get_model("hysteresis")
    w = compile_objective("(x + 3/2)**2", m.state_names, m.param_names)
    st = DescentSettings(rates=np.array([RATE]), lower=np.array([-5.0]), upper=np.array([5.0]), gradient_tol=1e-14,
                         max_steps=500)
    return m, w, st, descend(m.funcs, w, np.array([1.5]), np.array([1.875]), [0], st)


def test_descent_follows_the_upper_sheet_to_the_fold_jumps_and_ends_at_the_minimum(cubic_path):
    m, w, st, path = cubic_path
    assert path.end == "minimum", path.message
    phases = [pt.phase for pt in path.points]
    assert phases.count("fold") == 1 and phases.count("jump") == 1 and len(path.jumps) == 1
    i_fold = phases.index("fold")
    upper = path.points[:i_fold]
    for pt in upper:  # on the upper sheet: delta = x^3 - x, x > 1/sqrt(3), stable
        x, d = pt.x[0], pt.controls[0]
        assert x > 1 / S3 and abs(d - (x**3 - x)) < 1e-10 and pt.stability == 0
    assert np.all(np.diff([pt.W for pt in path.points[:i_fold]]) < 0)
    fold = path.points[i_fold]
    assert abs(fold.x[0] - 1 / S3) < 1e-9 and abs(fold.controls[0] + 2 / (3 * S3)) < 1e-9
    # the jump: controls frozen overshoot * rate past the fold; its equilibrium is the lower root there
    jump = path.points[i_fold + 1]
    dj = jump.controls[0]
    assert abs(dj - (-2 / (3 * S3) - st.overshoot * RATE)) < 1e-12
    roots = np.roots([-1.0, 0.0, 1.0, dj])
    lower = float(np.min(roots.real[np.abs(roots.imag) < 1e-12]))
    assert abs(jump.x[0] - lower) < 1e-10
    assert abs(jump.x[0] + 2 / S3) < st.overshoot * RATE / 3 * 1.01  # dx = d(delta)/(1 - 3x^2) = -d(delta)/3
    end = path.points[-1]
    assert abs(end.x[0] + 1.5) < 1e-10 and abs(end.controls[0] + 15 / 8) < 1e-9
    for pt in path.points[i_fold + 1:]:
        assert pt.x[0] < -1 / S3 and abs(pt.controls[0] - (pt.x[0] ** 3 - pt.x[0])) < 1e-10


def test_jump_target_agrees_with_an_independent_simulation(cubic_path):
    m, w, st, path = cubic_path
    jr = path.jumps[0]
    d = jr.controls[0]
    sol = solve_ivp(lambda t, x: [d + x[0] - x[0] ** 3], (0.0, 400.0), jr.x_start, method="LSODA", rtol=1e-12,
                    atol=1e-14)
    assert sol.success
    assert abs(sol.y[0, -1] - jr.result.x_equilibrium[0]) < 1e-9
    assert jr.result.ok and jr.result.t_entry < 400.0


def test_reduced_gradient_equals_the_closed_form_on_the_cubic():
    m = get_model("hysteresis")
    w = compile_objective("(x + 3/2)**2", m.state_names, m.param_names)
    for x in (1.5, 0.9, -1.2, -2.0):
        g, Xd, W = reduced_gradient(m.funcs, w, np.array([x]), np.array([x**3 - x]), [0])
        exact = 2 * (x + 1.5) / (3 * x * x - 1)  # dW/d(delta) = W'(x) dx/d(delta), dx/d(delta) = 1/(3x^2 - 1)
        assert abs(g[0] - exact) <= 1e-9 * max(1.0, abs(exact))
        assert abs(Xd[0, 0] - 1 / (3 * x * x - 1)) < 1e-9


@pytest.fixture(scope="module")
def flat_spin():
    from krit_cli.models.aircraft.trim import trim_flight

    m = get_model("fighter_open")
    r = trim_flight(m, alpha=68.92843647582538 * DEG, turn_rate=-50.44194059074443 * DEG, gamma=None,
                    free=["V", "beta", "theta", "phi", "phi_s", "da"],
                    fixed={"eta": 0.0, "dr": 0.0, "altitude": 3000.0, "asym_at_beta0": 1.0},
                    guess={"V": 62.7, "beta": -2.5 * DEG, "theta": -19.3 * DEG, "phi": -9.5 * DEG,
                           "phi_s": -25 * DEG, "da": 0.0})
    assert r.ok
    return m, r.x, r.p


def test_reduced_gradient_matches_a_finite_difference_of_w_along_the_manifold(flat_spin):
    m, x0, p0 = flat_spin
    w = compile_objective(energy_expression(m.state_names, m.param_names), m.state_names, m.param_names)
    idx = [m.param_index(k) for k in ("phi_s", "da", "dr")]
    g, _, _ = reduced_gradient(m.funcs, w, x0, p0, idx)
    out = np.empty(1)

    def W(pp):
        nr = newton_equilibrium(m.funcs, x0, pp, tol=1e-13)
        assert nr.converged
        w(nr.x, pp, out)
        return out[0]

    for j, k in enumerate(idx):
        def D(h):
            pp, pm = p0.copy(), p0.copy()
            pp[k] += h
            pm[k] -= h
            return (W(pp) - W(pm)) / (2 * h)
        ref = (4 * D(5e-6) - D(1e-5)) / 3  # Richardson: O(h^4)
        assert abs(g[j] - ref) <= 1e-7 * abs(ref), (j, g[j], ref)


def test_energy_expression_is_eq_5_1_with_weights(flat_spin):
    m, x, p = flat_spin
    wts = {"alpha": 1e-3, "q": 2.0}
    w = compile_objective(energy_expression(m.state_names, m.param_names, wts), m.state_names, m.param_names)
    out = np.empty(1)
    w(x, p, out)
    a, b, pr, q, r, V = x[:6]
    mass, Ixx, Iyy, Izz = (p[m.param_index(k)] for k in ("mass", "Ixx", "Iyy", "Izz"))
    ref = 0.5 * mass * V**2 * (1e-3 * a * a + b * b) + 0.5 * (Ixx * pr**2 + 2.0 * Iyy * q**2 + Izz * r**2)
    assert abs(out[0] - ref) <= 1e-14 * ref


@pytest.mark.parametrize("text, fragment", [
    ("alpha + gamma", "unknown name 'gamma'"),
    ("__import__('os')", "unknown function '__import__'"),
    ("alpha.real", "'Attribute' is not allowed"),
    ("[alpha][0]", "is not allowed"),
    ("alpha +", "syntax error"),
])
def test_objective_expressions_are_parsed_safely(text, fragment):
    m = get_model("fighter_open")
    with pytest.raises(ObjectiveError, match=fragment.replace("(", r"\(").replace("[", r"\[")):
        compile_objective(text, m.state_names, m.param_names)


def test_spin_recovery_with_the_stabilator_reaches_normal_flight(flat_spin):
    """Flat spin (black point at the higher alpha): the descent in phi_s meets the fold where the flat
    spin and the white spin merge, jumps to non-rotating flight and continues to lower alpha."""
    m, x0, p0 = flat_spin
    w = compile_objective(energy_expression(m.state_names, m.param_names), m.state_names, m.param_names)
    st = DescentSettings(rates=np.array([0.5 * DEG]), lower=np.array([-35 * DEG]), upper=np.array([25 * DEG]),
                         max_steps=40)
    path = descend(m.funcs, w, x0, p0, [m.param_index("phi_s")], st)
    assert path.end == "budget", path.message
    assert [j.cause for j in path.jumps] == ["fold"] and path.jumps[0].result.ok
    i = [pt.phase for pt in path.points].index("fold")
    spin = path.points[:i]
    assert np.all(np.diff([pt.x[0] for pt in spin]) < 0) and np.all(np.diff([pt.W for pt in spin]) < 0)
    after = path.points[i + 1]
    rot = np.sqrt(np.sum(after.x[2:5] ** 2))
    assert after.stability == 0 and rot < 0.01 * DEG and after.x[0] < 30 * DEG  # normal flight, no rotation
