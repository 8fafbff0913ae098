"""Steady spins of fighter_open (vertical-spiral equilibria, figure 4a) with the yaw asymmetry on.

1. Own finder (scipy, independent of krit): for alpha on a 0.5 deg grid the roll/yaw and force
   equations (alpha', beta', p', r', V' = 0) are solved for (beta, Omega, V, theta, phi) of a
   rotation Omega about the vertical, from several seeds and continued in alpha; the steady spins
   are the sign changes of the remaining pitch residual q' (intersections of the roll/yaw-balance
   and pitch-balance curves), refined by fsolve on the 6 unknowns; eigenvalues of a
   central-difference Jacobian classify them: "black" (stable, or unstable in an oscillatory mode
   only) or "white" (a real eigenvalue > 0: aperiodically unstable).
2. krit cross-check: numerics.search.search_equilibria in a small box around each spin (solution
   and stability code), numerics.equilibria.continue_equilibrium of the flat spin in phi_s.
3. Direct simulation (numerics.integrate, dopri5): a start near the stable flat spin converges to it.
4. --curves: the pitch-balance and roll/yaw-balance curves of figure 4a through each spin (krit
   continuation in cn_as, which enters only the yaw moment, and in cm0, which enters only the pitch moment).
usage: python tools/tune_fighter_spin.py [phi_s_deg] [--krit] [--curves] [name=value ...]
"""
import sys
from itertools import pairwise

import numpy as np
from scipy.optimize import fsolve

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from tune_fighter_lib import DEG, f8, jac_fd, open_model

M8 = open_model()
B_SPAN = 9.144


def params(phi_s_deg, over=None, asym=1.0):
    """fighter_open parameters at phi_s (deg), asymmetry switch, overrides in interface units."""
    p = M8.param_vector({"phi_s": phi_s_deg, "asym_at_beta0": asym})
    for k, v in (over or {}).items():
        q = M8.parameters[M8.param_index(k)]
        p[M8.param_index(k)] = v * DEG if q.unit == "rad" else v
    return p


def spin_state(z):
    """z = (alpha, beta, Omega, V, theta, phi): body rates of a rotation Omega about the vertical."""
    a, b, om, V, th, ph = z
    return np.array([a, b, -om * np.sin(th), om * np.sin(ph) * np.cos(th), om * np.cos(ph) * np.cos(th), V, th, ph])


def coning_rate(x):
    """Reduced coning rate p_w b/2V (section 2(a))."""
    a = x[0]
    pw = (x[2] * np.cos(a) + x[4] * np.sin(a)) * np.cos(x[1]) + x[3] * np.sin(x[1])
    return pw * B_SPAN / (2 * x[5])


def kind(ev, tol=1e-9):
    """'stable', 'oscillatory' (black points) or 'aperiodic' (white point: a real eigenvalue > 0)."""
    if np.any((ev.real > tol) & (np.abs(ev.imag) <= tol)):
        return "aperiodic"
    return "oscillatory" if np.any(ev.real > tol) else "stable"


def _res5(a, w, p):
    d = f8(spin_state([a, *w]), p)
    return [d[0], d[1], d[2], d[4], d[5]]


def _ok5(a, w, p):
    return max(abs(np.array(_res5(a, w, p)))) < 1e-8 and abs(w[0]) < 1.0 and w[2] > 5 and abs(w[1]) > 0.05


def roll_yaw_curves(p, alpha_deg=(48.0, 88.0), step=0.5):
    """Curves of the roll/yaw + force balance in alpha: lists of (alpha, w, q') (w = beta, Omega, V, theta, phi)."""
    A = np.arange(alpha_deg[0], alpha_deg[1] + 1e-9, step) * DEG
    curves = []
    for i, a in enumerate(A):
        sols = []
        for cv in curves:
            if i > 0 and cv[-1][0] == A[i - 1]:
                w, _, ier, _ = fsolve(lambda w, a=a: _res5(a, w, p), cv[-1][1], full_output=True, xtol=1e-12)
                if ier == 1 and _ok5(a, w, p):
                    cv.append((a, w, f8(spin_state([a, *w]), p)[3]))
                    sols.append(w)
        for sgn in (1.0, -1.0):
            for om0 in (0.3, 0.6, 1.0, 1.5, 2.2):
                w, _, ier, _ = fsolve(lambda w, a=a: _res5(a, w, p), [0.0, sgn * om0, 60.0, a - np.pi / 2, 0.0],
                                      full_output=True, xtol=1e-12)
                if ier == 1 and _ok5(a, w, p) and not any(np.allclose(w, s, atol=1e-5) for s in sols):
                    sols.append(w)
                    curves.append([(a, w, f8(spin_state([a, *w]), p)[3])])
    return curves


def _wrap(x):
    y = x.copy()
    y[6:8] = (y[6:8] + np.pi) % (2 * np.pi) - np.pi
    return y


def find_spins(p, alpha_deg=(48.0, 88.0), step=0.5):
    """Steady spins: list of (x, p_w b/2V, eigenvalues), sorted by direction then alpha."""
    out = []
    for cv in roll_yaw_curves(p, alpha_deg, step):
        for (a0, w0, q0), (a1, w1, q1) in pairwise(cv):
            if q0 * q1 >= 0:
                continue
            t = q0 / (q0 - q1)
            z0 = np.array([a0 + t * (a1 - a0), *(w0 + t * (w1 - w0))])
            z, _, ier, _ = fsolve(lambda v: f8(spin_state(v), p)[:6], z0, full_output=True, xtol=1e-13)
            x = _wrap(spin_state(z))
            if ier != 1 or np.max(np.abs(f8(x, p))) > 1e-8:
                continue
            if any(np.allclose(x[:6], y[0][:6], atol=1e-6) for y in out):
                continue
            out.append((x, coning_rate(x), np.linalg.eigvals(jac_fd(f8, x, p))))
    out.sort(key=lambda s: (np.sign(s[1]), s[0][0]))
    return out


def balance_curve(x, p, name, direction, span, max_points=4000):
    """krit continuation of the equilibrium x in the coefficient ``name``: with cm0 (pitch only) the
    roll/yaw-balance curve of figure 4a, with cn_as (yaw only) the pitch-balance curve."""
    from krit_cli.numerics.equilibria.continuation import continue_equilibrium
    from krit_cli.numerics.core.results import ContinuationSettings

    k = M8.param_index(name)
    st = ContinuationSettings(ds=0.002, ds_max=0.01, max_points=max_points, param_min=p[k] - span,
                              param_max=p[k] + span, state_bound=500.0, direction=direction)
    return continue_equilibrium(M8.funcs, x, p, k, st, param_name=name)


def continue_in_cm0(x, p, direction, span=0.3, max_points=4000):
    """krit continuation (numerics.equilibria.continue_equilibrium) of the equilibrium x in cm0.

    cm0 enters only the pitch balance, so the branch is the roll/yaw-balance curve of figure 4a
    (all equations but the pitch balance hold along it, folds in alpha included); the steady
    spins are its crossings of the nominal cm0.
    """
    from krit_cli.numerics.equilibria.continuation import continue_equilibrium
    from krit_cli.numerics.core.results import ContinuationSettings

    k = M8.param_index("cm0")
    st = ContinuationSettings(ds=0.002, ds_max=0.01, max_points=max_points, param_min=p[k] - span,
                              param_max=p[k] + span, state_bound=500.0, direction=direction)
    return continue_equilibrium(M8.funcs, x, p, k, st, param_name="cm0")


def find_spins_krit(p, seeds=None, max_beta_deg=30.0):
    """All steady spins on the roll/yaw curves through the seeds (default: :func:`find_spins`),
    traced by krit continuation in cm0; crossings of the nominal cm0 refined by fsolve.
    Returns (spins as in find_spins, curves) with |beta| < max_beta_deg."""
    k = M8.param_index("cm0")
    c0 = p[k]
    seeds = find_spins(p) if seeds is None else seeds
    out, curves = [], []
    for x, _, _ in seeds:
        for d in (1, -1):
            br = continue_in_cm0(x, p, d)
            curves.append(br)
            P = br.points
            for i in range(len(P) - 1):
                if (P[i, -1] - c0) * (P[i + 1, -1] - c0) > 0:
                    continue
                t = (c0 - P[i, -1]) / (P[i + 1, -1] - P[i, -1]) if P[i + 1, -1] != P[i, -1] else 0.0
                x0 = P[i, :-1] + t * (P[i + 1, :-1] - P[i, :-1])
                z, _, ier, _ = fsolve(lambda v: f8(v, p), x0, full_output=True, xtol=1e-13)
                z = _wrap(z)
                if ier != 1 or np.max(np.abs(f8(z, p))) > 1e-8 or abs(z[1]) > max_beta_deg * DEG:
                    continue
                if abs(coning_rate(z)) < 0.005 or any(np.allclose(z[:6], y[0][:6], atol=1e-6) for y in out):
                    continue
                out.append((z, coning_rate(z), np.linalg.eigvals(jac_fd(f8, z, p))))
    out.sort(key=lambda s: (np.sign(s[1]), s[0][0]))
    return out, curves


def krit_search(x, p, rel=0.03):
    """numerics.search.search_equilibria in a box around x (2 cells per state): solutions near x."""
    from krit_cli.numerics.equilibria.search import search_equilibria

    half = np.maximum(rel * np.abs(x), np.array([1, 1, 1, 1, 1, 100, 1, 1]) * 0.5 * DEG)
    res = search_equilibria(M8.funcs, p, x - half, x + half, cells=2)
    return res


def krit_branch(x, p, dphi_deg=3.0, max_points=200):
    """numerics.equilibria.continue_equilibrium of a spin in phi_s (both directions)."""
    from krit_cli.numerics.equilibria.continuation import continue_equilibrium
    from krit_cli.numerics.core.results import ContinuationSettings

    k = M8.param_index("phi_s")
    out = []
    for d in (1, -1):
        st = ContinuationSettings(ds=0.002, ds_max=0.005, max_points=max_points, param_min=p[k] - dphi_deg * DEG,
                                  param_max=p[k] + dphi_deg * DEG, state_bound=500.0, direction=d)
        out.append(continue_equilibrium(M8.funcs, x, p, k, st, param_name="phi_s"))
    return out


def simulate(x0, p, T=300.0):
    """numerics.integrate (dopri5, rtol 1e-9) from x0; returns the Trajectory sampled each second."""
    from krit_cli.numerics.trajectories.integrate import integrate

    return integrate(M8.funcs, x0, p, (0.0, T), rtol=1e-9, atol=1e-11, t_eval=np.linspace(0.0, T, int(T) + 1))


def describe(x, pwb, ev):
    return (f"alpha={x[0]/DEG:6.2f} beta={x[1]/DEG:6.2f} p={x[2]/DEG:6.1f} q={x[3]/DEG:6.1f} r={x[4]/DEG:6.1f} "
            f"V={x[5]:5.1f} theta={x[6]/DEG:6.1f} phi={x[7]/DEG:6.1f} pw_bar={pwb:+.4f} "
            f"max Re={max(ev.real):+.4f} {kind(ev)}")


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if "=" not in a and not a.startswith("--")]
    phi = float(args[0]) if args else -25.0
    over = {k: float(v) for k, v in (a.split("=") for a in sys.argv[1:] if "=" in a)}
    p = params(phi, over)
    spins, _ = find_spins_krit(p)
    for x, pwb, ev in spins:
        print(("right " if pwb > 0 else "left  ") + describe(x, pwb, ev))
    if "--curves" in sys.argv:  # figure 4a: p_w b/2V where both balance curves through each flat spin cross alpha
        for x, pwb, ev in spins:
            if kind(ev) == "aperiodic":
                continue  # the white spins lie on the same roll/yaw curve
            for name, span in (("cm0", 0.3), ("cn_as", 0.5)):
                for d in (-1, 1):
                    P = balance_curve(x, p, name, d, span).points
                    al = P[:, 0] / DEG
                    pw = np.array([coning_rate(y) for y in P[:, :-1]])
                    row = []
                    for g in np.arange(56.0, 84.1, 2.0):
                        hits = [pw[i] + (g - al[i]) / (al[i + 1] - al[i]) * (pw[i + 1] - pw[i])
                                for i in range(len(al) - 1) if (al[i] - g) * (al[i + 1] - g) < 0]
                        if hits:
                            row.append(f"{g:.0f}:" + "/".join(f"{h:+.3f}" for h in hits))
                    label = "roll/yaw (cm0 free)" if name == "cm0" else "pitch (cn_as free)"
                    print(f"flat spin alpha={x[0]/DEG:5.2f}, {label}, direction {d:+d}: " + " ".join(row))
    if "--krit" in sys.argv:
        for x, pwb, ev in spins:
            res = krit_search(x, p)
            d = [np.max(np.abs(s - x)) for s in res.solutions]
            i = int(np.argmin(d)) if d else -1
            print(f"search_equilibria near alpha={x[0]/DEG:.2f}: {res.n_solutions} solutions, "
                  + (f"closest |dx|={d[i]:.2e}, stability code {res.stability[i]} (0 stable, 1 aperiodic, 2 osc., 3 mixed)"
                     if i >= 0 else "none"))
        flat = [s for s in spins if kind(s[2]) == "stable"]
        for x, pwb, ev in flat:
            for br in krit_branch(x, p):
                ph = br.points[:, -1] / DEG
                print(f"  branch from alpha={x[0]/DEG:.2f}: {br.status.name} phi_s {ph[0]:.2f}..{ph[-1]:.2f}, "
                      f"alpha {br.points[0, 0]/DEG:.2f}..{br.points[-1, 0]/DEG:.2f}, codes {sorted(set(br.stability.tolist()))}, "
                      f"special {[(s.kind.name, round(s.param / DEG, 3)) for s in br.special]}")
            x0 = x.copy()
            x0[1] += 2.0 * DEG
            x0[2] *= 1.1
            x0[0] -= 2.0 * DEG
            tr = simulate(x0, p)
            print(f"  simulation from beta+2 deg, p*1.1, alpha-2 deg: {tr.message}; |x(300) - spin| = "
                  f"{np.max(np.abs(_wrap(tr.x[-1]) - x)):.2e}, |x(150) - spin| = {np.max(np.abs(_wrap(tr.x[150]) - x)):.2e}")
