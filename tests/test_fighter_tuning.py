"""krit_cli.tuning.fighter: the documented tuning helpers reproduce facts that other,
independent methods established (docs/aircraft.md; tests/test_aircraft_facts.py uses scipy fsolve,
own Jacobians and RK4/dopri5 runs)."""

import numpy as np
import pytest

from krit_cli.models import get_model
from krit_cli.tuning import fighter as ft

DEG = ft.DEG


def test_symmetric_trim_is_an_equilibrium_without_rotation():
    x, p, ev = ft.symmetric_trim(-24.0)
    m = get_model("fighter_open")
    assert np.max(np.abs(m.evaluate(x, p))) < 1e-10
    assert np.max(np.abs(x[[1, 2, 4, 7]])) < 1e-12  # beta, p, r, phi
    assert x[0] / DEG == pytest.approx(32.433, abs=1e-3)  # docs/aircraft.md: alpha = 32.4 deg at -24 deg
    assert np.max(ev.real) > 0.1  # inside (H2, H1): oscillatory unstable (+0.115 1/s)


def test_closed_loop_hopf_boundary_at_k_beta_1_2():
    """docs/aircraft.md: the Hopf boundary of the closed-loop equilibrium at -24 deg, K_omega = 9, is at
    K_beta = 1.20 (C_n_eta solved for it); the tuning helper brackets it within +-0.05."""
    re = [np.max(ft.closed_loop_trim(-24.0, kb, 9.0)[2].real) for kb in (1.15, 1.25)]
    assert re[0] > 0 > re[1]


def test_continuation_in_cm0_finds_the_left_spins():
    """The roll/yaw-balance curve (continuation in cm0, which enters the pitch balance only) crosses the
    nominal cm0 at the left lower black spin (60.223 deg, oscillatory unstable), the left white spin
    (61.065 deg, aperiodically unstable) and the left flat spin (68.928 deg, stable, p_w b/2V = -0.0637),
    the values fsolve finds in tests/test_aircraft_facts.py."""
    m = get_model("fighter_open")
    p = ft.params(m, {"phi_s": -25.0, "asym_at_beta0": 1.0})
    x, ev = ft.equilibrium(m, ft.spin_state(68.9 * DEG, -2.5 * DEG, -50.4 * DEG, 62.7, -19.3 * DEG, -9.5 * DEG), p)
    assert x[0] / DEG == pytest.approx(68.9284, abs=1e-3) and ft.coning_rate(x) == pytest.approx(-0.06372, abs=1e-4)
    br = ft.coefficient_branch(m, x, p, "cm0", 0.3, direction=-1)
    spins = [(y[0] / DEG, ft.coning_rate(y), e) for y, e in ft.crossings(m, br) if abs(ft.coning_rate(y)) > 0.005]
    alphas = sorted(round(a, 2) for a, _, _ in spins)
    assert alphas == [pytest.approx(60.22, abs=0.01), pytest.approx(61.07, abs=0.01), pytest.approx(68.93, abs=0.01)]
    for a, c, e in spins:
        real_unstable = np.any((e.real > 1e-6) & (np.abs(e.imag) < 1e-9))
        assert real_unstable == (61.0 < a < 65)  # black (oscillatory) below, white (aperiodic), black (stable) above
        assert c < 0


def test_track_attractor_loses_family_one_beyond_its_fold():
    """Family one is stable from -23.57 to -20.54 deg (fold of cycles, docs/aircraft.md): tracked from an
    orbit at -21 deg (A_beta 0.9..3.7 deg) to -20.3 deg the state falls onto the (stable) equilibrium."""
    x, p, _ = ft.symmetric_trim(-21.0)
    x = x.copy()
    x[1] += 1.5 * DEG
    rows = ft.track_attractor(get_model("fighter_open"), x, p, "phi_s", [-21.0, -20.3], t_end=600.0)
    a21, a20 = rows[0][2][1] / DEG, rows[1][2][1] / DEG
    assert 0.9 < a21 < 3.7
    assert a20 < 0.05
