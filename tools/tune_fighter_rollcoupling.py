"""Stabilator dependence of the rotary derivatives at moderate alpha (fighter_rollcoupling, eq. 4.1).

Trims the fifth-order model at (phi_s, da = 0) with scipy, then continues the roll-rate equilibria
in the aileron with krit's own continuation (numerics.equilibria.continue_equilibrium) and prints
the folds and the roll rate at chosen aileron settings, with the stabilator term
C_l_pw, C_n_pw += (clp_m, cnp_m) W_m(alpha) (phi_s - phi_m) as in the YAML and with it removed.
usage: python tools/tune_fighter_rollcoupling.py [phi_s_deg ...] [name=value ...]
"""
import math
import sys

import numpy as np
from scipy.optimize import fsolve

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from krit_cli.models import get_model
from krit_cli.numerics.equilibria.continuation import continue_equilibrium
from krit_cli.numerics.core.results import ContinuationSettings

DEG = math.pi / 180.0
M5 = get_model("fighter_rollcoupling")


def params(phi_s_deg, over=None):
    p = M5.param_vector({"phi_s": phi_s_deg})
    for k, v in (over or {}).items():
        q = M5.parameters[M5.param_index(k)]
        p[M5.param_index(k)] = v * DEG if q.unit == "rad" else v
    return p


def trim5(p):
    """Equilibrium of (4.1) at the given controls, started at alpha = 10 deg, no rotation."""
    def f(x):
        return M5.evaluate(np.asarray(x, float), p)

    x, _, ier, _ = fsolve(f, [10 * DEG, 0, 0, 0, 0], full_output=True, xtol=1e-13)
    assert ier == 1 and np.max(np.abs(f(x))) < 1e-10, f(x)
    return x


def aileron_branch(phi_s_deg, over=None, da_max=-25.0, max_points=3000):
    """Branch of equilibria of (4.1) from da = 0 towards da = da_max (deg)."""
    p = params(phi_s_deg, over)
    x0 = trim5(p)
    k = M5.param_index("da")
    lo, hi = sorted((da_max * DEG, 0.0))
    st = ContinuationSettings(ds=0.002, ds_max=0.01, max_points=max_points, param_min=lo - 1e-9,
                              param_max=hi + 1e-9, state_bound=50.0, direction=-1 if da_max < 0 else 1)
    return continue_equilibrium(M5.funcs, x0, p, k, st, param_name="da")


def roll_rate_at(br, p, da_deg):
    """Roll rates p (deg/s) where the branch crosses da = da_deg: linear interpolation between the
    continuation points, then fsolve at that aileron (residual < 1e-10)."""
    d = br.points[:, -1] / DEG
    q = p.copy()
    q[M5.param_index("da")] = da_deg * DEG
    out = []
    for i in range(len(d) - 1):
        if (d[i] - da_deg) * (d[i + 1] - da_deg) <= 0 and d[i] != d[i + 1]:
            t = (da_deg - d[i]) / (d[i + 1] - d[i])
            x0 = br.points[i, :-1] + t * (br.points[i + 1, :-1] - br.points[i, :-1])
            x = fsolve(lambda y: M5.evaluate(y, q), x0, xtol=1e-13)
            assert np.max(np.abs(M5.evaluate(x, q))) < 1e-10
            out.append(x[2] / DEG)
    return out


def summary(phi_s_deg, over=None):
    br = aileron_branch(phi_s_deg, over)
    folds = [(sp.param / DEG, sp.x[2] / DEG, sp.x[0] / DEG) for sp in br.special if sp.kind.name == "LP"]
    return br, folds, params(phi_s_deg, over)


if __name__ == "__main__":
    phis = [float(a) for a in sys.argv[1:] if "=" not in a] or [-5.0, -10.0]
    over = {k: float(v) for k, v in (a.split("=") for a in sys.argv[1:] if "=" in a)}
    for label, ov in (("with stabilator term", over), ("term removed", {**over, "clp_m": 0.0, "cnp_m": 0.0})):
        print(label)
        for ph in phis:
            br, folds, p = summary(ph, ov)
            rates = {da: roll_rate_at(br, p, da) for da in (-5.0, -10.0, -15.0, -20.0)}
            print(f"  phi_s={ph:6.1f}: status={br.status.name} n={len(br.points)} alpha(da=0)={br.points[0, 0]/DEG:.2f} "
                  f"folds (da, p, alpha)={[tuple(round(v, 3) for v in f) for f in folds]}")
            print("     p [deg/s] at da:", {k: [round(float(v), 3) for v in r] for k, r in rates.items()},
                  "stability codes", sorted(set(br.stability.tolist())))
