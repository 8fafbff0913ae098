"""Control interconnection laws by continuation (Goman & Khramtsovsky 1998, section 4, eq. 4.1):
states and controls are equivalent in the equilibrium equations F(x, delta) = 0, so some states
can be demanded (alpha_dem, beta_dem, p_dem) and as many controls taken as unknowns instead.

:func:`swapped_system` builds the right-hand side of the re-partitioned system
G(y, pe) = F(x, p) with the unknowns y = (x[unknown states], p[unknown parameters]) and the
parameter vector pe = (p, x[demanded states]): a model rhs of the usual signature, so the
pseudo-arclength continuation of :mod:`krit_cli.numerics.equilibria.kernel` continues
it in a demanded state (index n_params + j of pe). Its folds (LP) are demands that cannot be
held beyond; the stability of the demanded equilibrium is that of df/dx of the original
model, evaluated at the reconstructed (x, p). The wrapper is generated source compiled by numba
(``RHS_SIG``) with the model rhs as a compile-time constant. No I/O.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..core.signatures import RHS_SIG


def swapped_system(rhs, n_states, n_params, demanded, unknown_states, unknown_params):
    """numba rhs g(y, pe, out) of the re-partitioned system (see module doc).

    ``demanded``: state indices whose values are pe[n_params + j]; ``unknown_states`` then
    ``unknown_params``: the order of y. Needs len(unknown_states) + len(unknown_params) == n_states.
    """
    if len(unknown_states) + len(unknown_params) != n_states:
        raise ValueError("as many unknowns as equations are needed")
    if sorted(list(demanded) + list(unknown_states)) != list(range(n_states)):
        raise ValueError("every state must be demanded or unknown, once")
    lines = ["def g(y, pe, out):",
             f"    x = np.empty({n_states})",
             f"    p = pe[:{n_params}].copy()"]
    for j, i in enumerate(demanded):
        lines.append(f"    x[{int(i)}] = pe[{n_params + j}]")
    for j, i in enumerate(unknown_states):
        lines.append(f"    x[{int(i)}] = y[{j}]")
    for j, k in enumerate(unknown_params):
        lines.append(f"    p[{int(k)}] = y[{len(unknown_states) + j}]")
    lines.append("    model_rhs(x, p, out)")
    scope = {"np": np, "model_rhs": rhs}
    exec(compile("\n".join(lines) + "\n", "<krit interconnection>", "exec"), scope)  # generated from indices only
    return njit(RHS_SIG)(scope["g"])


def unpack(y, pe, n_states, n_params, demanded, unknown_states, unknown_params):
    """(x, p) of the original model from a point of the re-partitioned system."""
    x = np.empty(n_states)
    p = np.array(pe[:n_params], dtype=float)
    for j, i in enumerate(demanded):
        x[i] = pe[n_params + j]
    for j, i in enumerate(unknown_states):
        x[i] = y[j]
    for j, k in enumerate(unknown_params):
        p[k] = y[len(unknown_states) + j]
    return x, p
