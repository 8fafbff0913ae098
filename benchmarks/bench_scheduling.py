"""Gain-scheduling benchmark (issue 12).

(1) cost of the event-located switching against the same run without a schedule (fighter,
    phi_s = -24 deg, K_omega = 9, 60 s from the large cycle at K_beta = 1.0: plain K_beta = 0.2
    vs the schedule 1.8 in S / 0.2 outside);
(2) the ensemble target: N random starts of studies/scheduling_global_check_hysteresis.yaml
    (its law, box, seed and tolerances rtol 1e-7, atol 1e-9) over 600 s, classified on entering
    the Lyapunov ellipsoid or the flow-map certified set of numerics/scheduling/settle.py:
    starts/s, CPU s per start, the projected time of 10 000 starts on 2 cores, the plain
    (unscheduled, unstopped) ensemble of the same starts in the same run, and where a start's
    time goes (integrated time, steps per simulated second, rhs calls, switches, rhs-call floor,
    region-function (event) cost, per-call Python overhead, 1- vs 2-thread efficiency);
(3) with --compare: the same starts classified with the Lyapunov ellipsoid only (600 s, and the
    study's 1500 s) - classifications must agree at 1500 s.

    python benchmarks/bench_scheduling.py [--n 400] [--compare] [--threads-check]
"""

import argparse
import time

import numba
import numpy as np
from numba import njit, types

from krit_cli.models.base import to_internal
from krit_cli.numerics.basins import domains as B
from krit_cli.numerics.core.newton import newton_equilibrium
from krit_cli.numerics.core.signatures import F64_1D, RHS_TYPE
from krit_cli.numerics.scheduling.ensemble import EnsembleOptions, EnsembleProblem, ensemble
from krit_cli.numerics.scheduling.regions import region_value
from krit_cli.numerics.scheduling.settle import settled_set
from krit_cli.numerics.scheduling.switched import INSIDE, Schedule, scheduled_integrate
from krit_cli.numerics.trajectories import integrate as it
from krit_cli.numerics.trajectories.common import REGION_TYPE

STUDY = "studies/scheduling_global_check_hysteresis.yaml"


@njit(types.float64(RHS_TYPE, F64_1D, F64_1D, types.int64), cache=True)
def rhs_cost_loop(rhs, x, p, m):
    n = x.shape[0]
    y = x.copy()
    out = np.empty(n)
    acc = 0.0
    for k in range(m):
        y[k % n] += 1e-9
        rhs(y, p, out)
        acc += out[0]
    return acc


@njit(types.float64(REGION_TYPE, F64_1D, F64_1D, types.int64), cache=True)
def region_cost_loop(g, x, p, m):
    n = x.shape[0]
    y = x.copy()
    acc = 0.0
    for k in range(m):
        y[k % n] += 1e-9
        acc += g(y, p)
    return acc


def load():
    return open("/proc/loadavg").read().split()[0]


def cpu_call(fn):
    w, c = time.perf_counter(), time.process_time()
    r = fn()
    return r, time.perf_counter() - w, time.process_time() - c


def hysteresis_problem(path=STUDY):
    """(model, p, schedule, x_e, Lyapunov EquilibriumAttractor, p_in, integrator kw, starts(N))."""
    from krit_cli.runners.scheduling import _ellipsoid_in_region, _ikw
    from krit_cli.schema.loader import load_study

    L = load_study(path)
    study, model = L.study, L.model
    sc = study.schedule
    p = model.param_vector(study.parameters)
    k = model.param_index(sc.gain)
    qg = model.parameters[k]
    i, j = model.state_index(sc.states[0]), model.state_index(sc.states[1])
    qi, qj = model.states[i], model.states[j]
    p_in = p.copy()
    p_in[k] = to_internal(sc.inside, qg.unit)
    xe = newton_equilibrium(model.funcs, model.state_vector(study.reference_equilibrium), p_in,
                            tol=study.newton_tol).x
    nb = study.neighbourhoods
    eq, _ = B.equilibrium_attractor(model.funcs, xe, p_in, r_max=nb.r_max, newton_tol=study.newton_tol,
                                    safety=nb.safety)
    poly = np.asarray(study.region.polygon[:-1], dtype=np.float64)
    rings = [np.column_stack([to_internal(poly[:, 0], qi.unit), to_internal(poly[:, 1], qj.unit)])]
    h = float(to_internal(sc.hysteresis, qi.unit))
    sch = Schedule(index=k, inside=p_in[k], outside=to_internal(sc.outside, qg.unit), i=i, j=j, rings=rings,
                   hysteresis=h, max_switches=sc.max_switches, slide_dwell=sc.slide_dwell)
    eq.level *= min(1.0, _ellipsoid_in_region(eq, rings, i, j, h))
    e = study.checks.ensemble
    half = np.zeros(model.n_states)
    for key, w in e.box.items():
        half[model.state_index(key)] = to_internal(float(w), model.states[model.state_index(key)].unit)

    def starts(N):
        return xe + np.random.default_rng(e.seed).uniform(-1.0, 1.0, size=(N, model.n_states)) * half

    return model, p, sch, xe, eq, p_in, _ikw(study), starts


def switching_cost(model, p, sch, xe, kw):
    """60 s from the large cycle at K_beta = 1.0 with the paper's law (no hysteresis band, as in
    studies/scheduling_global_check.yaml) against the plain K_beta = 0.2 run (CPU time)."""
    from dataclasses import replace

    sch = replace(sch, hysteresis=0.0)
    k = sch.index
    p10 = p.copy()
    p10[k] = 1.0
    x0 = xe.copy()
    x0[sch.j], x0[sch.i] = np.radians(10.0), np.radians(40.0)
    x_large = it.integrate(model.funcs, x0, p10, (0, 300), t_eval=[300.0], **kw).x_final
    te = np.linspace(0, 60, 3001)
    for label, fn in (("plain K_beta 0.2", lambda: it.integrate(model.funcs, x_large, p, (0, 60), t_eval=te, **kw)),
                      ("scheduled", lambda: scheduled_integrate(model.funcs, x_large, p, sch, (0, 60), t_eval=te,
                                                                **kw))):
        fn()
        reps = 10
        t0 = time.process_time()
        for _ in range(reps):
            tr = fn()
        dt = (time.process_time() - t0) / reps
        extra = f", {tr.n_switches} switches" if hasattr(tr, "n_switches") else ""
        print(f"  {label:18s}: {1e3 * dt:8.2f} ms CPU per 60 s run, {tr.n_rhs} rhs calls{extra}")


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=400)
    ap.add_argument("--t", type=float, default=600.0)
    ap.add_argument("--compare", action="store_true")
    ap.add_argument("--threads-check", action="store_true")
    ap.add_argument("--no-plain", action="store_true")
    ap.add_argument("--study", default=STUDY, help="a scheduling study with a polygon region and an ensemble")
    ap.add_argument("--long", type=float, default=1500.0, help="t_max of the Lyapunov-only run of --compare")
    ap.add_argument("--skip-switching", action="store_true")
    a = ap.parse_args(argv)
    N, T = a.n, a.t
    print(f"load {open('/proc/loadavg').read().strip()}; numba threads {numba.get_num_threads()}")
    model, p, sch, xe, eq, p_in, kw, starts = hysteresis_problem(a.study)
    print(f"integrator {kw}")
    if not a.skip_switching:
        print("(1) switching cost:")
        switching_cost(model, p, sch, xe, kw)
    ss, w_ss, c_ss = cpu_call(lambda: settled_set(model.funcs, xe, p_in, sch, **kw))
    print(f"(2) certified set: level {ss.level:.4g} (cap {ss.projection_cap:.4g}), T = {ss.T:.1f} s, "
          f"{ss.samples} sampled runs, worst V ratio {ss.worst_ratio:.3f}; semi-axes {ss.semi_axes[0]:.3g}.."
          f"{ss.semi_axes[-1]:.3g} (Lyapunov ellipsoid {eq.semi_axes[0]:.3g}..{eq.semi_axes[-1]:.3g}); "
          f"{w_ss:.1f} s wall, {c_ss:.1f} s CPU, load {load()}")
    both = it.EllipsoidStop(np.stack([eq.x, ss.x]), np.stack([eq.P, ss.P]), np.array([eq.level, ss.level]))
    lyap = it.EllipsoidStop(eq.x[None], eq.P[None], np.array([eq.level]))
    X0 = starts(N)
    opt = EnsembleOptions(T, kw)
    prob = EnsembleProblem(model.funcs, p, sch, both)
    ensemble(X0[:4], prob, opt)  # warm
    ens, wall, cpu = cpu_call(lambda: ensemble(X0, prob, opt))
    nthr = numba.get_num_threads()
    print(f"  ensemble: {N} starts x {T:g} s in {wall:.1f} s wall ({N / wall:.1f} starts/s), {cpu / N * 1e3:.1f} ms CPU "
          f"per start, {nthr} threads, load {load()}; converged {int(ens.converged.sum())}/{N}")
    print(f"  projected 10 000 starts on 2 cores: {1e4 * cpu / N / 2:.0f} s from CPU time (perfect 2-core scaling), "
          f"{1e4 / (N / wall):.0f} s from this run's wall time (under this load); target 180 s")
    st = ens.status
    print(f"  per start: integrated time mean {ens.t.mean():.1f} s (median {np.median(ens.t):.1f}, max "
          f"{ens.t.max():.1f}); {ens.n_steps.sum() / ens.t.sum():.2f} steps per simulated s; {ens.n_rhs.mean():.0f} rhs "
          f"calls, {ens.n_steps.mean():.0f} steps; switches mean {ens.n_switches.mean():.2f} max "
          f"{ens.n_switches.max()}; sliding {ens.sliding_time.sum():.3g} s; status "
          f"{ {int(s): int((st == s).sum()) for s in np.unique(st)} }")
    x_probe = np.ascontiguousarray(xe + 0.01)
    rhs_cost_loop(model.funcs.rhs, x_probe, p, 1000)
    m = 500_000
    _, _, c_rhs = cpu_call(lambda: rhs_cost_loop(model.funcs.rhs, x_probe, p, m))
    pin = sch.params(p, INSIDE)
    region_cost_loop(region_value, x_probe, pin, 1000)
    _, _, c_reg = cpu_call(lambda: region_cost_loop(region_value, x_probe, pin, m))
    c_rhs /= m
    c_reg /= m
    floor = ens.n_rhs.mean() * c_rhs
    print(f"  rhs call {1e6 * c_rhs:.3f} us CPU, region function {1e6 * c_reg:.3f} us CPU (load {load()}); rhs floor "
          f"{1e3 * floor:.2f} ms per start = {floor / (cpu / N):.2f} of the CPU per start; region calls (one per step "
          f"+ location) ~ {1e3 * ens.n_steps.mean() * c_reg:.2f} ms per start")
    one = np.ascontiguousarray(xe[None, :])
    ensemble(one, prob, opt)
    _, w1, _ = cpu_call(lambda: [ensemble(one, prob, opt) for _ in range(20)])
    print(f"  Python + launch overhead per ensemble call (1 start entered at t = 0): {1e3 * w1 / 20:.2f} ms "
          f"(per start at N = {N}: {1e3 * w1 / 20 / N:.4f} ms)")
    if a.threads_check:
        sub = X0[: max(8, N // 4)]
        old = numba.get_num_threads()
        wt = {}
        for nt in (1, 2):
            numba.set_num_threads(nt)
            _, wt[nt], _ = cpu_call(lambda: ensemble(sub, prob, opt))
        numba.set_num_threads(old)
        print(f"  {sub.shape[0]} starts: 1 thread {wt[1]:.1f} s, 2 threads {wt[2]:.1f} s, efficiency "
              f"{wt[1] / (2 * wt[2]):.2f} (load {load()})")
    if not a.no_plain:
        it.integrate_ensemble(model.funcs, X0[:4], p, 10.0, **kw)
        _, w_pl, c_pl = cpu_call(lambda: it.integrate_ensemble(model.funcs, X0, p, T, **kw))
        print(f"  plain ensemble (K_beta 0.2, no schedule, no stop, {T:g} s): {N / w_pl:.1f} starts/s, {c_pl / N * 1e3:.1f}"
              f" ms CPU per start; scheduled/plain starts per s = {(N / wall) / (N / w_pl):.2f} (load {load()})")
    if a.compare:
        for tm in (T, a.long):
            e0, w0, c0 = cpu_call(lambda: ensemble(X0, EnsembleProblem(model.funcs, p, sch, lyap), EnsembleOptions(tm, kw)))
            e1 = ens if tm == T else ensemble(X0, prob, EnsembleOptions(tm, kw))
            same = np.array_equal(e0.converged, e1.converged)
            st0 = {int(v): int((e0.status == v).sum()) for v in np.unique(e0.status)}
            st1 = {int(v): int((e1.status == v).sum()) for v in np.unique(e1.status)}
            print(f"  status counts, Lyapunov only {st0}, with the certified set {st1}; certified-converged but not "
                  f"Lyapunov-converged: {int(np.sum(e1.converged & ~e0.converged))}, the reverse: "
                  f"{int(np.sum(e0.converged & ~e1.converged))}")
            print(f"  Lyapunov ellipsoid only, {tm:g} s: {w0:.1f} s wall, {c0 / N * 1e3:.1f} ms CPU per start, converged "
                  f"{int(e0.converged.sum())}/{N}, mean t {e0.t.mean():.1f} s; with the certified set "
                  f"{int(e1.converged.sum())}/{N}; classifications identical: {same}; entered no later: "
                  f"{bool(np.all(e1.t[e0.converged] <= e0.t[e0.converged] + 1e-9))} (load {load()})")


if __name__ == "__main__":
    main()
