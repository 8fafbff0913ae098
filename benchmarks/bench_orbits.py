"""Periodic-orbit continuation timings (collocation, NTST 50, NCOL 4).

Prints microseconds per continuation step for the A->B reaction (2 states) and the 13-state
``chain13`` model, with plain Newton and with the default chord (modified) Newton, the number of
Jacobian factorizations and chord iterations per step, the per-iteration breakdown (assembly /
interior condensation / reduced solve incl. the back-substitution of both right-hand sides /
Floquet; chord residual / replayed solve), and the linear scaling of the condensed solve in NTST.
A step of the default corrector: one factorization at the predictor, chord iterations to an
error estimate ~1e-12, one Newton update whose factorization also gives the tangent and the
monodromy matrix (a third factorization only where the cost model predicts it cheaper).

Run: python benchmarks/bench_orbits.py
Targets: <= 250 us/step (A->B), <= 20 ms/step (13 states). Times are process CPU time
(time.process_time), best of several runs, so that other load on the machine inflates them less.
"""

from __future__ import annotations

import os
import time

import numpy as np
from scipy.optimize import brentq, fsolve

from krit_cli.models import get_model
from krit_cli.numerics.orbits import collocation as col
from krit_cli.numerics.orbits import families as O


def _best(f, repeat=5):
    best = np.inf
    for _ in range(repeat):
        t0 = time.process_time()
        f()
        best = min(best, time.process_time() - t0)
    return best


def ab_hopf():
    m = get_model("ab_reaction")
    p = np.array([0.13, 14.0, 2.0])

    def eqs(z):
        pp = p.copy()
        pp[0] = z[2]
        return [*m.evaluate(z[:2], pp), np.trace(m.jacobian(z[:2], pp))]

    z = fsolve(eqs, [0.9, 4.2, 0.13], xtol=1e-13)
    p[0] = z[2]
    ev, V = np.linalg.eig(m.jacobian(z[:2], p))
    i = int(np.argmax(ev.imag))
    return m, p, z[:2], ev[i].imag, V[:, i], 0


def chain13_hopf():
    """Equilibria of chain13 parametrised by u (mu = u^3 - 3u + g x1); Hopf where a complex
    pair crosses the imaginary axis, located by brentq on u."""
    m = get_model("chain13")
    p = m.param_vector()
    g = p[2]
    n_osc = 6

    def equilibrium(u):
        def chain(xs):
            pp = p.copy()
            x = np.concatenate([[u], xs, np.zeros(n_osc)])
            return m.evaluate(x, pp)[1 + n_osc:]

        xs = fsolve(chain, np.full(n_osc, 0.1 * u), xtol=1e-13)
        x = np.concatenate([[u], xs, np.zeros(n_osc)])
        pp = p.copy()
        pp[0] = u**3 - 3.0 * u + g * xs[0]
        return x, pp

    def growth(u):
        x, pp = equilibrium(u)
        ev = np.linalg.eigvals(m.jacobian(x, pp))
        cplx = ev[np.abs(ev.imag) > 1e-6]
        return np.max(cplx.real)

    us = np.linspace(-3.0, 3.0, 121)
    gs = np.array([growth(u) for u in us])
    k = int(np.nonzero(np.sign(gs[:-1]) != np.sign(gs[1:]))[0][0])
    uH = brentq(growth, us[k], us[k + 1], xtol=1e-14)
    x, pp = equilibrium(uH)
    ev, V = np.linalg.eig(m.jacobian(x, pp))
    cand = np.nonzero(np.abs(ev.real) < 1e-7)[0]
    i = int(cand[np.argmax(ev[cand].imag)])
    return m, pp, x, ev[i].imag, V[:, i], 0


def _kernel_counts(funcs, st, p, k, s):
    """(Jacobian factorizations, chord iterations) of one continue_orbits run (info vector)."""
    cap = {}
    kernel = col.continue_kernel

    def spy(*a):
        cap["info"] = a[-1].info
        return kernel(*a)

    col.continue_kernel = spy
    try:
        O.continue_orbits(funcs, st, p, k, s)
    finally:
        col.continue_kernel = kernel
    info = cap["info"]
    return int(info[col.I_NFACT]), int(info[col.I_NCHORD])


def bench(name, hopf, points=60, ntst=50, ncol=4, period_max=1e3, target_us=None, repeat=5):
    m, p, xH, om, q, k = hopf()
    st = O.orbit_from_hopf(m.funcs, xH, p[k], om, q, p, k, amplitude=1e-3, ntst=ntst, ncol=ncol)
    print(f"\n{name}: n = {xH.size}, NTST {ntst}, NCOL {ncol}")
    for label, chord in (("plain Newton", 0.0), ("chord Newton (default)", O.OrbitSettings().chord_contraction)):
        s = O.OrbitSettings(ntst=ntst, ncol=ncol, max_points=points, ds=0.01, ds_max=0.2, adapt_every=3,
                            period_max=period_max, chord_contraction=chord)
        O.continue_orbits(m.funcs, st, p, k, s)  # warm-up (compile / load cache)
        br = None

        def run():
            nonlocal br
            br = O.continue_orbits(m.funcs, st, p, k, s)

        ts = []
        for _ in range(repeat):
            t0 = time.process_time()
            run()
            ts.append(time.process_time() - t0)
        t, tmed = min(ts), float(np.median(ts))
        steps = br.n_points - 1
        nfact, nchord = _kernel_counts(m.funcs, st, p, k, s)
        per = t / steps * 1e6
        tgt = "" if target_us is None else (f" [target <= {target_us:.0f} us: "
                                            f"{'met' if per <= target_us else 'NOT met'}]")
        print(f"  {label}: {steps} steps in {t * 1e3:.1f} ms (median of {repeat}: {tmed * 1e3:.1f}) -> "
              f"{per:.0f} us/step{tgt}; per step {nfact / steps:.2f} factorizations + "
              f"{nchord / steps:.2f} chord iterations (whole run incl. the start); end: T = {br.periods[-1]:.4g}, "
              f"param = {br.params[-1]:.8g}; status: {br.message[:70]}")
    # breakdown per iteration (one assembly + one condensed solve with two right-hand sides)
    z, w, L, D, cm = col.collocation_matrices(ncol)
    o = br.orbits[len(br.orbits) // 2]
    pp = p.copy()
    pp[k] = o.param
    args = (m.rhs, m.jac, m.has_jac, o.mesh.copy(), np.ascontiguousarray(o.x), o.period, pp, k, L, D, w)
    reps = max(20, int(2e5 // (ntst * xH.size ** 2 * 10)))
    tm = [_best(lambda: col.timing_entry(*args, mode, reps)) / reps for mode in range(6)]
    print(f"  per full Newton iteration: assembly {tm[0] * 1e6:.1f} us, interior condensation "
          f"{(tm[1] - tm[0]) * 1e6:.1f} us, reduced solve {(tm[2] - tm[1]) * 1e6:.1f} us, "
          f"Floquet {(tm[3] - tm[2]) * 1e6:.1f} us (total {tm[3] * 1e6:.1f} us)")
    print(f"  per chord iteration: residual {(tm[4] - tm[2]) / 10 * 1e6:.1f} us, replayed solve "
          f"{(tm[5] - tm[4]) / 10 * 1e6:.1f} us")
    return m, p, o, k


def scaling(m, p, o, k, ncol=4):
    z, w, L, D, cm = col.collocation_matrices(ncol)
    print("  condensed solve vs NTST (assembly + solve per iteration):")
    base = None
    for ntst in (25, 50, 100, 200):
        mesh = np.linspace(0, 1, ntst + 1)
        U = np.empty((ntst * ncol + 1, o.x.shape[1]))
        col.interpolate_profile(o.mesh, np.ascontiguousarray(o.x), ncol, col.node_times(mesh, ncol), U)
        pp = p.copy()
        pp[k] = o.param
        args = (m.rhs, m.jac, m.has_jac, mesh, U, o.period, pp, k, L, D, w)
        reps = 20
        t = _best(lambda: col.timing_entry(*args, 2, reps)) / reps
        ta = _best(lambda: col.timing_entry(*args, 0, reps)) / reps
        base = base or (t - ta) / ntst
        print(f"    NTST {ntst:4d}: total {t * 1e6:9.1f} us, solve only {(t - ta) * 1e6:9.1f} us "
              f"= {(t - ta) / ntst / base:.2f} x linear")


if __name__ == "__main__":
    print(f"load average at start: {os.getloadavg()} on {os.cpu_count()} cores (times are process CPU time)")
    bench("A->B reaction (ab_reaction), from its Hopf point to the homoclinic end", ab_hopf, target_us=250)
    bench("A->B reaction, the same family up to period 5 (before the homoclinic approach)", ab_hopf,
          period_max=5.0, target_us=250)
    m, p, o, k = bench("chain13 (13 states), from a Hopf point", chain13_hopf, points=30, target_us=20000, repeat=3)
    scaling(m, p, o, k)
    print(f"load average at end: {os.getloadavg()}")
