"""Run-time guard of a user model: an ``rhs`` / ``jac`` that raises part way becomes NaN.

:func:`guard` wraps a compiled user function in a compiled ``try/except``: when the
user's function raises (e.g. ``ValueError`` for a parameter out of its range), the output
is filled with NaN, so the solver stops that branch or trajectory as non-finite and
everything computed before is kept; the first state and parameters at which it raised are
recorded in a small buffer (written through a raw pointer, so it works inside numba's
parallel ensembles, where calling back into Python could deadlock).

:func:`model_failures` turns the record into report lines (re-running the plain Python
function at the recorded point to get the exception's type and message).
"""

from __future__ import annotations

import numpy as np
from numba import carray, njit, types
from numba.extending import intrinsic

from ..numerics.core.signatures import JAC_SIG, RHS_SIG


@intrinsic
def _f64_pointer(typingctx, address):
    """The integer ``address`` as a float64 pointer (for ``numba.carray``)."""
    sig = types.CPointer(types.float64)(address)

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], context.get_value_type(types.CPointer(types.float64)))

    return sig, codegen


class GuardRecord:
    """``[count, x (n), p (m)]`` of the first call that raised, shared with the compiled guard."""

    def __init__(self, n: int, m: int):
        self.n, self.m = n, m
        self.buffer = np.zeros(1 + n + m)

    @property
    def count(self) -> int:
        return int(self.buffer[0])

    def point(self):
        return self.buffer[1:1 + self.n].copy(), self.buffer[1 + self.n:].copy()

    def reset(self) -> None:
        self.buffer[:] = 0.0


def guard(compiled, kind: str, n: int, m: int):
    """``(guarded_function, GuardRecord)``: ``kind`` is "rhs" or "jac"."""
    record = GuardRecord(n, m)
    address = record.buffer.ctypes.data
    size = 1 + n + m
    user = compiled

    def guarded(x, p, out):
        failed = False
        try:
            user(x, p, out)
        except Exception:  # noqa: BLE001 - numba: any exception raised by the user's code
            failed = True
        if failed:
            rec = carray(_f64_pointer(address), (size,))
            if rec[0] == 0.0:
                for i in range(n):
                    rec[1 + i] = x[i]
                for j in range(m):
                    rec[1 + n + j] = p[j]
            rec[0] += 1.0
            flat = out.reshape(out.size)
            for i in range(flat.size):
                flat[i] = np.nan

    sig = RHS_SIG if kind == "rhs" else JAC_SIG
    fn = njit(sig)(guarded)
    fn._krit_guard_record = record  # keeps the buffer alive as long as the function
    return fn, record


def model_failures(model) -> list[str]:
    """Report lines for every guarded function of ``model`` that raised during the run."""
    from .user_probe import point_text

    lines = []
    for fname, record, py in model.extras.get("guards", ()):
        if record.count == 0:
            continue
        x, p = record.point()
        shape = (model.n_states,) if fname == "rhs" else (model.n_states, model.n_states)
        try:
            py(x.copy(), p.copy(), np.full(shape, np.nan))
            why = "raised an exception"
        except Exception as exc:  # noqa: BLE001 - the user's error, reported
            why = f"raised {type(exc).__name__}: {exc}"
        lines.append(
            f"model failure: '{fname}' of {model.source} {why} {point_text(model.states, model.parameters, x, p)} "
            f"({record.count} call(s) failed; their results were treated as non-finite)"
        )
    return lines


def reset_guards(model) -> None:
    for _, record, _ in model.extras.get("guards", ()):
        record.reset()
