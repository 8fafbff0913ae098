"""Probe a user model file in a child process before krit imports and uses it.

The child imports the file, reads STATES / PARAMETERS, compiles ``rhs`` (and ``jac``) with
numba *bounds checking on* and calls them at the defaults with outputs pre-filled twice
(NaN, then a finite sentinel): an entry left unwritten differs between the two calls, a
written entry must be finite, the inputs must be left unchanged, and an index outside an
array raises IndexError instead of writing over memory. Anything that ends the child
(``sys.exit`` / ``os._exit`` at import, a crash, a hang past the timeout) is reported as
the model's problem, so krit itself never dies from it.

``probe_model_file(path) -> list[str]`` (parent side): the problems, empty when the file is
usable. The child is ``python -m krit_cli.models.user_probe FILE RESULT_JSON``.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

def _timeout() -> float:
    try:
        value = float(os.environ.get("KRIT_PROBE_TIMEOUT", "300"))
    except ValueError:
        return 300.0
    return value if value > 0 else 300.0


PROBE_TIMEOUT_S = _timeout()
_SENTINEL = 7.25e300  # a finite value no model returns by chance


def _entry(name: str, index: tuple) -> str:
    return f"{name}[{', '.join(str(int(i)) for i in index)}]"


def check_outputs(fname: str, arr_name: str, first, second, labels) -> list[str]:
    """Compare the outputs of the NaN-prefilled (``first``) and sentinel-prefilled call."""
    import numpy as np

    problems = []
    for index in np.ndindex(first.shape):
        a, b = first[index], second[index]
        label = labels(index)
        if np.isnan(a) and b == _SENTINEL:
            problems.append(f"'{fname}' does not write {_entry(arr_name, index)}{label} (entry not written)")
        elif not (np.isfinite(a) and np.isfinite(b)):
            bad = a if not np.isfinite(a) else b
            problems.append(f"'{fname}' gives {_entry(arr_name, index)}{label} = {bad} (not finite)")
        if len(problems) >= 6:
            problems.append("...")
            break
    return problems


def point_text(states, params, x, p) -> str:
    """``at x = 0.3, y = 0 and mu = 0.1`` (internal units)."""
    xs = ", ".join(f"{q.name} = {float(v):.6g}" for q, v in zip(states, x))
    ps = ", ".join(f"{q.name} = {float(v):.6g}" for q, v in zip(params, p))
    return f"at {xs}" + (f" and {ps}" if ps else "") + " (internal units)"


def _python_error_line(py_func, args, file: str) -> str:
    """Line of ``file`` at which the plain-Python function raises for ``args``, if it does."""
    import traceback

    try:
        py_func(*[a.copy() for a in args])
    except Exception as exc:  # noqa: BLE001 - any error of the user's function
        frames = [f for f in traceback.extract_tb(exc.__traceback__) if Path(f.filename).resolve() == Path(file)]
        if frames:
            return f" (line {frames[-1].lineno}: {frames[-1].line})"
    return ""


def probe_functions(module, file: str, states, params, points=None) -> list[str]:
    """Compile rhs/jac with bounds checking and probe them at the defaults and at ``points``
    [(label, x, p)] in internal units (the study's start and parameter range ends; child side).
    At the defaults every problem counts; at a study point only the unsafe ones (an index out of
    bounds, an entry not written, an input changed): a model that raises or gives NaN there is
    left to the run-time guard, which reports it as a model failure and keeps what was computed."""
    import numpy as np

    x0 = np.array([q.default for q in states], dtype=np.float64)
    p0 = np.array([q.default for q in params], dtype=np.float64)
    todo = [("", x0, p0)] + [(lab, np.asarray(x, dtype=np.float64), np.asarray(pp, dtype=np.float64))
                             for lab, x, pp in (points or [])]
    compiled: dict = {}
    problems: list[str] = []
    for label, x, pp in todo:
        if x.shape != x0.shape or pp.shape != p0.shape:
            continue
        found = _probe_point(module, file, states, params, x, pp, label, compiled)
        if label:  # a study point: only what the run-time guard cannot make safe (memory, unwritten
            # entries, changed inputs); a raise or NaN there is a reported model failure of the run
            found = [f for f in found if any(k in f for k in _UNSAFE)]
        problems += found
        if found:
            break  # one point's problems are enough to fix first
    return problems


_UNSAFE = ("indexes out of bounds", "does not write", "changes its input", "numba cannot compile")


def _probe_point(module, file: str, states, params, x0, p0, label: str, compiled: dict) -> list[str]:
    """The problems of rhs/jac at one point (x0, p0); ``compiled`` keeps the bounds-checked
    functions between points."""
    import numpy as np
    from numba import njit

    from ..numerics.core.signatures import JAC_SIG, RHS_SIG
    from .user import _first_numba_line

    n, m = len(states), len(params)
    where = point_text(states, params, x0, p0) + (f" ({label})" if label else "")
    problems: list[str] = []
    specs = [("rhs", RHS_SIG, (n,), "out", lambda i: f" (d {states[i[0]].name}/dt)")]
    if getattr(module, "jac", None) is not None:
        specs.append(("jac", JAC_SIG, (n, n), "J",
                      lambda i: f" (d f_{states[i[0]].name} / d {states[i[1]].name})"))
    for fname, sig, shape, arr_name, labels in specs:
        fn = getattr(module, fname)
        if not callable(fn):
            problems.append(f"'{fname}' must be a function")
            continue
        py = getattr(fn, "py_func", fn)
        if fname not in compiled:
            try:
                compiled[fname] = njit(sig, boundscheck=True)(py)
            except Exception as exc:  # noqa: BLE001
                compiled[fname] = None
                problems.append(f"numba cannot compile '{fname}': {_first_numba_line(exc, file)}")
                continue
        if compiled[fname] is None:
            continue
        results = []
        for fill in (np.nan, _SENTINEL):
            x, p = x0.copy(), p0.copy()
            buf = np.full(shape, fill)
            try:
                compiled[fname](x, p, buf)
            except IndexError as exc:
                line = _python_error_line(py, (x0, p0, np.full(shape, fill)), file)
                problems.append(f"'{fname}' indexes out of bounds ({exc}; x and out have {n} entries, p has {m}"
                                f"{', J is ' + str(n) + ' x ' + str(n) if fname == 'jac' else ''}){line} {where}")
                break
            except Exception as exc:  # noqa: BLE001
                line = _python_error_line(py, (x0, p0, np.full(shape, fill)), file)
                problems.append(f"'{fname}' raised {type(exc).__name__}: {exc}{line} {where}")
                break
            changed = [f"x[{i}]" for i in range(n) if not (x[i] == x0[i] or (np.isnan(x[i]) and np.isnan(x0[i])))]
            changed += [f"p[{j}]" for j in range(m) if not (p[j] == p0[j] or (np.isnan(p[j]) and np.isnan(p0[j])))]
            if changed:
                problems.append(f"'{fname}' changes its input {', '.join(changed)} (it must only write {arr_name})")
                break
            results.append(buf)
        else:
            found = check_outputs(fname, arr_name, results[0], results[1], labels)
            problems += [f"{line} {where}" if line != "..." else line for line in found]
    return problems


# ------------------------------------------------------------------------------------------- child


def _child(file: str, result_path: str, points_path: str | None = None) -> int:
    def report(payload: dict) -> None:
        with open(result_path, "w") as fh:
            json.dump(payload, fh)

    def stage(name: str) -> None:
        with open(result_path + ".stage", "w") as fh:
            fh.write(name)

    import importlib.util

    stage("import")
    spec = importlib.util.spec_from_file_location("krit_user_model_probe", file)
    if spec is None or spec.loader is None:
        report({"problems": [f"{file}: cannot be imported as a Python file"]})
        return 0
    module = importlib.util.module_from_spec(spec)
    sys.modules["krit_user_model_probe"] = module
    try:
        spec.loader.exec_module(module)
    except SyntaxError:
        report({"problems": []})  # the parent reports it with its line and column
        return 0
    except SystemExit as exc:
        report({"problems": [f"{file}: the model file called sys.exit({exc.code!r}) while being imported"]})
        return 0
    except KeyboardInterrupt:
        report({"problems": [f"{file}: the model file raised KeyboardInterrupt while being imported"]})
        return 0
    except BaseException as exc:  # noqa: BLE001 - whatever the user's module raises
        report({"problems": [f"{file}: importing the model file failed: {type(exc).__name__}: {exc}"]})
        return 0
    from .user import UserModelError, _quantities

    stage("reading STATES and PARAMETERS")
    missing = [name for name in ("STATES", "PARAMETERS", "rhs") if not hasattr(module, name)]
    if missing:
        report({"problems": []})  # the parent reports the missing names with its own message
        return 0
    try:
        states = _quantities(module.STATES, "STATES", file)
        params = _quantities(module.PARAMETERS, "PARAMETERS", file)
    except UserModelError:
        report({"problems": []})  # reported again, in the same words, by the parent
        return 0
    points = []
    if points_path:
        with open(points_path) as fh:
            points = json.load(fh)
    stage("compiling and calling rhs/jac at the defaults" + (" and the study's points" if points else ""))
    try:
        problems = probe_functions(module, file, states, params, points)
    except SystemExit as exc:
        problems = [f"the model called sys.exit({exc.code!r}) while being probed"]
    report({"problems": [f"{file}: {line}" for line in problems]})
    return 0


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    return _child(argv[0], argv[1], argv[2] if len(argv) > 2 else None)


# ------------------------------------------------------------------------------------------ parent


def _signal_name(rc: int) -> str:
    try:
        return signal.Signals(-rc).name
    except ValueError:
        return f"signal {-rc}"


def _verdict_path(file: str, points=None) -> Path | None:
    """Where a clean probe of this exact file content (and probe points) is remembered (next to
    numba's cache)."""
    import hashlib

    import numba

    from .. import __version__

    try:
        data = Path(file).read_bytes()
    except OSError:
        return None
    extra = json.dumps(points or [], sort_keys=True)
    key = hashlib.sha256(data + f"|{__version__}|{sys.version}|{numba.__version__}|{extra}".encode()).hexdigest()[:20]
    return Path(file).parent / "__pycache__" / f"{Path(file).stem}.krit-probe-{key}.ok"


def probe_model_file(path, points=None) -> list[str]:
    """Run the probe child on ``path``; the problems found (each starts with the file).

    ``points``: [(label, x, p)] in internal units probed after the defaults (see
    :func:`probe_study`). A clean verdict is remembered per file content and points (and krit /
    Python / numba version), so an unchanged model is probed once, not on every run.
    """
    file = str(Path(path).resolve())
    points = [(str(lab), [float(v) for v in x], [float(v) for v in p]) for lab, x, p in (points or [])]
    verdict = _verdict_path(file, points)
    if verdict is not None and verdict.is_file():
        return []
    problems = _probe_in_child(file, points)
    if not problems and verdict is not None:
        try:
            verdict.parent.mkdir(exist_ok=True)
            verdict.write_text("probed clean\n")
        except OSError:
            pass
    return problems


def _probe_in_child(file: str, points=None) -> list[str]:
    root = str(Path(__file__).resolve().parents[2])
    env = dict(os.environ)
    env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    with tempfile.TemporaryDirectory(prefix="krit-probe-") as tmp:
        result = os.path.join(tmp, "result.json")
        cmd = [sys.executable, "-c", "import sys; from krit_cli.models.user_probe import main; sys.exit(main())",
               file, result]
        if points:
            with open(os.path.join(tmp, "points.json"), "w") as fh:
                json.dump(points, fh)
            cmd.append(os.path.join(tmp, "points.json"))
        try:
            proc = subprocess.run(cmd, cwd=str(Path(file).parent), env=env, stdin=subprocess.DEVNULL,
                                  capture_output=True, text=True, errors="replace", timeout=PROBE_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            return [f"{file}: probing the model file did not finish within {PROBE_TIMEOUT_S:g} s "
                    f"(stage: {_read(result + '.stage') or 'start'}; an endless loop in the module or in rhs/jac?)"]
        payload = _read(result)
        if payload:
            try:
                return list(json.loads(payload)["problems"])
            except (ValueError, KeyError, TypeError):
                pass
        stage = _read(result + ".stage") or "start"
        how = f"killed by {_signal_name(proc.returncode)}" if proc.returncode < 0 else f"exit status {proc.returncode}"
        tail = [ln for ln in (proc.stderr or "").strip().splitlines() if ln.strip()][-1:]
        extra = f"; last message: {tail[0][:300]}" if tail else ""
        return [f"{file}: the model file ended the process ({how}; os._exit, a crash or an abort) during "
                f"the {stage} stage of probing{extra}"]


# ------------------------------------------------------------------------------ the study's points


def study_points(study, model) -> list[tuple[str, list, list]]:
    """Where a study will call the model first, in internal units: its start state at its
    parameters (after --set), and for a continuation both ends of the parameter range; a
    simulation's explicit start states with their parameters. [(label, x, p)]."""
    import numpy as np

    out = []
    try:
        p = model.param_vector(getattr(study, "parameters", None) or {})
    except (KeyError, ValueError):
        return out
    start = getattr(study, "start", None)
    state = getattr(start, "state", None) if start is not None else None
    x = model.state_vector(state) if state else model.state_vector(None)
    c = getattr(study, "continuation", None)
    if c is not None and getattr(c, "parameter", None) in model.param_names:
        from .base import to_internal

        k = model.param_index(c.parameter)
        unit = model.parameters[k].unit
        p1 = p.copy()
        p1[k] = to_internal(float(study.start_parameter_value(model)), unit)
        out.append(("the study's start", x, p1))
        for end, value in (("lower", c.range[0]), ("upper", c.range[1])):
            pe = p.copy()
            pe[k] = to_internal(float(value), unit)
            out.append((f"the {end} end of continuation.range, {c.parameter} = {float(value):g}", x, pe))
    else:
        out.append(("the study's start state and parameters", x, p))
    for i, case in enumerate(getattr(study, "initial_conditions", None) or []):
        if getattr(case, "state", None) is not None:
            pc = model.param_vector({**(study.parameters or {}), **(case.parameters or {})})
            out.append((f"initial_conditions[{i}]", model.state_vector(case.state), pc))
    return [(lab, np.asarray(xx, dtype=float).tolist(), np.asarray(pp, dtype=float).tolist())
            for lab, xx, pp in out if np.all(np.isfinite(xx)) and np.all(np.isfinite(pp))]


def probe_study(study, model) -> list[str]:
    """The probe problems of a user model at the study's own points (:func:`study_points`);
    empty for a built-in or tabulated model. Called by the loader after the study's checks,
    so that a model failing only at some parameter value is refused (exit 2) before any work."""
    src = getattr(model, "source", None)
    if not src or src in ("built-in", "tabulated") or not Path(src).is_file() or not Path(src).suffix == ".py":
        return []
    return probe_model_file(src, study_points(study, model))


def _read(path: str) -> str:
    try:
        with open(path) as fh:
            return fh.read()
    except OSError:
        return ""


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
