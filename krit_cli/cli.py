"""krit command line: ``krit run | validate | schema | models``.

Exit status: 0 success; 2 invalid input (reported before any work starts); 1 a numerical
failure (everything computed is still written, the failure is stated in the report and
on stderr).
"""

from __future__ import annotations

import json
import os
import sys
import time
from datetime import datetime, timezone
from pathlib import Path
from typing import List, Optional

import typer

EXIT_OK, EXIT_FAILURE, EXIT_INVALID = 0, 1, 2

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="krit: continuation and bifurcation analysis of dynamical systems from YAML studies.",
)


def _err(text: str) -> None:
    typer.echo(text, err=True)


def _load(study: Path, overrides: list[str]):
    """Load and validate, or print the located errors and exit 2."""
    from .schema import StudyError, load_study

    try:
        return load_study(study, overrides)
    except StudyError as exc:
        for line in exc.messages:
            _err(f"error: {line}")
        _err(f"krit: {len(exc.messages)} problem(s) in {study}; nothing was run")
        raise typer.Exit(EXIT_INVALID)


def _prefetch_plotting() -> None:
    """Import matplotlib in a background thread while the study loads.

    Its import costs about 0.5 s; numba's loading of cached machine code runs in LLVM through
    ctypes with the GIL released, so the two overlap. Any problem is left to the real import.
    """
    import threading

    def work():
        try:
            from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: F401
            from matplotlib.figure import Figure  # noqa: F401
        except Exception:
            pass

    threading.Thread(target=work, name="krit-prefetch-matplotlib", daemon=True).start()


class _ProgressBar:
    """A rich progress bar on stderr driven by the runner's progress callback."""

    def __init__(self, quiet: bool):
        self.quiet = quiet
        self.progress = None
        self.task = None

    def __enter__(self):
        if not self.quiet:
            from rich.console import Console
            from rich.progress import BarColumn, Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

            self.progress = Progress(
                SpinnerColumn(), TextColumn("{task.description}"), BarColumn(), TimeElapsedColumn(),
                console=Console(stderr=True), transient=True,
            )
            self.progress.__enter__()
            self.task = self.progress.add_task("starting", total=1)
        return self

    def __call__(self, stage: str, done: int, total: int) -> None:
        if self.progress is not None:
            self.progress.update(self.task, description=stage, completed=done, total=max(total, 1))

    def __exit__(self, *exc):
        if self.progress is not None:
            self.progress.__exit__(*exc)
        return False


@app.command()
def run(
    study: Path = typer.Argument(..., help="study file (YAML)"),
    out: Optional[Path] = typer.Option(None, "--out", help="output directory (default: output.dir or outputs/<name>)"),
    set_: List[str] = typer.Option([], "--set", help="override a field: dotted.key=value (YAML scalar or list)"),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress bar, no summary"),
    resume: bool = typer.Option(False, "--resume", help="basin maps: finish an interrupted run from its finished "
                                "tiles (refused, exit 2, when the inputs changed)"),
) -> None:
    """Run a study and write CSV tables, a diagram and a manifest into the output directory."""
    t_start = time.perf_counter()
    _prefetch_plotting()
    with _ProgressBar(quiet) as bar:
        bar("loading and validating the study", 0, 1)
        loaded = _load(study, list(set_))
        t_loaded = time.perf_counter()
        from .reports import get_report
        from .reports.atomic import OutputError, check_output_dir
        from .runners import get_runner

        s = loaded.study
        out_dir = out if out is not None else Path(s.output.dir if s.output.dir else Path("outputs") / s.name)
        try:
            check_output_dir(out_dir)
        except OutputError as exc:
            _err(f"error: {exc}")
            raise typer.Exit(EXIT_INVALID)
        runner = get_runner(s.kind)
        report = get_report(s.kind)
        store = _tile_store(loaded, out_dir, resume)
        try:
            result, files, t_run = _compute_and_write(loaded, runner, report, out_dir, study, list(set_), bar,
                                                      t_start, t_loaded)
        except Exception as exc:  # a bug, not a numerical failure: the previous output is untouched
            from .reports.tiles import ResumeMismatch

            if isinstance(exc, ResumeMismatch):
                for d in exc.diffs:
                    _err(f"error: --resume: {d}")
                _err(f"krit: {s.name}: the inputs differ from those of the finished tiles in {store.root}; "
                     "not resumed (run without --resume to start afresh)")
                raise typer.Exit(EXIT_INVALID)
            if os.environ.get("KRIT_DEBUG"):
                raise
            _err(f"krit: internal error: {type(exc).__name__}: {exc} (set KRIT_DEBUG=1 for the traceback); "
                 f"nothing was written to {out_dir}")
            raise typer.Exit(EXIT_FAILURE)
    if store is not None:
        store.finish()
        if store.note:
            result.warnings.append(store.note)
        if store.loaded_tiles:
            result.warnings.append(f"resumed: {store.loaded_tiles} finished tile(s) loaded, {store.saved_tiles} "
                                   "computed")
    elapsed = time.perf_counter() - t_start
    for w in result.warnings:
        _err(f"warning: {w}")
    if result.failures:
        for f in result.failures:
            _err(f"FAILED: {f}")
        _err(f"krit: {s.name}: numerical failure(s); results so far written to {out_dir}")
        raise typer.Exit(EXIT_FAILURE)
    if not quiet:
        _summary(result, out_dir, files, elapsed, t_run - t_loaded)


def _tile_store(loaded, out_dir, resume: bool):
    """The on-disk tile store of a basin map (``loaded.tile_store``, see reports/tiles.py); with
    --resume, inputs that differ from the stored ones are refused here, before any work. SIGTERM
    then unwinds like Ctrl-C: the tiles finished so far are already on disk."""
    if loaded.study.kind != "basin":
        if resume:
            _err(f"error: --resume applies to basin studies (this study is kind '{loaded.study.kind}')")
            raise typer.Exit(EXIT_INVALID)
        return None
    import signal

    from .reports.tiles import ResumeMismatch, TileStore, staging_dir, study_inputs

    store = TileStore(staging_dir(out_dir), study_inputs(loaded), resume)
    try:
        store.check()
    except ResumeMismatch as exc:
        for d in exc.diffs:
            _err(f"error: --resume: {d}")
        _err(f"krit: {loaded.study.name}: the inputs differ from those of the finished tiles in {store.root}; "
             "not resumed (run without --resume to start afresh)")
        raise typer.Exit(EXIT_INVALID)
    loaded.tile_store = store

    def _term(signum, frame):
        raise KeyboardInterrupt(f"signal {signum}")

    try:
        signal.signal(signal.SIGTERM, _term)
    except ValueError:  # not the main thread (embedded use)
        pass
    return store


def _compute_and_write(loaded, runner, report, out_dir, study, overrides, bar, t_start, t_loaded):
    from .reports.atomic import staged_directory

    result = runner(loaded, bar)
    t_run = time.perf_counter()
    bar("writing the report", 0, 1)
    meta = {
        "study_file": str(study),
        "command_line": sys.argv[:],
        "overrides": overrides,
        "created_utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "timings": {"load_and_validate": round(t_loaded - t_start, 6)},
    }
    with staged_directory(out_dir) as stage:
        files = report(result, stage, meta)
    bar("writing the report", 1, 1)
    return result, files, t_run


def _summary(result, out_dir, files, elapsed, t_run) -> None:
    from rich.console import Console

    con = Console(stderr=True, highlight=False)
    con.print(
        f"krit: {result.study.name}: {result.summary()} in {t_run:.2f} s "
        f"(total {elapsed:.2f} s) -> {out_dir}/ ({', '.join(files)})",
        markup=False,
        soft_wrap=True,
    )


@app.command()
def validate(
    study: Path = typer.Argument(..., help="study file (YAML)"),
    set_: List[str] = typer.Option([], "--set", help="override a field: dotted.key=value"),
) -> None:
    """Check a study file (schema, model, names, ranges) without running it."""
    loaded = _load(study, list(set_))
    typer.echo(f"{study}: valid {loaded.study.kind} study '{loaded.study.name}' (model {loaded.model.name})")


@app.command()
def schema(kind: Optional[str] = typer.Argument(None, help="study kind (default: all kinds)")) -> None:
    """Print the JSON Schema of a study kind."""
    from .schema import json_schema, study_kinds

    if kind is not None and kind not in study_kinds():
        _err(f"error: unknown study kind '{kind}' (known kinds: {', '.join(study_kinds())})")
        raise typer.Exit(EXIT_INVALID)
    typer.echo(json.dumps(json_schema(kind), indent=2))


@app.command()
def models(name: Optional[str] = typer.Argument(None, help="a built-in model (default: list all)")) -> None:
    """List the built-in models: states, parameters, interface units and defaults."""
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    from .models import builtin_names, get_model, to_interface

    con = Console(highlight=False, width=max(100, Console().width))
    if name is None:
        table = Table(title="built-in models")
        for col in ("model", "states", "parameters (default)", "description"):
            table.add_column(col)
        for n in builtin_names():
            m = get_model(n)
            table.add_row(
                escape(n),
                escape(", ".join(q.label() for q in m.states)),
                escape(", ".join(f"{q.label()} = {to_interface(q.default, q.unit):g}" for q in m.parameters)),
                escape(m.description),
            )
        con.print(table)
        return
    if name not in builtin_names():
        _err(f"error: unknown model '{name}'; built-in models: {', '.join(builtin_names())}")
        raise typer.Exit(EXIT_INVALID)
    m = get_model(name)
    con.print(f"{m.name}: {m.description}", markup=False)
    for ref in m.references:
        con.print(f"  reference: {ref}", markup=False)
    for title, qs in (("states", m.states), ("parameters", m.parameters)):
        table = Table(title=f"{title} of {m.name}")
        for col in ("name", "unit", "default", "description"):
            table.add_column(col)
        for q in qs:
            table.add_row(escape(q.name), escape(q.display_unit), f"{to_interface(q.default, q.unit):g}",
                          escape(q.description))
        con.print(table)
    con.print(f"analytic Jacobian: {'yes' if m.has_jac else 'no (central differences)'}", markup=False)


def main() -> None:  # pragma: no cover - console entry alternative
    app()


if __name__ == "__main__":  # pragma: no cover
    app()
