"""Interrupted basin runs lose nothing (krit_cli/reports/tiles.py): a run killed (SIGKILL, no
clean-up at all) half way keeps its finished tiles on disk; ``krit run --resume`` integrates
only the missing tiles and writes a map equal, node by node and byte by byte in basin.csv, to
an uninterrupted run; changed inputs are refused with exit status 2, naming what differs.
Study: Lorenz at r = 20 (shipped basin_lorenz.yaml) on a 32 x 32 grid in tiles of 16 nodes.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

from conftest import ROOT, STUDIES

SETS = ["--set", "section.resolution=[32, 32]", "--set", "execution.tile=16"]
N_TILES = 64


def _tiles(out):
    d = out.parent / f".{out.name}.tiles"
    return sorted(d.glob("tile_*.npz")) if d.exists() else []


def test_killed_run_resumes_to_the_uninterrupted_map(cli, tmp_path):
    full = tmp_path / "full"
    r = cli("run", STUDIES / "basin_lorenz.yaml", "--out", full, "--quiet", *SETS)
    assert r.exit_code == 0, r.output
    assert not (tmp_path / ".full.tiles").exists()  # the staging area goes once the report is written

    part = tmp_path / "part"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-m", "krit_cli.cli", "run", str(STUDIES / "basin_lorenz.yaml"), "--out",
                             str(part), "--quiet", *SETS], cwd=ROOT, env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    t0 = time.monotonic()
    while len(_tiles(part)) < N_TILES // 2 and proc.poll() is None and time.monotonic() - t0 < 300:
        time.sleep(0.005)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    kept = len(_tiles(part))
    assert N_TILES // 2 <= kept < N_TILES, kept  # killed half way, not after the end
    assert not part.exists()  # nothing was written to the output

    # changed inputs: refused before any work, saying what differs
    r = cli("run", STUDIES / "basin_lorenz.yaml", "--out", part, "--quiet", *SETS, "--set", "integration.t_max=300",
            "--resume")
    assert r.exit_code == 2
    assert "integration.t_max: 400.0 -> 300.0" in r.output
    assert len(_tiles(part)) == kept  # the finished tiles are kept

    r = cli("run", STUDIES / "basin_lorenz.yaml", "--out", part, "--quiet", *SETS, "--resume")
    assert r.exit_code == 0, r.output
    assert f"resumed: {kept} finished tile(s) loaded, {N_TILES - kept} computed" in r.output
    assert "resumed: the attractor discovery of the interrupted run was reused" in r.output
    assert (part / "basin.csv").read_bytes() == (full / "basin.csv").read_bytes()
    assert (part / "attractors.csv").read_bytes() == (full / "attractors.csv").read_bytes()
    mf, mp = (json.loads((d / "manifest.json").read_text()) for d in (full, part))
    assert mf["attractors"] == mp["attractors"] and mf["discovery"]["notes"] == mp["discovery"]["notes"]
    m = json.loads((part / "manifest.json").read_text())
    assert m["map"]["nodes_computed"] == (N_TILES - kept) * 16
    assert not (tmp_path / ".part.tiles").exists()
