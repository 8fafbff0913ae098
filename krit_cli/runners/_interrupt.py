"""Interrupts between chunks (issue 14, item 7): SIGINT / SIGTERM during a runner set a flag.

While :func:`deferred` is active (the CLI wraps the runner in it), the first SIGINT or SIGTERM
does not raise: it records the signal, and every runner checks :func:`requested` between its
chunks (a branch, an orbit family, a simulation case, a time window, a row, a curve, a basin
tile), stops there and returns what is complete with ``result.interrupted`` set to the signal's
name. The CLI then writes that report marked as interrupted and exits 130 / 143. A second
signal raises at once (KeyboardInterrupt: nothing new is written), the escape hatch of a stage
that would not stop.
"""

from __future__ import annotations

import contextlib
import signal
import threading
import time

_NAMES = {signal.SIGINT: "SIGINT", signal.SIGTERM: "SIGTERM"}
_state = {"active": False, "signum": None, "t": None}


class Interrupted(KeyboardInterrupt):
    """Raised by a progress callback (:func:`checkpoint`) to leave a numerics loop between two
    chunks; the runner that called the loop catches it and keeps what is complete."""


class Escalated(KeyboardInterrupt):
    """A second signal while the first one was being honoured: stop at once."""

    def __init__(self, signum: int):
        super().__init__(_NAMES.get(signum, str(signum)))
        self.signum = signum


def requested() -> str | None:
    """The name of the signal received during :func:`deferred` (``"SIGINT"``/``"SIGTERM"``), else None."""
    s = _state["signum"]
    return None if s is None else _NAMES.get(s, str(s))


def stop(result) -> bool:
    """True (and ``result.interrupted`` set) when a signal asked the runner to stop."""
    name = requested()
    if name is not None and result is not None:
        result.interrupted = name
    return name is not None


def checkpoint(progress):
    """``progress`` that also raises :class:`Interrupted` between chunks once a signal came."""

    def call(stage, done, total):
        if _state["signum"] is not None:
            raise Interrupted(requested())
        progress(stage, done, total)

    return call


def _handler(signum, frame):
    if _state["signum"] is not None:
        raise Escalated(signum)
    _state["signum"] = signum
    _state["t"] = time.perf_counter()


def seconds_since() -> float | None:
    """Seconds since the recorded signal (None without one): the latency of a stop."""
    return None if _state["t"] is None else time.perf_counter() - _state["t"]


@contextlib.contextmanager
def deferred():
    """Within this block the first SIGINT/SIGTERM only sets the flag (main thread only; in any
    other thread the block does nothing and signals keep their handlers)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _state["signum"] = _state["t"] = None
    previous = {s: signal.signal(s, _handler) for s in _NAMES}
    _state["active"] = True
    try:
        yield
    finally:
        _state["active"] = False
        _state["last"] = requested()
        _state["signum"] = None  # outside the block no runner is asked to stop
        for s, h in previous.items():
            signal.signal(s, h)


def last() -> str | None:
    """The signal recorded by the last :func:`deferred` block (None if none came)."""
    return _state.get("last")


