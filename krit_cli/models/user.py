"""User model files: a plain Python file compiled with numba into a :class:`Model`.

Contract (see README, "User models"):

* ``STATES`` and ``PARAMETERS``: lists of names, or of dicts
  ``{name, unit, description, default}``; ``unit`` is the *internal* unit ('rad',
  'rad/s', 'm/s', '-', ...), ``default`` is in the *interface* unit (degrees for 'rad').
* ``def rhs(x, p, out)``: writes dx/dt into ``out`` (internal units), numba nopython subset.
* optional ``def jac(x, p, J)``: the state Jacobian df/dx into ``J`` (n x n).
* optional ``NAME``, ``DESCRIPTION`` strings.

The functions are compiled with ``njit(RHS_SIG / JAC_SIG, cache=True)``.
"""

from __future__ import annotations

import hashlib
import importlib.util
import re
import sys
from pathlib import Path

import numpy as np

from .base import Model, Quantity, to_internal


class UserModelError(Exception):
    """A user model file that cannot be used (exit status 2); ``messages`` lines."""

    def __init__(self, messages):
        self.messages = [messages] if isinstance(messages, str) else list(messages)
        super().__init__("\n".join(self.messages))


_CACHE: dict[tuple[str, float], Model] = {}


def _quantities(raw, what: str, file: str) -> tuple[Quantity, ...]:
    if not isinstance(raw, (list, tuple)) or not raw:
        raise UserModelError(f"{file}: {what} must be a non-empty list of names or of dicts")
    out = []
    seen = set()
    for i, item in enumerate(raw):
        if isinstance(item, str):
            q = Quantity(item)
        elif isinstance(item, dict):
            unknown = set(item) - {"name", "unit", "description", "default"}
            if unknown:
                raise UserModelError(f"{file}: {what}[{i}]: unknown keys {sorted(unknown)} (allowed: name, unit, description, default)")
            if not isinstance(item.get("name"), str):
                raise UserModelError(f"{file}: {what}[{i}]: needs a string 'name'")
            unit = item.get("unit", "-")
            if not isinstance(unit, str):
                raise UserModelError(f"{file}: {what}[{i}] ('{item['name']}'): 'unit' must be a string")
            default = item.get("default", 0.0)
            try:
                default = float(default)
            except (TypeError, ValueError):
                raise UserModelError(f"{file}: {what}[{i}] ('{item['name']}'): 'default' must be a number") from None
            q = Quantity(item["name"], unit, str(item.get("description", "")), to_internal(default, unit))
        else:
            raise UserModelError(f"{file}: {what}[{i}]: expected a name or a dict, found {type(item).__name__}")
        if not q.name.isidentifier():
            raise UserModelError(f"{file}: {what}[{i}]: name '{q.name}' is not an identifier")
        if q.name in seen:
            raise UserModelError(f"{file}: {what}: duplicate name '{q.name}'")
        seen.add(q.name)
        out.append(q)
    return tuple(out)


_ANSI = re.compile(r"\x1b\[[0-9;]*m")


def _first_numba_line(exc: Exception, file: str) -> str:
    """The informative first line of a numba compile error, with the source line if given."""
    lines = [ln.strip() for ln in _ANSI.sub("", str(exc)).splitlines() if ln.strip()]
    useful = [ln for ln in lines if not ln.startswith(("Failed in", "During:"))]
    if not useful:
        return lines[0] if lines else type(exc).__name__
    head = useful[0]
    if head.endswith("found for signature:"):
        sig = next((ln for ln in useful if ln.startswith(">>>")), "")
        head = f"{head} {sig.lstrip('> ')}".strip()
    name = Path(file).name
    m = re.search(r'File "([^"]*)", line (\d+)', _ANSI.sub("", str(exc)))
    if m and Path(m.group(1)).name == name:
        head += f" (line {m.group(2)})"
    return head


def load_user_model(path) -> Model:
    """Import and compile the user model file ``path``. Raises :class:`UserModelError`."""
    path = Path(path).resolve()
    file = str(path)
    if not path.is_file():
        raise UserModelError(f"{file}: no such model file")
    key = (file, path.stat().st_mtime)
    if key in _CACHE:
        return _CACHE[key]
    module_name = "krit_user_model_" + hashlib.sha1(file.encode()).hexdigest()[:12]
    spec = importlib.util.spec_from_file_location(module_name, file)
    if spec is None or spec.loader is None:
        raise UserModelError(f"{file}: cannot be imported as a Python file")
    module = importlib.util.module_from_spec(spec)
    sys.modules[module_name] = module
    try:
        spec.loader.exec_module(module)
    except SyntaxError as exc:
        raise UserModelError(f"{file}:{exc.lineno}:{exc.offset or 0}: syntax error in model file: {exc.msg}") from None
    except Exception as exc:  # the user's module raised while importing
        raise UserModelError(f"{file}: importing the model file failed: {type(exc).__name__}: {exc}") from None
    missing = [n for n in ("STATES", "PARAMETERS", "rhs") if not hasattr(module, n)]
    if missing:
        raise UserModelError(f"{file}: missing {', '.join(missing)} (a model file defines STATES, PARAMETERS and rhs)")
    states = _quantities(module.STATES, "STATES", file)
    params = _quantities(module.PARAMETERS, "PARAMETERS", file)
    clash = {q.name for q in states} & {q.name for q in params}
    if clash:
        raise UserModelError(f"{file}: names used both as state and parameter: {', '.join(sorted(clash))}")
    from numba import njit

    from ..numerics.core.signatures import JAC_SIG, RHS_SIG

    def compile_one(name, sig):
        fn = getattr(module, name)
        if not callable(fn):
            raise UserModelError(f"{file}: '{name}' must be a function")
        py = getattr(fn, "py_func", fn)
        try:
            return njit(sig, cache=True)(py)
        except Exception as exc:
            raise UserModelError(f"{file}: numba cannot compile '{name}': {_first_numba_line(exc, file)}") from None

    rhs = compile_one("rhs", RHS_SIG)
    jac = compile_one("jac", JAC_SIG) if getattr(module, "jac", None) is not None else None
    model = Model(
        name=str(getattr(module, "NAME", path.stem)),
        description=str(getattr(module, "DESCRIPTION", f"user model {path.name}")),
        states=states,
        parameters=params,
        rhs=rhs,
        jac=jac,
        source=file,
    )
    x = np.array([q.default for q in states])
    p = np.array([q.default for q in params])
    try:
        model.evaluate(x, p)
        if jac is not None:
            model.jacobian(x, p)
    except Exception as exc:
        raise UserModelError(f"{file}: calling rhs/jac at the defaults failed: {type(exc).__name__}: {exc}") from None
    _CACHE[key] = model
    return model
