"""Runners: one module per study kind, registered with :func:`register_runner`.

``run(loaded, progress) -> result``: ``loaded`` is a :class:`krit_cli.schema.LoadedStudy`
(study + model), ``progress(stage, done, total)`` a callback; runners never write files.
Modules of this package are discovered automatically.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

from ..kinds import KindRegistry

Progress = Callable[[str, int, int], None]


@dataclass(kw_only=True)
class StudyResult:
    """What every runner's result carries besides its own data: ``failures`` (numerical
    failures: the CLI exits 1 after writing the report), ``warnings`` and ``timings`` [s]."""

    warnings: list[str] = field(default_factory=list)
    failures: list[str] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return not self.failures

def nonfinite_note(model, x, p) -> str:
    """`` (NONFINITE: ...)`` when rhs or the Jacobian is NaN/inf at (x, p), else ``""``.

    A Newton solve that stops on non-finite values reports the last finite residual (which
    may be 0); this says why it stopped instead.
    """
    import numpy as np

    try:
        f = model.evaluate(x, p)
        J = model.jacobian(x, p)
    except Exception as exc:  # noqa: BLE001 - a built-in model raising: say so
        return f" (NONFINITE: the model raised {type(exc).__name__}: {exc})"
    bad = [what for what, a in (("rhs", f), ("Jacobian", J)) if not np.all(np.isfinite(a))]
    if not np.all(np.isfinite(x)):
        bad.insert(0, "state")
    return f" (NONFINITE: the model's {' and '.join(bad)} has NaN/inf values there)" if bad else ""


_RUNNERS = KindRegistry(__name__, "runner for kind '{kind}' registered twice",
                        "no runner for study kind '{kind}' (known: {known})")
register_runner = _RUNNERS.register


def get_runner(kind: str) -> Callable:
    return _RUNNERS.get(kind)


def no_progress(stage: str, done: int, total: int) -> None:
    """Progress callback that does nothing."""
