"""Many runs in one process: ``krit run a.yaml b.yaml ...`` and ``--grid key=v1,v2,...``.

Every study file and every combination of the grid values is one run; each run is loaded and
validated before any work starts (an invalid one stops the whole batch with exit status 2), is
written into its own output folder named after its grid values, and gets one row in the
batch's summary table ``runs.csv``. The start-up (imports, numba cache loading) is paid once;
with ``--jobs N`` (default: one per core) the runs are spread over N local worker processes
forked from the loaded parent, so they share its imported modules and loaded machine code.

Output layout:

* one study with a grid: ``<out or output.dir or outputs/<name>>/<k1>=<v1>_<k2>=<v2>/``,
  summary in that base folder;
* several studies: ``<out or outputs>/<name>[/<grid folder>]/``, summary in ``<out or outputs>``.

``runs.csv`` (one row per run, in the order of the command line and the grid): run, study file,
study name, one column per grid key, status (ok / failed / error), exit status, the run's one-line
summary, its failures, its output folder. Timings go to ``batch.json``, so runs.csv is the
same for the same inputs.
"""

from __future__ import annotations

import itertools
import json
import os
import re
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

EXIT_OK, EXIT_FAILURE, EXIT_INVALID = 0, 1, 2


@dataclass
class Job:
    """One run of a batch."""

    index: int
    study_file: Path
    overrides: list[str]
    values: dict[str, str]  # grid key -> value as written on the command line
    out_dir: Path | None = None
    loaded: object = None
    name: str = ""


@dataclass
class Outcome:
    """What a run produced (one row of runs.csv)."""

    index: int
    status: str  # ok | failed | error
    exit_code: int
    summary: str = ""
    failures: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    files: list[str] = field(default_factory=list)
    elapsed: float = 0.0
    special_points: dict = field(default_factory=dict)


def split_values(text: str) -> list[str]:
    """Split ``v1,v2,...`` at the commas outside brackets and quotes (``[0,1],[0,2]`` is two values)."""
    out, depth, quote, cur = [], 0, "", []
    for ch in text:
        if quote:
            cur.append(ch)
            if ch == quote:
                quote = ""
            continue
        if ch in "'\"":
            quote = ch
        elif ch in "[{(":
            depth += 1
        elif ch in "]})":
            depth -= 1
        elif ch == "," and depth == 0:
            out.append("".join(cur).strip())
            cur = []
            continue
        cur.append(ch)
    out.append("".join(cur).strip())
    return out


def parse_grid(grid: list[str]) -> list[tuple[str, list[str]]]:
    """``["a.b=1,2", "c=x,y"]`` -> ``[("a.b", ["1", "2"]), ("c", ["x", "y"])]``; ValueError when malformed."""
    axes = []
    for item in grid:
        key, sep, rest = item.partition("=")
        key = key.strip()
        if not sep or not key or not rest.strip():
            raise ValueError(f"--grid {item}: expected dotted.key=value1,value2,...")
        values = split_values(rest)
        if any(v == "" for v in values):
            raise ValueError(f"--grid {item}: empty value in the list")
        if key in (k for k, _ in axes):
            raise ValueError(f"--grid {item}: key '{key}' given twice")
        axes.append((key, values))
    return axes


_UNSAFE = re.compile(r"[^A-Za-z0-9._+=-]+")


def folder_name(values: dict[str, str]) -> str:
    """Folder of a grid combination: ``K_beta=0.2_K_omega=5`` (last key component; the full
    dotted key where two keys share their last component); unsafe characters become ``_``."""
    last = [k.rsplit(".", 1)[-1] for k in values]
    keys = [k.rsplit(".", 1)[-1] if last.count(k.rsplit(".", 1)[-1]) == 1 else k for k in values]
    name = "_".join(f"{k}={_UNSAFE.sub('_', str(v)).strip('_') or '_'}" for k, v in zip(keys, values.values()))
    return name[:200]


def plan(studies: list[Path], out: Path | None, overrides: list[str], grid: list[str]):
    """The jobs of the batch, loaded and validated, with their output folders, and the batch's
    base folder; returns ``(jobs, base, errors)`` with ``errors`` the located problems (exit 2)."""
    from .reports.atomic import OutputError, check_output_dir
    from .schema import StudyError, load_study

    try:
        axes = parse_grid(grid)
    except ValueError as exc:
        return [], None, [str(exc)]
    combos = [dict(zip([k for k, _ in axes], vals)) for vals in itertools.product(*[v for _, v in axes])] or [{}]
    jobs, errors = [], []
    for study in studies:
        for values in combos:
            ov = list(overrides) + [f"{k}={v}" for k, v in values.items()]
            job = Job(len(jobs), Path(study), ov, values)
            try:
                job.loaded = load_study(study, ov)
                job.name = job.loaded.study.name
            except StudyError as exc:
                tag = f" [{folder_name(values)}]" if values else ""
                errors += [f"{line}{tag}" for line in exc.messages]
            jobs.append(job)
    if errors:
        return jobs, None, errors
    if len(studies) == 1:
        s = jobs[0].loaded.study
        base = out if out is not None else Path(s.output.dir if s.output.dir else Path("outputs") / s.name)
        for j in jobs:
            j.out_dir = base / folder_name(j.values)
    else:
        base = out if out is not None else Path("outputs")
        for j in jobs:
            j.out_dir = base / j.name / folder_name(j.values) if j.values else base / j.name
    seen = {}
    for j in jobs:
        key = str(j.out_dir.resolve())
        if key in seen:
            errors.append(f"{j.study_file}: runs {seen[key] + 1} and {j.index + 1} would both write {j.out_dir} "
                          f"(two studies with the same name: give them different names)")
        seen[key] = j.index
        try:
            check_output_dir(j.out_dir)
        except OutputError as exc:
            errors.append(str(exc))
    if base.exists() and not base.is_dir():
        errors.append(f"{base}: exists and is not a directory")
    return jobs, base, errors


_JOBS: list[Job] = []  # the planned jobs, inherited by forked workers


def execute(index: int) -> Outcome:
    """Compute and write one job (in the parent or in a forked worker); never raises."""
    from .reports import get_report
    from .reports.atomic import staged_directory
    from .runners import get_runner

    job = _JOBS[index]
    t0 = time.perf_counter()
    try:
        loaded = job.loaded
        if loaded is None:  # a spawned worker: load again
            from .schema import load_study

            loaded = load_study(job.study_file, job.overrides)
        s = loaded.study
        result = get_runner(s.kind)(loaded, lambda *a: None)
        meta = {
            "study_file": str(job.study_file),
            "output_dir": str(job.out_dir.resolve()),
            "command_line": sys.argv[:],
            "overrides": job.overrides,
            "batch_run": job.index + 1,
            "created_utc": time.strftime("%Y-%m-%dT%H:%M:%S+00:00", time.gmtime()),
            "timings": {},
        }
        with staged_directory(job.out_dir) as stage:
            files = get_report(s.kind)(result, stage, meta)
        try:
            man = json.loads((job.out_dir / "manifest.json").read_text(encoding="utf-8"))
        except (OSError, ValueError):
            man = {}
        failed = bool(result.failures)
        return Outcome(index, "failed" if failed else "ok", EXIT_FAILURE if failed else EXIT_OK, result.summary(),
                       list(result.failures), list(result.warnings), list(files), time.perf_counter() - t0,
                       man.get("special_points") or {})
    except Exception as exc:  # a bug in one run: the others go on, the batch fails
        if os.environ.get("KRIT_DEBUG"):
            raise
        return Outcome(index, "error", EXIT_FAILURE, "", [f"internal error: {type(exc).__name__}: {exc}"],
                       elapsed=time.perf_counter() - t0)


def _prefetch() -> None:
    """Import what every run needs once in the parent, so that forked workers inherit it."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: F401
    from matplotlib.figure import Figure  # noqa: F401

    from .reports import get_report
    from .reports.provenance import krit_source, package_versions
    from .runners import get_runner

    krit_source()
    package_versions()
    for kind in {j.loaded.study.kind for j in _JOBS}:
        get_runner(kind)
        get_report(kind)


def run_all(n_jobs: int, done=None) -> list[Outcome]:
    """Execute every planned job, over ``n_jobs`` forked processes when n_jobs > 1."""
    outcomes: list[Outcome | None] = [None] * len(_JOBS)
    if n_jobs <= 1 or len(_JOBS) == 1:
        for i in range(len(_JOBS)):
            outcomes[i] = execute(i)
            if done:
                done(outcomes[i])
        return outcomes
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    ctx = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else mp.get_context()
    with ProcessPoolExecutor(max_workers=n_jobs, mp_context=ctx) as pool:
        chunk = max(1, len(_JOBS) // (4 * n_jobs))
        for out in pool.map(execute, range(len(_JOBS)), chunksize=chunk):
            outcomes[out.index] = out
            if done:
                done(out)
    return outcomes


def runs_table(jobs: list[Job], outcomes: list[Outcome], base: Path):
    keys = list(dict.fromkeys(k for j in jobs for k in j.values))
    header = ["run", "study_file", "study", *keys, "status", "exit_status", "summary", "failures", "output_dir"]
    rows = []
    for j, o in zip(jobs, outcomes):
        try:
            rel = os.path.relpath(j.out_dir, base)
        except ValueError:
            rel = str(j.out_dir)
        rows.append([j.index + 1, str(j.study_file), j.name, *[j.values.get(k, "") for k in keys], o.status,
                     o.exit_code, o.summary, "; ".join(o.failures), rel])
    return header, rows


def run_batch(studies, out, overrides, grid, n_jobs, quiet, json_) -> int:
    """``krit run`` with several studies or a grid; returns the exit status (0, 1 or 2)."""
    global _JOBS
    t0 = time.perf_counter()
    jobs, base, errors = plan([Path(s) for s in studies], out, overrides, grid)
    if errors:
        for line in errors:
            print(f"error: {line}", file=sys.stderr)
        print(f"krit: {len(errors)} problem(s) in the batch; nothing was run", file=sys.stderr)
        return EXIT_INVALID
    _JOBS = jobs
    n_jobs = n_jobs if n_jobs and n_jobs > 0 else (os.cpu_count() or 1)
    n_jobs = min(n_jobs, len(jobs))
    _prefetch()
    t_planned = time.perf_counter()

    def done(o: Outcome):
        j = jobs[o.index]
        tag = f"{j.name}" + (f" [{folder_name(j.values)}]" if j.values else "")
        for w in o.warnings:
            print(f"warning: {tag}: {w}", file=sys.stderr)
        for f in o.failures:
            print(f"FAILED: {tag}: {f}", file=sys.stderr)

    outcomes = run_all(n_jobs, done)
    from .reports.atomic import write_text_atomic
    from .reports.common import csv_text

    base.mkdir(parents=True, exist_ok=True)
    header, rows = runs_table(jobs, outcomes, base)
    write_text_atomic(base / "runs.csv", csv_text(header, rows))
    elapsed = time.perf_counter() - t0
    n_bad = sum(o.status != "ok" for o in outcomes)
    write_text_atomic(base / "batch.json", json.dumps({
        "command_line": sys.argv[:], "runs": len(jobs), "failed": n_bad, "jobs": n_jobs,
        "timings_s": {"plan_and_load": round(t_planned - t0, 6), "total": round(elapsed, 6),
                      "runs": [round(o.elapsed, 6) for o in outcomes]},
        "summary_table": str((base / "runs.csv").resolve()),
    }, indent=2) + "\n")
    code = EXIT_FAILURE if n_bad else EXIT_OK
    if json_:
        print(json.dumps({
            "status": "failed" if n_bad else "ok", "exit_code": code, "runs": len(jobs), "failed": n_bad,
            "summary_table": str((base / "runs.csv").resolve()),
            "results": [{"study": jobs[o.index].name, "values": jobs[o.index].values, "status": o.status,
                         "exit_code": o.exit_code, "special_points": o.special_points,
                         "output_dir": str(jobs[o.index].out_dir.resolve())} for o in outcomes],
        }))
    if not quiet or n_bad:
        print(f"krit: {len(jobs)} run(s), {n_bad} failed, in {elapsed:.2f} s over {n_jobs} process(es) "
              f"-> {base / 'runs.csv'}", file=sys.stderr)
    return code
