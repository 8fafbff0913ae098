"""Neimark-Sacker and branch point of cycles on systems with closed-form multipliers.

Hopf normal form (x1, x2) (c = -1, d = 0) times
* NS: a linear oscillator (x3, x4) with damping nu - r^2: on the orbit r^2 = mu, x3 = x4 = 0,
  T = 2 pi / w, and the multipliers of the (x3, x4) block are exp((nu - mu) T +- i beta T):
  a complex pair crosses |mu| = 1 at mu = nu;
* BPC: a scalar z' = (mu - nu) z - z^2: the families z = 0 and z = mu - nu cross at mu = nu
  (transcritical of cycles), the z-multiplier exp((mu - nu) T) passes +1 there.
"""

import numpy as np
from numba import njit

from krit_cli.numerics.orbits import families as O
from krit_cli.numerics.core.derivatives import missing_jacobian
from krit_cli.numerics.core.signatures import RHS_SIG, ModelFunctions


@njit(RHS_SIG, cache=True)
def _hopf_times_oscillator(x, p, out):
    mu, w, nu, beta = p[0], p[1], p[2], p[3]
    r2 = x[0] * x[0] + x[1] * x[1]
    out[0] = (mu - r2) * x[0] - w * x[1]
    out[1] = w * x[0] + (mu - r2) * x[1]
    s = nu - r2
    out[2] = s * x[2] - beta * x[3]
    out[3] = beta * x[2] + s * x[3]


@njit(RHS_SIG, cache=True)
def _hopf_times_transcritical(x, p, out):
    mu, w, nu = p[0], p[1], p[2]
    r2 = x[0] * x[0] + x[1] * x[1]
    out[0] = (mu - r2) * x[0] - w * x[1]
    out[1] = w * x[0] + (mu - r2) * x[1]
    out[2] = (mu - nu) * x[2] - x[2] * x[2]


NSF = ModelFunctions(_hopf_times_oscillator, missing_jacobian, False)
BPF = ModelFunctions(_hopf_times_transcritical, missing_jacobian, False)


def test_neimark_sacker_closed_form():
    w, nu, beta = 1.0, 0.3, 0.7
    p = np.array([0.0, w, nu, beta])
    q = np.array([1.0, -1j, 0.0, 0.0])
    st = O.orbit_from_hopf(NSF, np.zeros(4), 0.0, w, q, p, 0, amplitude=0.05, ntst=20)
    br = O.continue_orbits(NSF, st, p, 0, O.OrbitSettings(ntst=20, max_points=60, ds=0.05, param_max=0.6))
    assert br.status == O.OrbitStatus.RANGE, br.message
    ns = [sp for sp in br.special if sp.kind == O.OrbitSpecialKind.NS]
    assert len(ns) == 1 and ns[0].located
    sp = ns[0]
    assert abs(sp.param - nu) < 1e-8
    T = 2 * np.pi / w
    assert abs(sp.period - T) < 1e-9
    pair = sp.multipliers[np.abs(sp.multipliers.imag) > 1e-6]
    assert pair.size == 2
    assert np.allclose(np.abs(pair), 1.0, atol=1e-7)
    theta = abs(np.angle(np.exp(1j * beta * T)))
    assert np.allclose(np.abs(np.angle(pair)), theta, atol=1e-7)
    for o in br.orbits:  # multipliers of the whole family in closed form
        ref = np.array([np.exp(-2 * o.param * T), 1.0, np.exp((nu - o.param) * T + 1j * beta * T),
                        np.exp((nu - o.param) * T - 1j * beta * T)])
        err = [np.min(np.abs(o.multipliers - r)) for r in ref]  # each reference value is matched
        assert max(err) < 1e-7 * max(1.0, np.max(np.abs(ref)))
        assert o.stable == (o.param > nu)
    assert not [s for s in br.special if s.kind == O.OrbitSpecialKind.PD]


def test_branch_point_of_cycles_closed_form():
    w, nu = 1.0, 0.3
    p = np.array([0.0, w, nu])
    q = np.array([1.0, -1j, 0.0])
    st = O.orbit_from_hopf(BPF, np.zeros(3), 0.0, w, q, p, 0, amplitude=0.05, ntst=20)
    s = O.OrbitSettings(ntst=20, max_points=60, ds=0.05, param_max=0.6, detect_bpc=True)
    br = O.continue_orbits(BPF, st, p, 0, s)
    assert br.status == O.OrbitStatus.RANGE, br.message
    bpc = [sp for sp in br.special if sp.kind == O.OrbitSpecialKind.BPC]
    assert len(bpc) == 1
    assert abs(bpc[0].param - nu) < 1e-6
    assert not [sp for sp in br.special if sp.kind == O.OrbitSpecialKind.LPC]
    # a second multiplier passes +1 there
    assert np.sort(np.abs(bpc[0].multipliers - 1.0))[1] < 1e-5
