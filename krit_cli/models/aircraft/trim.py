"""Trim (steady-state) solver for any model, with flat-Earth flight-condition constraints.

Unknowns z = (chosen states, chosen parameters); the rest of x and p keep the demanded
values. Residual F(z) = [ f(x, p)[rows] ; constraints ], where the optional constraints are
the steady-flight relations of Stevens & Lewis, *Aircraft Control and Simulation*, 2nd ed.,
sec. 3.6:

* flight-path angle: sin(gamma) = a sin(theta) - b cos(theta), a = cos(alpha) cos(beta),
  b = sin(phi) sin(beta) + cos(phi) sin(alpha) cos(beta)  (rate-of-climb constraint);
* steady rotation about the vertical at rate Omega (level turn psi_dot, or a steady spin's
  coning rate): p = -Omega sin(theta), q = Omega sin(phi) cos(theta), r = Omega cos(phi) cos(theta),
  imposed by setting p, q, r before f is evaluated (then phi_dot = theta_dot = 0 identically);
* turn coordination (Stevens, Lewis & Johnson, 3rd ed., sec. 3.6, eq. 3.6-7; the body-axis lateral
  specific force is zero): phi = atan( G cos(beta)/cos(alpha) [(a - b^2) + b tan(alpha)
  sqrt(c (1 - b^2) + G^2 sin^2 beta)] / [a^2 - b^2 (1 + c tan^2 alpha)] ), G = Omega V / g,
  a = 1 - G tan(alpha) sin(beta), b = sin(gamma)/cos(beta), c = 1 + G^2 cos^2 beta;
* steady roll about the stability x-axis: p cos(alpha) + r sin(alpha) = p_s (a body-axis roll
  fixes p itself). A steady pull-up or roll fixes p, q, r (or some of them) directly; theta' and
  phi' are then not zero and are not equations.

F is solved by scipy's trust-region reflective least squares with bounds (control limits),
Jacobian by central differences inside numba, then polished by Gauss-Newton steps. A trim
exists when max |F| <= tol; otherwise the result says why not (status + message): the
least-squares minimum is not zero, and which unknowns sit on a bound (e.g. a speed below
the stall speed ends with alpha or the elevator at its limit).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np
from numba import njit, types

from ...numerics.core.derivatives import FD_STEP
from ...numerics.core.signatures import F64_1D, F64_2D, I64_1D, RHS_TYPE

KIN_RATES = 1  # impose p, q, r from the rotation rate
KIN_GAMMA = 2  # add the flight-path-angle equation
KIN_COORD = 4  # add the turn-coordination equation (phi from alpha, beta, gamma, V and the turn rate)
KIN_ROLL_STAB = 8  # add the stability-axis roll-rate equation p cos(alpha) + r sin(alpha) = p_s
# kin = [flags, i_alpha, i_beta, i_p, i_q, i_r, i_theta, i_phi, i_V]; dem = [gamma, omega, g, p_s]


class TrimStatus(IntEnum):
    CONVERGED = 0  # max |F| <= tol
    NO_TRIM = 1  # least-squares minimum with max |F| > tol (no solution near the start)
    NO_TRIM_AT_LIMIT = 2  # as NO_TRIM, and some unknowns are on their bounds (control/state limits)
    NONFINITE = 3  # NaN/inf in the residual

    @property
    def ok(self) -> bool:
        return self == TrimStatus.CONVERGED


@njit(cache=True)
def _assemble(x0, p0, free_x, free_p, kin, dem, z, x, p):
    for i in range(x0.shape[0]):
        x[i] = x0[i]
    for i in range(p0.shape[0]):
        p[i] = p0[i]
    nx = free_x.shape[0]
    for i in range(nx):
        x[free_x[i]] = z[i]
    for i in range(free_p.shape[0]):
        p[free_p[i]] = z[nx + i]
    if kin[0] & KIN_RATES:
        om = dem[1]
        th = x[kin[6]]
        ph = x[kin[7]]
        x[kin[3]] = -om * math.sin(th)
        x[kin[4]] = om * math.sin(ph) * math.cos(th)
        x[kin[5]] = om * math.cos(ph) * math.cos(th)


@njit(cache=True)
def _residual(rhs, x0, p0, free_x, free_p, rows, kin, dem, z, res, x, p, f):
    _assemble(x0, p0, free_x, free_p, kin, dem, z, x, p)
    rhs(x, p, f)
    nr = rows.shape[0]
    for i in range(nr):
        res[i] = f[rows[i]]
    if kin[0] & KIN_GAMMA:
        al = x[kin[1]]
        be = x[kin[2]]
        th = x[kin[6]]
        ph = x[kin[7]]
        a = math.cos(al) * math.cos(be)
        b = math.sin(ph) * math.sin(be) + math.cos(ph) * math.sin(al) * math.cos(be)
        res[nr] = math.sin(dem[0]) - (a * math.sin(th) - b * math.cos(th))
        nr += 1
    if kin[0] & KIN_COORD:
        res[nr] = x[kin[7]] - coordinated_bank(x[kin[1]], x[kin[2]], dem[0], dem[1] * x[kin[8]] / dem[2])
        nr += 1
    if kin[0] & KIN_ROLL_STAB:
        res[nr] = x[kin[3]] * math.cos(x[kin[1]]) + x[kin[5]] * math.sin(x[kin[1]]) - dem[3]


@njit(cache=True)
def coordinated_bank(alpha, beta, gamma, G):
    """Bank angle [rad] of a coordinated turn (Stevens, Lewis & Johnson, 3rd ed., eq. 3.6-7).

    tan(phi) = G cos(beta)/cos(alpha) [(a - b^2) + b tan(alpha) sqrt(c (1 - b^2) + G^2 sin^2 beta)]
    / [a^2 - b^2 (1 + c tan^2 alpha)], with G = Omega V / g (turn rate Omega), a = 1 - G tan(alpha)
    sin(beta), b = sin(gamma)/cos(beta), c = 1 + G^2 cos^2 beta. This is the condition that the
    body-axis lateral specific force vanishes in the steady turn.
    """
    ta = math.tan(alpha)
    a = 1.0 - G * ta * math.sin(beta)
    b = math.sin(gamma) / math.cos(beta)
    c = 1.0 + (G * math.cos(beta)) ** 2
    num = (a - b * b) + b * ta * math.sqrt(max(0.0, c * (1.0 - b * b) + (G * math.sin(beta)) ** 2))
    den = a * a - b * b * (1.0 + c * ta * ta)
    return math.atan(G * math.cos(beta) / math.cos(alpha) * num / den)


_RES_SIG = types.void(RHS_TYPE, F64_1D, F64_1D, I64_1D, I64_1D, I64_1D, I64_1D, F64_1D, F64_1D, F64_1D)


@njit(_RES_SIG, cache=True)
def trim_residual(rhs, x0, p0, free_x, free_p, rows, kin, dem, z, res):
    """F(z) into ``res`` (see the module docstring)."""
    x = np.empty(x0.shape[0])
    p = np.empty(p0.shape[0])
    f = np.empty(x0.shape[0])
    _residual(rhs, x0, p0, free_x, free_p, rows, kin, dem, z, res, x, p, f)


@njit(types.void(RHS_TYPE, F64_1D, F64_1D, I64_1D, I64_1D, I64_1D, I64_1D, F64_1D, F64_1D, F64_2D), cache=True)
def trim_jacobian(rhs, x0, p0, free_x, free_p, rows, kin, dem, z, J):
    """dF/dz by central differences, step FD_STEP * max(1, |z_j|)."""
    m = J.shape[0]
    x = np.empty(x0.shape[0])
    p = np.empty(p0.shape[0])
    f = np.empty(x0.shape[0])
    rp = np.empty(m)
    rm = np.empty(m)
    zz = z.copy()
    for j in range(z.shape[0]):
        h = FD_STEP * max(1.0, abs(z[j]))
        zz[j] = z[j] + h
        _residual(rhs, x0, p0, free_x, free_p, rows, kin, dem, zz, rp, x, p, f)
        zz[j] = z[j] - h
        _residual(rhs, x0, p0, free_x, free_p, rows, kin, dem, zz, rm, x, p, f)
        zz[j] = z[j]
        for i in range(m):
            J[i, j] = (rp[i] - rm[i]) / (2.0 * h)


@dataclass
class TrimProblem:
    """Unknowns, equations and constraints of a trim (internal units, indices into x and p)."""

    x0: np.ndarray  # base state (fixed entries hold the demanded values)
    p0: np.ndarray  # base parameters
    free_x: np.ndarray  # indices of unknown states
    free_p: np.ndarray  # indices of unknown parameters
    rows: np.ndarray  # components of f that must vanish
    lower: np.ndarray  # bounds of the unknowns (z = [x[free_x], p[free_p]])
    upper: np.ndarray
    kin: np.ndarray = field(default_factory=lambda: np.zeros(9, dtype=np.int64))
    dem: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0, 0.0]))
    names: tuple = ()  # names of the unknowns, for messages

    def __post_init__(self):
        self.x0 = np.ascontiguousarray(self.x0, dtype=np.float64)
        self.p0 = np.ascontiguousarray(self.p0, dtype=np.float64)
        self.free_x = np.ascontiguousarray(self.free_x, dtype=np.int64)
        self.free_p = np.ascontiguousarray(self.free_p, dtype=np.int64)
        self.rows = np.ascontiguousarray(self.rows, dtype=np.int64)
        self.kin = np.ascontiguousarray(self.kin, dtype=np.int64)
        self.dem = np.ascontiguousarray(self.dem, dtype=np.float64)
        self.lower = np.asarray(self.lower, dtype=np.float64)
        self.upper = np.asarray(self.upper, dtype=np.float64)
        if not self.names:
            self.names = tuple(f"x[{i}]" for i in self.free_x) + tuple(f"p[{i}]" for i in self.free_p)

    @property
    def n_unknowns(self) -> int:
        return self.free_x.size + self.free_p.size

    @property
    def n_equations(self) -> int:
        return self.rows.size + sum(1 for f in (KIN_GAMMA, KIN_COORD, KIN_ROLL_STAB) if self.kin[0] & f)

    def split(self, z):
        """(x, p) for the unknowns z (with the kinematic rates imposed)."""
        x = np.empty_like(self.x0)
        p = np.empty_like(self.p0)
        _assemble_py(self, np.ascontiguousarray(z, dtype=np.float64), x, p)
        return x, p


def _assemble_py(prob, z, x, p):
    x[:] = prob.x0
    p[:] = prob.p0
    nx = prob.free_x.size
    x[prob.free_x] = z[:nx]
    p[prob.free_p] = z[nx:]
    if prob.kin[0] & KIN_RATES:
        om = prob.dem[1]
        th, ph = x[prob.kin[6]], x[prob.kin[7]]
        x[prob.kin[3]] = -om * math.sin(th)
        x[prob.kin[4]] = om * math.sin(ph) * math.cos(th)
        x[prob.kin[5]] = om * math.cos(ph) * math.cos(th)


@dataclass
class TrimResult:
    status: TrimStatus
    message: str
    x: np.ndarray  # trimmed state (internal units)
    p: np.ndarray  # trimmed parameters
    residual: float  # max |F| (equations + constraints)
    derivative: np.ndarray  # the full f(x, p) at the result
    unknowns: dict  # name -> value
    at_bounds: list  # names of unknowns on a bound
    nfev: int = 0

    @property
    def ok(self) -> bool:
        return self.status.ok


def solve_trim(rhs, prob: TrimProblem, z0, tol: float = 1e-10, max_nfev: int = 2000) -> TrimResult:
    """Solve F(z) = 0 of ``prob`` from ``z0`` (trust-region least squares + Gauss-Newton polish)."""
    from scipy.optimize import least_squares

    m, n = prob.n_equations, prob.n_unknowns
    args = (rhs, prob.x0, prob.p0, prob.free_x, prob.free_p, prob.rows, prob.kin, prob.dem)

    def fun(z):
        r = np.empty(m)
        trim_residual(*args, np.ascontiguousarray(z, dtype=np.float64), r)
        return r

    def jac(z):
        J = np.empty((m, n))
        trim_jacobian(*args, np.ascontiguousarray(z, dtype=np.float64), J)
        return J

    lo, hi = prob.lower, prob.upper
    z0 = np.clip(np.asarray(z0, dtype=np.float64), lo, hi)
    # keep the start strictly inside finite bounds (least_squares requires it)
    width = hi - lo
    inside = np.where(np.isfinite(width), 1e-9 * np.maximum(width, 1.0), 0.0)
    z0 = np.minimum(np.maximum(z0, lo + inside), hi - inside)
    r0 = fun(z0)
    if not np.all(np.isfinite(r0)):
        return _result(rhs, prob, z0, r0, TrimStatus.NONFINITE, "non-finite residual at the start guess", 1)
    sol = least_squares(fun, z0, jac=jac, bounds=(lo, hi), method="trf", x_scale="jac",
                        xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=max_nfev)
    z = sol.x
    r = fun(z)
    nfev = int(sol.nfev)
    # Gauss-Newton polish (least_squares stops on its own tolerances); keep within bounds
    for _ in range(8):
        if not np.all(np.isfinite(r)) or np.max(np.abs(r)) <= 0.01 * tol:
            break
        dz = np.linalg.lstsq(jac(z), -r, rcond=None)[0]
        zn = np.clip(z + dz, lo, hi)
        rn = fun(zn)
        nfev += 1
        if not np.all(np.isfinite(rn)) or np.max(np.abs(rn)) >= np.max(np.abs(r)):
            break
        z, r = zn, rn
    if not np.all(np.isfinite(r)):
        return _result(rhs, prob, z, r, TrimStatus.NONFINITE, "non-finite residual during the solve", nfev)
    res = float(np.max(np.abs(r))) if r.size else 0.0
    at = _at_bounds(prob, z)
    if res <= tol:
        msg = f"trimmed: max |residual| = {res:.2e}"
        if at:
            msg += f" (on a bound: {', '.join(at)})"
        return _result(rhs, prob, z, r, TrimStatus.CONVERGED, msg, nfev)
    if at:
        return _result(rhs, prob, z, r, TrimStatus.NO_TRIM_AT_LIMIT,
                       f"no trim: max |residual| = {res:.3e} > {tol:.1e} with {', '.join(at)} on a limit "
                       f"(the demanded condition needs more than the limits allow)", nfev)
    return _result(rhs, prob, z, r, TrimStatus.NO_TRIM,
                   f"no trim found: least-squares minimum has max |residual| = {res:.3e} > {tol:.1e} "
                   f"({m} equations, {n} unknowns)", nfev)


def _at_bounds(prob, z):
    out = []
    for name, v, lo, hi in zip(prob.names, z, prob.lower, prob.upper):
        scale = max(1.0, abs(v))
        if (np.isfinite(lo) and v - lo <= 1e-7 * scale) or (np.isfinite(hi) and hi - v <= 1e-7 * scale):
            out.append(name)
    return out


def _result(rhs, prob, z, r, status, msg, nfev):
    x, p = prob.split(z)
    f = np.empty_like(x)
    rhs(x, p, f)
    if r.size == 0:
        res = 0.0
    else:
        res = float(np.max(np.abs(r))) if np.all(np.isfinite(r)) else float("nan")
    return TrimResult(status, msg, x, p, res, f, dict(zip(prob.names, map(float, z))), _at_bounds(prob, z), nfev)


# ---- aircraft convenience: demanded flight conditions by state/parameter names -------------
DEFAULT_NAMES = {"alpha": "alpha", "beta": "beta", "p": "p", "q": "q", "r": "r", "V": "V",
                 "theta": "theta", "phi": "phi", "altitude": "altitude"}

#: default bounds [rad] of the angle unknowns: theta and beta in their physical range [-90, 90] deg;
#: alpha and phi are periodic, bounded to two turns so that a solve can cross +-180 deg, and the
#: result is wrapped into (-180, 180] deg (WRAPPED). A study's bounds replace these.
ANGLE_BOUNDS = {"theta": (-0.5 * math.pi, 0.5 * math.pi), "beta": (-0.5 * math.pi, 0.5 * math.pi),
                "alpha": (-2.0 * math.pi, 2.0 * math.pi), "phi": (-2.0 * math.pi, 2.0 * math.pi)}
WRAPPED = ("alpha", "phi")


def wrap_angle(v: float) -> float:
    """v [rad] wrapped into (-pi, pi]."""
    w = math.remainder(v, 2.0 * math.pi)
    return math.pi if w == -math.pi else w


def _wrap_result(r: TrimResult, model, nm) -> TrimResult:
    """The periodic angles of a trim wrapped into (-pi, pi] (the same attitude)."""
    for key in WRAPPED:
        i = model.state_index(nm[key])
        r.x[i] = wrap_angle(float(r.x[i]))
        if nm[key] in r.unknowns:
            r.unknowns[nm[key]] = float(r.x[i])
    return r


def trim_flight(model, *, speed=None, alpha=None, altitude=None, gamma=0.0, turn_rate=0.0,
                coordinated=False, pitch_rate=None, load_factor=None, roll_rate=None, roll_axis="stability",
                free=None, fixed=None, guess=None, bounds=None, names=None, tol=1e-10) -> TrimResult:
    """Trim an aircraft model (duck-typed krit Model) for a demanded flight condition.

    Internal units throughout (rad, rad/s, the model's length unit). Demand ``speed`` (level
    flight, turns) or ``alpha`` (e.g. a steady spin with ``turn_rate`` = coning rate and
    ``gamma=None``); ``gamma`` None leaves the flight-path angle free. ``free``: names of
    the unknown states/parameters (default: :func:`default_unknowns`); p, q, r follow from the
    manoeuvre. ``fixed``: name -> value for other states/parameters; ``guess``: start
    values; ``bounds``: name -> (lo, hi) (controls default to ``model.extras['control_limits']``).

    Manoeuvres (one at a time):

    * steady rotation about the vertical (``turn_rate`` Omega): p, q, r = Omega (-sin theta,
      sin phi cos theta, cos phi cos theta); with ``coordinated`` the bank angle obeys the
      turn-coordination equation (:func:`coordinated_bank`) and beta is an unknown;
    * steady pull-up, wings level (``pitch_rate`` q, or ``load_factor`` n, the force normal to
      the flight path per unit weight: q = g (n - cos gamma) / V): p = r = phi = 0; the point is
      the instant of the pull-up at flight-path angle gamma (theta' = q is not an equation);
    * steady roll (``roll_rate``) about the stability x-axis (p cos alpha + r sin alpha = p_s,
      p and r unknowns) or the body x-axis (p = p_s); theta and phi keep their fixed values (they
      only set the direction of gravity, so with g != 0 the roll is steady only instantaneously);
      no flight-path equation (``gamma`` must be None).

    The equations are all state derivatives except theta_dot, phi_dot (zero by construction in
    a rotation about the vertical, not equations in a pull-up or roll) plus the constraints.
    """
    nm = dict(DEFAULT_NAMES, **(names or {}))
    si = model.state_index
    if (speed is None) == (alpha is None):
        raise ValueError("demand exactly one of speed or alpha")
    pull = pitch_rate is not None or load_factor is not None
    roll = roll_rate is not None
    if pitch_rate is not None and load_factor is not None:
        raise ValueError("demand pitch_rate or load_factor, not both")
    if sum([turn_rate != 0.0 or coordinated, pull, roll]) > 1:
        raise ValueError("demand one manoeuvre: a turn (turn_rate), a pull-up (pitch_rate or load_factor) or a roll")
    if roll and gamma is not None:
        raise ValueError("a steady roll has no flight-path-angle equation: give gamma=None")
    if roll_axis not in ("stability", "body"):
        raise ValueError(f"roll_axis must be 'stability' or 'body', not {roll_axis!r}")
    if pull and gamma is None:
        raise ValueError("a pull-up needs the flight-path angle gamma")
    x0 = model.state_vector()
    p0 = model.param_vector()
    if free is None:
        free = [k for k in default_unknowns(model, speed is not None, turn_rate != 0.0, coordinated, roll_axis, roll)
                if k not in (fixed or {})]
    free = list(free)
    allowed = {"q", "r"} | ({"p"} if roll_axis == "stability" else set()) if roll else set()
    for rate in ("p", "q", "r"):
        if nm[rate] in free and rate not in allowed:
            raise ValueError(f"{nm[rate]} follows from the demanded manoeuvre and cannot be an unknown")
    if pull and nm["phi"] in free:
        raise ValueError("a pull-up is wings level: phi cannot be an unknown")
    if speed is not None:
        if nm["V"] in free:
            raise ValueError("speed is demanded: V cannot be an unknown")
        x0[si(nm["V"])] = speed
    else:
        if nm["alpha"] in free:
            raise ValueError("alpha is demanded: it cannot be an unknown")
        x0[si(nm["alpha"])] = alpha
    if altitude is not None:
        p0[model.param_index(nm["altitude"])] = altitude
    for key, val in (fixed or {}).items():
        if key in free:
            raise ValueError(f"{key} is both fixed and free")
        if key in model.state_names:
            x0[si(key)] = val
        else:
            p0[model.param_index(key)] = val
    g = _gravity(model, p0)
    if g is None and (coordinated or load_factor is not None):
        raise ValueError(f"model '{model.name}' has no gravity g (parameter or tabulated description)")
    if pull:
        if float(x0[si(nm["phi"])]) != 0.0:
            raise ValueError("a pull-up is wings level: phi must be 0")
        if speed is None and load_factor is not None:
            raise ValueError("a load-factor demand needs the speed (q = g (n - cos gamma) / V)")
        V = float(x0[si(nm["V"])])
        q = pitch_rate if pitch_rate is not None else g * (load_factor - math.cos(gamma)) / V
        x0[si(nm["p"])], x0[si(nm["q"])], x0[si(nm["r"])] = 0.0, q, 0.0
    if roll and roll_axis == "body":
        x0[si(nm["p"])] = roll_rate
    fx, fp = [], []
    for key in free:
        if key in model.state_names:
            fx.append(si(key))
        else:
            fp.append(model.param_index(key))
    fnames = [model.state_names[i] for i in fx] + [model.param_names[i] for i in fp]
    limits = {nm[k]: b for k, b in ANGLE_BOUNDS.items() if nm[k] in model.state_names}
    limits.update(getattr(model, "extras", {}).get("control_limits", {}))
    limits.update(bounds or {})
    lo = np.array([limits.get(k, (-np.inf, np.inf))[0] for k in fnames], dtype=float)
    hi = np.array([limits.get(k, (-np.inf, np.inf))[1] for k in fnames], dtype=float)
    z0 = np.concatenate([x0[fx], p0[fp]])
    for key, val in (guess or {}).items():
        if key not in fnames:
            raise ValueError(f"guess for {key}, which is not an unknown ({', '.join(fnames)})")
        z0[fnames.index(key)] = val
    for key in ("alpha", "beta", "theta", "phi"):  # a guess of -544 deg means -184 deg
        if nm[key] in fnames:
            j = fnames.index(nm[key])
            z0[j] = wrap_angle(float(z0[j]))
    skip = {si(nm["theta"]), si(nm["phi"])}
    rows = [i for i in range(model.n_states) if i not in skip]
    flags = (0 if pull or roll else KIN_RATES) | (KIN_GAMMA if gamma is not None else 0)
    flags |= (KIN_COORD if coordinated else 0) | (KIN_ROLL_STAB if roll and roll_axis == "stability" else 0)
    kin = [flags] + [si(nm[k]) for k in ("alpha", "beta", "p", "q", "r", "theta", "phi", "V")]
    dem = [gamma or 0.0, turn_rate, 1.0 if g is None else g, roll_rate or 0.0]
    prob = TrimProblem(x0, p0, fx, fp, rows, lo, hi, kin, dem, tuple(fnames))
    return _wrap_result(solve_trim(model.rhs, prob, z0, tol=tol), model, nm)


def default_unknowns(model, speed_demanded: bool, turning: bool, coordinated: bool = False,
                     roll_axis: str = "body", rolling: bool = False) -> list[str]:
    """The unknowns of a trim when none are given: alpha (or V when alpha is demanded), theta,
    beta (phi instead in a turn with beta held, both in a coordinated turn; in a roll: beta, q, r
    and p about the stability axis, no theta), the other states (actuators), and every parameter
    of group 'control'."""
    free = ["alpha" if speed_demanded else "V"]
    if rolling:
        free += ["beta"] + (["p"] if roll_axis == "stability" else []) + ["q", "r"]
    else:
        free += ["theta"] + (["phi", "beta"] if coordinated else ["phi"] if turning else ["beta"])
    free += [q.name for q in model.states if q.name not in DEFAULT_NAMES]
    free += [q.name for q in model.parameters if q.group == "control"]
    return free


def _gravity(model, p0) -> float | None:
    """g [model length / s^2] from the parameter ``g`` or a tabulated description (None if neither)."""
    if "g" in model.param_names:
        return float(p0[model.param_index("g")])
    tab = (getattr(model, "extras", None) or {}).get("tabulated")
    return float(tab.description.g) if tab is not None else None
