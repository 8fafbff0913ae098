"""Benchmark of two-parameter curves against one-parameter continuation (a script, not a test).

    python benchmarks/bench_curves.py [--repeat 3]

The closed-loop fighter (13 states, no analytic Jacobian: central differences), stabilator
-24 deg, warm (after compilation), measured in one run:
* us per step of an equilibrium continuation in K_beta at K_omega = 9 (eigenvalues and LP/BP/HB
  detection on);
* us per step of the Hopf curve in (K_beta, K_omega) from the one-parameter Hopf point
  (codimension-2 detection and l1 on: what a `boundary` study runs);
* the closed loop has no fold in the gain plane, so the fold-curve step is measured on the
  13-state chain13 test system (analytic Jacobian) in (mu, g), against an equilibrium step of
  chain13 in mu;
* ms per step of the LPC curve of the closed loop at NTST 40, NCOL 4 against a one-parameter
  orbit-continuation step of the same family (target <= 3);
and the ratios. Each number is the best of ``--repeat`` runs.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from krit_cli.models import get_model  # noqa: E402
from krit_cli.numerics.core.newton import newton_equilibrium  # noqa: E402
from krit_cli.numerics.core.results import ContinuationSettings, SpecialKind  # noqa: E402
from krit_cli.numerics.curves.continuation import (  # noqa: E402
    CurveSettings,
    continue_fold_curve,
    continue_hopf_curve,
)
from krit_cli.numerics.equilibria import continue_equilibrium  # noqa: E402


def best(fn, repeat):
    out, t_best = None, np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        t_best = min(t_best, time.perf_counter() - t0)
    return out, t_best


def fighter(repeat):
    m = get_model("fighter")
    p = m.param_vector({"phi_s_cmd": -24.0, "asym_at_beta0": 0.0, "K_beta": -0.5, "K_omega": 9.0})
    x0 = m.state_vector({"alpha": 30.0, "V": 60.0, "theta": 10.0, "phi_s": -24.0, "T": 40000.0})
    nr = newton_equilibrium(m.funcs, x0, p, tol=1e-11, max_iter=50)
    kb, kw = m.param_index("K_beta"), m.param_index("K_omega")
    s = ContinuationSettings(ds=0.01, ds_max=0.05, max_points=400, param_min=-0.5, param_max=2.5)
    run = lambda: continue_equilibrium(m.funcs, nr.x, p, kb, s)  # noqa: E731
    run()
    br, t_eq = best(run, repeat)
    hb = [sp for sp in br.special if sp.kind == SpecialKind.HB][0]
    q = p.copy()
    q[kb] = hb.param
    cs = CurveSettings(ds=0.02, ds_max=0.1, max_points=400, pa_min=0.0, pa_max=2.5, pb_min=0.0, pb_max=15.0)
    runh = lambda: continue_hopf_curve(m.funcs, hb.x, q, kb, kw, hb.omega, cs, both_directions=True)  # noqa: E731
    runh()
    h, t_h = best(runh, repeat)
    # steps: points after the start of each half (the equilibrium branch also locates its special points)
    n_eq = br.n_points - 1
    n_h = h.n_points - 2
    return t_eq / n_eq, t_h / n_h, n_eq, n_h


def chain13_fold(repeat):
    """Fold curve of chain13 (13 states, analytic Jacobian) in (mu, g) against its equilibrium
    continuation in mu (the set-up of tests/test_curves_chain13.py)."""
    from scipy.optimize import brentq

    m = get_model("chain13")
    p = m.param_vector()
    x0 = np.zeros(13)
    x0[0] = brentq(lambda u: p[0] + 3 * u - u**3, -5, 5)
    s = ContinuationSettings(ds=0.05, ds_max=0.2, max_points=2000, param_min=-6, param_max=6)
    run = lambda: continue_equilibrium(m.funcs, x0, p, 0, s)  # noqa: E731
    run()
    br, t_eq = best(run, repeat)
    lp = [sp for sp in br.special if sp.kind == SpecialKind.LP][0]
    q = p.copy()
    q[0] = lp.param
    cs = CurveSettings(ds=0.02, ds_max=0.1, max_points=400, pa_min=-8, pa_max=8, pb_min=0.0, pb_max=2.0)
    runf = lambda: continue_fold_curve(m.funcs, lp.x, q, 0, 2, cs, both_directions=True)  # noqa: E731
    runf()
    f, t_f = best(runf, repeat)
    return t_eq / (br.n_points - 1), t_f / (f.n_points - 2), br.n_points - 1, f.n_points - 2


def fighter_lpc(repeat):
    """LPC curve step of the closed loop at NTST 40, NCOL 4 against a one-parameter orbit step of
    the same family (the family from the Hopf point at K_omega = 9, continued in K_beta)."""
    from krit_cli.numerics.curves.cycles import LPCSettings, continue_lpc_curve
    from krit_cli.numerics.orbits.families import (OrbitSettings, OrbitSpecialKind, continue_orbits,
                                                   orbit_from_special_point)

    m = get_model("fighter")
    p = m.param_vector({"phi_s_cmd": -24.0, "asym_at_beta0": 0.0, "K_beta": -0.5, "K_omega": 9.0})
    x0 = m.state_vector({"alpha": 30.0, "V": 60.0, "theta": 10.0, "phi_s": -24.0, "T": 40000.0})
    nr = newton_equilibrium(m.funcs, x0, p, tol=1e-11, max_iter=50)
    kb, kw = m.param_index("K_beta"), m.param_index("K_omega")
    s = ContinuationSettings(ds=0.01, ds_max=0.05, max_points=400, param_min=-0.5, param_max=2.5)
    br = continue_equilibrium(m.funcs, nr.x, p, kb, s)
    hb = [sp for sp in br.special if sp.kind == SpecialKind.HB][0]
    q = p.copy()
    q[kb] = hb.param
    st = orbit_from_special_point(m.funcs, hb, q, kb, amplitude=1e-3, ntst=40, ncol=4)
    os_ = OrbitSettings(ntst=40, ncol=4, ds=0.02, ds_max=0.2, max_points=300, param_min=-0.5, param_max=2.5,
                        period_max=100, locate_tol=1e-10)
    run = lambda: continue_orbits(m.funcs, st, q, kb, os_)  # noqa: E731
    fam, t_fam = best(run, repeat)
    lpc = [x for x in fam.special if x.kind == OrbitSpecialKind.LPC][0]
    o = lpc.orbit
    q2 = q.copy()
    q2[kb] = o.param
    ls = LPCSettings(ds=0.02, ds_max=0.2, max_points=15, pa_min=0.0, pa_max=2.5, pb_min=0.0, pb_max=15.0)
    runl = lambda: continue_lpc_curve(m.funcs, o.mesh, o.x, o.period, q2, kb, kw, 4, ls)  # noqa: E731
    c, t_l = best(runl, repeat)
    # the family time includes locating its special points; the LPC time includes correcting its start
    return t_fam / (fam.n_points - 1), t_l / (c.n_points - 1), fam.n_points - 1, c.n_points - 1, c.factorizations


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    eq, hopf, n_eq, n_h = fighter(a.repeat)
    print("closed-loop fighter (13 states, FD Jacobian), phi_s = -24 deg")
    print(f"  equilibrium step (K_beta, K_omega = 9): {eq * 1e6:9.1f} us  ({n_eq} steps)")
    print(f"  Hopf curve step (K_beta, K_omega):      {hopf * 1e6:9.1f} us  ({n_h} steps)")
    print(f"  ratio Hopf / equilibrium:               {hopf / eq:9.2f}   (target <= 2)")
    eq2, fold, n2, nf = chain13_fold(a.repeat)
    print("chain13 (13 states, analytic Jacobian)")
    print(f"  equilibrium step:                       {eq2 * 1e6:9.1f} us  ({n2} steps)")
    print(f"  fold curve step (mu, g):                {fold * 1e6:9.1f} us  ({nf} steps)")
    print(f"  ratio fold / equilibrium:               {fold / eq2:9.2f}   (target <= 2)")
    orb, lpc, n_o, n_l, nfac = fighter_lpc(max(1, a.repeat - 1))
    print("closed-loop fighter, NTST 40, NCOL 4: the orbit family from H1 at K_omega = 9")
    print(f"  one-parameter orbit step (K_beta):      {orb * 1e3:9.2f} ms  ({n_o} steps)")
    print(f"  LPC curve step (K_beta, K_omega):       {lpc * 1e3:9.2f} ms  ({n_l} steps, {nfac} factorizations)")
    print(f"  ratio LPC / orbit:                      {lpc / orb:9.2f}   (target <= 3)")


if __name__ == "__main__":
    main()
