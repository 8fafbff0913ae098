"""Basin-map benchmark: paper figure 11 (studies/fig11_basins.yaml) by adaptive refinement (prints
figures; not a timed test).

    python benchmarks/bench_basins.py [--coarse 33] [--levels 3] [--sample 48]
    python benchmarks/bench_basins.py --dask [--nodes 24] [--tile 16]

``--dask``: the Dask backend's scaling (issue 10 target: two local worker processes give at
least 1.8x the throughput of one on the same map, measured in one run). The attractors of
figure 11 are found once on a 9 x 9 map in this process; then the same --nodes x --nodes grid
goes, in tiles of --tile nodes, to a LocalCluster of one worker process and then to one of two
(processes=True, threads_per_worker=1, one numba thread per tile), each warmed up first (its
numba cache loaded, the model built) and checked to give the same labels. Printed: nodes/s of
each, their ratio, CPU-seconds per node on the workers (from the tiles' process times) and
their ratio, and the load average before and after.

Defaults: coarse 33 x 33, 3 levels = a 257 x 257 lattice (the resolution of a 256 x 256 grid).
Reports, for the whole ``krit run`` pipeline (discovery from the nodes, then the refined map):
wall time of discovery and of the map, nodes integrated (against the 257^2 lattice), nodes per
level, mean integrated (simulated) time per node, CPU time per node; then, on a random sample
of the integrated nodes integrated again one thread at a time: rhs calls per node and the cost
per node relative to (rhs calls x cost of one rhs call through the same function pointer), the
integrator's overhead factor. Run on an idle machine for the < 3 min target; on a loaded one
the CPU/wall ratio printed shows how much of the 2 cores the run had.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numba
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))


def _dask_run(n_workers, problem, todo, ref):
    """(seconds, worker stats, labels) of the tiles on a fresh LocalCluster of n_workers processes."""
    from distributed import LocalCluster

    from krit_cli.execution.dask_backend import DaskExecutor

    with LocalCluster(processes=True, n_workers=n_workers, threads_per_worker=1, dashboard_address=None) as lc:
        with DaskExecutor(lc.scheduler_address, ref, tile_timeout=3600.0) as ex:
            warm = [(f"warm{k}", todo[k][1][:2]) for k in range(n_workers)]
            ex(problem, warm, lambda k, r: None)  # each worker: model built, numba cache loaded
            ex.client.run(lambda: None)
            ex.stats.clear()
            out = {}
            t0 = time.perf_counter()
            ex(problem, todo, lambda k, r: out.__setitem__(k, r["label"]))
            dt = time.perf_counter() - t0
            return dt, list(ex.stats), np.concatenate([out[k] for k, _ in todo])


def dask_benchmark(a) -> None:
    from krit_cli.execution import model_ref
    from krit_cli.numerics.basins.maps import NodeProblem, stop_set, tile_ranges
    from krit_cli.runners.basin import _ig, run
    from krit_cli.schema import load_study

    loaded = load_study(ROOT / "studies" / "fig11_basins.yaml", ["section.resolution=[9, 9]", "section.refine.levels=0"])
    res = run(loaded)
    s = loaded.study
    print(f"fig11 attractors (9 x 9 discovery map): {[a_.name for a_ in res.attractors]}")
    bm = res.map
    u = np.linspace(bm.u[0], bm.u[-1], a.nodes)
    v = np.linspace(bm.v[0], bm.v[-1], a.nodes)
    problem = NodeProblem(res.plane, u, v, np.ascontiguousarray(res.p), stop_set(res.attractors, s.neighbourhoods.hits),
                          float(s.integration.t_max), _ig(s))
    N = u.size * v.size
    todo = [(k, np.arange(x, y, dtype=np.int64)) for k, (x, y) in enumerate(tile_ranges(N, a.tile))]
    ref = model_ref(loaded)
    load0 = open("/proc/loadavg").read().split()[:3]
    t1, st1, lab1 = _dask_run(1, problem, todo, ref)
    t2, st2, lab2 = _dask_run(2, problem, todo, ref)
    load1 = open("/proc/loadavg").read().split()[:3]
    assert np.array_equal(lab1, lab2), "1 and 2 workers gave different labels"
    cpu1 = sum(m[1] for m in st1) / N
    cpu2 = sum(m[1] for m in st2) / N
    print(f"grid {a.nodes} x {a.nodes} = {N} nodes in {len(todo)} tiles of {a.tile}; labels equal: True; "
          f"counts {dict(zip(*np.unique(lab1, return_counts=True)))}")
    print(f"  1 worker : {t1:.2f} s, {N / t1:.1f} nodes/s, {1e3 * cpu1:.1f} ms CPU per node, workers {len({m[0] for m in st1})}")
    print(f"  2 workers: {t2:.2f} s, {N / t2:.1f} nodes/s, {1e3 * cpu2:.1f} ms CPU per node, workers {len({m[0] for m in st2})}")
    print(f"  throughput ratio 2/1 = {t1 / t2:.2f} (target >= 1.8); CPU per node ratio 2/1 = {cpu2 / cpu1:.2f}; "
          f"cores the workers got: {cpu1 * N / t1:.2f} (1 worker), {cpu2 * N / t2:.2f} (2 workers)")
    print(f"  load average before {' '.join(load0)}, after {' '.join(load1)}; {os.cpu_count()} cpus")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--coarse", type=int, default=33)
    ap.add_argument("--levels", type=int, default=3)
    ap.add_argument("--sample", type=int, default=48)
    ap.add_argument("--dask", action="store_true", help="the Dask backend: 1 vs 2 local worker processes")
    ap.add_argument("--nodes", type=int, default=24, help="--dask: grid nodes per axis")
    ap.add_argument("--tile", type=int, default=16, help="--dask: nodes per tile")
    a = ap.parse_args()
    if a.dask:
        dask_benchmark(a)
        return

    from bench_ensemble import rhs_call_cost_loop

    from krit_cli.numerics.trajectories.integrate import integrate_ensemble
    from krit_cli.runners.basin import _ig, run
    from krit_cli.schema import load_study

    sets = [f"section.resolution=[{a.coarse}, {a.coarse}]", f"section.refine.levels={a.levels}"]
    loaded = load_study(ROOT / "studies" / "fig11_basins.yaml", sets)
    print(f"fig11_basins: coarse {a.coarse} x {a.coarse}, {a.levels} levels, {numba.get_num_threads()} threads, "
          f"{os.cpu_count()} cpus")
    c0, w0 = time.process_time(), time.perf_counter()
    res = run(loaded)
    c1, w1 = time.process_time(), time.perf_counter()
    bm = res.map
    print(f"  attractors: {[(x.name, x.kind, round(getattr(x, 'period', 0.0), 4)) for x in res.attractors]}")
    print(f"  counts: {bm.counts()}; failures: {res.failures}")
    print(f"  total wall {w1 - w0:.1f} s, CPU {c1 - c0:.1f} s (CPU/wall {(c1 - c0) / (w1 - w0):.2f}); discovery "
          f"{res.timings.get('attractors', float('nan')):.1f} s, map {bm.elapsed:.1f} s")
    lattice = len(bm.u) * len(bm.v)
    n = bm.n_integrated
    print(f"  lattice {len(bm.u)} x {len(bm.v)} = {lattice} nodes; integrated {n} ({100.0 * n / lattice:.1f} %), "
          f"per level {bm.nodes_per_level}, re-integrated after late discovery {bm.rerun}")
    te = bm.t_end[bm.integrated]
    print(f"  mean integrated time per node {np.mean(te):.1f} s (median {np.median(te):.1f} s); map wall per node "
          f"{1e3 * bm.elapsed / n:.1f} ms")

    # sample: rhs calls and cost per node against rhs calls x rhs cost (one thread)
    from krit_cli.numerics.basins.maps import stop_set

    rng = np.random.default_rng(0)
    J, I = np.nonzero(bm.integrated)
    pick = rng.choice(J.size, size=min(a.sample, J.size), replace=False)
    X0 = np.ascontiguousarray(res.plane.point(bm.u[I[pick]], bm.v[J[pick]]))
    ig = _ig(loaded.study)
    stops = stop_set(res.attractors, loaded.study.neighbourhoods.hits)
    old = numba.get_num_threads()
    numba.set_num_threads(1)
    t0 = time.perf_counter()
    ens = integrate_ensemble(res.model.funcs, X0, res.p, loaded.study.integration.t_max, method=ig.method,
                             rtol=ig.rtol, atol=ig.atol, bound=ig.bound, max_steps=ig.max_steps, stop=stops)
    t_sample = time.perf_counter() - t0
    numba.set_num_threads(old)
    x = np.ascontiguousarray(res.center)
    m = 200_000
    rhs_call_cost_loop(res.model.funcs.rhs, x, res.p, 10)
    t0 = time.perf_counter()
    rhs_call_cost_loop(res.model.funcs.rhs, x, res.p, m)
    c_rhs = (time.perf_counter() - t0) / m
    n_rhs = float(np.mean(ens.n_rhs))
    per_node = t_sample / X0.shape[0]
    print(f"  sample of {X0.shape[0]} nodes on 1 thread: {1e3 * per_node:.1f} ms per node, {n_rhs:.0f} rhs calls "
          f"per node ({np.mean(ens.n_steps):.0f} steps), rhs cost {1e9 * c_rhs:.0f} ns -> cost / (rhs calls x rhs "
          f"cost) = {per_node / (n_rhs * c_rhs):.2f}")
    print(f"  projected 2-core wall for the integrated nodes: {per_node * n / 2:.1f} s")


if __name__ == "__main__":
    main()
