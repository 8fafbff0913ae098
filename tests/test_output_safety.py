"""The output folder (issue 14, items 3, 4, 9, 12): krit owns and replaces only its own.

* a folder is replaced only when its manifest.json carries krit's marker and version and
  every entry in it is one krit listed; anything else is refused with exit 2 before work;
* unusable targets (under a file, the working directory, a name too long for the file
  system, an unwritable parent) are exit 2 before any work;
* files and folders honour the umask;
* the swap is atomic (renameat2 RENAME_EXCHANGE where available), leftovers of a killed
  run (.NAME.tmp-*, .NAME.old-*) are cleaned / recovered by the next run, and a symlinked
  --out keeps its link (the target is replaced).
"""

from __future__ import annotations

import json
import os
import stat

import pytest

from conftest import STUDIES
from krit_cli.reports import atomic
from krit_cli.reports.atomic import OutputError, check_output_dir, staged_directory

PITCHFORK = STUDIES / "pitchfork.yaml"


def _run(cli, out, *extra):
    return cli("run", PITCHFORK, "--out", out, "--quiet", *extra)


def _is_krit_output(out):
    m = json.loads((out / "manifest.json").read_text())
    return m.get("generator") == "krit" and isinstance(m.get("krit_version"), str)


# ------------------------------------------------------------------------ ownership (item 3)


def test_user_folder_with_own_manifest_is_refused(cli, tmp_path):
    out = tmp_path / "W"
    out.mkdir()
    (out / "manifest.json").write_text('{"project": "my thesis", "files": ["index.html"]}\n')
    (out / "index.html").write_text("<html>mine</html>")
    r = _run(cli, out)
    assert r.exit_code == 2, r.stderr
    assert "not a krit output" in r.stderr and "nothing was run" not in r.stdout
    assert (out / "manifest.json").read_text().startswith('{"project"')
    assert (out / "index.html").read_text() == "<html>mine</html>"


@pytest.mark.parametrize("manifest", ["not json at all", "[1, 2]", '{"generator": "krit"}',
                                      '{"generator": "someone-else", "krit_version": "1"}', ""])
def test_manifest_without_marker_and_version_is_refused(tmp_path, manifest):
    out = tmp_path / "W"
    out.mkdir()
    (out / "manifest.json").write_text(manifest)
    with pytest.raises(OutputError, match="not a krit output"):
        check_output_dir(out)
    assert (out / "manifest.json").read_text() == manifest


def test_krit_output_is_replaced_and_carries_marker(cli, tmp_path):
    out = tmp_path / "o"
    assert _run(cli, out).exit_code == 0
    assert _is_krit_output(out)
    before = (out / "manifest.json").stat().st_ino
    assert _run(cli, out).exit_code == 0  # its own output: replaced
    assert (out / "manifest.json").stat().st_ino != before


def test_krit_output_with_a_user_file_added_is_refused(cli, tmp_path):
    out = tmp_path / "o"
    assert _run(cli, out).exit_code == 0
    (out / "my_notes.txt").write_text("keep")
    r = _run(cli, out)
    assert r.exit_code == 2 and "my_notes.txt" in r.stderr
    assert (out / "my_notes.txt").read_text() == "keep"


def test_legacy_krit_manifest_without_marker_is_still_krits(tmp_path):
    out = tmp_path / "old"
    out.mkdir()
    (out / "manifest.json").write_text(json.dumps({"krit_version": "0.1.0", "kind": "continuation", "study": {},
                                                   "files": ["branches.csv", "manifest.json"]}))
    (out / "branches.csv").write_text("x\n")
    check_output_dir(out)  # no exception


# ------------------------------------------------------------------------ unusable targets (item 4)


def test_out_under_a_file_exit_2_before_work(cli, tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    r = _run(cli, f / "sub")
    assert r.exit_code == 2 and "not a directory" in r.stderr, r.stderr
    assert f.read_text() == "x"


@pytest.mark.parametrize("target", [".", "..", "/"])
def test_out_working_directory_or_above_refused(cli, tmp_path, monkeypatch, target):
    work = tmp_path / "a" / "b"
    work.mkdir(parents=True)
    monkeypatch.chdir(work)
    r = _run(cli, target)
    assert r.exit_code == 2 and "working directory" in r.stderr, r.stderr


def test_name_too_long_exit_2(cli, tmp_path):
    r = _run(cli, tmp_path / ("n" * 300))
    assert r.exit_code == 2 and "too long" in r.stderr, r.stderr
    r = _run(cli, tmp_path / ("n" * 250))  # fits alone, but not with the staging prefix/suffix
    assert r.exit_code == 2 and "too long" in r.stderr, r.stderr


def test_unwritable_parent_exit_2(cli):
    r = _run(cli, "/proc/self/krit-out")
    assert r.exit_code == 2 and "cannot" in r.stderr, r.stderr


def test_nothing_created_for_refused_targets(cli, tmp_path):
    r = _run(cli, tmp_path / "deep" / ("n" * 300))
    assert r.exit_code == 2
    assert not (tmp_path / "deep").exists()


# ------------------------------------------------------------------------ umask (item 9)


def test_umask_is_honoured(cli, tmp_path):
    old = os.umask(0o022)
    try:
        out = tmp_path / "o22"
        assert _run(cli, out).exit_code == 0
        assert stat.S_IMODE(out.stat().st_mode) == 0o755
        assert {stat.S_IMODE(f.stat().st_mode) for f in out.iterdir()} == {0o644}
        os.umask(0o077)
        out2 = tmp_path / "o77"
        assert _run(cli, out2).exit_code == 0
        assert stat.S_IMODE(out2.stat().st_mode) == 0o700
        assert {stat.S_IMODE(f.stat().st_mode) for f in out2.iterdir()} == {0o600}
    finally:
        os.umask(old)


# ------------------------------------------------------------------------ swap, leftovers, symlinks (item 12)


def test_swap_never_leaves_old_output_only_in_hidden_name(tmp_path, monkeypatch):
    out = tmp_path / "o"
    with staged_directory(out) as st:
        (st / "manifest.json").write_text(json.dumps({"generator": "krit", "krit_version": "x", "files": ["a"]}))
        (st / "a").write_text("1")
    renames = []
    real_rename = os.rename
    monkeypatch.setattr(atomic.os, "rename", lambda a, b: (renames.append((a, b)), real_rename(a, b))[1])
    with staged_directory(out) as st:
        (st / "manifest.json").write_text(json.dumps({"generator": "krit", "krit_version": "x", "files": ["a"]}))
        (st / "a").write_text("2")
    assert (out / "a").read_text() == "2"
    if atomic.exchange_supported(tmp_path):
        assert renames == []  # one renameat2(RENAME_EXCHANGE): the target name always holds a complete output
    assert [p.name for p in tmp_path.iterdir()] == ["o"]


def test_leftovers_of_a_killed_run_are_cleaned_and_recovered(cli, tmp_path):
    out = tmp_path / "o"
    assert _run(cli, out).exit_code == 0
    # a run killed between the two renames of the old scheme: only .o.old-* holds the output
    os.rename(out, tmp_path / ".o.old-abc12345")
    (tmp_path / ".o.tmp-deadbeef").mkdir()
    (tmp_path / ".o.tmp-deadbeef" / "branches.csv").write_text("partial")
    (tmp_path / ".other.tmp-keepme").mkdir()  # another target's: not ours to touch
    check_and_recover = atomic.recover_leftovers
    check_and_recover(out)
    assert _is_krit_output(out)
    assert sorted(p.name for p in tmp_path.iterdir()) == [".other.tmp-keepme", "o"]
    assert _run(cli, out).exit_code == 0


def test_symlinked_out_keeps_the_link(cli, tmp_path):
    target = tmp_path / "real"
    assert _run(cli, target).exit_code == 0
    link = tmp_path / "link"
    link.symlink_to(target)
    assert _run(cli, link).exit_code == 0
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert _is_krit_output(target)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link", "real"]
