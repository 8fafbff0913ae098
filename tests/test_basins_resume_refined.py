"""A refined basin map resumes too (krit_cli/numerics/basins/refine.py keeps its finished tiles per
refinement level): a run killed (SIGKILL) at about half of its tiles, then ``krit run --resume``,
gives the basin.csv of an uninterrupted run byte for byte, integrating only the nodes of the
missing tiles (the target: at most 60 % of the nodes of a full run). Study: Lorenz at r = 20
(basin_lorenz.yaml), 9 x 9 coarse grid, 2 levels (33 x 33 lattice, 506 integrated nodes in 34
tiles of 16); the x range [-20, 21] keeps the z axis (the saddle's stable manifold) off the lattice.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time

from conftest import ROOT, STUDIES

SETS = ["--set", "section.resolution=[9, 9]", "--set", "section.refine.levels=2", "--set", "execution.tile=16",
        "--set", "section.ranges.x=[-20, 21]"]


def _tiles(out):
    d = out.parent / f".{out.name}.tiles"
    return sorted(d.glob("tile_L*.npz")) if d.exists() else []


def test_killed_refined_run_resumes_to_the_uninterrupted_map(cli, tmp_path):
    full = tmp_path / "full"
    t0 = time.perf_counter()
    r = cli("run", STUDIES / "basin_lorenz.yaml", "--out", full, "--quiet", *SETS)
    t_full = time.perf_counter() - t0
    assert r.exit_code == 0, r.output
    mf = json.loads((full / "manifest.json").read_text())["map"]
    per_level = mf["refinement"]["nodes_per_level"]
    n_tiles = sum(math.ceil(n / 16) for n in per_level)
    assert n_tiles >= 20, per_level

    part = tmp_path / "part"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-m", "krit_cli.cli", "run", str(STUDIES / "basin_lorenz.yaml"), "--out",
                             str(part), "--quiet", *SETS], cwd=ROOT, env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    t1 = time.monotonic()
    while len(_tiles(part)) < n_tiles // 2 and proc.poll() is None and time.monotonic() - t1 < 300:
        time.sleep(0.005)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    kept = _tiles(part)
    assert n_tiles // 2 <= len(kept) < n_tiles, len(kept)
    assert not part.exists()

    t0 = time.perf_counter()
    r = cli("run", STUDIES / "basin_lorenz.yaml", "--out", part, "--quiet", *SETS, "--resume")
    t_resumed = time.perf_counter() - t0
    assert r.exit_code == 0, r.output
    assert f"resumed: {len(kept)} finished tile(s) loaded, {n_tiles - len(kept)} computed" in r.output
    assert (part / "basin.csv").read_bytes() == (full / "basin.csv").read_bytes()
    mp = json.loads((part / "manifest.json").read_text())["map"]
    assert mp["counts"] == mf["counts"] and mp["refinement"] == mf["refinement"]
    assert mp["nodes_computed"] <= 0.6 * mf["nodes_computed"], (mp["nodes_computed"], mf["nodes_computed"])
    print(f"full run {t_full:.1f} s, resumed {t_resumed:.1f} s ({100 * t_resumed / t_full:.0f} %), nodes computed "
          f"{mp['nodes_computed']} of {mf['nodes_computed']}, load {open('/proc/loadavg').read().split()[:3]}")
    assert not (tmp_path / ".part.tiles").exists()
