"""Per-run costs a batch of small studies pays (issue 15 item 15), without skipping work:

* inside a staging folder the report files are written directly and fsynced once, by the stage,
  before it is swapped in (the stage is invisible until then): per run one fsync per file plus the
  stage folder and its parent, not three per file; outside a stage a file still goes through a
  temporary name, fsync and rename;
* the PNG is the same image at a faster zlib level (pixels compared with PIL's decoder).
"""

from __future__ import annotations

import io
import os

import numpy as np


def test_files_in_a_stage_are_fsynced_once_each(tmp_path, monkeypatch):
    from krit_cli.reports import atomic

    calls = []
    real = os.fsync
    monkeypatch.setattr(atomic.os, "fsync", lambda fd: (calls.append(fd), real(fd))[1])
    target = tmp_path / "out"
    with atomic.staged_directory(target) as stage:
        for name in ("a.csv", "b.png", "manifest.json"):
            atomic.write_text_atomic(stage / name, name)
        assert sorted(os.listdir(stage)) == ["a.csv", "b.png", "manifest.json"]  # no temporary names
    assert len(calls) == 3 + 2  # each file once, the stage, the parent after the swap
    assert (target / "b.png").read_text() == "b.png"
    assert (target / "a.csv").stat().st_mode & 0o777 == 0o666 & ~atomic.current_umask()
    calls.clear()
    atomic.write_text_atomic(tmp_path / "plain.txt", "x")  # not in a stage: temp file, fsync, rename, dir fsync
    assert len(calls) == 2 and (tmp_path / "plain.txt").read_text() == "x"
    assert not [n for n in os.listdir(tmp_path) if n.endswith(".tmp")]


def test_png_is_the_same_image():
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from PIL import Image

    from krit_cli.reports.plotting import new_figure, render

    fig = new_figure(4, 3, 100)
    ax = fig.subplots()
    ax.plot(np.linspace(0, 1, 50), np.sin(np.linspace(0, 6, 50)), label="x")
    ax.legend()
    png = render(fig, ["png"], 100)["png"]
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    want = np.asarray(canvas.buffer_rgba())
    got = np.asarray(Image.open(io.BytesIO(png)).convert("RGBA"))
    assert got.shape == want.shape and np.array_equal(got, want)
