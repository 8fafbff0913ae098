"""Special-point labels of bifurcation diagrams (issue 15 item 12): labels of points of different
kinds on the same spot are merged ("BP1 = LP2"), and no two labels overprint: their bounding
boxes, measured by matplotlib's renderer on the finished figure, do not intersect (a dense
synthetic case here; figure 5 in tests/test_fig_studies.py)."""

from __future__ import annotations

import itertools

import numpy as np


def label_overlaps(fig) -> list[tuple[str, str]]:
    """Pairs of special-point labels (and other annotations) whose boxes intersect."""
    renderer = fig.canvas.get_renderer()
    found = []
    for ax in fig.axes:
        boxes = [(t.get_text(), t.get_window_extent(renderer)) for t in ax.texts]
        found += [(a, b) for (a, ba), (b, bb) in itertools.combinations(boxes, 2) if ba.overlaps(bb)]
    return found


def test_dense_labels_are_merged_or_moved_apart():
    from krit_cli.numerics.core.results import SpecialKind
    from krit_cli.reports.plotting import build_diagram

    x = np.linspace(-1.0, 1.0, 200)
    curves = [(x, x ** 2, np.zeros(200, dtype=int)), (x, -x ** 2, np.ones(200, dtype=int))]
    specials = [(f"H{i + 1}", SpecialKind.HB, 0.02 * i, [0.0004 * i * i]) for i in range(8)]  # a tight cluster
    specials += [("BP1", SpecialKind.BP, 0.5, [0.25]), ("LP2", SpecialKind.LP, 0.5, [0.25])]  # one spot, two kinds
    fig = build_diagram([("y", curves)], specials, [], [], title="dense", xlabel="mu", dpi=100)
    texts = [t.get_text() for t in fig.axes[0].texts]
    assert "BP1 = LP2" in texts and len(texts) == 9
    assert label_overlaps(fig) == []


def test_without_spreading_the_cluster_overprints(monkeypatch):
    """The check above can fail: with the labels left at their first slot they intersect."""
    from krit_cli.numerics.core.results import SpecialKind
    from krit_cli.reports import plotting

    monkeypatch.setattr(plotting, "spread_labels", lambda fig, labels, obstacles=(): None)
    x = np.linspace(-1.0, 1.0, 200)
    specials = [(f"H{i + 1}", SpecialKind.HB, 0.02 * i, [0.0004 * i * i]) for i in range(8)]
    fig = plotting.build_diagram([("y", [(x, x ** 2, np.zeros(200, dtype=int))])], specials, [], [], title="dense",
                                 xlabel="mu", dpi=100)
    assert label_overlaps(fig)


def test_title_shows_the_parameters_a_set_override_gave(cli, tmp_path, write_study, monkeypatch):
    from krit_cli.reports import plotting
    from krit_cli.reports import trim as trim_report  # it calls its own imported name `render`

    figs, real = [], plotting.render
    monkeypatch.setattr(trim_report, "render", lambda fig, formats, dpi: (figs.append(fig), real(fig, formats, dpi))[1])
    path = write_study("""
        kind: trim
        name: titled
        model: fighter_open
        parameters: {altitude: 3000.0}
        demand: {speed: [140.0, 150.0], gamma: 0.0}
        trim:
          fixed: {eta: 0.0, phi: 0.0}
          guess: {alpha: 8.0, theta: 8.0, phi_s: -2.0, thrust: 10000.0}
        """)
    r = cli("run", str(path), "--out", str(tmp_path / "out"), "--set", "parameters.altitude=2500")
    assert r.exit_code == 0, r.output
    (fig,) = figs
    assert fig._suptitle.get_text() == "titled (altitude = 2500)"


def test_legend_sits_outside_the_data():
    from krit_cli.numerics.core.results import SpecialKind
    from krit_cli.reports.plotting import build_diagram

    x = np.linspace(-1.0, 1.0, 50)
    curves = [(x, x, np.array([0, 1, 2, 3] * 12 + [0, 0]))]
    specials = [("H1", SpecialKind.HB, 0.0, [0.0, 0.0]), ("LP1", SpecialKind.LP, 0.5, [0.5, 0.5]),
                ("BP1", SpecialKind.BP, -0.5, [-0.5, -0.5])]
    fig = build_diagram([("y", curves), ("z", curves)], specials, [], [], title="legend", xlabel="mu", dpi=100)
    renderer = fig.canvas.get_renderer()
    fig.canvas.draw()
    (leg,) = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    lb = leg.get_window_extent(renderer)
    assert len(leg.get_texts()) == 7
    for ax in fig.axes:
        assert not lb.overlaps(ax.get_window_extent(renderer))  # not on any panel
    assert not lb.overlaps(fig._suptitle.get_window_extent(renderer))  # nor on the title
