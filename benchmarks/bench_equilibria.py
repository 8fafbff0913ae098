"""Benchmark of the equilibrium continuation core (a script, not a test).

    python benchmarks/bench_equilibria.py [--no-compile-timing]

Prints, warm (after compilation):
* us/step and steps/s of the numba loop (predictor, Moore-Penrose corrector, step control,
  eigenvalues, stability, LP/BP/HB test functions, detection) for ab_reaction (1000 steps
  through both folds and the Hopf point) and for chain13 (13 states);
* the same algorithm in plain Python/numpy (one numpy/LAPACK call per operation, the model's
  compiled rhs/jac called from Python), measured in the same run, and the ratio;
* the cost of locating the special points (one numba call each);
* cold compile time and warm cache-load time (subprocesses with a fresh NUMBA_CACHE_DIR).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from krit_cli.models import get_model  # noqa: E402
from krit_cli.numerics.equilibria import continue_equilibrium  # noqa: E402
from krit_cli.numerics.equilibria.common import branch_out, eq_settings  # noqa: E402
from krit_cli.numerics.equilibria.kernel import continue_entry  # noqa: E402
from krit_cli.numerics.core.newton import newton_equilibrium  # noqa: E402
from krit_cli.numerics.core.results import ContinuationSettings  # noqa: E402

FD = np.finfo(float).eps ** (1.0 / 3.0)


# ----------------------------------------------------------------- plain Python baseline


def python_continuation(funcs, x0, p, k, s: ContinuationSettings):
    """Same algorithm as numerics.equilibria.continue_core, in plain Python with numpy per step."""
    rhs, jac, has_jac = funcs
    n = len(x0)
    p = p.copy()
    w2 = s.param_weight**2
    W = np.ones(n + 1)
    W[n] = w2

    def H(u):
        p[k] = u[n]
        out = np.empty(n)
        rhs(np.ascontiguousarray(u[:n]), p, out)
        return out

    def DH(u):
        x = np.ascontiguousarray(u[:n])
        p[k] = u[n]
        A = np.empty((n, n))
        if has_jac:
            jac(x, p, A)
        else:
            f1, f2, xw = np.empty(n), np.empty(n), x.copy()
            for j in range(n):
                h = FD * max(1.0, abs(x[j]))
                xw[j] = x[j] + h
                rhs(xw, p, f1)
                xw[j] = x[j] - h
                rhs(xw, p, f2)
                xw[j] = x[j]
                A[:, j] = (f1 - f2) / (2 * h)
        h = FD * max(1.0, abs(u[n]))
        fp, fm = np.empty(n), np.empty(n)
        p[k] = u[n] + h
        rhs(x, p, fp)
        p[k] = u[n] - h
        rhs(x, p, fm)
        p[k] = u[n]
        return np.hstack([A, ((fp - fm) / (2 * h))[:, None]])

    def tangent(D, v):
        M = np.vstack([D, v * W])
        e = np.zeros(n + 1)
        e[n] = 1.0
        t = np.linalg.solve(M, e)
        nrm = np.sqrt(t @ (W * t))
        return t / nrm, np.linalg.det(M) * nrm

    def corrector(u, v):
        dn = np.inf
        for it in range(s.max_newton_iter + 1):
            h = H(u)
            r = np.max(np.abs(h))
            if r <= s.newton_tol and (dn <= np.sqrt(s.newton_tol) * (1 + np.max(np.abs(u))) or r <= 1e-3 * s.newton_tol):
                return True, it, u, v
            if it == s.max_newton_iter:
                break
            D = DH(u)
            M = np.vstack([D, v * W])
            sol = np.linalg.solve(M, np.column_stack([np.r_[h, 0.0], np.r_[D @ v, 0.0]]))
            u = u - sol[:, 0]
            v = v - sol[:, 1]
            v = v / np.sqrt(v @ (W * v))
            dn = np.max(np.abs(sol[:, 0]))
        return False, s.max_newton_iter, u, v

    def tests(D, t, bp):
        ev = np.linalg.eigvals(D[:, :n])
        i, j = np.triu_indices(n, 1)
        sums = ev[i] + ev[j]
        a = np.abs(sums)
        sign = np.sign(np.prod(sums / a).real)
        return ev, np.array([t[n], bp, sign * a.min()])

    p[k] = p[k]
    u = np.r_[newton_equilibrium(funcs, x0, p).x, p[k]]
    v = np.zeros(n + 1)
    v[n] = s.direction
    t, bp = tangent(DH(u), v)
    pts, evs, tv, events = [u], [], [], []
    ev, tst = tests(DH(u), t, bp)
    evs.append(ev)
    tv.append(tst)
    ds = s.ds
    while len(pts) < s.max_points:
        un = u + ds * t
        ok, it, un, vn = corrector(un, t.copy())
        if ok:
            dev = un - (u + ds * t)
            ok = np.sqrt(dev @ (W * dev)) <= ds
        if ok:
            D = DH(un)
            tn, bpn = tangent(D, vn)
            ok = tn @ (W * t) >= 0.8
        if not ok:
            ds *= 0.5
            if ds < s.ds_min:
                break
            continue
        ev, tst = tests(D, tn, bpn)
        a = tv[-1]
        bpc = a[1] * tst[1] < 0
        if bpc:
            events.append((2, len(pts) - 1))
        if not bpc and a[0] * tst[0] < 0:
            events.append((1, len(pts) - 1))
        if a[2] * tst[2] < 0:
            events.append((3, len(pts) - 1))
        pts.append(un)
        evs.append(ev)
        tv.append(tst)
        u, t = un, tn
        if it <= 3:
            ds = min(ds * s.step_growth, s.ds_max)
    return np.array(pts), events


# ----------------------------------------------------------------- timing helpers


def run_core(funcs, x0, p, k, s):
    n = len(x0)
    rec = branch_out(s.max_points + 2, n)
    out = continue_entry(funcs.rhs, funcs.jac, bool(funcs.has_jac), k, p, x0, np.zeros(n + 1), eq_settings(s), rec)
    return out, rec.pts[: out[0]], rec.events[: out[1]]


def best_of(fn, repeat):
    best = np.inf
    res = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = fn()
        best = min(best, time.perf_counter() - t0)
    return best, res


def bench(name, model, x0, p, k, s, repeat_core=20, repeat_py=3):
    funcs = model.funcs
    x0 = np.ascontiguousarray(x0, dtype=np.float64)
    run_core(funcs, x0, p, k, s)  # warm
    t_core, (out, pts, ev) = best_of(lambda: run_core(funcs, x0, p, k, s), repeat_core)
    steps = out[0] - 1
    t_full, br = best_of(lambda: continue_equilibrium(funcs, x0, p, k, s), 5)
    t_py, (ppts, pev) = best_of(lambda: python_continuation(funcs, x0, p.copy(), k, s), repeat_py)
    steps_py = len(ppts) - 1
    us = 1e6 * t_core / steps
    us_py = 1e6 * t_py / steps_py
    kinds = {1: "LP", 2: "BP", 3: "HB"}
    print(f"\n== {name}: n = {len(x0)}, {steps} steps (python baseline {steps_py} steps)")
    print(f"   numba loop (eigenvalues + tests + detection): {us:8.2f} us/step  {1e6 / us:10.0f} steps/s")
    print(f"   plain Python/numpy baseline:                  {us_py:8.2f} us/step  {1e6 / us_py:10.0f} steps/s")
    print(f"   speed-up numba / Python:                      {us_py / us:8.1f} x")
    print(f"   detected (numba): {[kinds[int(e[0])] for e in ev]}  (python): {[kinds[e[0]] for e in pev]}")
    n_sp = len(br.special)
    print(f"   full continue_equilibrium incl. location of {n_sp} special points: {1e3 * t_full:.2f} ms "
          f"({1e3 * (t_full - t_core) / max(n_sp, 1):.2f} ms per point)")
    same = np.allclose(ppts[: min(len(ppts), len(pts))], pts[: min(len(ppts), len(pts))], rtol=1e-7, atol=1e-9)
    print(f"   python and numba paths agree point by point: {same}")
    return us, us_py


COMPILE_SNIPPET = r"""
import time, sys
t0 = time.perf_counter()
sys.path.insert(0, {root!r})
import numpy as np
from krit_cli.models.benchmarks import ab_reaction  # the factory: no discovery of other models
from krit_cli.numerics.equilibria import continue_equilibrium
from krit_cli.numerics.equilibria.kernel import continue_entry
from krit_cli.numerics.equilibria.locate import locate_entry
from krit_cli.numerics.core.results import ContinuationSettings
t1 = time.perf_counter()
m = ab_reaction()
p = m.param_vector({{"p1": 0.0, "p2": 14.0, "p3": 2.0}})
br = continue_equilibrium(m.funcs, [0.0, 0.0], p, 0, ContinuationSettings(param_min=0.0, param_max=0.3, ds_max=0.05))
t2 = time.perf_counter()
hits = sum(continue_entry.stats.cache_hits.values()) + sum(locate_entry.stats.cache_hits.values())
print(f"{{t1 - t0:.2f}} {{t2 - t1:.2f}} {{hits}} {{len(br.special)}}")
"""


def compile_timing():
    with tempfile.TemporaryDirectory() as d:
        env = dict(os.environ, NUMBA_CACHE_DIR=d)
        code = COMPILE_SNIPPET.format(root=str(ROOT))
        res = []
        for label in ("cold (empty cache)", "warm (cache load)"):
            out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
            t_imp, t_run, hits, nsp = out.stdout.split()
            res.append((label, float(t_imp), float(t_run), int(hits)))
        print("\n== compile / cache (ab_reaction run incl. location of its special points, fresh NUMBA_CACHE_DIR)")
        for label, t_imp, t_run, hits in res:
            print(f"   {label:20s}: import {t_imp:6.2f} s, first continuation {t_run:6.2f} s, entry cache hits {hits}")


def main():
    ab = get_model("ab_reaction")
    p = ab.param_vector({"p1": 0.0, "p2": 14.0, "p3": 2.0})
    s = ContinuationSettings(ds=0.01, ds_max=0.01, max_points=1001, param_min=0.0)
    us_ab, us_ab_py = bench("ab_reaction (p2 = 14, p3 = 2; 2 folds + Hopf)", ab, [0.0, 0.0], p, 0, s)

    ch = get_model("chain13")
    pc = ch.param_vector()
    x0 = newton_equilibrium(ch.funcs, np.r_[-2.3, np.zeros(12)], pc).x
    s = ContinuationSettings(ds=0.01, ds_max=0.01, max_points=1001, param_min=-4.0, param_max=4.0)
    us_ch, us_ch_py = bench("chain13 (mu from -4; 2 folds + 6 Hopf)", ch, x0, pc, 0, s, repeat_core=5, repeat_py=2)

    print("\n== targets: <= 25 us/step on ab_reaction, >= 50x the Python baseline")
    print(f"   ab_reaction: {us_ab:.2f} us/step ({'met' if us_ab <= 25 else 'NOT met'}), "
          f"{us_ab_py / us_ab:.0f}x ({'met' if us_ab_py / us_ab >= 50 else 'NOT met'})")
    print(f"   chain13:     {us_ch:.2f} us/step, {us_ch_py / us_ch:.0f}x")
    if "--no-compile-timing" not in sys.argv:
        compile_timing()


if __name__ == "__main__":
    main()
