"""Warnings a user can act on (issue 15 item 14): every warning is one short line with the cause in
plain words and what to change; internal numbers and solver jargon go to the manifest
(``warnings_detail``).

* statically: every warning of the runners goes through ``runners.warn`` (no other
  ``warnings.append``), and the short text of each call, with 8 characters per formatted value,
  is one line of at most 120 characters naming an action;
* by running studies that warn: the printed lines obey the same rule, and the detail sits in the
  manifest (table ranges of the F-16 and the ab_reaction orbits are checked where those studies
  already run, tests/test_table_ranges.py and tests/test_orbit_study.py).
"""

from __future__ import annotations

import ast
import json

from conftest import ROOT, WARNING_ACTIONS, warning_problems

SOURCES = sorted((ROOT / "krit_cli").rglob("*.py"))


def _template(node) -> str | None:
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return node.value
    if isinstance(node, ast.JoinedStr):
        return "".join(v.value if isinstance(v, ast.Constant) else "X" * 8 for v in node.values)
    return None


def test_every_warning_goes_through_warn_and_is_short():
    calls, bad = 0, []
    for path in SOURCES:
        text = path.read_text()
        rel = path.relative_to(ROOT)
        if "/numerics/" not in str(path) and path.name != "__init__.py" and path.name != "cli.py":
            for no, line in enumerate(text.splitlines(), 1):
                if "warnings.append(" in line or "warnings +=" in line or "warnings.extend(" in line:
                    bad.append(f"{rel}:{no}: warning added without runners.warn")
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "warn":
                calls += 1
                t = _template(node.args[1]) if len(node.args) > 1 else None
                if t is None:
                    bad.append(f"{rel}:{node.lineno}: short text is not a literal")
                    continue
                if "\n" in t or len(t) > 120:
                    bad.append(f"{rel}:{node.lineno}: {len(t)} characters: {t}")
                if any("no action" in w for w in warning_problems(f"warning: {t}")):
                    bad.append(f"{rel}:{node.lineno}: names no action ({', '.join(WARNING_ACTIONS)}): {t}")
    assert calls >= 25 and not bad, "\n".join(bad)


def test_a_steady_roll_with_gravity_warns_in_one_line(cli, tmp_path, write_study):
    out = tmp_path / "out"
    r = cli("run", str(write_study("""
        kind: trim
        name: roll_g
        model: fighter_open
        parameters: {altitude: 3000.0}
        demand: {speed: 150.0, roll_rate: 30.0}
        trim:
          fixed: {eta: 0.0, dr: 0.0, phi_s: -2.0}
          guess: {alpha: 8.0, thrust: 10000.0}
        """)), "--out", str(out))
    man = json.loads((out / "manifest.json").read_text())
    lines = [ln for ln in r.stderr.splitlines() if ln.startswith("warning: ")]
    assert any("gravity" in ln for ln in lines), r.stderr
    assert not warning_problems(r.stderr)
    assert "warnings_detail" in man and man["warnings"] == [ln[len("warning: "):] for ln in lines]
