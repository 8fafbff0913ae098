"""Balance curves of steady spins (figure 4a of Goman & Khramtsovsky 1998): continuation of
a spin in a coefficient that enters one moment equation only.

A coefficient that enters only the pitching moment (e.g. C_m0) is free along the one-parameter
branch through a spin, so every other equilibrium equation holds there: the branch is the
roll/yaw (and force) balance curve; where the coefficient returns to its nominal value the
pitch balance holds too, and the point is a steady spin. Likewise a coefficient of the yaw
moment only (e.g. C_n_as) traces the pitch-balance curve. The curves are computed by
:func:`krit_cli.numerics.equilibria.continue_equilibrium`; the crossings of the
nominal value are refined by Newton on the full system. No I/O.
"""

from __future__ import annotations

import numpy as np

from ..core.newton import newton_equilibrium
from ..core.results import ContinuationSettings


def balance_branch(funcs, x, p, k, span, direction, ds=0.002, ds_max=0.01, max_points=4000, state_bound=500.0):
    """The branch through the equilibrium x in parameter k over p[k] +- span, leaving in ``direction``."""
    from ..equilibria import continue_equilibrium

    st = ContinuationSettings(ds=ds, ds_max=ds_max, max_points=max_points, param_min=p[k] - span,
                              param_max=p[k] + span, state_bound=state_bound, direction=direction,
                              detect_bp=False, detect_hopf=False)
    return continue_equilibrium(funcs, x, p, k, st)


def nominal_crossings(funcs, branch_points, p, k, tol=1e-10):
    """Equilibria of the full system (parameter k at its value in ``p``) where the branch crosses it.

    Linear interpolation between the bracketing points, then Newton at fixed parameters.
    Returns a list of states (duplicates within 1e-7 removed).
    """
    P = branch_points
    c0 = p[k]
    out = []
    for i in range(P.shape[0] - 1):
        a, b = P[i, -1] - c0, P[i + 1, -1] - c0
        if a * b > 0 or (a == 0 and b == 0):
            continue
        t = a / (a - b) if a != b else 0.0
        x0 = P[i, :-1] + t * (P[i + 1, :-1] - P[i, :-1])
        nr = newton_equilibrium(funcs, x0, p, tol=tol)
        if nr.converged and not any(np.max(np.abs(nr.x - y)) < 1e-7 for y in out):
            out.append(nr.x)
    return out
