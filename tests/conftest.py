"""Shared fixtures: in-process CLI invocation, study files in temporary directories."""

from __future__ import annotations

import importlib.util
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
STUDIES = ROOT / "studies"
EXAMPLES = ROOT / "examples"

HAVE_CONTINUATION = importlib.util.find_spec("krit_cli.numerics.equilibria.driver") is not None
needs_continuation = pytest.mark.skipif(
    not HAVE_CONTINUATION, reason="krit_cli.numerics.equilibria.driver (continuation core) not available yet"
)


def level_flight_trim_study(turn_rate: float) -> str:
    """A one-row trim study of fighter_open at 150 m/s, 3000 m, level (gamma = 0): straight flight
    (phi fixed at 0) or a level turn at ``turn_rate`` deg/s (beta fixed at 0, the bank angle free)."""
    fixed = "{eta: 0.0, phi: 0.0}" if turn_rate == 0.0 else "{eta: 0.0, beta: 0.0}"
    bank = "" if turn_rate == 0.0 else ", phi: 20.0"
    return f"""
kind: trim
name: t
model: fighter_open
parameters: {{altitude: 3000.0}}
demand: {{speed: 150.0, gamma: 0.0, turn_rate: {turn_rate}}}
trim:
  fixed: {fixed}
  guess: {{alpha: 8.0, theta: 8.0, phi_s: -2.0, thrust: 10000.0{bank}}}
"""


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


#: words that name what the user should change; every warning line carries one (issue 15 item 14)
WARNING_ACTIONS = ("raise", "lower", "set", "widen", "narrow", "check", "give", "use", "move", "end", "keep",
                   "refine", "accept")


def warning_problems(text: str) -> list[str]:
    """Why the printed warnings in ``text`` (stderr) break the rule: one line each, at most 120
    characters after ``warning: ``, naming an action (one of WARNING_ACTIONS as a word)."""
    import re

    bad = []
    for line in text.splitlines():
        if not line.startswith("warning: "):
            continue
        w = line[len("warning: "):]
        if len(w) > 120:
            bad.append(f"longer than 120 characters: {w}")
        if not any(re.search(rf"\b{a}\b", w.lower()) for a in WARNING_ACTIONS):
            bad.append(f"names no action: {w}")
    return bad
