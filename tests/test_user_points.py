"""User points (issue 15 item 1, AUTO's UZR): continuation.report_at gives the equilibria of every
branch at exactly the requested parameter values (UZ in special_points.csv), optionally ending the
branch there.

Reference: the A->B reaction (p2 = 14, p3 = 2) has its equilibria on u1 = a u2, a = (1 + p3)/p2,
with p1(u2) = a u2 / ((1 - a u2) e^{u2}); the equilibria at p1 = v are the roots of p1(u2) = v,
found here on a dense grid with brentq (no continuation involved).
"""

from __future__ import annotations

import csv

import numpy as np
import pytest
from scipy.optimize import brentq

from conftest import STUDIES

VALUES = [0.05, 0.095, 0.1, 0.2]  # folds at p1 = 0.0889 and 0.1057


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_bracket_indices():
    from krit_cli.numerics.equilibria.user_points import bracket_indices

    assert bracket_indices(np.array([0.0, 1.0, 2.0, 1.0, 0.0]), 0.5) == [0, 3]
    assert bracket_indices(np.array([0.0, 1.0, 2.0]), 1.0) == [0]  # a point exactly at the value: once
    assert bracket_indices(np.array([0.0, 1.0, 2.0]), 0.0) == [0]
    assert bracket_indices(np.array([0.0, 1.0, 2.0]), 3.0) == []


def test_user_points_match_closed_form(cli, tmp_path):
    out = tmp_path / "ab"
    r = cli("run", STUDIES / "ab_reaction.yaml", "--out", out, "--quiet",
            "--set", f"continuation.report_at.p1={VALUES}")
    assert r.exit_code == 0, r.stderr
    uz = [x for x in _rows(out / "special_points.csv") if x["type"] == "UZ"]
    p2, p3 = 14.0, 2.0
    a = (1 + p3) / p2

    def p1_of(s):
        return a * s / ((1 - a * s) * np.exp(s))

    grid = np.linspace(1e-9, (1 - 1e-9) / a, 80001)  # u1 = a u2 < 1 on the branch
    for v in VALUES:
        g = p1_of(grid) - v
        roots = [brentq(lambda s: p1_of(s) - v, grid[i], grid[i + 1], xtol=1e-15)
                 for i in np.nonzero(np.sign(g[:-1]) != np.sign(g[1:]))[0]]
        got = sorted(float(x["u2"]) for x in uz if float(x["p1"]) == v)
        assert len(got) == len(roots), (v, got, roots)
        np.testing.assert_allclose(got, sorted(roots), rtol=1e-9)
    assert len(uz) == 1 + 3 + 3 + 1  # one equilibrium below the folds and above, three between
    assert all(x["located"] == "true" and float(x["residual"]) < 1e-10 for x in uz)
    assert {x["label"] for x in uz} == {f"UZ{i}" for i in range(1, len(uz) + 1)}


def test_stop_at_user_point(cli, tmp_path):
    out = tmp_path / "pf"
    r = cli("run", STUDIES / "pitchfork.yaml", "--out", out, "--quiet", "--set", "branch_switching.enabled=false",
            "--set", "continuation.report_at.mu=[0.3]", "--set", "continuation.stop_at_report=true")
    assert r.exit_code == 0, r.stderr
    rows = _rows(out / "branches.csv")
    assert float(rows[-1]["mu"]) == 0.3 and max(float(x["mu"]) for x in rows) == 0.3
    assert [x["type"] for x in _rows(out / "special_points.csv")] == ["BP", "UZ"]


def test_user_points_of_another_parameter_are_an_input_error(cli):
    r = cli("validate", STUDIES / "lorenz.yaml", "--set", "continuation.report_at.sigma=[1]")
    assert r.exit_code == 2 and "continuation.report_at.sigma" in r.stderr
