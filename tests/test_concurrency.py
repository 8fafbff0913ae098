"""Two krit runs to the same --out (issue 14, item 10): a lock, exit 2 for the second, and
no hidden leftovers on any path."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

from conftest import ROOT, STUDIES
from krit_cli.reports.atomic import output_lock

PITCHFORK = STUDIES / "pitchfork.yaml"


def test_second_run_while_locked_exit_2(cli, tmp_path):
    out = tmp_path / "o"
    with output_lock(out):
        r = cli("run", PITCHFORK, "--out", out, "--quiet")
        assert r.exit_code == 2, r.stderr
        assert f"another krit run is writing {out}" in r.stderr
        assert not out.exists()
    r = cli("run", PITCHFORK, "--out", out, "--quiet")  # lock released: runs
    assert r.exit_code == 0, r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o"]


def test_lock_released_on_failure_paths(cli, tmp_path, monkeypatch):
    out = tmp_path / "o"
    import krit_cli.reports.continuation as rep

    def boom(*a, **k):
        raise RuntimeError("report failed")

    monkeypatch.setattr(rep, "_figure", boom)
    r = cli("run", PITCHFORK, "--out", out, "--quiet")
    assert r.exit_code == 1 and "internal error" in r.stderr
    assert list(tmp_path.iterdir()) == []  # no lock file, no .o.tmp-*, no .o.old-*
    with output_lock(out):  # and the lock is free again
        pass


def test_two_processes_at_once(tmp_path):
    out = tmp_path / "o"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    cmd = [sys.executable, "-m", "krit_cli.cli", "run", str(PITCHFORK), "--out", str(out), "--quiet"]
    procs = [subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for _ in range(3)]
    results = [(p.wait(timeout=600), p.stderr.read()) for p in procs]
    for p in procs:
        p.stdout.close()
        p.stderr.close()
    codes = sorted(rc for rc, _ in results)
    assert set(codes) <= {0, 2} and 0 in codes, results
    for rc, err in results:
        if rc == 2:
            assert "another krit run is writing" in err
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["generator"] == "krit" and set(manifest["files"]) == {p.name for p in out.iterdir()}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o"]  # nothing hidden left behind


def test_lock_of_a_killed_run_does_not_block(tmp_path):
    out = tmp_path / "o"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    code = ("import sys, time; from krit_cli.reports.atomic import output_lock\n"
            "with output_lock(sys.argv[1]):\n    print('locked', flush=True); time.sleep(60)\n")
    p = subprocess.Popen([sys.executable, "-c", code, str(out)], cwd=ROOT, env=env, stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "locked"
    t0 = time.time()
    p.kill()  # kill -9 leaves the lock file, but the kernel drops the flock
    p.wait()
    p.stdout.close()
    with output_lock(out):
        pass
    assert time.time() - t0 < 5
