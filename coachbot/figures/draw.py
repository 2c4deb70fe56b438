"""Draw a figure spec (:mod:`coachbot.figures.charts`): an SVG with matplotlib (Agg), or the terminal with plotext.

Both libraries are imported inside the functions that use them, so importing this module (or
``coachbot --help``) loads neither.
"""

from __future__ import annotations

import textwrap
from pathlib import Path
from typing import Any

#: Reference marks (the thesis's values) are black, so they never read as one of the series.
REFERENCE_COLOUR = "black"
#: plotext markers, one per series (the terminal chart has no colours).
MARKERS = ("█", "▒", "░", "#", "@", "%", "+", "*")


def _errors(errors: list | None, n: int):
    """Matplotlib's yerr: a (2, n) array of below/above, or None."""
    if not errors or all(e is None for e in errors):
        return None
    low, high = [], []
    for e in (errors + [None] * n)[:n]:
        if isinstance(e, (list, tuple)):
            low.append(float(e[0]))
            high.append(float(e[1]))
        else:
            low.append(float(e or 0.0))
            high.append(float(e or 0.0))
    return [low, high]


def _bars(ax, panel: dict[str, Any]) -> None:
    groups, series = panel["groups"], panel["series"]
    width = 0.8 / max(1, len(series))
    centre: dict[tuple[str, str], float] = {}
    for k, s in enumerate(series):
        xs = [i - 0.4 + width * (k + 0.5) for i in range(len(groups))]
        values = [float("nan") if v is None else float(v) for v in s["values"]]
        ax.bar(xs, values, width, label=s["label"], yerr=_errors(s.get("errors"), len(values)), capsize=3,
               error_kw={"elinewidth": 0.8})
        centre.update({(g, s["label"]): x for g, x in zip(groups, xs)})
    ax.set_xticks(range(len(groups)))
    ax.set_xticklabels(["\n".join(textwrap.wrap(g, 16)) for g in groups], fontsize=8)
    for j, ref in enumerate(panel.get("references", [])):
        x = centre.get((ref["x"], ref.get("series")), groups.index(ref["x"]) if ref["x"] in groups else None)
        if x is None:
            continue
        ax.plot([x], [ref["y"]], marker="D", color=REFERENCE_COLOUR, linestyle="none", markersize=7,
                label="thesis's value" if j == 0 else None)
        ax.annotate(ref["label"].removeprefix("thesis: "), (x, ref["y"]), textcoords="offset points", xytext=(6, 4),
                    fontsize=7)


def _lines(ax, panel: dict[str, Any]) -> None:
    for s in panel["series"]:
        if not s["x"]:
            continue
        ax.errorbar(s["x"], s["y"], yerr=_errors(s.get("errors"), len(s["y"])), marker="o", capsize=3,
                    label=s["label"], linewidth=1.2, markersize=4)
    for ref in panel.get("references", []):
        if "vline" in ref:
            ax.axvline(ref["vline"], color=REFERENCE_COLOUR, linestyle="--", linewidth=1, label=ref["label"])
        elif ref.get("low") is not None:
            ax.errorbar([ref["x"]], [ref["y"]], yerr=[[ref["y"] - ref["low"]], [ref["high"] - ref["y"]]], marker="D",
                        color=REFERENCE_COLOUR, capsize=5, linestyle="none", label=ref["label"])
        else:
            ax.plot([ref["x"]], [ref["y"]], marker="D", color=REFERENCE_COLOUR, linestyle="none", label=ref["label"])


def write_svg(spec: dict[str, Any], path: str | Path) -> Path:
    """Write ``spec`` as an SVG at ``path``: one subplot per panel, the caption under them."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": "coachbot"}):  # text stays text
        return _write_svg(plt, spec, Path(path))


def _write_svg(plt, spec: dict[str, Any], out: Path) -> Path:
    panels = spec["panels"]
    n = len(panels)
    cols = min(n, 3)
    rows = -(-n // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(6.2 * cols, 4.6 * rows + 1.4), squeeze=False)
    for ax, panel in zip(axes.flat, panels):
        (_bars if panel["kind"] == "bars" else _lines)(ax, panel)
        ax.set_title(panel["title"], fontsize=9)
        ax.set_xlabel(panel["xlabel"], fontsize=8)
        ax.set_ylabel("\n".join(textwrap.wrap(panel["ylabel"], 40)), fontsize=8)
        if panel.get("xscale") == "log":
            ax.set_xscale("log")
        if panel.get("yscale") == "log":
            ax.set_yscale("log")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=6.5, loc="best")
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.suptitle(spec["title"], fontsize=11)
    fig.text(0.01, 0.005, "\n".join(textwrap.wrap(spec["caption"], 60 * cols + 40)), fontsize=7, va="bottom")
    fig.tight_layout(rect=(0, 1.3 / (4.6 * rows + 1.4), 1, 0.96))
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, format="svg", metadata={"Date": None})  # no date: the same run writes the same file
    plt.close(fig)
    return out


def terminal(spec: dict[str, Any], *, width: int | None = None, height: int = 22) -> str:
    """The figure drawn in text with plotext (one chart per panel), with the caption; returned, not printed."""
    import plotext as plt

    out = [spec["title"]]
    for panel in spec["panels"]:
        plt.clear_figure()
        plt.theme("clear")  # no colours: each series has its own marker, so the chart reads in any terminal
        plt.plotsize(width or 100, height)
        if panel["kind"] == "bars":
            labels = [s["label"] for s in panel["series"]]
            values = [[0.0 if v is None else float(v) for v in s["values"]] for s in panel["series"]]
            groups = [g[:18] for g in panel["groups"]]
            plt.multiple_bar(groups, values, labels=labels, marker=[MARKERS[i % len(MARKERS)] for i in range(len(labels))])
        else:
            for i, s in enumerate(panel["series"]):
                if s["x"]:
                    xs = list(s["x"])
                    plt.plot(xs, [float(y) for y in s["y"]], label=s["label"], marker=MARKERS[i % len(MARKERS)])
            for ref in panel.get("references", []):
                if "vline" in ref:
                    plt.vline(ref["vline"])
            if panel.get("xscale") == "log":
                plt.xscale("log")
            if panel.get("yscale") == "log":
                plt.yscale("log")
        out.append(f"  {panel['title']}")
        out.append(plt.uncolorize(plt.build()))
        out.append(f"x: {panel['xlabel']}{' (log scale)' if panel.get('xscale') == 'log' else ''}; "
                   f"y: {panel['ylabel']}{' (log scale)' if panel.get('yscale') == 'log' else ''}")
        refs = [r["label"] for r in panel.get("references", [])]
        if refs:
            out.append("reference marks: " + "; ".join(refs))
    plt.clear_figure()
    out.append(textwrap.fill(spec["caption"], width or 100))
    return "\n".join(out) + "\n"
