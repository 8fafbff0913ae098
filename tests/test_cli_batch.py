"""Output a script can use (issue 15 items 10, 11, 15): --version, run --json, a clean stderr,
manifest provenance (SHA-256, git commit, package versions, absolute paths), deterministic
simulation summaries, and many runs in one process (several studies, --grid, --jobs).

References are independent of krit: hashlib on the files, ``git rev-parse HEAD``, importlib.metadata,
the pitchfork's closed form (branch point at mu = 0, side branches x^2 = mu).
"""

from __future__ import annotations

import csv
import hashlib
import json
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import pytest

from conftest import ROOT, STUDIES


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_version_option(cli):
    from krit_cli import __version__

    r = cli("--version")
    assert r.exit_code == 0 and r.stdout.strip() == f"krit {__version__}"


def test_run_json_one_line_and_clean_stderr(tmp_path):
    """In a subprocess (stderr not a terminal): stdout is exactly one JSON line, stderr does not
    start with a blank line."""
    out = tmp_path / "pf"
    r = subprocess.run([sys.executable, "-m", "krit_cli.cli", "run", str(STUDIES / "pitchfork.yaml"), "--out", str(out),
                        "--json"], capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert len(lines) == 1
    s = json.loads(lines[0])
    assert s["status"] == "ok" and s["exit_code"] == 0 and s["study"] == "pitchfork"
    assert s["special_points"] == {"BP": 1} and s["counts"]["branches"] == 3 and s["counts"]["points"] > 10
    assert s["output_dir"] == str(out.resolve())
    assert sorted(Path(f).name for f in s["files"]) == sorted(p.name for p in out.iterdir())
    assert not r.stderr.startswith("\n") and r.stderr.strip().startswith("krit: pitchfork:")


def test_manifest_provenance(cli, tmp_path):
    out = tmp_path / "pf"
    r = cli("run", STUDIES / "pitchfork.yaml", "--out", out, "--quiet")
    assert r.exit_code == 0, r.stderr
    man = json.loads((out / "manifest.json").read_text())
    study = (STUDIES / "pitchfork.yaml").resolve()
    assert man["study_file"] == str(study) and man["output_dir"] == str(out.resolve())
    assert man["inputs"] == [{"role": "study", "path": str(study),
                              "sha256": hashlib.sha256(study.read_bytes()).hexdigest()}]
    for pkg in ("numpy", "scipy", "numba", "matplotlib", "pydantic", "typer", "rich", "PyYAML"):
        assert man["versions"][pkg] == metadata.version(pkg)
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True)
    if head.returncode == 0:
        assert man["krit"]["git_commit"] == head.stdout.strip()
    assert man["krit"]["path"] == str((ROOT / "krit_cli").resolve())


def test_manifest_hashes_user_model_file(cli, tmp_path):
    out = tmp_path / "user"
    r = cli("run", ROOT / "examples" / "my_model_study.yaml", "--out", out, "--quiet")
    assert r.exit_code == 0, r.stderr
    man = json.loads((out / "manifest.json").read_text())
    model = (ROOT / "examples" / "my_model.py").resolve()
    roles = {i["role"]: i for i in man["inputs"]}
    assert roles["model"] == {"role": "model", "path": str(model),
                              "sha256": hashlib.sha256(model.read_bytes()).hexdigest()}


def test_simulation_summary_is_deterministic(cli, tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    for out in (a, b):
        r = cli("run", STUDIES / "vdp_time_history.yaml", "--out", out, "--quiet")
        assert r.exit_code == 0, r.stderr
    assert (a / "summary.csv").read_bytes() == (b / "summary.csv").read_bytes()
    assert "elapsed" not in (a / "summary.csv").read_text().splitlines()[0]
    assert all("elapsed_s" in c for c in json.loads((a / "manifest.json").read_text())["cases"])


# ---------------------------------------------------------------------------- several runs in one process


def test_split_and_folder_names():
    from krit_cli.batch import folder_name, parse_grid, split_values

    assert split_values("[0,1],[0,2], 3") == ["[0,1]", "[0,2]", "3"]
    assert parse_grid(["parameters.K_beta=0.2,0.6", "parameters.K_omega=5"]) == [
        ("parameters.K_beta", ["0.2", "0.6"]), ("parameters.K_omega", ["5"])]
    assert folder_name({"parameters.K_beta": "0.2", "parameters.K_omega": "5"}) == "K_beta=0.2_K_omega=5"
    assert folder_name({"a.x": "1", "b.x": "[0, 2]"}) == "a.x=1_b.x=0_2"
    for bad in (["nokey"], ["a="], ["a=1,,2"], ["a=1", "a=2"]):
        with pytest.raises(ValueError):
            parse_grid(bad)


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_grid_runs_each_combination(cli, tmp_path, jobs):
    out = tmp_path / "grid"
    r = cli("run", STUDIES / "pitchfork.yaml", "--out", out, "--quiet", "--json", "-j", jobs,
            "--grid", "continuation.range=[-1,0.25],[-1,1]", "--grid", "continuation.ds=0.02,0.05")
    assert r.exit_code == 0, r.stderr
    rows = _rows(out / "runs.csv")
    assert [(x["continuation.range"], x["continuation.ds"]) for x in rows] == [
        ("[-1,0.25]", "0.02"), ("[-1,0.25]", "0.05"), ("[-1,1]", "0.02"), ("[-1,1]", "0.05")]
    assert all(x["status"] == "ok" and x["exit_status"] == "0" for x in rows)
    for x in rows:
        d = out / x["output_dir"]
        man = json.loads((d / "manifest.json").read_text())
        assert man["study"]["continuation"]["ds"] == float(x["continuation.ds"])
        hi = json.loads(x["continuation.range"])[1]
        assert man["study"]["continuation"]["range"][1] == hi
        sp = _rows(d / "special_points.csv")
        assert [s["type"] for s in sp] == ["BP"] and abs(float(sp[0]["mu"])) < 1e-10
        br = _rows(d / "branches.csv")
        side = [b for b in br if b["branch"] != "0"]
        assert max(float(b["mu"]) for b in side) == pytest.approx(hi, abs=1e-12)
        assert max(abs(float(b["x"]) ** 2 - float(b["mu"])) for b in side) < 1e-9
    assert (out / "range=-1_1_ds=0.05").is_dir()
    s = json.loads(r.stdout.strip().splitlines()[-1])
    assert s["runs"] == 4 and s["failed"] == 0 and s["summary_table"] == str((out / "runs.csv").resolve())


def test_several_studies_and_failures_counted(cli, tmp_path, write_study):
    bad = write_study("""
        kind: continuation
        model: lorenz
        continuation: {parameter: q, range: [0, 1]}
        start: {state: {x: 0}}
    """, name="bad.yaml")
    out = tmp_path / "many"
    r = cli("run", STUDIES / "pitchfork.yaml", STUDIES / "lorenz.yaml", "--out", out, "--quiet")
    assert r.exit_code == 0, r.stderr
    rows = _rows(out / "runs.csv")
    assert [x["study"] for x in rows] == ["pitchfork", "lorenz"]
    assert (out / "pitchfork" / "manifest.json").is_file() and (out / "lorenz" / "manifest.json").is_file()
    # an invalid study stops the batch before any work: exit 2, nothing written
    out2 = tmp_path / "invalid"
    r = cli("run", STUDIES / "pitchfork.yaml", bad, "--out", out2)
    assert r.exit_code == 2 and "nothing was run" in r.stderr and not out2.exists()
    r = cli("run", STUDIES / "pitchfork.yaml", "--out", out2, "--grid", "continuation.ds=0.02,fast")
    assert r.exit_code == 2 and "continuation.ds" in r.stderr and "[ds=fast]" in r.stderr and not out2.exists()


def test_failed_run_in_batch_exit_1(cli, tmp_path):
    out = tmp_path / "fail"
    r = cli("run", STUDIES / "pitchfork.yaml", "--out", out, "--quiet",
            "--grid", "continuation.max_newton_iter=7,1", "--set", "continuation.newton_tol=1e-300")
    rows = _rows(out / "runs.csv")
    assert r.exit_code == 1
    assert {x["status"] for x in rows} == {"failed"} and all(x["failures"] for x in rows)
