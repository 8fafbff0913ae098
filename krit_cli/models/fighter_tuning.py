"""Tuning helpers of the built-in fighter (krit_cli/models/aircraft.py), built on krit's own solvers.

What a user needs to re-tune the fighter's data (or to shape their own model the same way) and
what docs/aircraft.md cites for each paper fact: equilibria by krit's Newton, continuation in a
control or in any aerodynamic coefficient (the "aero" parameter block), fold curves in two
parameters (numerics.curves), eigenvalue crossings along a sweep. No I/O: the functions return
numbers and krit result objects; angles are radians inside, the ``*_deg`` arguments degrees.

Sections:

* parameters: :func:`params` (any model, interface-unit overrides).
* symmetric open-loop equilibrium: :func:`symmetric_trim`, :func:`symmetric_sweep`,
  :func:`eigen_crossings` (Hopf and real crossings along phi_s).
* fifth-order roll coupling (eq. 4.1, figure 3): :func:`rollcoupling_trim`,
  :func:`aileron_branch`, :func:`aileron_folds`, :func:`rollcoupling_fold_curve`.
* continuation in a coefficient: :func:`coefficient_branch`.
"""

from __future__ import annotations

import math

import numpy as np

from . import get_model
from ..numerics.curves import CurveSettings, continue_fold_curve
from ..numerics.equilibria import continue_equilibrium
from ..numerics.newton import newton_equilibrium
from ..numerics.results import ContinuationSettings, SpecialKind

DEG = math.pi / 180.0


def params(model, overrides=None) -> np.ndarray:
    """Parameter vector of ``model`` (a Model or its name) with ``overrides`` in interface units
    (degrees for angles, as in a study file)."""
    m = get_model(model) if isinstance(model, str) else model
    return m.param_vector(overrides or {})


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
    from ..numerics.integrate import integrate

    m = get_model("fighter_rollcoupling")
    if x0 is None:
        x0 = rollcoupling_trim(params(m, {"phi_s": phi_s_deg, **(overrides or {})}))
    p = params(m, {"phi_s": phi_s_deg, "da": da_deg, **(overrides or {})})
    return integrate(m.funcs, x0, p, (0.0, t_end), rtol=1e-10, atol=1e-12)
