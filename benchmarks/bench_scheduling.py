"""Gain-scheduling benchmark (issue 12): (1) cost of the event-located switching against the same
run without a schedule (fighter, phi_s = -24 deg, K_omega = 9, 60 s from the large cycle at
K_beta = 1.0: plain K_beta = 0.2 vs the schedule 1.8 in S / 0.2 outside, S the polygon of
studies/scheduling_global_check.yaml); (2) the scheduled ensemble: N random starts over 600 s
(box of studies/scheduling_global_check.yaml), starts per second and the time for 10 000.

    python benchmarks/bench_scheduling.py [N]       (default N = 10000)
"""

import sys
import time

import numpy as np

from krit_cli.models import get_model
from krit_cli.numerics.core.newton import newton_equilibrium
from krit_cli.numerics.scheduling.switched import Schedule, scheduled_ensemble, scheduled_integrate
from krit_cli.numerics.trajectories import integrate as it

POLY = np.radians([[-2.068965517, -6.896551724], [10.34482759, -5.517241379], [20.68965517, -2.068965517],
                   [20.68965517, 2.068965517], [16.55172414, 4.827586207], [6.206896552, 6.896551724],
                   [-10.34482759, 5.517241379], [-20.68965517, 2.068965517], [-20.68965517, -2.068965517]])


def main(N: int):
    m = get_model("fighter")
    base = {"phi_s_cmd": -24.0, "K_omega": 9.0, "asym_at_beta0": 0.0}
    p = m.param_vector({**base, "K_beta": 0.2})
    k = m.param_index("K_beta")
    ip, ib = m.state_index("p"), m.state_index("beta")
    sch = Schedule(index=k, inside=1.8, outside=0.2, i=ip, j=ib, rings=[POLY], max_switches=200)
    p18 = p.copy()
    p18[k] = 1.8
    xe = newton_equilibrium(m.funcs, m.state_vector({"alpha": 30.0, "theta": 10.0, "phi_s": -24.0}), p18).x
    kw = dict(rtol=1e-7, atol=1e-9, bound=1e6)
    p10 = p.copy()
    p10[k] = 1.0
    x0 = xe.copy()
    x0[ib], x0[ip] = np.radians(10.0), np.radians(40.0)
    x_large = it.integrate(m.funcs, x0, p10, (0, 300), t_eval=[300.0], **kw).x_final
    te = np.linspace(0, 60, 3001)
    for label, fn in (("plain K_beta 0.2", lambda: it.integrate(m.funcs, x_large, p, (0, 60), t_eval=te, **kw)),
                      ("scheduled", lambda: scheduled_integrate(m.funcs, x_large, p, sch, (0, 60), t_eval=te, **kw))):
        fn()
        reps = 20
        t0 = time.perf_counter()
        for _ in range(reps):
            tr = fn()
        dt = (time.perf_counter() - t0) / reps
        extra = f", {tr.n_switches} switches" if hasattr(tr, "n_switches") else ""
        print(f"{label:18s}: {1e3 * dt:8.2f} ms per 60 s run, {tr.n_rhs} rhs calls{extra}")
    rng = np.random.default_rng(1)
    half = np.zeros(m.n_states)
    for name, w in dict(beta=20.0, p=60.0, r=20.0, phi=30.0, alpha=10.0, q=10.0).items():
        half[m.state_index(name)] = np.radians(w)
    X0 = xe + rng.uniform(-1, 1, size=(N, m.n_states)) * half
    from krit_cli.numerics.basins.domains import equilibrium_attractor

    eq, _ = equilibrium_attractor(m.funcs, xe, p18, r_max=0.7)
    conv = it.EllipsoidStop(eq.x[None], eq.P[None], np.array([eq.level]))
    scheduled_ensemble(m.funcs, X0[:8], p, sch, 600.0, converge=conv, **kw)  # warm
    t0 = time.perf_counter()
    ens = scheduled_ensemble(m.funcs, X0, p, sch, 600.0, converge=conv, **kw)
    dt = time.perf_counter() - t0
    import numba

    it.integrate_ensemble(m.funcs, X0[:8], p, 10.0, **kw)  # warm
    t0 = time.perf_counter()
    it.integrate_ensemble(m.funcs, X0, p, 600.0, **kw)
    dt_plain = time.perf_counter() - t0
    print(f"plain ensemble (K_beta 0.2, no schedule, no stop): {N / dt_plain:.1f} starts/s")
    print(f"ensemble: {N} starts over 600 s in {dt:.1f} s ({N / dt:.1f} starts/s, {numba.get_num_threads()} threads, "
          f"{ens.rounds} rounds); 10 000 starts: {1e4 / (N / dt):.0f} s; converged {ens.converged.sum()}/{N}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 10000)
