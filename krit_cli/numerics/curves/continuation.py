"""Two-parameter continuation of fold (LP) and Hopf curves of equilibria.

Python API over the numba kernels of :mod:`krit_cli.numerics.curves.kernel` (defining systems,
derivatives, corrector and codimension-2 tests are documented there; Govaerts, *Numerical
Methods for Bifurcations of Dynamical Equilibria*, SIAM 2000; Kuznetsov, *Elements of Applied
Bifurcation Theory*, 3rd ed., ch. 8 and 10).

* :func:`continue_fold_curve` -- unknowns (x, p_a, p_b); a curve point is ``(x, p_a, p_b)``.
* :func:`continue_hopf_curve` -- unknowns (x, p_a, p_b, kappa), kappa = omega^2; kappa < 0 marks
  a neutral saddle (real pair +-sqrt(-kappa)), kappa -> 0 a Bogdanov-Takens point.

The whole continuation loop runs inside one cached numba call. ``direction = +1`` starts with
d p_a / ds > 0 (with d p_b / ds > 0 if the curve is vertical in p_a).

Switching at codimension-2 points: a Hopf curve starts from a BT point of a fold curve with
``continue_hopf_curve(funcs, bt.x, bt.p, ia, ib, omega0=0.0)`` (the bordered A^2 + kappa I system
is regular at BT; ``direction`` picks the Hopf (kappa > 0) or the neutral-saddle side), and from
a ZH point with omega0 = the imaginary part of its critical pair. A Hopf curve may pass through
the same double-Hopf parameter point twice (once for each critical pair): both are reported.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

from . import common as _cc
from .kernel import curve_entry
from ..core.results import BranchStatus


class CurveSpecialKind(IntEnum):
    """Codimension-2 points on fold / Hopf curves (codes of curves_core)."""

    CP = 1  # cusp (fold curve)
    BT = 2  # Bogdanov-Takens (fold and Hopf curves)
    ZH = 3  # zero-Hopf / fold-Hopf (fold and Hopf curves)
    GH = 4  # generalised Hopf / Bautin (Hopf curve, l1 = 0)
    HH = 5  # double Hopf (Hopf curve)


FOLD_TESTS = ("cusp", "bt", "zero_hopf", "unused")
HOPF_TESTS = ("kappa", "zero_hopf", "l1", "double_hopf")

_REASONS = {
    _cc.R_NONE: "",
    _cc.R_PA: "left the range of the first parameter",
    _cc.R_PB: "left the range of the second parameter",
    _cc.R_XBOUND: "a state exceeded the state bound",
    _cc.R_NEUTRAL: "the Hopf curve turned into a neutral-saddle curve (kappa < 0)",
    _cc.R_CLOSED: "the curve closed on itself",
    _cc.R_MAXPTS: "point budget used up",
    _cc.R_SMALL: "corrector failed at the minimum step",
    _cc.R_START: "Newton on the start point did not converge (is the guess near a fold / Hopf point?)",
    _cc.R_NONFINITE: "NaN/inf in the right-hand side or Jacobian",
    _cc.R_SINGULAR: "singular bordered system (degenerate curve point)",
}


@dataclass
class CurveSettings:
    """Controls of the two-parameter continuation (internal units)."""

    ds: float = 0.01
    ds_min: float = 1e-8
    ds_max: float = 0.1
    max_points: int = 500
    newton_tol: float = 1e-10  # |G|_inf and |dz|_inf / (1 + |z|_inf)
    max_newton_iter: int = 8
    pa_min: float = -np.inf
    pa_max: float = np.inf
    pb_min: float = -np.inf
    pb_max: float = np.inf
    state_bound: float = 1e6
    step_growth: float = 1.3
    locate_tol: float = 1e-10  # on the arclength interval of a codim-2 point
    detect: bool = True  # codimension-2 detection
    compute_l1: bool = True  # l1 along Hopf curves (needed for GH)
    min_cos: float = 0.95  # reject steps turning the tangent by more than acos(min_cos)
    stop_at_neutral_saddle: bool = False

    def vector(self) -> np.ndarray:
        s = np.empty(_cc.N_SETTINGS)
        s[_cc.S_DS] = self.ds
        s[_cc.S_DSMIN] = self.ds_min
        s[_cc.S_DSMAX] = self.ds_max
        s[_cc.S_MAXPTS] = self.max_points
        s[_cc.S_TOL] = self.newton_tol
        s[_cc.S_MAXIT] = self.max_newton_iter
        s[_cc.S_PAMIN] = self.pa_min
        s[_cc.S_PAMAX] = self.pa_max
        s[_cc.S_PBMIN] = self.pb_min
        s[_cc.S_PBMAX] = self.pb_max
        s[_cc.S_XBOUND] = self.state_bound
        s[_cc.S_GROW] = self.step_growth
        s[_cc.S_LOCTOL] = self.locate_tol
        s[_cc.S_DETECT] = 1.0 if self.detect else 0.0
        s[_cc.S_L1] = 1.0 if self.compute_l1 else 0.0
        s[_cc.S_MINCOS] = self.min_cos
        s[_cc.S_STOPNS] = 1.0 if self.stop_at_neutral_saddle else 0.0
        return s


@dataclass
class CurveSpecialPoint:
    """A codimension-2 point on a curve. ``point`` = (x, p_a, p_b[, kappa])."""

    kind: CurveSpecialKind
    index: int  # index of the curve point just before it
    point: np.ndarray
    test_value: float  # value of the test function at the located point
    located: bool
    eigenvalues: np.ndarray
    n_states: int
    p: np.ndarray | None = None  # full parameter vector at the point (p_a, p_b filled in)

    @property
    def x(self) -> np.ndarray:
        return self.point[: self.n_states]

    @property
    def pa(self) -> float:
        return float(self.point[self.n_states])

    @property
    def pb(self) -> float:
        return float(self.point[self.n_states + 1])

    @property
    def kappa(self) -> float:
        return float(self.point[self.n_states + 2]) if self.point.shape[0] > self.n_states + 2 else np.nan


@dataclass
class Curve:
    """A fold or Hopf curve. ``points[:, :n]`` states, then p_a, p_b (and kappa for Hopf)."""

    kind: str  # "fold" or "hopf"
    ia: int
    ib: int
    n_states: int
    points: np.ndarray
    eigenvalues: np.ndarray  # (m, n) complex
    l1: np.ndarray  # (m,) first Lyapunov coefficient (NaN on fold curves / where kappa <= 0)
    tests: np.ndarray  # (m, 4) codim-2 test values, names in test_names
    test_names: tuple
    status: BranchStatus
    message: str = ""
    special: list[CurveSpecialPoint] = field(default_factory=list)
    newton_failures: int = 0
    start_index: int = 0  # index of the start point (> 0 when both directions were joined)
    p: np.ndarray | None = None  # the parameter vector the curve was computed with (other parameters fixed)

    def param_vector(self, i: int) -> np.ndarray:
        """Full parameter vector at curve point i."""
        return _params_at(self.p, self.ia, self.ib, self.pa[i], self.pb[i])

    @property
    def n_points(self) -> int:
        return self.points.shape[0]

    @property
    def x(self) -> np.ndarray:
        return self.points[:, : self.n_states]

    @property
    def pa(self) -> np.ndarray:
        return self.points[:, self.n_states]

    @property
    def pb(self) -> np.ndarray:
        return self.points[:, self.n_states + 1]

    @property
    def kappa(self) -> np.ndarray:
        if self.kind != "hopf":
            return np.full(self.n_points, np.nan)
        return self.points[:, self.n_states + 2]

    @property
    def omega(self) -> np.ndarray:
        """sqrt(kappa) where kappa > 0 (Hopf), NaN elsewhere."""
        k = self.kappa
        return np.where(k > 0, np.sqrt(np.abs(k)), np.nan)

    @property
    def neutral_saddle(self) -> np.ndarray:
        """True where the Hopf-curve point is a neutral saddle (kappa < 0)."""
        return self.kappa < 0


def _params_at(p, ia, ib, pa, pb):
    q = np.array(p, dtype=np.float64, copy=True)
    q[ia] = pa
    q[ib] = pb
    return q


def _run(kind, funcs, z0, p, ia, ib, settings, direction):
    n = z0.shape[0] - (2 if kind == _cc.KIND_FOLD else 3)
    m = max(int(settings.max_points), 1)
    N = z0.shape[0]
    pts = np.zeros((m, N))
    eig = np.zeros((m, n), dtype=np.complex128)
    l1 = np.full(m, np.nan)
    tests = np.full((m, _cc.N_TESTS), np.nan)
    sp_z = np.zeros((_cc.MAX_SPECIAL, N))
    sp_val = np.zeros(_cc.MAX_SPECIAL)
    sp_info = np.zeros((_cc.MAX_SPECIAL, 3), dtype=np.int64)
    sp_eig = np.zeros((_cc.MAX_SPECIAL, n), dtype=np.complex128)
    info = np.zeros(6, dtype=np.int64)
    curve_entry(
        kind, funcs.rhs, funcs.jac, bool(funcs.has_jac), z0, p, int(ia), int(ib), settings.vector(),
        int(direction), pts, eig, l1, tests, sp_z, sp_val, sp_info, sp_eig, info,
    )
    k = int(info[0])
    specials = [
        CurveSpecialPoint(
            kind=CurveSpecialKind(int(sp_info[i, 0])),
            index=int(sp_info[i, 1]),
            point=sp_z[i].copy(),
            test_value=float(sp_val[i]),
            located=bool(sp_info[i, 2]),
            eigenvalues=sp_eig[i].copy(),
            n_states=n,
            p=_params_at(p, ia, ib, sp_z[i, n], sp_z[i, n + 1]),
        )
        for i in range(int(info[2]))
    ]
    return dict(
        points=pts[:k].copy(), eigenvalues=eig[:k].copy(), l1=l1[:k].copy(), tests=tests[:k].copy(),
        status=BranchStatus(int(info[1])), reason=int(info[4]), special=specials, fails=int(info[3]),
    )


def _join(a: dict, b: dict | None):
    """Join the -direction half b (reversed, without its start point) before the +direction half a."""
    if b is None or b["points"].shape[0] == 0:
        return a, 0
    if a["points"].shape[0] == 0:
        return b, 0
    mb = b["points"].shape[0] - 1
    out = {}
    for key in ("points", "eigenvalues", "l1", "tests"):
        out[key] = np.concatenate([b[key][1:][::-1], a[key]], axis=0)
    sp = []
    for s in b["special"]:
        s.index = mb - 1 - s.index  # the point before it, in the joined order
        sp.append(s)
    sp.reverse()
    for s in a["special"]:
        s.index += mb
        sp.append(s)
    out["special"] = sp
    out["fails"] = a["fails"] + b["fails"]
    out["status"] = a["status"]
    out["reason"] = a["reason"]
    return out, mb


def _check_indices(p, ia, ib):
    """numba does not check bounds: validate the parameter indices here."""
    p = np.asarray(p)
    if p.ndim != 1 or not (0 <= ia < p.shape[0] and 0 <= ib < p.shape[0]):
        raise ValueError(f"parameter indices ({ia}, {ib}) out of range for {p.shape[0]} parameters")
    if ia == ib:
        raise ValueError("the two curve parameters must differ")


def _curve(kind, funcs, z0, p, ia, ib, settings, direction, both_directions) -> Curve:
    settings = settings or CurveSettings()
    p = np.ascontiguousarray(p, dtype=np.float64).copy()
    z0 = np.ascontiguousarray(z0, dtype=np.float64)
    _check_indices(p, ia, ib)
    if z0.ndim != 1 or z0.shape[0] < (3 if kind == _cc.KIND_FOLD else 4):
        raise ValueError("x0 must be a non-empty 1-D state vector")
    d = 1 if direction >= 0 else -1
    a = _run(kind, funcs, z0, p, ia, ib, settings, d)
    msg = _REASONS.get(a["reason"], "")
    start = 0
    if both_directions and a["status"] != BranchStatus.START_FAILED and a["status"] != BranchStatus.CLOSED:
        b = _run(kind, funcs, z0, p, ia, ib, settings, -d)
        msg_b = _REASONS.get(b["reason"], "")
        status_b = b["status"]
        a, start = _join(a, b)
        msg = f"direction {d:+d}: {msg}; direction {-d:+d}: {msg_b}"
        if not status_b.ok and a["status"].ok:
            a["status"] = status_b
    n = z0.shape[0] - (2 if kind == _cc.KIND_FOLD else 3)
    if kind == _cc.KIND_HOPF and a["points"].shape[0]:
        n_ns = int(np.count_nonzero(a["points"][:, n + 2] < 0))
        if n_ns:
            msg += f"; {n_ns} of {a['points'].shape[0]} points are neutral saddles (kappa < 0)"
    return Curve(
        kind="fold" if kind == _cc.KIND_FOLD else "hopf",
        ia=int(ia),
        ib=int(ib),
        n_states=n,
        points=a["points"],
        eigenvalues=a["eigenvalues"],
        l1=a["l1"],
        tests=a["tests"],
        test_names=FOLD_TESTS if kind == _cc.KIND_FOLD else HOPF_TESTS,
        status=a["status"],
        message=msg,
        special=a["special"],
        newton_failures=a["fails"],
        start_index=start,
        p=p,
    )


def continue_fold_curve(funcs, x0, p, ia: int, ib: int, settings: CurveSettings | None = None, *,
                        direction: int = 1, both_directions: bool = False) -> Curve:
    """Fold curve in (p[ia], p[ib]) from a guess (x0, p) near a fold point (minimally augmented system)."""
    x0 = np.asarray(x0, dtype=np.float64)
    p = np.asarray(p, dtype=np.float64)
    _check_indices(p, ia, ib)
    z0 = np.concatenate([x0, [p[ia], p[ib]]])
    return _curve(_cc.KIND_FOLD, funcs, z0, p, ia, ib, settings, direction, both_directions)


def continue_hopf_curve(funcs, x0, p, ia: int, ib: int, omega0: float, settings: CurveSettings | None = None, *,
                        direction: int = 1, both_directions: bool = False) -> Curve:
    """Hopf curve in (p[ia], p[ib]) from a guess (x0, p, omega0) near a Hopf point (bordered A^2 + kappa I)."""
    x0 = np.asarray(x0, dtype=np.float64)
    p = np.asarray(p, dtype=np.float64)
    _check_indices(p, ia, ib)
    z0 = np.concatenate([x0, [p[ia], p[ib], float(omega0) ** 2]])
    return _curve(_cc.KIND_HOPF, funcs, z0, p, ia, ib, settings, direction, both_directions)
