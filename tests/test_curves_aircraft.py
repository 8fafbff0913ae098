"""Hopf curve of the closed-loop fighter (13 states, no analytic Jacobian) in the plane of the
feedback gains (K_beta, K_omega) at stabilator -20.9 deg -- the computation behind figure 9(a).

Second methods: every curve point re-checked by numpy eigenvalues of the model Jacobian
(a pair +-i sqrt(kappa)); points of the curve against one-parameter continuation in K_beta at
fixed K_omega (numerics.equilibria locates an HB at the same K_beta and omega).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import fsolve

from krit_cli.models import get_model
from krit_cli.numerics.curves.continuation import CurveSettings, continue_hopf_curve
from krit_cli.numerics.core.results import BranchStatus, ContinuationSettings, SpecialKind

equilibria = pytest.importorskip("krit_cli.numerics.equilibria")


@pytest.fixture(scope="module")
def fighter_hopf():
    m = get_model("fighter")
    p = m.param_vector({"phi_s_cmd": -20.9})
    guess = np.array([np.radians(30), 0, 0, 0, 0, 60.0, np.radians(10), 0, p[0], 0, 0, 0, p[4]])
    x = fsolve(lambda x: m.evaluate(x, p), guess, xtol=1e-13)
    assert np.max(np.abs(m.evaluate(x, p))) < 1e-8
    kb, kw = m.param_index("K_beta"), m.param_index("K_omega")
    s = ContinuationSettings(ds=0.01, ds_max=0.05, max_points=100, param_min=-1.0, param_max=2.0)
    br = equilibria.continue_equilibrium(m.funcs, x, p, kw, s)
    hb = [sp for sp in br.special if sp.kind == SpecialKind.HB]
    assert hb, br.message
    q = p.copy()
    q[kw] = hb[0].param
    st = CurveSettings(ds=0.02, ds_max=0.1, max_points=600, pa_min=-0.5, pa_max=2.0, pb_min=-0.5, pb_max=3.0)
    h = continue_hopf_curve(m.funcs, hb[0].x, q, kb, kw, hb[0].omega, st, both_directions=True)
    return m, p, kb, kw, h


def test_fighter_hopf_curve_eigenvalues(fighter_hopf):
    m, p, kb, kw, h = fighter_hopf
    assert h.status == BranchStatus.RANGE, h.message
    assert h.n_points >= 20  # enough points for the checks below (the count follows the step control)
    assert h.pa.min() < -0.49 and h.pa.max() > 1.99  # crosses the whole K_beta window
    for i in range(h.n_points):
        q = h.param_vector(i)
        assert np.max(np.abs(m.evaluate(h.x[i], q))) < 1e-8
        ev = np.linalg.eigvals(m.jacobian(h.x[i], q))
        assert h.kappa[i] > 0
        assert np.min(np.abs(ev - 1j * np.sqrt(h.kappa[i]))) < 1e-8


def test_fighter_hopf_curve_against_one_parameter_continuation(fighter_hopf):
    m, p, kb, kw, h = fighter_hopf
    for i in (h.n_points // 5, h.n_points // 2, 4 * h.n_points // 5):
        q = h.param_vector(i)
        kb0 = q[kb]
        found = []
        for d in (1, -1):
            q2 = q.copy()
            q2[kb] = kb0 - d * 0.02
            s = ContinuationSettings(ds=0.005, ds_max=0.01, max_points=200, param_min=kb0 - 0.05,
                                     param_max=kb0 + 0.05, direction=d, locate_tol=1e-12)
            br = equilibria.continue_equilibrium(m.funcs, h.x[i], q2, kb, s)
            found += [sp for sp in br.special if sp.kind == SpecialKind.HB and sp.located]
        assert found
        sp = min(found, key=lambda sp: abs(sp.param - kb0))
        assert abs(sp.param - kb0) < 1e-7
        assert abs(sp.omega - h.omega[i]) < 1e-7
