"""Python drivers: one branch with its located special points (:func:`continue_equilibrium`) and the
location of one special point (:func:`locate_special`)."""

from __future__ import annotations

import numpy as np

from ..core.results import Branch, BranchStatus, ContinuationSettings, SpecialKind, SpecialPoint
from .common import (
    NOTE_LANDED,
    NOTE_START_OUTSIDE,
    NOTE_START_SINGULAR,
    NOTE_STATE_BOUND,
    _KIND,
    branch_out,
    eq_settings,
    locate_out,
)
from .detect import first_lyapunov
from .kernel import continue_entry
from .locate import _fx, locate_entry


def _message(status: BranchStatus, note: int, m: int, pmin: float, pmax: float, fails: int, ds_min: float) -> str:
    if status == BranchStatus.START_FAILED:
        if note == NOTE_START_SINGULAR:
            return "start point converged but its tangent is undefined (singular augmented Jacobian)"
        return "Newton did not converge at the start point"
    if status == BranchStatus.RANGE:
        if note == NOTE_STATE_BOUND:
            return f"state left the bound after {m} points"
        if note == NOTE_START_OUTSIDE:
            return "start point outside the parameter window"
        if note == NOTE_LANDED:
            return f"reached the parameter window end after {m} points"
        return f"crossed the parameter window end after {m} points (landing on the end value failed)"
    if status == BranchStatus.MAX_POINTS:
        return f"point budget of {m} used up"
    if status == BranchStatus.CLOSED:
        return f"branch closed on itself after {m} points"
    if status == BranchStatus.STEP_TOO_SMALL:
        return f"corrector failed with step below ds_min = {ds_min:g} after {m} points ({fails} failures)"
    if status == BranchStatus.NONFINITE:
        return f"non-finite right-hand side after {m} points"
    return ""


def locate_special(funcs, kind: int, ua, ub, p, param_index, settings: ContinuationSettings, *,
                   branch_id: int = 0, index: int = 0) -> SpecialPoint:
    """Locate one special point of ``kind`` (1 LP, 2 BP, 3 HB) between branch points ua, ub."""
    ua = np.ascontiguousarray(ua, dtype=np.float64)
    ub = np.ascontiguousarray(ub, dtype=np.float64)
    pp = np.ascontiguousarray(p, dtype=np.float64)
    n = ua.shape[0] - 1
    out = locate_out(n)
    locate_entry(funcs.rhs, funcs.jac, bool(funcs.has_jac), int(param_index), pp, int(kind), ua, ub,
                 eq_settings(settings), out)
    out_u, out_t, out_q, info = out
    kf = _KIND[int(info[4])] if int(info[4]) in _KIND else _KIND[int(kind)]
    x = out_u[:n].copy()
    pl = pp.copy()
    pl[param_index] = out_u[n]
    A = _fx(funcs, x, pl)
    ev = np.linalg.eigvals(A).astype(np.complex128)
    sp = SpecialPoint(
        kind=kf, branch_id=branch_id, index=index, x=x, param=float(out_u[n]), residual=float(info[2]),
        test_value=float(info[1]), located=bool(info[0]), eigenvalues=ev, tangent=out_t.copy(),
    )
    sp.extra = {"secant_iterations": int(info[5]), "newton_iterations": int(info[6]),
                "secant_param": float(info[7]), "extended_newton_converged": bool(info[8])}
    if kf == SpecialKind.HB:
        omega = float(info[3])
        q = out_q.copy()
        wl, Vl = np.linalg.eig(A.T)
        j = int(np.argmin(np.abs(wl + 1j * omega)))
        padj = Vl[:, j].astype(np.complex128)
        sp.omega = omega
        sp.eigvec = q / np.linalg.norm(q)
        sp.l1 = first_lyapunov(funcs, x, pl, omega, q, padj)
    return sp


def continue_equilibrium(funcs, x0, p, param_index, settings: ContinuationSettings, *, branch_id=0,
                         tangent=None, param_name="") -> Branch:
    """Continue the equilibrium branch through (x0, p[param_index]) in the parameter ``param_index``.

    Without ``tangent`` the start is corrected by Newton at fixed parameter and the branch
    leaves in the direction ``settings.direction`` of the parameter; with ``tangent`` ((n+1,)
    direction in (x, lambda)) the start is corrected by the Moore-Penrose corrector and the
    branch follows that direction (a start whose bordered matrix [DH; t^T] is singular, e.g.
    exactly on a branch point, is moved ds along ``tangent`` and retried). Special points are
    located after the loop. Extra attributes on the returned Branch: ``tangents`` (m, n+1) and
    ``test_values`` (m, 3) = (LP, BP, HB) test functions at each point.
    """
    x0 = np.ascontiguousarray(x0, dtype=np.float64)
    pp = np.ascontiguousarray(p, dtype=np.float64)
    n = x0.shape[0]
    N = n + 1
    cap = int(settings.max_points) + 2
    out = branch_out(cap, n)
    pts, tans, eig, stab, tests, events = out
    t0 = np.zeros(N) if tangent is None else np.ascontiguousarray(tangent, dtype=np.float64)
    m, n_ev, status, fails, note = continue_entry(
        funcs.rhs, funcs.jac, bool(funcs.has_jac), int(param_index), pp, x0, t0, eq_settings(settings), out,
    )
    if status == BranchStatus.START_FAILED and note == NOTE_START_SINGULAR and tangent is not None:
        # e.g. started exactly on a branch point: [DH; t^T] is singular there; start ds further on
        t_unit = t0 / np.linalg.norm(t0)
        u1 = np.concatenate([x0, [pp[param_index]]]) + settings.ds * t_unit
        p1 = pp.copy()
        p1[param_index] = u1[n]
        br = continue_equilibrium(funcs, u1[:n], p1, param_index, settings, branch_id=branch_id,
                                  tangent=t_unit, param_name=param_name)
        br.message = (br.message + "; " if br.message else "") + "started ds along the tangent (singular start point)"
        return br
    status = BranchStatus(int(status))
    br = Branch(
        id=branch_id, param_name=param_name, points=pts[:m].copy(), eigenvalues=eig[:m].copy(),
        stability=stab[:m].copy(), status=status,
        message=_message(status, note, m, settings.param_min, settings.param_max, fails, settings.ds_min),
        newton_failures=int(fails),
    )
    br.tangents = tans[:m].copy()  # extra attribute: unit tangents (n+1) at each point
    br.test_values = tests[:m].copy()  # extra attribute: (LP, BP, HB) test functions
    for e in range(n_ev):
        kind, a = int(events[e, 0]), int(events[e, 1])
        sp = locate_special(funcs, kind, pts[a], pts[a + 1], pp, param_index, settings,
                            branch_id=branch_id, index=a)
        br.special.append(sp)
    br.special.sort(key=lambda s: (s.index, s.param))
    return br
