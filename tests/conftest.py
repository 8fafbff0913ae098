"""Shared fixtures: in-process CLI invocation, study files in temporary directories."""

from __future__ import annotations

import importlib.util
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
STUDIES = ROOT / "studies"
EXAMPLES = ROOT / "examples"

HAVE_CONTINUATION = importlib.util.find_spec("krit_cli.numerics.equilibria.continuation") is not None
needs_continuation = pytest.mark.skipif(
    not HAVE_CONTINUATION, reason="krit_cli.numerics.equilibria.continuation (continuation core) not available yet"
)


@pytest.fixture(scope="session")
def out_root(tmp_path_factory) -> Path:
    """One temporary directory for the outputs of all CLI runs of the session."""
    return tmp_path_factory.mktemp("krit-out")


@pytest.fixture
def cli():
    """``cli(*args)`` runs the krit app in-process; returns click's Result (exit_code, stdout, stderr)."""
    from typer.testing import CliRunner

    from krit_cli.cli import app

    runner = CliRunner()

    def invoke(*args):
        result = runner.invoke(app, [str(a) for a in args])
        if result.exception is not None and not isinstance(result.exception, SystemExit):
            raise result.exception
        return result

    return invoke


@pytest.fixture
def write_study(tmp_path):
    """``write_study(text, name='study.yaml')`` writes a dedented study file and returns its path."""

    def write(text: str, name: str = "study.yaml") -> Path:
        path = tmp_path / name
        path.write_text(textwrap.dedent(text).lstrip("\n"))
        return path

    return write
