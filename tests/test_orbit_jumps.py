"""A corrected orbit far from the previous one is a jump to another part of the family: refused.

Zigzag family in closed form: x' = g x - y, y' = x + g y with g = mu - A cos(2 pi r), r = |(x, y)|.
The closed orbits are the circles r = const with mu = A cos(2 pi r) (period 2 pi): from the Hopf
point at mu = A the family folds at every r = k/2 (mu = -A for odd k, +A for even k). In the
arclength norm (L2 of the profile over t/T, plus mu) two circles are sqrt(dr^2 + dmu^2) apart,
so a family followed without jumps has r increasing by at most about ds per step.
"""

import math

import numpy as np
from numba import njit

from krit_cli.numerics.core.derivatives import missing_jacobian
from krit_cli.numerics.core.signatures import RHS_SIG, ModelFunctions
from krit_cli.numerics.orbits import families as O

A = 0.3
DS_MAX = 0.2


@njit(RHS_SIG, cache=True)
def _zigzag(x, p, out):
    mu, amp = p[0], p[1]
    r = math.sqrt(x[0] * x[0] + x[1] * x[1])
    g = mu - amp * math.cos(2.0 * math.pi * r)
    out[0] = g * x[0] - x[1]
    out[1] = x[0] + g * x[1]


ZIGZAG = ModelFunctions(_zigzag, missing_jacobian, False)


def _family(max_step_ratio):
    p = np.array([A, A])
    st = O.orbit_from_hopf(ZIGZAG, np.zeros(2), A, 1.0, np.array([1.0, -1j]), p, 0, amplitude=0.02, ntst=20)
    s = O.OrbitSettings(ntst=20, max_points=80, ds=0.05, ds_max=DS_MAX, step_growth=1.5, param_min=-2 * A,
                        param_max=2 * A, max_step_ratio=max_step_ratio, homoclinic_window=0)
    return O.continue_orbits(ZIGZAG, st, p, 0, s)


def _radii(br):
    return np.array([0.5 * o.amplitude[0] for o in br.orbits])


def test_jumps_are_refused_and_every_fold_is_passed_in_order():
    br = _family(2.0)
    r = _radii(br)
    mu = np.array([o.param for o in br.orbits])
    assert np.allclose(mu, A * np.cos(2 * np.pi * r), atol=1e-6)  # every orbit is on the family
    assert br.status == O.OrbitStatus.MAX_POINTS, br.message
    assert "refused" in br.message
    steps = np.diff(r)
    assert np.all(steps > 0.0), "the family went back"
    assert np.all(steps < 2.0 * DS_MAX), "a step skipped part of the family"
    lpc = [sp for sp in br.special if sp.kind == O.OrbitSpecialKind.LPC]
    want = [k / 2 for k in range(1, int(2 * r[-1]) + 1)]
    assert len(want) >= 10
    got = [0.5 * sp.orbit.amplitude[0] for sp in lpc]
    assert np.allclose(got, want, atol=1e-6), (got, want)
    assert np.allclose([sp.param for sp in lpc], [A * math.cos(2 * math.pi * k) for k in want], atol=1e-9)


def test_without_the_check_the_same_settings_jump():
    """The check is what keeps the family in order: switched off, a step lands on another sheet."""
    br = _family(0.0)
    r = _radii(br)
    assert np.any(np.diff(r) < 0.0) and len(br.orbits) < 80 and "refused" not in br.message
