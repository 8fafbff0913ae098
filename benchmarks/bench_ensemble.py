"""Ensemble integration benchmark (prints figures; not a timed test).

    python benchmarks/bench_ensemble.py [--n 1000] [--scipy 4]

* trajectories/second of :func:`krit_cli.numerics.trajectories.integrate.integrate_ensemble` for a
  13-state system, t = 0..100, rtol = 1e-6 (atol 1e-8), on 1 and 2 threads;
* versus scipy ``solve_ivp`` (RK45, the same Dormand-Prince pair) with a Python rhs of the
  same equations, in the same run;
* versus the cost floor = (rhs calls made) x (measured cost of one rhs call from numba
  through the same FunctionType pointer);
* the stiff method (RODAS4) versus DOPRI5 with an actuator time constant tau = 0.01 s,

for two 13-state systems: ``chain13`` (rhs ~11 ns: the integrator's own arithmetic dominates)
and the built-in closed-loop fighter (rhs ~0.3 us, the systems krit is for).

The 13-state system is ``chain13`` of :mod:`krit_cli.models.testsystems` when that model
exists (with a = 0.01 so that the first oscillator is damped on the stable actuator sheet
and trajectories settle; with the default a = 0.5 they diverge), else the local one below:
six damped pendulums coupled in a chain (12 states) driven by one first-order actuator
delta' = (u(x) - delta)/tau with a feedback law u. The scipy run uses a numpy transcription
of the same equations as its Python rhs.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import time

import numba
import numpy as np
from numba import njit, types
from scipy.integrate import solve_ivp

from krit_cli.numerics.core.derivatives import missing_jacobian
from krit_cli.numerics.trajectories.integrate import ENTERED, T_END, integrate_ensemble
from krit_cli.numerics.core.signatures import F64_1D, JAC_SIG, RHS_SIG, RHS_TYPE, ModelFunctions

N_PEND = 6
DAMP = 0.1
COUPLING = 0.5
GAIN_Q, GAIN_W = 0.8, 0.6


@njit(RHS_SIG, cache=True)
def chain_rhs(x, p, out):
    """q_i' = w_i; w_i' = -sin q_i - c w_i + k (q_{i-1} - 2 q_i + q_{i+1}) + [i = 0] delta;
    delta' = (-g_q q_0 - g_w w_0 - delta) / tau, tau = p[0]; x = (q_0..q_5, w_0..w_5, delta)."""
    tau = p[0]
    for i in range(N_PEND):
        q = x[i]
        left = x[i - 1] if i > 0 else 0.0
        right = x[i + 1] if i < N_PEND - 1 else 0.0
        out[i] = x[N_PEND + i]
        out[N_PEND + i] = -math.sin(q) - DAMP * x[N_PEND + i] + COUPLING * (left - 2.0 * q + right)
    out[N_PEND] += x[2 * N_PEND]
    out[2 * N_PEND] = (-GAIN_Q * x[0] - GAIN_W * x[N_PEND] - x[2 * N_PEND]) / tau


@njit(JAC_SIG, cache=True)
def chain_jac(x, p, J):
    """Analytic Jacobian of :func:`chain_rhs`."""
    tau = p[0]
    J[:, :] = 0.0
    for i in range(N_PEND):
        J[i, N_PEND + i] = 1.0
        J[N_PEND + i, i] = -math.cos(x[i]) - 2.0 * COUPLING
        if i > 0:
            J[N_PEND + i, i - 1] = COUPLING
        if i < N_PEND - 1:
            J[N_PEND + i, i + 1] = COUPLING
        J[N_PEND + i, N_PEND + i] = -DAMP
    J[N_PEND, 2 * N_PEND] = 1.0
    J[2 * N_PEND, 0] = -GAIN_Q / tau
    J[2 * N_PEND, N_PEND] = -GAIN_W / tau
    J[2 * N_PEND, 2 * N_PEND] = -1.0 / tau


def chain_rhs_python(t, x, tau):
    """The same equations in numpy, for solve_ivp."""
    q = x[:N_PEND]
    w = x[N_PEND : 2 * N_PEND]
    lap = -2.0 * q
    lap[1:] += q[:-1]
    lap[:-1] += q[1:]
    dw = -np.sin(q) - DAMP * w + COUPLING * lap
    dw[0] += x[2 * N_PEND]
    dd = (-GAIN_Q * q[0] - GAIN_W * w[0] - x[2 * N_PEND]) / tau
    return np.concatenate((w, dw, [dd]))


@njit(types.float64(RHS_TYPE, F64_1D, F64_1D, types.int64), cache=True)
def rhs_call_cost_loop(rhs, x, p, m):
    """Call rhs m times through the FunctionType pointer (varying x so nothing is hoisted)."""
    n = x.shape[0]
    y = x.copy()
    out = np.empty(n)
    acc = 0.0
    for k in range(m):
        y[k % n] += 1e-9
        rhs(y, p, out)
        acc += out[0]
    return acc


def _best_of(fn, repeat, clock=time.perf_counter):
    """Smallest time of ``repeat`` runs (wall clock by default; process CPU time with
    ``clock=time.process_time``, which is robust to other processes on the machine for
    single-threaded work)."""
    best = math.inf
    for _ in range(repeat):
        t = clock()
        fn()
        best = min(best, clock() - t)
    return best


def chain13_rhs_python(t, x, p):
    """numpy transcription of krit_cli.models.testsystems.chain13 (for solve_ivp)."""
    mu, tau, g, kappa, d0, a = p
    u = x[0]
    xs = x[1:7]
    ys = x[7:13]
    k = 1.0 + 0.3 * np.arange(6)
    d = np.full(6, d0)
    d[0] = d0 - a * u * u
    lap = -2.0 * xs
    lap[1:] += xs[:-1]
    lap[:-1] += xs[1:]
    dy = -k * xs - d * ys - xs**3 + kappa * lap
    dy[0] += u
    return np.concatenate(([(mu + 3.0 * u - u**3 - g * xs[0]) / tau], ys, dy))


def _fighter_system(rng, n_traj):
    """The built-in closed-loop fighter (13 states, rhs ~0.3 us) at phi_s = -24 deg, K_beta = 1,
    K_omega = 9 (figure 11: equilibrium, medium and large wing-rock orbits), starts spread in
    (p, beta) around the equilibrium. Its Python rhs for solve_ivp calls the compiled rhs
    (``Model.evaluate``), a faster baseline than a numpy transcription would be."""
    from krit_cli.models.aircraft.fighter import fighter
    from krit_cli.numerics.core.newton import newton_equilibrium

    m = fighter()
    p = m.param_vector({"phi_s_cmd": -24.0, "K_beta": 1.0, "K_omega": 9.0})
    x_eq = newton_equilibrium(m.funcs, m.state_vector({"alpha": 33.0, "V": 70.0, "phi_s": -24.0}), p, tol=1e-12).x
    p_stiff = p.copy()
    for name in ("tau_s", "tau_a", "tau_r"):
        p_stiff[m.param_index(name)] = 0.01
    X0 = np.tile(x_eq, (n_traj, 1))
    X0[:, 1] += np.radians(rng.uniform(-10.0, 10.0, n_traj))  # beta
    X0[:, 2] += np.radians(rng.uniform(-40.0, 40.0, n_traj))  # p
    py = lambda t, x, pp: m.evaluate(x, pp)  # noqa: E731
    name = "fighter (krit_cli.models.aircraft.fighter, closed loop, 13 states), phi_s_cmd = -24 deg, K_beta = 1, K_omega = 9"
    return m.funcs, py, p, p_stiff, X0, m.funcs, name


def _system(rng, n_traj, which="chain13"):
    """(funcs, python rhs(t, x, p), p non-stiff, p with tau = 0.01, X0, fd funcs, name).

    Imports only krit_cli.models.testsystems (not the whole registry, whose discovery
    would compile every built-in model) and uses its ``chain13`` factory when present.
    """
    import importlib
    import importlib.util

    if which == "fighter":
        return _fighter_system(rng, n_traj)
    try:
        if which == "chain13" and importlib.util.find_spec("krit_cli.models.testsystems") is not None:
            mod = importlib.import_module("krit_cli.models.testsystems")
            factory = getattr(mod, "chain13", None)
            if callable(factory):
                m = factory()
                if m.n_states == 13 and m.param_names == ["mu", "tau", "g", "kappa", "d0", "a"]:
                    p = m.param_vector({"a": 0.01})
                    p_stiff = p.copy()
                    p_stiff[1] = 0.01
                    X0 = np.zeros((n_traj, 13))
                    X0[:, 0] = rng.uniform(-3.0, 3.0, n_traj)
                    X0[:, 1:7] = rng.uniform(-1.0, 1.0, (n_traj, 6))
                    X0[:, 7:13] = rng.uniform(-0.5, 0.5, (n_traj, 6))
                    fd = ModelFunctions(m.rhs, missing_jacobian, False)
                    name = f"chain13 (krit_cli.models.testsystems), p = {dict(zip(m.param_names, p))}"
                    return m.funcs, chain13_rhs_python, p, p_stiff, X0, fd, name
    except Exception as exc:  # a broken or unfinished module: fall back to the local system
        print(f"(chain13 not usable: {exc!r}; using the local system)")
    X0 = np.zeros((n_traj, 13))
    X0[:, :N_PEND] = rng.uniform(-1.5, 1.5, size=(n_traj, N_PEND))
    X0[:, N_PEND : 2 * N_PEND] = rng.uniform(-0.5, 0.5, size=(n_traj, N_PEND))
    funcs = ModelFunctions(chain_rhs, chain_jac, True)
    fd = ModelFunctions(chain_rhs, missing_jacobian, False)
    py = lambda t, x, p: chain_rhs_python(t, x, p[0])  # noqa: E731
    return funcs, py, np.array([1.0]), np.array([0.01]), X0, fd, "local 13-state pendulum chain + actuator"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1000, help="trajectories per ensemble run")
    ap.add_argument("--scipy", type=int, default=4, help="trajectories integrated by solve_ivp")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--n-fighter", type=int, default=200, help="trajectories per ensemble run for the fighter")
    ap.add_argument(
        "--system", choices=["all", "chain13", "fighter", "local"], default="all",
        help="chain13 of krit_cli.models.testsystems (rhs ~11 ns), the built-in closed-loop fighter (rhs ~0.3 us), "
             "the local pendulum chain (rhs ~60 ns, sin), or chain13 then the fighter (all)",
    )  # fmt: skip
    args = ap.parse_args(argv)
    for which in (["chain13", "fighter"] if args.system == "all" else [args.system]):
        run_system(args, which, args.n_fighter if which == "fighter" else args.n)


def run_system(args, which, n_traj):
    """All figures of the module docstring for one 13-state system."""
    rng = np.random.default_rng(0)
    funcs, py_rhs, p, p_stiff, X0, funcs_fd, name = _system(rng, n_traj, which)
    args = argparse.Namespace(**{**vars(args), "n": n_traj})
    rtol, atol, t_end = 1e-6, 1e-8, 100.0
    py_fun = lambda t, x: py_rhs(t, x, p)  # noqa: E731
    n = X0.shape[1]

    print(f"\n== krit ensemble benchmark: {which} ==")
    print(f"system: {name}; t = 0..{t_end:g}, rtol = {rtol:g}, atol = {atol:g}, N = {args.n}")
    load = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
        f"numba {numba.__version__} (threading layer after first parallel run), "
        f"load average before: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}"
    )

    # warm-up (compile or load from cache)
    integrate_ensemble(funcs, X0[:4], p, t_end, rtol=rtol, atol=atol)
    integrate_ensemble(funcs, X0[:4], p, t_end, rtol=rtol, atol=atol, method="rosenbrock")
    print(f"threading layer: {numba.threading_layer()}")

    times = {}
    cpu = {}
    for nt in (1, 2):
        numba.set_num_threads(nt)
        run = lambda: integrate_ensemble(funcs, X0, p, t_end, rtol=rtol, atol=atol)  # noqa: E731
        times[nt] = _best_of(run, args.repeat)
        cpu[nt] = _best_of(run, args.repeat, time.process_time)
    numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
    res = integrate_ensemble(funcs, X0, p, t_end, rtol=rtol, atol=atol)
    n_rhs_total = int(res.n_rhs.sum())
    print(
        f"\nDOPRI5 ensemble: statuses {res.counts()}; mean steps {res.n_steps.mean():.0f}, "
        f"mean rhs calls {res.n_rhs.mean():.0f} per trajectory"
    )
    for nt in (1, 2):
        print(
            f"  {nt} thread(s): wall {times[nt]:.3f} s -> {args.n / times[nt]:.0f} trajectories/s "
            f"(process CPU time {cpu[nt]:.3f} s)"
        )
    print(f"  1 thread by CPU time: {args.n / cpu[1]:.0f} trajectories/s")
    eff = times[1] / (2.0 * times[2])
    print(
        f"  parallel efficiency on 2 threads (wall): {100 * eff:.0f} %  (target >= 85 %); "
        f"CPU-time overhead of the 2-thread run: {100 * (cpu[2] / cpu[1] - 1):.0f} %"
    )

    # cost floor
    m_calls = 2_000_000
    x_probe = np.ascontiguousarray(X0[0])
    rhs_call_cost_loop(funcs[0], x_probe, p, 1000)
    t_call = _best_of(lambda: rhs_call_cost_loop(funcs[0], x_probe, p, m_calls), args.repeat, time.process_time)
    t_call /= m_calls
    floor = n_rhs_total * t_call
    print(
        f"\ncost of one rhs call (numba, FunctionType, CPU time): {1e9 * t_call:.1f} ns; floor for the "
        f"{n_rhs_total} calls: {floor:.3f} s; 1-thread run (CPU) {cpu[1]:.3f} s -> "
        f"floor/actual = {floor / cpu[1]:.2f}  (target >= 0.8)"
    )

    # scipy
    k = min(args.scipy, args.n)
    c0 = time.process_time()
    nfev = 0
    max_dev = 0.0
    for i in range(k):
        sol = solve_ivp(py_fun, (0.0, t_end), X0[i], method="RK45", rtol=rtol, atol=atol)
        nfev += sol.nfev
        max_dev = max(max_dev, float(np.max(np.abs(sol.y[:, -1] - res.x[i]))))
    t_scipy = (time.process_time() - c0) / k
    t_ours = cpu[1] / args.n
    print(
        f"\nscipy solve_ivp RK45, Python rhs (CPU time): {1e3 * t_scipy:.1f} ms/trajectory ({nfev / k:.0f} rhs "
        f"calls); krit 1 thread: {1e3 * t_ours:.3f} ms/trajectory -> speed-up {t_scipy / t_ours:.0f}x "
        f"(2 threads, wall: {t_scipy / (times[2] / args.n):.0f}x; target >= 150x); "
        f"max |x_end difference| over {k} runs: {max_dev:.1e}"
    )

    # stiff actuator: tau = 0.01 s
    if True:
        numba.set_num_threads(1)
        ns = max(50, args.n // 10)
        Xs = X0[:ns]
        variants = [("dopri5", funcs, "dopri5")]
        if funcs.has_jac:
            variants.append(("rodas4, analytic J", funcs, "rosenbrock"))
        variants.append(("rodas4, FD J", funcs_fd, "rosenbrock"))
        print(f"\nstiff case, actuator tau = 0.01 s, {ns} trajectories, 1 thread (CPU time):")
        t_ref = None
        x_ref = None
        for label, f, meth in variants:
            integrate_ensemble(f, Xs[:2], p_stiff, t_end, rtol=rtol, atol=atol, method=meth)
            tt = _best_of(
                lambda: integrate_ensemble(f, Xs, p_stiff, t_end, rtol=rtol, atol=atol, method=meth),
                args.repeat,
                time.process_time,
            )
            r = integrate_ensemble(f, Xs, p_stiff, t_end, rtol=rtol, atol=atol, method=meth)
            ok = np.all((r.status == T_END) | (r.status == ENTERED))
            if t_ref is None:
                t_ref, x_ref = tt, r.x
            dev = float(np.max(np.abs(r.x - x_ref)))
            print(
                f"  {label:20s}: {tt:.3f} s, mean steps {r.n_steps.mean():6.0f}, mean rhs {r.n_rhs.mean():7.0f}, "
                f"time / dopri5 = {tt / t_ref:.2f}, all ok: {bool(ok)}, max |x_end - dopri5| = {dev:.1e}"
            )
        print("  (target: stiff <= 2x the explicit time at tau = 0.01 s)")
        numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
    load = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    print(f"\nload average after: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} (other helpers share the machine)")


if __name__ == "__main__":
    main()
