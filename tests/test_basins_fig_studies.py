"""Figures 10-13 of Goman & Khramtsovsky (1998): the closed-loop fighter at stabilator -24 deg,
K_omega = 9, K_beta = 0.2, 1.0, 1.4, 1.8, section (p, beta), ``attractors: auto``. Each shipped
study, on a coarse 6 x 6 grid (suite time), must find exactly the attractors of the paper's table
(../shared/PAPER-TARGETS.md, figures 10-13), with the design values of docs/aircraft.md found
by other methods (collocation continuation, long simulations: tune_fighter_closedloop.py):

| K_beta | equilibrium Re(lambda) | medium orbit A_beta, period | large orbit A_beta, period |
| 0.2    | +0.0195 (unstable)     | 1.91 deg, 3.9 s             | none                       |
| 1.0    | +0.0034 (unstable)     | 1.38 deg, 3.7 s             | 9.9 deg, 3.5 s             |
| 1.4    | -0.0032 (stable)       | 0.99 deg (near its fold)    | 10.3 deg                   |
| 1.8    | -0.0088 (stable)       | none                        | 10.6 deg                   |

A wrong attractor set (one missing, a duplicate, a wrong kind) fails these tests.
"""

from __future__ import annotations

import json

import pytest

from conftest import STUDIES

# K_beta: (equilibrium max Re(lambda) or None if unstable, medium A_beta or None, large A_beta or None)
EXPECTED = {
    10: (None, 1.91, None),
    11: (None, 1.38, 9.9),
    12: (-0.0032, 0.99, 10.3),
    13: (-0.0088, None, 10.6),
}


@pytest.fixture(scope="module")
def fig_run(tmp_path_factory):
    from typer.testing import CliRunner

    from krit_cli.cli import app

    root = tmp_path_factory.mktemp("basin_figs")
    done = {}

    def run(fig):
        if fig not in done:
            out = root / f"fig{fig}"
            r = CliRunner().invoke(app, ["run", str(STUDIES / f"fig{fig}_basins.yaml"), "--out", str(out), "--quiet",
                                         "--set", "section.resolution=[6, 6]", "--set", "discovery.samples=[6, 6]",
                                         "--set", "section.refine.levels=0", "--set", "plot.style=markers"])
            if r.exception is not None and not isinstance(r.exception, SystemExit):
                raise r.exception
            done[fig] = (json.loads((out / "manifest.json").read_text()), r.exit_code)
        return done[fig]

    return run


@pytest.mark.parametrize("fig", [10, 11, 12, 13])
def test_fig_basins_find_exactly_the_papers_attractors(fig_run, fig):
    man, code = fig_run(fig)
    eq_re, medium, large = EXPECTED[fig]
    atts = man["attractors"]
    eqs = [a for a in atts if a["kind"] == "equilibrium"]
    orbs = sorted((a for a in atts if a["kind"] == "orbit"), key=lambda a: a["amplitude"]["beta"])
    assert not man["discovery"]["aperiodic_attractors"]
    # the equilibrium: listed exactly when stable, with its slowest eigenvalue
    if eq_re is None:
        assert eqs == []
    else:
        assert len(eqs) == 1
        re = max(e[0] for e in eqs[0]["eigenvalues"])
        assert abs(re - eq_re) < 1e-4, re
        assert abs(eqs[0]["state"][1]) < 1e-9  # beta = 0: the symmetric equilibrium
    want = [a for a in (medium, large) if a is not None]
    assert len(orbs) == len(want), [(o["period"], o["amplitude"]["beta"]) for o in orbs]
    for o, a_beta in zip(orbs, want):
        assert abs(o["amplitude"]["beta"] - a_beta) < 0.06, (o["amplitude"]["beta"], a_beta)
        mu = max((m[0] ** 2 + m[1] ** 2) ** 0.5 for m in o["multipliers"])
        assert 0.5 < mu < 1.0
        assert 3.3 < o["period"] < 4.0
    if medium is not None and large is not None:
        # the medium orbit's period is the longer one (docs/aircraft.md: 3.7 s vs 3.5 s at K_beta = 1)
        assert orbs[0]["period"] > orbs[1]["period"]
    # every node of the coarse grid ends on one of them; fractions add up
    counts = man["map"]["counts"]
    assert "unresolved" not in counts and "failed" not in counts, counts
    assert code == 0
    assert abs(sum(a["fraction"] for a in atts) - 1.0) < 1e-12
    if large is not None:
        assert next(a for a in atts if a is orbs[-1])["fraction"] > 0.5  # the large orbit attracts most


def test_fig13_refinement_resolves_the_small_equilibrium_domain(tmp_path, cli):
    """Coarse 5 x 5 (the stable equilibrium at the centre node is its only node: a small domain),
    2 levels: the cells around it are refined, so its domain gets several integrated nodes, every
    one of them a node that entered its Lyapunov ellipsoid by integration."""
    out = tmp_path / "fig13r"
    r = cli("run", STUDIES / "fig13_basins.yaml", "--out", out, "--quiet", "--set", "section.resolution=[5, 5]",
            "--set", "discovery.samples=[5, 5]", "--set", "section.refine.levels=2")
    man = json.loads((out / "manifest.json").read_text())
    ref = man["map"]["refinement"]
    assert ref["finest_lattice"] == [17, 17] and ref["nodes_per_level"][0] == 25
    eq = next(a for a in man["attractors"] if a["kind"] == "equilibrium")
    assert eq["nodes"] >= 10, man["map"]["counts"]  # 21 measured; 1 on the coarse grid
    assert [a["kind"] for a in man["attractors"]] == ["equilibrium", "orbit"]
    rows = (out / "basin.csv").read_text().splitlines()
    assert len(rows) - 1 == man["map"]["nodes"] < 17 * 17
    assert r.exit_code == 0, r.output
