"""Tuning helpers of the built-in fighter (krit_cli/models/aircraft.py), built on krit's own solvers.

What a user needs to re-tune the fighter's data (or to shape their own model the same way) and
what docs/aircraft.md cites for each paper fact: equilibria by krit's Newton, continuation in a
control or in any aerodynamic coefficient (the "aero" parameter block), fold curves in two
parameters (numerics.curves), eigenvalue crossings along a sweep. No I/O: the functions return
numbers and krit result objects; angles are radians inside, the ``*_deg`` arguments degrees.

Sections:

* parameters: :func:`params` (any model, interface-unit overrides).
* equilibria and their stability: :func:`equilibrium` (krit Newton + eigenvalues of krit's
  Jacobian), :func:`symmetric_trim` (fighter_open, no rotation, no sideslip),
  :func:`closed_loop_trim` (the 13-state ``fighter`` at a gain point).
* continuation in a model coefficient (the "aero" block, or any parameter):
  :func:`coefficient_branch`, and :func:`crossings` (where a branch meets the nominal value of
  its coefficient: with a coefficient that enters one balance only, e.g. ``cm0`` (pitch), the
  branch is the balance curve of the other equations and the crossings are the equilibria of
  the nominal model, e.g. the steady spins of figure 4a).
* attractors by simulation: :func:`attractor_amplitudes` (half peak-to-peak on the tail of a
  long run) and :func:`track_attractor` (hysteresis tracking: step a parameter, restart from the
  last state; where the amplitude collapses the tracked attractor has vanished).
* steady spins: :func:`spin_state` (rotation about the vertical), :func:`coning_rate`.
* fifth-order roll coupling (eq. 4.1, figure 3): :func:`rollcoupling_trim`,
  :func:`aileron_branch`, :func:`aileron_folds`, :func:`rollcoupling_fold_curve`,
  :func:`rolling_manoeuvre`.

Hopf and branch points along phi_s with l1 (figure 5), orbit families (figures 6-8) and basins
(figures 10-13) are krit studies (studies/fig05..fig08, basin_fighter_wingrock); this module
holds what the studies do not give directly.
"""

from __future__ import annotations

import math

import numpy as np

from ..models import get_model
from ..numerics.curves.continuation import CurveSettings, continue_fold_curve
from ..numerics.equilibria import continue_equilibrium
from ..numerics.core.newton import newton_equilibrium
from ..numerics.core.results import ContinuationSettings, SpecialKind

DEG = math.pi / 180.0


def params(model, overrides=None) -> np.ndarray:
    """Parameter vector of ``model`` (a Model or its name) with ``overrides`` in interface units
    (degrees for angles, as in a study file)."""
    m = get_model(model) if isinstance(model, str) else model
    return m.param_vector(overrides or {})


def _model(model):
    return get_model(model) if isinstance(model, str) else model


def jacobian(model, x, p, h=1e-7):
    """Central-difference Jacobian of ``model`` at (x, p) (step h on every state, internal units)."""
    m = _model(model)
    n = len(x)
    J = np.empty((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = h * max(1.0, abs(x[j]))
        J[:, j] = (m.evaluate(x + e, p) - m.evaluate(x - e, p)) / (2 * e[j])
    return J


def equilibrium(model, x0, p, tol=1e-12):
    """krit's Newton from ``x0`` at parameters ``p``; returns (x, eigenvalues). Raises if Newton fails."""
    m = _model(model)
    res = newton_equilibrium(m.funcs, np.asarray(x0, dtype=float), p, tol=tol)
    if not res.converged:
        raise RuntimeError(f"equilibrium of {m.name}: Newton did not converge (residual {res.residual:.3g})")
    return res.x, np.linalg.eigvals(jacobian(m, res.x, p))


def symmetric_trim(phi_s_deg, overrides=None, guess=(30.0, 75.0, 10.0)):
    """Symmetric equilibrium of ``fighter_open`` (beta = p = r = phi = 0 by symmetry of the start;
    asym_at_beta0 = 0 as for figure 5) from the guess (alpha deg, V m/s, theta deg).
    Returns (x, p, eigenvalues)."""
    m = get_model("fighter_open")
    p = params(m, {"phi_s": phi_s_deg, "asym_at_beta0": 0.0, **(overrides or {})})
    x0 = np.array([guess[0] * DEG, 0.0, 0.0, 0.0, 0.0, guess[1], guess[2] * DEG, 0.0])
    x, ev = equilibrium(m, x0, p)
    return x, p, ev


def closed_loop_trim(phi_s_deg, K_beta, K_omega, overrides=None):
    """Symmetric equilibrium of the 13-state ``fighter`` at a gain point (asym_at_beta0 = 0), started
    from :func:`symmetric_trim` with the actuators at their commands. Returns (z, p, eigenvalues)."""
    m = get_model("fighter")
    ov = {"phi_s_cmd": phi_s_deg, "K_beta": K_beta, "K_omega": K_omega, "asym_at_beta0": 0.0, **(overrides or {})}
    p = params(m, ov)
    x, po, _ = symmetric_trim(phi_s_deg, {k: v for k, v in (overrides or {}).items()
                                          if k in get_model("fighter_open").param_names})
    z0 = np.concatenate([x, [phi_s_deg * DEG, 0.0, 0.0, 0.0, p[m.param_index("thrust_cmd")]]])
    z, ev = equilibrium(m, z0, p)
    return z, p, ev


def coefficient_branch(model, x0, p, name, span, direction=1, max_points=4000, ds_max=0.01, state_bound=500.0):
    """krit continuation (numerics.equilibria.continue_equilibrium) of the equilibrium x0 in the
    parameter ``name`` (any aerodynamic coefficient of the "aero" block, or any other parameter)
    over p[name] +- span (internal units). Returns the krit Branch (extra attribute ``nominal``)."""
    m = _model(model)
    k = m.param_index(name)
    st = ContinuationSettings(ds=0.002, ds_max=ds_max, max_points=max_points, param_min=p[k] - span,
                              param_max=p[k] + span, state_bound=state_bound, direction=direction)
    br = continue_equilibrium(m.funcs, np.asarray(x0, dtype=float), p, k, st, param_name=name)
    br.nominal = float(p[k])
    br.p = np.array(p, dtype=float)
    return br


def crossings(model, branch, tol=1e-12):
    """Equilibria of the nominal model on a :func:`coefficient_branch`: where the branch parameter
    crosses its nominal value (linear interpolation, then krit's Newton at the nominal parameters).
    Returns a list of (x, eigenvalues), duplicates (|dx| < 1e-7) removed."""
    m = _model(model)
    c = branch.points[:, -1] - branch.nominal
    out = []
    for i in range(len(c) - 1):
        if c[i] == 0.0 or c[i] * c[i + 1] < 0:
            t = 0.0 if c[i] == 0.0 else c[i] / (c[i] - c[i + 1])
            xg = branch.points[i, :-1] + t * (branch.points[i + 1, :-1] - branch.points[i, :-1])
            try:
                x, ev = equilibrium(m, xg, branch.p, tol=tol)
            except RuntimeError:
                continue
            if not any(np.max(np.abs(x - y)) < 1e-7 for y, _ in out):
                out.append((x, ev))
    return out


def spin_state(alpha, beta, omega, V, theta, phi):
    """State of fighter_open rotating at ``omega`` (rad/s) about the vertical (a steady spin):
    body rates (-omega sin theta, omega sin phi cos theta, omega cos phi cos theta)."""
    return np.array([alpha, beta, -omega * math.sin(theta), omega * math.sin(phi) * math.cos(theta),
                     omega * math.cos(phi) * math.cos(theta), V, theta, phi])


def coning_rate(x, span=9.144):
    """Reduced coning rate p_w b/2V of an 8- or 13-state fighter state (section 2(a))."""
    a, b = x[0], x[1]
    pw = (x[2] * math.cos(a) + x[4] * math.sin(a)) * math.cos(b) + x[3] * math.sin(b)
    return pw * span / (2 * x[5])


def attractor_amplitudes(model, x0, p, t_end=400.0, tail=0.5, rtol=1e-9, atol=1e-11):
    """Simulate ``model`` from x0 (krit dopri5) and return (final state, half peak-to-peak of every
    state over the last ``tail`` fraction of [0, t_end]): ~0 on an equilibrium, the orbit's
    amplitudes on a closed orbit."""
    from ..numerics.trajectories.integrate import integrate

    m = _model(model)
    t = np.linspace(0.0, t_end, 4001)
    tr = integrate(m.funcs, x0, p, (0.0, t_end), rtol=rtol, atol=atol, t_eval=t)
    x = tr.x[int(len(tr.x) * (1 - tail)):]
    return tr.x[-1], 0.5 * (x.max(axis=0) - x.min(axis=0))


def track_attractor(model, x0, p, name, values, t_end=400.0, overrides_unit=True):
    """Hysteresis tracking: for each value of the parameter ``name`` in turn (interface units when
    ``overrides_unit``), simulate from the previous final state (:func:`attractor_amplitudes`).
    Returns a list of (value, final state, amplitudes)."""
    m = _model(model)
    k = m.param_index(name)
    q = np.array(p, dtype=float)
    x = np.asarray(x0, dtype=float)
    out = []
    for v in values:
        q[k] = m.param_vector({name: v})[k] if overrides_unit else v
        x, amp = attractor_amplitudes(m, x, q, t_end)
        out.append((v, x.copy(), amp))
    return out


# ---------------------------------------------------------------------------------------------
# fifth-order roll-coupling model (eq. 4.1)


def rollcoupling_trim(p, alpha0_deg=10.0):
    """Non-rotating equilibrium of ``fighter_rollcoupling`` at the parameters ``p`` (da = 0 for a
    symmetric trim), by krit's Newton from alpha = alpha0_deg. Returns the state (rad, rad/s)."""
    m = get_model("fighter_rollcoupling")
    res = newton_equilibrium(m.funcs, np.array([alpha0_deg * DEG, 0.0, 0.0, 0.0, 0.0]), p, tol=1e-12)
    if not res.converged:
        raise RuntimeError(f"rollcoupling_trim: Newton did not converge (residual {res.residual:.3g})")
    return res.x


def aileron_branch(phi_s_deg, overrides=None, da_range_deg=(-30.0, 0.0), max_points=4000,
                   ds_max=0.01, x0=None, da0_deg=0.0, direction=-1):
    """Equilibria of ``fighter_rollcoupling`` along the aileron at fixed mean stabilator, by krit's
    continuation (numerics.equilibria.continue_equilibrium), from the trim at da = da0_deg (or
    from ``x0``) in ``direction`` of da. Returns the krit Branch (points: state + da, rad)."""
    m = get_model("fighter_rollcoupling")
    ov = {"phi_s": phi_s_deg, "da": da0_deg, **(overrides or {})}
    p = params(m, ov)
    if x0 is None:
        x0 = rollcoupling_trim(p)
    lo, hi = sorted(da_range_deg)
    st = ContinuationSettings(ds=0.002, ds_max=ds_max, max_points=max_points, param_min=lo * DEG - 1e-9,
                              param_max=hi * DEG + 1e-9, state_bound=50.0, direction=direction)
    br = continue_equilibrium(m.funcs, x0, p, m.param_index("da"), st, param_name="da")
    br.p = p  # extra attribute: the parameter vector of the branch
    return br


def aileron_folds(branch):
    """Folds (LP) of an :func:`aileron_branch`: list of (da_deg, p_deg_s, alpha_deg, beta_deg)."""
    return [(sp.param / DEG, sp.x[2] / DEG, sp.x[0] / DEG, sp.x[1] / DEG)
            for sp in branch.special if sp.kind == SpecialKind.LP]


def rollcoupling_fold_curve(branch, fold_index=0, phi_s_range_deg=(-20.0, 10.0), da_range_deg=(-40.0, 40.0),
                            max_points=400, both_directions=True):
    """Fold curve in (phi_s, da) of ``fighter_rollcoupling`` from the ``fold_index``-th fold of an
    :func:`aileron_branch` (numerics.curves.continue_fold_curve). Returns the krit Curve
    (pa = phi_s, pb = da, rad)."""
    m = get_model("fighter_rollcoupling")
    folds = [sp for sp in branch.special if sp.kind == SpecialKind.LP]
    sp = folds[fold_index]
    p = branch.p.copy()
    p[m.param_index("da")] = sp.param
    st = CurveSettings(ds=0.005, ds_max=0.02, max_points=max_points,
                       pa_min=phi_s_range_deg[0] * DEG, pa_max=phi_s_range_deg[1] * DEG,
                       pb_min=da_range_deg[0] * DEG, pb_max=da_range_deg[1] * DEG, state_bound=50.0)
    return continue_fold_curve(m.funcs, sp.x, p, m.param_index("phi_s"), m.param_index("da"), st,
                               both_directions=both_directions)


def rolling_manoeuvre(phi_s_deg, da_deg, t_end=30.0, overrides=None, x0=None):
    """Step of the aileron to ``da_deg`` from the non-rotating trim at da = 0 (or from ``x0``):
    simulation of ``fighter_rollcoupling`` by krit's dopri5 (rtol 1e-10). Returns the krit
    Trajectory; its last state is where the rolling manoeuvre settles."""
    from ..numerics.trajectories.integrate import integrate

    m = get_model("fighter_rollcoupling")
    if x0 is None:
        x0 = rollcoupling_trim(params(m, {"phi_s": phi_s_deg, **(overrides or {})}))
    p = params(m, {"phi_s": phi_s_deg, "da": da_deg, **(overrides or {})})
    return integrate(m.funcs, x0, p, (0.0, t_end), rtol=1e-10, atol=1e-12)
