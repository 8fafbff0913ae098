"""Figure 3 (section 4/5): the fifth-order roll-coupling model has fold curves in (phi_s, da) that
bound a critical region with fast-rolling autorotational equilibria, reachable from a rolling
manoeuvre (docs/aircraft.md, row "figure 3").

Numbers from krit's continuation in da (krit_cli.tuning.fighter.aileron_branch, also
`krit run studies/fig03_rollcoupling.yaml`) and the fold curve (rollcoupling_fold_curve); the
folds are checked independently by simulation (the jump brackets each fold) and by the
singularity of a central-difference Jacobian.
"""

import numpy as np
import pytest

from krit_cli.models import get_model
from krit_cli.tuning.fighter import (DEG, aileron_branch, aileron_folds, params, rolling_manoeuvre,
                                            rollcoupling_fold_curve)

M5 = "fighter_rollcoupling"


def _jac(x, p, h=1e-7):
    m = get_model(M5)
    J = np.empty((5, 5))
    for j in range(5):
        e = np.zeros(5)
        e[j] = h
        J[:, j] = (m.evaluate(x + e, p) - m.evaluate(x - e, p)) / (2 * h)
    return J


@pytest.fixture(scope="module")
def branch_m5():
    return aileron_branch(-5.0, da_range_deg=(-40.0, 0.0))


def test_two_folds_along_the_aileron_at_phi_s_minus_5(branch_m5):
    folds = aileron_folds(branch_m5)
    assert len(folds) == 2
    (da1, p1, a1, _), (da2, p2, a2, _) = folds
    # lower fold (slow roll ends, jump up) and upper fold (fast roll ends, jump down); tolerance 0.01 deg
    assert da1 == pytest.approx(-7.006, abs=0.01) and p1 == pytest.approx(38.84, abs=0.05)
    assert da2 == pytest.approx(-3.606, abs=0.01) and p2 == pytest.approx(69.86, abs=0.05)
    # at each fold the 5x5 Jacobian (own central differences) is singular: smallest singular value
    # relative to the largest below 1e-6 (between the folds and away from them it is > 1e-3)
    m = get_model(M5)
    for sp in [s for s in branch_m5.special if s.kind.name == "LP"]:
        p = branch_m5.p.copy()
        p[m.param_index("da")] = sp.param
        s = np.linalg.svd(_jac(sp.x, p), compute_uv=False)
        assert s[-1] / s[0] < 1e-6
    x0 = branch_m5.points[0]
    p = branch_m5.p.copy()
    s = np.linalg.svd(_jac(x0[:5], p), compute_uv=False)
    assert s[-1] / s[0] > 1e-3
    # the fast branch beyond the upper fold (past its Hopf point at da = -3.97) is stable, with
    # roll rates of about 80..114 deg/s for da = -5..-30 deg
    d = branch_m5.points[:, -1] / DEG
    fast = (branch_m5.points[:, 2] / DEG > 75.0) & (d < -4.5) & (d > -30.0)
    assert fast.sum() > 20 and np.all(branch_m5.stability[fast] == 0)


def test_no_fold_at_phi_s_minus_10_and_one_sided_region_at_phi_s_0():
    assert aileron_folds(aileron_branch(-10.0, da_range_deg=(-40.0, 0.0))) == []
    f0 = aileron_folds(aileron_branch(0.0, da_range_deg=(-40.0, 25.0)))
    # the slow roll ends at da = -3.93 deg; the fast branch reaches over da = 0 to da = +9.17 deg
    assert [round(f[0], 2) for f in f0] == [pytest.approx(-3.93, abs=0.01), pytest.approx(9.17, abs=0.01)]


def test_fold_curve_in_stabilator_and_aileron_has_a_cusp(branch_m5):
    c = rollcoupling_fold_curve(branch_m5, 0, phi_s_range_deg=(-20.0, 5.0), da_range_deg=(-40.0, 40.0))
    cusps = [s for s in c.special if s.kind.name == "CP"]
    assert len(cusps) == 1
    assert cusps[0].pa / DEG == pytest.approx(-7.44, abs=0.02) and cusps[0].pb / DEG == pytest.approx(-9.00, abs=0.02)
    pa, pb = c.pa / DEG, c.pb / DEG
    # both folds at phi_s = -5 deg lie on this one curve (the two fold curves meet at the cusp)
    k = np.where(np.sign(pa[:-1] + 5.0) != np.sign(pa[1:] + 5.0))[0]
    da_at = sorted(pb[i] + (pb[i + 1] - pb[i]) * (-5.0 - pa[i]) / (pa[i + 1] - pa[i]) for i in k)
    assert da_at == [pytest.approx(-7.006, abs=0.02), pytest.approx(-3.606, abs=0.02)]
    # the upper fold crosses da = 0 at phi_s = -3.5 deg: for larger phi_s the autorotation
    # survives the release of the aileron
    upper = c.x[:, 2] / DEG > 60.0
    k = np.where(upper[:-1] & upper[1:] & (np.sign(pb[:-1]) != np.sign(pb[1:])))[0]
    assert len(k) == 1
    i = k[0]
    phi0 = pa[i] + (pa[i + 1] - pa[i]) * (0 - pb[i]) / (pb[i + 1] - pb[i])
    assert phi0 == pytest.approx(-3.5, abs=0.1)


def test_rolling_manoeuvre_jumps_at_the_fold_and_recovery_by_stabilator():
    """Simulation (dopri5) brackets the lower fold at phi_s = -5 deg between da = -6.9 and -7.1 deg;
    at phi_s = 0 the autorotation survives the release of the aileron (p = 129.4 deg/s at da = 0,
    stable), and moving the stabilator to -5 deg (across the upper fold curve) recovers."""
    slow = rolling_manoeuvre(-5.0, -6.9, t_end=60.0).x_final
    fast = rolling_manoeuvre(-5.0, -7.1, t_end=200.0).x_final
    assert slow[2] / DEG == pytest.approx(35.29, abs=0.05)
    assert fast[2] / DEG == pytest.approx(87.3, abs=0.2)
    auto = rolling_manoeuvre(0.0, 0.0, t_end=60.0, x0=rolling_manoeuvre(0.0, -6.0, t_end=40.0).x_final).x_final
    assert auto[2] / DEG == pytest.approx(129.38, abs=0.05)
    p0 = params(M5, {"phi_s": 0.0, "da": 0.0})
    assert np.max(np.abs(get_model(M5).evaluate(auto, p0))) < 1e-8
    assert np.max(np.linalg.eigvals(_jac(auto, p0)).real) < 0
    rec = rolling_manoeuvre(-5.0, 0.0, t_end=60.0, x0=auto).x_final
    assert abs(rec[2]) / DEG < 1e-3 and abs(rec[1]) / DEG < 1e-3
