"""Shooting (single and multiple) against scipy solve_ivp and against collocation."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from krit_cli.models import get_model
from krit_cli.numerics.orbits import families as O


def _ivp_period(m, p, x0):
    f = lambda t, x: m.evaluate(x, p)
    ev = lambda t, x: x[0] - p[0]
    ev.direction = 1
    sol = solve_ivp(f, (0, 300), x0, rtol=1e-12, atol=1e-12, method="DOP853", events=ev, dense_output=True)
    te = sol.t_events[0]
    return te[-1] - te[-2], sol.sol(te[-1])


@pytest.mark.parametrize("segments", [1, 3])
def test_shooting_brusselator_vs_solve_ivp(segments):
    m = get_model("brusselator")
    p = np.array([1.0, 2.3])
    T_ref, x_on = _ivp_period(m, p, [1.0, 1.5])
    orb = O.shoot_orbit(m.funcs, x_on + 0.01, T_ref * 1.01, p, n_segments=segments, steps_per_period=6000)
    assert abs(orb.period - T_ref) < 1e-8
    assert orb.residual < 1e-9
    assert orb.trivial_error < 1e-8
    assert orb.stable
    # the profile closes on itself
    assert np.max(np.abs(orb.x[-1] - orb.x[0])) < 1e-8


def test_shooting_vs_collocation_period_lorenz_unstable_orbit():
    """Unstable Lorenz orbit (r = 18): multiple shooting and collocation agree on T to 1e-8."""
    m = get_model("lorenz")
    sig, b = 10.0, 8.0 / 3.0
    rH = sig * (sig + b + 3) / (sig - b - 1)
    p = np.array([rH, sig, b])
    xe = np.array([np.sqrt(b * (rH - 1)), np.sqrt(b * (rH - 1)), rH - 1])
    ev, V = np.linalg.eig(m.jacobian(xe, p))
    i = int(np.argmax(ev.imag))
    st = O.orbit_from_hopf(m.funcs, xe, rH, ev[i].imag, V[:, i], p, 0, amplitude=1e-2, ntst=60)
    br = O.continue_orbits(m.funcs, st, p, 0, O.OrbitSettings(ntst=60, max_points=300, ds=0.05, ds_max=1.0,
                                                              param_min=18.0))
    assert br.status == O.OrbitStatus.RANGE, br.message
    o = br.orbits[-2]  # last orbit inside the range
    pp = p.copy()
    pp[0] = o.param
    sh = O.shoot_orbit(m.funcs, o.x[0], o.period, pp, n_segments=4, steps_per_period=20000)
    assert abs(sh.period - o.period) < 1e-8
    assert not sh.stable and not o.stable
    assert np.max(np.abs(sh.x[0] - o.x[0])) < 1e-6
