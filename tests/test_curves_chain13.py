"""Fold and Hopf curves of the 13-state ``chain13`` system, cross-checked by second methods.

* every fold-curve point: F = 0 and the smallest singular value of A (numpy SVD) ~ 0;
* every Hopf-curve point: eig(A) contains +-i sqrt(kappa) (numpy eig);
* points of both curves against one-parameter continuation (numerics.equilibria) at a fixed
  second parameter: the LP / HB located there coincide with the curve;
* double-Hopf points: two imaginary pairs at the located point; Bautin points: l1 of the HB
  points found by one-parameter continuation on either side has opposite signs.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from krit_cli.models import get_model
from krit_cli.numerics.curves.continuation import CurveSettings, CurveSpecialKind, continue_fold_curve, continue_hopf_curve
from krit_cli.numerics.core.results import BranchStatus, ContinuationSettings, SpecialKind

equilibria = pytest.importorskip("krit_cli.numerics.equilibria")

TOL = 1e-8


@pytest.fixture(scope="module")
def chain():
    m = get_model("chain13")
    p = m.param_vector()
    x0 = np.zeros(13)
    x0[0] = brentq(lambda u: p[0] + 3 * u - u**3, -5, 5)
    s = ContinuationSettings(ds=0.05, ds_max=0.2, max_points=2000, param_min=-6, param_max=6)
    br = equilibria.continue_equilibrium(m.funcs, x0, p, 0, s)
    lp = [sp for sp in br.special if sp.kind == SpecialKind.LP]
    hb = [sp for sp in br.special if sp.kind == SpecialKind.HB]
    assert lp and hb
    return m, p, lp[0], hb[0]


def _one_param(m, z, p, ib, kind):
    """Special point of ``kind`` nearest the curve point z = (x, p_a, p_b, ...) by one-parameter
    continuation in p[0] at p[ib] = z[14], started near x at p_a -+ 0.05 (both sides, both directions)."""
    pa = z[13]
    s = ContinuationSettings(ds=0.01, ds_max=0.02, max_points=400, param_min=pa - 0.1, param_max=pa + 0.1,
                             locate_tol=1e-12)
    found = []
    for shift in (-0.05, 0.05):
        pp = p.copy()
        pp[0], pp[ib] = pa + shift, z[14]
        for dx in (-0.02, 0.02):  # off the singular fold point, so that Newton can start
            x = z[:13].copy()
            x[0] += dx
            for d in (1, -1):
                s.direction = d
                br = equilibria.continue_equilibrium(m.funcs, x, pp, 0, s)
                found += [sp for sp in br.special if sp.kind == kind and sp.located]
    assert found
    om = np.sqrt(z[15]) if kind == SpecialKind.HB else 0.0

    def distance(sp):
        return abs(sp.param - pa) + np.max(np.abs(sp.x - z[:13])) + abs(np.nan_to_num(sp.omega) - om)

    return min(found, key=distance)


def test_chain13_fold_curve(chain):
    m, p, lp, hb = chain
    q = p.copy()
    q[0] = lp.param
    st = CurveSettings(ds=0.02, ds_max=0.1, max_points=400, pa_min=-8, pa_max=8, pb_min=0.0, pb_max=2.0)
    c = continue_fold_curve(m.funcs, lp.x, q, 0, 2, st, both_directions=True)  # (mu, g)
    assert c.status == BranchStatus.RANGE, c.message
    assert c.pb.min() < 0.01 and c.pb.max() > 1.99
    for z in c.points:
        pp = p.copy()
        pp[0], pp[2] = z[13], z[14]
        assert np.max(np.abs(m.evaluate(z[:13], pp))) < TOL
        sv = np.linalg.svd(m.jacobian(z[:13], pp), compute_uv=False)
        assert sv[-1] / sv[0] < TOL
    # a middle point against one-parameter continuation at fixed g
    z = c.points[c.n_points // 3]
    sp = _one_param(m, z, p, 2, SpecialKind.LP)
    assert abs(sp.param - z[13]) < TOL and np.max(np.abs(sp.x - z[:13])) < 1e-6


def test_chain13_hopf_curve_double_hopf_and_bautin(chain):
    m, p, lp, hb = chain
    q = p.copy()
    q[0] = hb.param
    st = CurveSettings(ds=0.02, ds_max=0.1, max_points=400, pa_min=-8, pa_max=8, pb_min=0.0, pb_max=2.0)
    h = continue_hopf_curve(m.funcs, hb.x, q, 0, 2, hb.omega, st, both_directions=True)  # (mu, g)
    assert h.status == BranchStatus.RANGE, h.message
    for z, ev in zip(h.points, h.eigenvalues):
        pp = p.copy()
        pp[0], pp[2] = z[13], z[14]
        assert np.max(np.abs(m.evaluate(z[:13], pp))) < TOL
        assert z[15] > 0
        evn = np.linalg.eigvals(m.jacobian(z[:13], pp))
        assert np.min(np.abs(evn - 1j * np.sqrt(z[15]))) < TOL
        assert max(np.min(np.abs(evn - e)) for e in ev) < 1e-7  # stored eigenvalues = numpy's
    # one point against one-parameter continuation at fixed g
    # (a point whose other eigenvalues are well off the imaginary axis: near a double Hopf point two
    # pairs cross within one step of the one-parameter continuation and its test cannot see them)
    def off_axis(j):
        ev = h.eigenvalues[j]
        crit = np.abs(ev**2 + h.kappa[j]) < 1e-6
        return np.min(np.abs(ev[~crit].real))

    z = h.points[max(range(h.n_points), key=off_axis)]
    sp = _one_param(m, z, p, 2, SpecialKind.HB)
    assert abs(sp.param - z[13]) < TOL and abs(sp.omega - np.sqrt(z[15])) < 1e-7
    # double Hopf: a second imaginary pair at the located point
    hh = [s for s in h.special if s.kind == CurveSpecialKind.HH]
    assert hh and all(s.located for s in hh)
    for s in hh:
        pp = p.copy()
        pp[0], pp[2] = s.pa, s.pb
        ev = np.linalg.eigvals(m.jacobian(s.x, pp))
        imag_axis = ev[(np.abs(ev.real) < 1e-7) & (ev.imag > 0)]
        assert len(imag_axis) == 2, ev
    # Bautin: l1 of one-parameter HB points changes sign across the GH point along the curve
    gh = [s for s in h.special if s.kind == CurveSpecialKind.GH]
    assert gh and all(s.located for s in gh)
    s = gh[0]
    i = s.index
    signs = []
    for j in (max(i - 1, 0), min(i + 2, h.n_points - 1)):
        z = h.points[j]
        sp = _one_param(m, z, p, 2, SpecialKind.HB)
        assert abs(sp.param - z[13]) < 1e-7
        signs.append(np.sign(sp.l1))
        assert np.sign(h.l1[j]) == np.sign(sp.l1)
    assert signs[0] == -signs[1]
