"""Bifurcation-diagram drawing in the paper's style (Goman & Khramtsovsky 1998, fig. 5).

Solid: stable; dashed: aperiodically unstable; dash-dot: oscillatory unstable;
dotted: mixed. Special points: LP squares, BP triangles, Hopf circles, labelled
LP1, BP1, H1, ... Uses matplotlib's object API (no pyplot, no GUI backend).
"""

from __future__ import annotations

import contextlib
import io

import numpy as np

from ..numerics.core.results import SpecialKind, Stability

LINESTYLES = {
    Stability.STABLE: "-",
    Stability.APERIODIC: "--",
    Stability.OSCILLATORY: "-.",
    Stability.MIXED: ":",
}
STYLE_LABELS = {
    Stability.STABLE: "stable",
    Stability.APERIODIC: "unstable (aperiodic)",
    Stability.OSCILLATORY: "unstable (oscillatory)",
    Stability.MIXED: "unstable (mixed)",
}
def figure_title(study, max_len: int = 110) -> str:
    """A figure title built from what the run used: the study's ``plot.title`` (else its name)
    and the model parameters the study sets, with their values after ``--set`` overrides
    ("fig09a_gain_plane (K_omega = 9, phi_s = -25)"), cut to ``max_len`` characters."""
    plot = getattr(study, "plot", None)
    base = getattr(plot, "title", None) or study.name
    params = ", ".join(f"{k} = {v:g}" for k, v in (getattr(study, "parameters", None) or {}).items())
    if not params:
        return base
    text = f"{base} ({params})"
    return text if len(text) <= max_len else text[: max_len - 4] + "...)"


def new_figure(width: float, height: float, dpi: int):
    """A matplotlib Figure [inches] on an Agg canvas (object API: no pyplot, no GUI backend)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=dpi)
    FigureCanvasAgg(fig)
    return fig


_MARK = {"text": None}


@contextlib.contextmanager
def figure_mark(text):
    """Within this block :func:`render` stamps ``text`` (e.g. "INTERRUPTED (SIGINT)") across
    every figure, large and red, so that a partial report is never mistaken for a full one."""
    before = _MARK["text"]
    _MARK["text"] = text
    try:
        yield
    finally:
        _MARK["text"] = before


def render(fig, formats, dpi: int) -> dict[str, bytes]:
    """The figure encoded in each of ``formats`` (png, pdf, svg): format -> bytes.

    PNG at zlib level 3 instead of PIL's 6: the same pixels, about 12 % larger files, half the
    encoding time (a tenth of a small study's run in a batch)."""
    if _MARK["text"]:
        fig.text(0.5, 0.5, _MARK["text"], ha="center", va="center", rotation=20, fontsize=28, color="red",
                 alpha=0.45, weight="bold", zorder=1000, gid="krit-interrupted-mark")
    out = {}
    for fmt in formats:
        buf = io.BytesIO()
        extra = {"pil_kwargs": {"compress_level": 3}} if fmt == "png" else {}
        fig.savefig(buf, format=fmt, dpi=dpi, **extra)
        out[fmt] = buf.getvalue()
    return out


MARKERS = {SpecialKind.LP: ("s", "LP", "fold (LP)"), SpecialKind.BP: ("^", "BP", "branch point (BP)"),
           SpecialKind.HB: ("o", "H", "Hopf (H)"), SpecialKind.LIM: ("D", "LIM", "surface at a limit (LIM)"),
           SpecialKind.UZ: ("X", "UZ", "user point (UZ)")}


def stability_runs(stability: np.ndarray) -> list[tuple[int, int, int]]:
    """Maximal runs ``(start, stop, code)`` of equal stability; ``stop`` exclusive."""
    runs = []
    m = len(stability)
    i = 0
    while i < m:
        j = i + 1
        while j < m and stability[j] == stability[i]:
            j += 1
        runs.append((i, j, int(stability[i])))
        i = j
    return runs


def merge_coincident(specials, panel: int, curves, rel: float = 0.005):
    """Group special points of one kind that fall on the same spot of panel ``panel``.

    Returns [(labels, kind, x, y)]; points closer than ``rel`` of the data span in both
    axes share one marker (e.g. symmetric Hopf points projected onto the same state).
    """
    xs = [c[0] for c in curves] + [np.array([s[2] for s in specials])]
    ys = [c[1] for c in curves] + [np.array([s[3][panel] for s in specials])]
    xall = np.concatenate([np.ravel(v) for v in xs]) if xs else np.zeros(1)
    yall = np.concatenate([np.ravel(v) for v in ys]) if ys else np.zeros(1)
    xspan = float(np.ptp(xall)) if xall.size else 1.0
    yspan = float(np.ptp(yall)) if yall.size else 1.0
    xspan = xspan if xspan > 0 else 1.0
    yspan = yspan if yspan > 0 else 1.0
    groups = []
    for label, kind, sx, sys_ in specials:
        sy = sys_[panel]
        for g in groups:
            if g[1] == kind and abs(g[2] - sx) <= rel * xspan and abs(g[3] - sy) <= rel * yspan:
                g[0].append(label)
                break
        else:
            groups.append(([label], kind, sx, sy))
    return groups


ORBIT_MARKERS = {"LPC": "D", "PD": "v", "NS": "p", "BPC": "^"}


def _orbit_curves(ax, families, panel, used):
    """Amplitude diagram (Goman & Khramtsovsky 1998, fig. 6): max and min of the state over
    each orbit vs the parameter; ``stable`` codes: 1 stable (solid, filled markers), 0 unstable
    (dashed, open markers), 2 stability unreliable (|mu_triv - 1| too large: dotted); each family
    labelled by its name (its Hopf point) at its last orbit."""
    for f, fam in enumerate(families):
        name, x, ymax, ymin, stable = fam["name"], fam["param"], fam["max"][panel], fam["min"][panel], fam["stable"]
        if len(x) == 0:
            continue
        color = f"C{f % 10}"
        for i, j, code in stability_runs(np.asarray(stable, dtype=int)):
            stop = min(j + 1, len(x))
            used.add(code)
            style = {1: "-", 0: "--"}.get(code, ":")
            for y in (ymax, ymin):
                ax.plot(x[i:stop], y[i:stop], color=color, linestyle=style, linewidth=1.0,
                        marker="o" if code in (0, 1) else None, markersize=2.5, markevery=max(1, (stop - i) // 12),
                        markerfacecolor=color if code == 1 else "white", markeredgewidth=0.7)
        ax.annotate(f"{name} orbits", (x[-1], ymax[-1]), textcoords="offset points", xytext=(-4, 5 + 9 * (f % 3)), ha="right",
                    fontsize=7, color=color)
        for lab, kind, sx, symax, symin in fam["specials"]:
            m = ORBIT_MARKERS.get(kind, "*")
            used.add(kind)
            for y in (symax[panel], symin[panel]):
                ax.plot([sx], [y], marker=m, color=color, markerfacecolor="white", markersize=5, linestyle="none",
                        zorder=6)
            ax.annotate(lab, (sx, symax[panel]), textcoords="offset points", xytext=(4, -9), fontsize=7, color=color)


def draw_diagram(panels, specials, failures, notes, *, title, xlabel, dpi, formats, xlim=None,
                 orbits=None) -> dict[str, bytes]:
    """Render the figure of :func:`build_diagram`; returns {format: bytes}."""
    fig = build_diagram(panels, specials, failures, notes, title=title, xlabel=xlabel, dpi=dpi, xlim=xlim,
                        orbits=orbits)
    return render(fig, formats, dpi)


#: offsets [points] and alignment tried in turn for a special-point label until it overprints no other
LABEL_SLOTS = [(4, 4, "left"), (-4, 4, "right"), (4, -12, "left"), (-4, -12, "right"), (4, 14, "left"),
               (-4, 14, "right"), (4, -22, "left"), (-4, -22, "right"), (4, 24, "left"), (-4, 24, "right"),
               (4, -32, "left"), (-4, -32, "right"), (4, 34, "left"), (-4, 34, "right")]


def merged_labels(groups, rel: float = 0.005, spans=(1.0, 1.0)):
    """Join the groups of :func:`merge_coincident` that sit on the same spot although of different
    kinds (a branch point that is also a fold): [(text, [kinds], x, y)] with the labels of one kind
    joined by "," and of different kinds by " = " (e.g. "P2 = LP3")."""
    out = []
    for labels, kind, sx, sy in groups:
        for g in out:
            if abs(g[2] - sx) <= rel * spans[0] and abs(g[3] - sy) <= rel * spans[1]:
                g[0].append(",".join(labels))
                g[1].append(kind)
                break
        else:
            out.append(([",".join(labels)], [kind], sx, sy))
    return [(" = ".join(t), kinds, x, y) for t, kinds, x, y in out]


def spread_labels(fig, labels, obstacles=()) -> None:
    """Move each special-point label (matplotlib Annotations, in order) to the first slot of
    :data:`LABEL_SLOTS` where its box, measured by the figure's renderer, meets neither a label
    placed before nor an ``obstacles`` box; a label that finds no free slot keeps the last one."""
    renderer = fig.canvas.get_renderer()
    for ax in fig.axes:  # the view limits as drawn (autoscaling is lazy)
        ax.get_xlim(), ax.get_ylim()
    placed = [o.get_window_extent(renderer) for o in obstacles]
    for ann in labels:
        for dx, dy, ha in LABEL_SLOTS:
            ann.xyann = (dx, dy)
            ann.set_horizontalalignment(ha)
            box = ann.get_window_extent(renderer)
            if not any(box.overlaps(b) for b in placed):
                break
        placed.append(box)


def build_diagram(panels, specials, failures, notes, *, title, xlabel, dpi, xlim=None, orbits=None):
    """The bifurcation-diagram Figure (see :func:`draw_diagram` for the arguments).

    ``panels``: list of (ylabel, [(x, y, stability) per branch]);
    ``specials``: list of (label, kind, x, [y per panel]);
    ``failures``: list of (x, [y per panel], text) marking where failed branches stopped;
    ``notes``: failure texts printed on the figure; ``xlim``: the parameter window;
    ``orbits``: periodic-orbit families, dicts with name, param (m,), max / min (per panel, (m,)),
    stable (m,) int (1 stable, 0 unstable, 2 unreliable), specials [(label, kind, x, [ymax per panel], [ymin per panel])].
    """
    from matplotlib.lines import Line2D

    n = max(1, len(panels))
    fig = new_figure(7.0, 2.6 * n + 0.9, dpi)  # grows below by the legend's rows
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    used_styles = set()
    used_kinds = set()
    used_orbit = set()
    point_labels, other_labels = [], []
    for a, (ylabel, curves) in enumerate(panels):
        ax = axes[a]
        for x, y, stab in curves:
            for i, j, code in stability_runs(stab):
                stop = min(j + 1, len(x))
                if 0 <= code <= 3:
                    st = Stability(code)
                    used_styles.add(st)
                    ax.plot(x[i:stop], y[i:stop], color="black", linestyle=LINESTYLES[st], linewidth=1.3)
                else:  # stability unknown (non-finite Jacobian)
                    used_styles.add(None)
                    ax.plot(x[i:stop], y[i:stop], color="0.6", linestyle=":", linewidth=1.0)
        groups = merge_coincident(specials, a, curves)
        for labels, kind, sx, sy in groups:
            used_kinds.add(kind)
            ax.plot([sx], [sy], marker=MARKERS[kind][0], color="black", markerfacecolor="white", markersize=6,
                    zorder=5)
        xs = np.concatenate([np.ravel(c[0]) for c in curves] + [np.array([g[2] for g in groups])])
        ys = np.concatenate([np.ravel(c[1]) for c in curves] + [np.array([g[3] for g in groups])])
        spans = tuple(float(np.ptp(v)) if v.size and np.ptp(v) > 0 else 1.0 for v in (xs, ys))
        for text, kinds, sx, sy in merged_labels(groups, spans=spans):
            point_labels.append(ax.annotate(text, (sx, sy), textcoords="offset points", xytext=(4, 4), fontsize=8,
                                            zorder=7))
        for fx, fys, text in failures:
            ax.plot([fx], [fys[a]], marker="X", color="red", markersize=9, zorder=6)
            right_half = xlim is not None and fx > 0.5 * (xlim[0] + xlim[1])
            other_labels.append(ax.annotate(text, (fx, fys[a]), textcoords="offset points",
                                            xytext=(-6 if right_half else 6, -12), ha="right" if right_half else "left",
                                            fontsize=7, color="red"))
        if orbits:
            n_texts = len(ax.texts)
            _orbit_curves(ax, orbits, a, used_orbit)
            other_labels += list(ax.texts[n_texts:])
        ax.set_ylabel(ylabel)
        ax.grid(True, linewidth=0.3, alpha=0.5)
    axes[-1].set_xlabel(xlabel)
    if xlim is not None:
        pad = 0.02 * (xlim[1] - xlim[0])
        axes[-1].set_xlim(xlim[0] - pad, xlim[1] + pad)
    handles = [Line2D([], [], color="black", linestyle=LINESTYLES[s], label=STYLE_LABELS[s]) for s in Stability
               if s in used_styles]
    if None in used_styles:
        handles.append(Line2D([], [], color="0.6", linestyle=":", label="stability unknown"))
    handles += [Line2D([], [], color="black", marker=MARKERS[k][0], markerfacecolor="white", linestyle="none",
                       label=MARKERS[k][2]) for k in MARKERS if k in used_kinds]
    if 1 in used_orbit:
        handles.append(Line2D([], [], color="0.3", marker="o", markersize=3, label="stable orbits: max / min"))
    if 0 in used_orbit:
        handles.append(Line2D([], [], color="0.3", linestyle="--", marker="o", markersize=3, markerfacecolor="white",
                              label="unstable orbits: max / min"))
    if 2 in used_orbit:
        handles.append(Line2D([], [], color="0.3", linestyle=":", label="orbits, stability unreliable"))
    handles += [Line2D([], [], color="0.3", marker=m, markerfacecolor="white", linestyle="none", label=k)
                for k, m in ORBIT_MARKERS.items() if k in used_orbit]
    if failures:
        handles.append(Line2D([], [], color="red", marker="X", linestyle="none", label="branch failed here"))
    legend_rows = -(-len(handles) // 3)
    if handles:  # above the top panel, outside the data (3 columns)
        axes[0].legend(handles=handles, fontsize=7, loc="lower left", bbox_to_anchor=(0.0, 1.01, 1.0, 0.1),
                       mode="expand", ncol=3, frameon=False, borderaxespad=0.0)
    full_title = title + ("  [FAILED: see manifest.json]" if notes else "")
    fig.suptitle(full_title, fontsize=10, color="red" if notes else "black")
    if notes:
        text = "\n".join(notes[:6]) + ("\n..." if len(notes) > 6 else "")
        fig.text(0.01, 0.005, text, fontsize=6.5, color="red", va="bottom", ha="left", wrap=True)
    # fixed margins in inches (tight_layout costs ~0.25 s per figure)
    bottom_in = 0.55 + (0.13 * min(len(notes), 7) + 0.1 if notes else 0.0)
    top_in = 0.45 + 0.15 * legend_rows
    fig.set_size_inches(7.0, 2.6 * n + 0.85 + 0.15 * legend_rows)
    height = fig.get_figheight()
    fig.subplots_adjust(left=0.12, right=0.97, top=1.0 - top_in / height, bottom=bottom_in / height, hspace=0.12)
    spread_labels(fig, point_labels, obstacles=other_labels)
    return fig


def draw_orbit_projections(orbits, pairs, *, title, cbar_label, dpi, formats) -> dict[str, bytes]:
    """Projections of the orbits of one family (Goman & Khramtsovsky 1998, figs 7-8), one panel
    per axis pair, coloured by the parameter value (colorbar); solid stable, dashed unstable.

    ``orbits``: list of (param, code, {axis name: (m,) samples}) with code 1 stable, 0 unstable,
    2 stability unreliable (dotted); ``pairs``: [(xlabel, ylabel,
    xkey, ykey)]."""
    from matplotlib import colormaps
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize
    from matplotlib.lines import Line2D

    n = max(1, len(pairs))
    width = 4.4 * n + 1.4
    fig = new_figure(width, 4.0, dpi)
    axes = fig.subplots(1, n, squeeze=False)[0]
    params = np.array([o[0] for o in orbits]) if orbits else np.zeros(1)
    lo, hi = float(params.min()), float(params.max())
    if hi <= lo:
        lo, hi = lo - 0.5, hi + 0.5
    norm = Normalize(lo, hi)
    cmap = colormaps["viridis"]
    for ax, (xl, yl, xk, yk) in zip(axes, pairs):
        for param, stable, data in orbits:
            style = {1: "-", 0: "--"}.get(int(stable), ":")
            ax.plot(data[xk], data[yk], color=cmap(norm(param)), linestyle=style, linewidth=0.9)
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.grid(True, linewidth=0.3, alpha=0.5)
    codes = {int(o[1]) for o in orbits}
    handles = [Line2D([], [], color="0.3", linestyle=ls, label=lab)
               for c, ls, lab in ((1, "-", "stable"), (0, "--", "unstable"), (2, ":", "stability unreliable"))
               if c in codes]
    if handles:
        axes[0].legend(handles=handles, fontsize=7, loc="best", framealpha=0.85)
    # fixed margins in inches: 0.75 left, 1.25 right (colorbar and its label)
    fig.subplots_adjust(left=0.75 / width, right=1.0 - 1.25 / width, top=0.88, bottom=0.14, wspace=0.85 / 4.4)
    cax = fig.add_axes([1.0 - 1.05 / width, 0.14, 0.18 / width, 0.74])
    fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), cax=cax, label=cbar_label)
    fig.suptitle(title, fontsize=10)
    return render(fig, formats, dpi)
