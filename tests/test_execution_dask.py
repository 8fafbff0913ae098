"""The Dask cluster backend (krit_cli/execution): the same basin.csv bytes as the local backend
on a LocalCluster of two worker processes started here, on a uniform and a refined map; a
lost cluster stops the run with exit status 1 and keeps the finished tiles for --resume.
Skipped (with the reason) when ``distributed`` is not installed (pip install 'krit[cluster]')."""

from __future__ import annotations

import json

import pytest

from conftest import STUDIES

distributed = pytest.importorskip("distributed", reason="the Dask backend needs 'distributed' (krit[cluster])")

SETS = ["--set", "section.resolution=[24, 24]", "--set", "execution.tile=48"]


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(processes=True, n_workers=2, threads_per_worker=1, dashboard_address=None,
                                  scheduler_port=0) as lc:
        yield lc


def _pids(address):
    with distributed.Client(address, set_as_default=False) as c:
        import os

        return set(c.run(os.getpid).values())


def test_dask_map_equals_local_map_byte_for_byte(cli, tmp_path, cluster):
    local, dask = tmp_path / "local", tmp_path / "dask"
    r = cli("run", STUDIES / "basin_lorenz.yaml", "--out", local, "--quiet", *SETS)
    assert r.exit_code == 0, r.output
    r = cli("run", STUDIES / "basin_lorenz.yaml", "--out", dask, "--quiet", *SETS, "--scheduler",
            cluster.scheduler_address)
    assert r.exit_code == 0, r.output
    assert (dask / "basin.csv").read_bytes() == (local / "basin.csv").read_bytes()
    assert (dask / "attractors.csv").read_bytes() == (local / "attractors.csv").read_bytes()
    assert len(_pids(cluster.scheduler_address)) == 2


def test_dask_refined_map_equals_local(cli, tmp_path, cluster):
    sets = ["--set", "section.resolution=[9, 9]", "--set", "section.refine.levels=2", "--set", "execution.tile=20"]
    local, dask = tmp_path / "local", tmp_path / "dask"
    r0 = cli("run", STUDIES / "basin_lorenz.yaml", "--out", local, "--quiet", *sets)
    r = cli("run", STUDIES / "basin_lorenz.yaml", "--out", dask, "--quiet", *sets, "--set", "execution.backend=dask",
            "--set", f"execution.address={json.dumps(cluster.scheduler_address)}")
    # one node of this coarse map stays unresolved (a Lorenz transient longer than t_max): exit 1
    # on both backends, with the map written
    assert r.exit_code == r0.exit_code == 1, r.output
    assert "1 of 555 nodes unresolved" in r.output
    assert (dask / "basin.csv").read_bytes() == (local / "basin.csv").read_bytes()


def test_lost_cluster_exits_1_and_keeps_tiles(cli, tmp_path):
    """No scheduler at the address: exit 1 within the connect timeout, never a hang."""
    out = tmp_path / "x"
    r = cli("run", STUDIES / "basin_lorenz.yaml", "--out", out, "--quiet", *SETS, "--scheduler", "tcp://127.0.0.1:9",
            "--set", "execution.connect_timeout=2")
    assert r.exit_code == 1, r.output
    assert "cannot use the Dask scheduler at tcp://127.0.0.1:9" in r.output
    assert not out.exists()


def test_dask_without_address_is_refused_before_work(cli, tmp_path):
    r = cli("run", STUDIES / "basin_lorenz.yaml", "--out", tmp_path / "x", "--quiet", "--set",
            "execution.backend=dask")
    assert r.exit_code == 2
    assert "execution.address" in r.output


def test_dask_scheduling_ensemble_equals_local(cli, tmp_path, write_study, cluster):
    """The scheduled loop's map and random-start ensemble on the cluster (tiles of 16 rows):
    every CSV equal to the local run's (planar study of test_scheduling_study)."""
    from test_scheduling_study import GOOD

    study = write_study(GOOD.format(name="sched", h=1.5))
    local, dask = tmp_path / "local", tmp_path / "dask"
    assert cli("run", study, "--out", local, "--quiet").exit_code == 0
    r = cli("run", study, "--out", dask, "--quiet", "--set", "execution.tile=16", "--scheduler",
            cluster.scheduler_address)
    assert r.exit_code == 0, r.output
    names = sorted(f.name for f in local.glob("*.csv"))
    assert "ensemble.csv" in names or len(names) >= 3, names
    for name in names:
        assert (dask / name).read_bytes() == (local / name).read_bytes(), name


def test_cluster_lost_mid_run_exits_1_and_resume_finishes_locally(cli, tmp_path):
    """The whole cluster (scheduler and worker) goes away after a few tiles: exit 1 within the
    timeouts, the finished tiles kept; --resume on the local backend finishes the map, equal byte
    for byte to an uninterrupted local run."""
    import threading
    import time

    out, ref = tmp_path / "x", tmp_path / "ref"
    stage = tmp_path / ".x.tiles"
    lc = distributed.LocalCluster(processes=True, n_workers=1, threads_per_worker=1, dashboard_address=None)

    def kill_after_tiles():
        t0 = time.monotonic()
        while len(list(stage.glob("tile_*.npz"))) < 2 and time.monotonic() - t0 < 300:
            time.sleep(0.01)
        lc.close()

    th = threading.Thread(target=kill_after_tiles)
    th.start()
    sets = ["--set", "section.resolution=[24, 24]", "--set", "execution.tile=24"]
    r = cli("run", STUDIES / "basin_lorenz.yaml", "--out", out, "--quiet", *sets, "--scheduler", lc.scheduler_address,
            "--set", "execution.connect_timeout=5", "--set", "execution.tile_timeout=60")
    th.join()
    assert r.exit_code == 1, r.output
    assert "finished tiles kept" in r.output
    kept = len(list(stage.glob("tile_*.npz")))
    assert 2 <= kept < 24, kept
    assert not out.exists()
    r = cli("run", STUDIES / "basin_lorenz.yaml", "--out", out, "--quiet", *sets, "--resume")
    assert r.exit_code == 0, r.output
    assert f"resumed: {kept} finished tile(s) loaded" in r.output
    assert cli("run", STUDIES / "basin_lorenz.yaml", "--out", ref, "--quiet", *sets).exit_code == 0
    assert (out / "basin.csv").read_bytes() == (ref / "basin.csv").read_bytes()
