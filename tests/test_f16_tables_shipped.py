"""The F-16 example runs from a fresh clone (issue 15 item 9): its tables ship in examples/f16/data;
the copies equal the reference folders in ../shared (the independent check, skipped without them);
mass properties accept a short arithmetic expression."""

from __future__ import annotations

import csv
import hashlib
import json
import math
import shutil
from pathlib import Path

import pytest

from conftest import EXAMPLES, ROOT

SHARED = ROOT.parent / "shared" / "reference"
SHIPPED = EXAMPLES / "f16" / "data"
PAIRS = [("f16-stevens-lewis/tables-daveml", 18), ("f16-stevens-lewis/engine", 3), ("f16-nasa-tp1538-hifi", 49)]


@pytest.mark.skipif(not SHARED.is_dir(), reason="reference folders ../shared/reference not available")
@pytest.mark.parametrize("folder,n", PAIRS)
def test_shipped_tables_equal_reference(folder, n):
    ref = sorted(p for p in (SHARED / folder).iterdir() if p.suffix in (".csv", ".dat"))
    assert len(ref) == n
    for p in ref:
        assert (SHIPPED / folder / p.name).read_bytes() == p.read_bytes(), p.name


def test_example_yaml_points_inside_the_project():
    for name in ("f16_stevens_lewis.yaml", "f16_hifi.yaml"):
        text = (EXAMPLES / "f16" / name).read_text()
        assert "shared" not in [ln for ln in text.splitlines() if ln.startswith("data_dir:")][0]


def test_f16_example_runs_from_a_fresh_copy(cli, tmp_path):
    """A copy of examples/f16 alone (no ../shared reachable) runs and starts at Stevens & Lewis'
    502 ft/s trim (2nd ed. table 3.6-3: alpha = 0.03691 rad at elevator -0.7588 deg); the manifest
    hashes every table it read."""
    shutil.copytree(EXAMPLES / "f16", tmp_path / "f16")
    out = tmp_path / "out"
    r = cli("run", tmp_path / "f16" / "f16_elevator_continuation.yaml", "--out", out, "--quiet")
    assert r.exit_code == 0, r.output
    with open(out / "branches.csv") as fh:
        first = next(csv.DictReader(fh))
    assert float(first["elevator [deg]"]) == pytest.approx(-0.7588, abs=1e-9)
    assert math.radians(float(first["alpha [deg]"])) == pytest.approx(0.03691, abs=5e-6)
    man = json.loads((out / "manifest.json").read_text())
    tables = [i for i in man["inputs"] if i["role"] == "table"]
    assert len(tables) == 21  # 18 aerodynamic + 3 engine tables
    for t in tables:
        assert t["path"].startswith(str((tmp_path / "f16" / "data").resolve()))
        assert t["sha256"] == hashlib.sha256(Path(t["path"]).read_bytes()).hexdigest()


def test_mass_properties_accept_expressions():
    from krit_cli.models.aircraft.tabulated_schema import MassProperties

    m = MassProperties.model_validate({"m": "1/1.57e-3", "Ixx": "9496", "Iyy": 55814.0, "Izz": 63100, "Ixz": "982",
                                       "xcg": 0.35, "xcgr": "0.7/2"})
    assert m.m == 1 / 1.57e-3 and m.Ixz == 982.0 and m.xcgr == 0.35
    with pytest.raises(ValueError, match="not a number expression"):
        MassProperties.model_validate({"m": "1/x", "Ixx": 1, "Iyy": 1, "Izz": 1, "xcg": 0, "xcgr": 0})
