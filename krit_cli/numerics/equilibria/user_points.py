"""User points (AUTO's UZR): the equilibrium of a computed branch at given parameter values.

After the continuation, every pair of consecutive branch points (x_i, lambda_i), (x_{i+1},
lambda_{i+1}) that brackets a requested value v (lambda_i - v and lambda_{i+1} - v of opposite
sign, or one of them zero) gives the secant predictor x0 = x_i + s (x_{i+1} - x_i) with
s = (v - lambda_i) / (lambda_{i+1} - lambda_i), corrected by Newton's method on f(x, v) = 0 at the
fixed parameter v (the Jacobian f_x is regular between two branch points that are not a fold:
a fold has its own LP label, and a bracket that contains one is still solved from the secant
point). The point is located when max |f| <= tol and the last update is below tol (1 + |x|).
No I/O; numpy only.
"""

from __future__ import annotations

from typing import Callable, NamedTuple

import numpy as np


class UserPoint(NamedTuple):
    """One located (or failed) user point on a branch."""

    index: int  # branch point just before it
    value: float  # the requested parameter value
    x: np.ndarray  # state at the point
    residual: float  # max |f(x, value)|
    located: bool


def bracket_indices(params: np.ndarray, value: float) -> list[int]:
    """Indices i with params[i], params[i+1] on both sides of ``value`` (a point equal to it counts once)."""
    d = np.asarray(params, dtype=float) - value
    return [i for i in range(len(d) - 1) if d[i] * d[i + 1] < 0.0 or d[i + 1] == 0.0 or (i == 0 and d[0] == 0.0)]


def locate_user_points(f: Callable, jac: Callable, points: np.ndarray, k_param: int, p: np.ndarray,
                       values, tol: float = 1e-10, max_iter: int = 20) -> list[UserPoint]:
    """User points of one branch. ``points`` (m, n+1): states then the parameter; ``f(x, p)`` and
    ``jac(x, p)`` evaluate the right-hand side and its Jacobian; ``p`` the parameter vector
    (entry ``k_param`` is replaced by each value). Returned in branch order."""
    pts = np.asarray(points, dtype=float)
    n = pts.shape[1] - 1
    found = []
    for v in values:
        for i in bracket_indices(pts[:, n], float(v)):
            a, b = pts[i], pts[i + 1]
            dl = b[n] - a[n]
            s = 0.0 if dl == 0.0 else (v - a[n]) / dl
            x = a[:n] + s * (b[:n] - a[:n])
            pp = np.array(p, dtype=float)
            pp[k_param] = v
            ok = False
            r = np.asarray(f(x, pp), dtype=float)
            for _ in range(max_iter):
                try:
                    dx = np.linalg.solve(np.asarray(jac(x, pp), dtype=float), -r)
                except np.linalg.LinAlgError:
                    break
                x = x + dx
                r = np.asarray(f(x, pp), dtype=float)
                if np.max(np.abs(r)) <= tol and np.max(np.abs(dx)) <= tol * (1.0 + np.max(np.abs(x))):
                    ok = True
                    break
            found.append(UserPoint(i, float(v), x, float(np.max(np.abs(r))), ok))
    found.sort(key=lambda u: (u.index, u.value))
    return found
