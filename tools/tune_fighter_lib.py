"""Helpers of the fighter tuning scripts (tools/tune_fighter*.py): trim, eigenvalues, simulation.

Independent of krit's continuation code (scipy + a numba RK4), so that the tuning can be
reproduced and cross-checked against krit's own solvers.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import fsolve

from krit_cli.models import get_model
from krit_cli.models.aircraft.fighter import fighter_open_rhs, fighter_rhs
from krit_cli.numerics.orbits.shooting import flow_samples

DEG = math.pi / 180.0


def open_model():
    return get_model("fighter_open")


def params_open(phi_s_deg, overrides=None, asym=0.0):
    m = open_model()
    p = m.param_vector()
    p[m.param_index("phi_s")] = phi_s_deg * DEG
    p[m.param_index("asym_at_beta0")] = asym
    for k, v in (overrides or {}).items():
        p[m.param_index(k)] = v  # internal units
    return p


def f8(x, p):
    out = np.empty(8)
    fighter_open_rhs(np.ascontiguousarray(x, dtype=float), p, out)
    return out


def trim_symmetric(p, guess=(0.5, 80.0, 0.0)):
    """Symmetric equilibrium beta = p = q = r = phi = 0: solve alpha', q', V' = 0 for alpha, V, theta."""

    def res(z):
        x = np.array([z[0], 0, 0, 0, 0, z[1], z[2], 0.0])
        d = f8(x, p)
        return [d[0], d[3], d[5]]

    z, info, ier, msg = fsolve(res, guess, full_output=True, xtol=1e-12)
    x = np.array([z[0], 0, 0, 0, 0, z[1], z[2], 0.0])
    return x, ier == 1 and np.max(np.abs(f8(x, p))) < 1e-8


def jac_fd(f, x, p, h=1e-6):
    n = len(x)
    J = np.empty((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = h * max(1.0, abs(x[j]))
        J[:, j] = (f(x + e, p) - f(x - e, p)) / (2 * e[j])
    return J


def sweep_symmetric(phis_deg, overrides=None):
    """alpha, V, theta and eigenvalues of the symmetric equilibrium along phi_s."""
    rows = []
    guess = (0.5, 80.0, 0.0)
    for ph in phis_deg:
        p = params_open(ph, overrides)
        x, ok = trim_symmetric(p, guess)
        guess = (x[0], x[5], x[6])
        ev = np.linalg.eigvals(jac_fd(f8, x, p))
        rows.append((ph, x, ok, ev))
    return rows


def crossings(rows):
    """Hopf (complex pair real part sign change) and real-eigenvalue zero crossings along a sweep."""
    hopf, real = [], []
    for (a, xa, _, ea), (b, xb, _, eb) in zip(rows[:-1], rows[1:]):
        ca = max((e.real for e in ea if abs(e.imag) > 1e-6), default=-np.inf)
        cb = max((e.real for e in eb if abs(e.imag) > 1e-6), default=-np.inf)
        if np.isfinite(ca) and np.isfinite(cb) and ca * cb < 0:
            hopf.append(a + (b - a) * ca / (ca - cb))
        ra = max((e.real for e in ea if abs(e.imag) <= 1e-6), default=-np.inf)
        rb = max((e.real for e in eb if abs(e.imag) <= 1e-6), default=-np.inf)
        if np.isfinite(ra) and np.isfinite(rb) and ra * rb < 0:
            real.append(a + (b - a) * ra / (ra - rb))
    return hopf, real


def rk4_open(x0, p, dt, nsteps, nsave):
    """Fixed-step RK4 of fighter_open (krit_cli.numerics.orbits.shooting.flow_samples); every nsave-th state."""
    return flow_samples(fighter_open_rhs, np.ascontiguousarray(x0, dtype=float), p, dt * nsteps, nsteps, nsave)


def rk4_closed(x0, p, dt, nsteps, nsave):
    """Fixed-step RK4 of fighter (13 states), as :func:`rk4_open`."""
    return flow_samples(fighter_rhs, np.ascontiguousarray(x0, dtype=float), p, dt * nsteps, nsteps, nsave)


def write_yaml(values_interface: dict, path=None):
    """Rewrite ``value:`` of the named coefficients in fighter_aero.yaml (interface units), keeping comments."""
    import re
    from importlib import resources

    if path is None:
        path = str(resources.files("krit_cli.data").joinpath("fighter_aero.yaml"))
    text = open(path).read()
    for name, v in values_interface.items():
        pat = re.compile(r"^(\s*" + re.escape(name) + r":\s*\{value:\s*)([-+0-9.eE]+)", re.M)
        text, n = pat.subn(lambda mm: mm.group(1) + f"{v:.6g}", text)
        if n != 1:
            raise KeyError(name)
    open(path, "w").write(text)


def to_interface_dict(overrides_internal: dict):
    m = open_model()
    out = {}
    for k, v in overrides_internal.items():
        q = m.parameters[m.param_index(k)]
        out[k] = v / DEG if q.unit == "rad" else v
    return out
