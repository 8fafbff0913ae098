"""Benchmark of a recovery path step against an equilibrium continuation step (a script, not a test).

    python benchmarks/bench_recovery.py

On the closed-loop fighter (13 states, central-difference Jacobian; the start of
studies/closed_loop_eta_limit.yaml with K_beta = K_omega = 0), warm (after one run for compilation):

* continuation step: :func:`continue_equilibrium` in the stabilator command phi_s_cmd over 200
  points (predictor, Moore-Penrose corrector, eigenvalues, LP/BP/HB test functions), seconds per point;
* recovery step: :func:`descend` moving phi_s_cmd (and phi_s_cmd, da_cmd, dr_cmd) by eq. (5.3) with
  W of eq. (5.1): the time of the numba descent loop per accepted step (predictor, Newton
  corrector, F_x, F_delta, W gradients, eigenvalues, acceptance, rejected trials included) and
  the wall time of the whole descend() call per accepted step (start Newton, Python bookkeeping).

Target (issue 11): a recovery step costs at most 3x a continuation step.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from krit_cli.models import get_model  # noqa: E402
from krit_cli.numerics.core.newton import newton_equilibrium  # noqa: E402
from krit_cli.numerics.core.results import ContinuationSettings  # noqa: E402
from krit_cli.numerics.equilibria import continue_equilibrium  # noqa: E402
from krit_cli.numerics.recovery.descent import DescentSettings, descend  # noqa: E402
from krit_cli.numerics.recovery.objective import compile_objective, energy_expression  # noqa: E402

DEG = np.pi / 180


def setup():
    m = get_model("fighter")
    p = m.param_vector({"phi_s_cmd": -15.0, "asym_at_beta0": 0.0})
    x0 = m.state_vector({"alpha": 24.0, "V": 80.0, "theta": 10.0, "phi_s": -15.0, "T": 40000.0})
    nr = newton_equilibrium(m.funcs, x0, p)
    assert nr.converged, nr.residual
    return m, nr.x, p


def bench_continuation(m, x, p, points=200):
    k = m.param_index("phi_s_cmd")
    st = ContinuationSettings(ds=0.005, ds_max=0.005, max_points=points, param_min=-30 * DEG, param_max=10 * DEG,
                              direction=1)
    continue_equilibrium(m.funcs, x, p, k, st)  # compile / load
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        br = continue_equilibrium(m.funcs, x, p, k, st)
        best = min(best, (time.perf_counter() - t0) / br.n_points)
    return best, br.n_points


def bench_recovery(m, x, p, names, steps=100):
    w = compile_objective(energy_expression(m.state_names, m.param_names), m.state_names, m.param_names)
    idx = [m.param_index(k) for k in names]
    st = DescentSettings(rates=np.full(len(idx), 0.05 * DEG), lower=np.full(len(idx), -30 * DEG),
                         upper=np.full(len(idx), 30 * DEG), max_steps=steps)
    descend(m.funcs, w, x, p, idx, st)  # compile / load
    best_trial, best_acc = np.inf, np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        path = descend(m.funcs, w, x, p, idx, st)
        total = time.perf_counter() - t0
        n_acc = sum(pt.phase == "descent" for pt in path.points)
        best_trial = min(best_trial, float(np.mean(path.step_seconds)))
        best_acc = min(best_acc, total / max(n_acc, 1))
    return best_trial, best_acc, n_acc, len(path.step_seconds), path.end


def main():
    m, x, p = setup()
    t_cont, n = bench_continuation(m, x, p)
    print(f"continuation step (13 states, phi_s_cmd): {1e6 * t_cont:8.1f} us/point over {n} points")
    for names in (["phi_s_cmd"], ["phi_s_cmd", "da_cmd", "dr_cmd"]):
        trial, acc, n_acc, n_trial, end = bench_recovery(m, x, p, names)
        print(f"recovery step ({', '.join(names)}): {1e6 * trial:8.1f} us/step in the numba loop, {1e6 * acc:8.1f} "
              f"us/step wall ({n_acc} steps, end {end}); ratio to a continuation step "
              f"{trial / t_cont:.2f}x (loop), {acc / t_cont:.2f}x (wall)")


if __name__ == "__main__":
    main()
