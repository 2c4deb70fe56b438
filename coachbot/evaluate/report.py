"""Where in the world the coach spoke: hand-written SVG and HTML reports of evaluated logs.

Grid scenarios (evacuation, sudoku, two-rewards, treasure, minesweeper) get one heatmap per
domain: the world drawn from the ``domain.toml`` attached to the logs (walls, exits, fires,
filled Sudoku cells), with each square shaded by how many coach utterances were made while the
human (or the agent) stood there, pooled over every session of that domain. Scenarios without a
grid (tabletop) get a timeline per session: one tick per coach utterance, by seconds since start.
No dependencies: the SVG is built as strings, and text is escaped.
"""

from __future__ import annotations

from html import escape
from typing import Any

CELL = 22  # pixels per grid square
MAX_TIMELINES = 40
_COLOURS = {"red": "#d62728", "orange": "#ff7f0e", "yellow": "#e6c619", "green": "#2ca02c", "blue": "#1f77b4",
            "purple": "#9467bd"}


def world_grid(scenario: str, domain_toml: str | None) -> dict[tuple[int, int], str] | None:
    """Square -> ``wall | floor | exit | fire | <colour name>`` from a log's attached domain file.

    Returns None when there is no attachment, the scenario has no grid, or the file does not load
    (the report then draws the bounding box of the utterance squares).
    """
    from coachbot.errors import CoachbotError
    from coachbot.registry import load_domain, spec

    entry = spec(scenario)
    if not domain_toml or entry is None or not entry.grid:
        return None
    try:
        domain = load_domain(entry, domain_toml, "domain.toml")
    except (CoachbotError, ValueError, KeyError, TypeError):
        return None
    cells: dict[tuple[int, int], str] = {}
    if entry.grid == "terrain":
        for r, row in enumerate(domain.terrain):
            for c, ch in enumerate(row):
                cells[(r, c)] = {"#": "wall", "E": "exit", "F": "fire"}.get(ch, "floor")
    elif entry.grid == "board":
        size = int(round(len(domain.board) ** 0.5))
        for i, v in enumerate(domain.board):
            cells[divmod(i, size)] = domain.colours[v] if v >= 0 else "floor"
    elif hasattr(domain, "passable"):
        for (r, c), ok in _enumerate(domain.passable):
            cells[(r, c)] = "floor" if ok else "wall"
    return cells or None


def _has_grid(scenario: str) -> bool:
    """Whether the report draws a grid for the scenario (ids not registered: the utterance squares)."""
    from coachbot.registry import spec

    entry = spec(scenario)
    return entry is None or bool(entry.grid)


def _enumerate(array) -> list[tuple[tuple[int, int], bool]]:
    return [((r, c), bool(v)) for r, row in enumerate(array.tolist()) for c, v in enumerate(row)]


def _fill(kind: str) -> str:
    return {"wall": "#444", "floor": "#fafafa", "exit": "#8fd18f", "fire": "#f4a582"}.get(kind, _COLOURS.get(kind, "#ddd"))


def _heatmap(title: str, grid: dict[tuple[int, int], str] | None, counts: dict[tuple[int, int], int],
             y0: int) -> tuple[list[str], int, int]:
    squares = set(grid or {}) | set(counts)
    if not squares:
        return [], 0, 0
    h = max(r for r, _ in squares) + 1
    w = max(c for _, c in squares) + 1
    top = max(counts.values(), default=1)
    out = [f'<text x="4" y="{y0 + 14}" font-size="13" font-family="sans-serif">{escape(title)}</text>']
    gy = y0 + 22
    for (r, c) in sorted(squares):
        kind = (grid or {}).get((r, c), "floor")
        out.append(f'<rect x="{4 + c * CELL}" y="{gy + r * CELL}" width="{CELL}" height="{CELL}" '
                   f'fill="{_fill(kind)}" stroke="#bbb" stroke-width="0.5"/>')
    for (r, c), n in sorted(counts.items()):
        out.append(f'<rect x="{4 + c * CELL}" y="{gy + r * CELL}" width="{CELL}" height="{CELL}" fill="#08519c" '
                   f'fill-opacity="{0.15 + 0.75 * n / top:.3f}"><title>row {r}, col {c}: {n} '
                   f'utterance{"s" if n != 1 else ""}</title></rect>')
        out.append(f'<text x="{4 + c * CELL + CELL // 2}" y="{gy + r * CELL + CELL // 2 + 4}" font-size="9" '
                   f'text-anchor="middle" fill="#fff" font-family="sans-serif">{n}</text>')
    return out, 8 + w * CELL, 22 + h * CELL + 12


def _timeline(title: str, times: list[float], y0: int, width: int = 600) -> tuple[list[str], int, int]:
    span = max(times, default=0.0) or 1.0
    out = [f'<text x="4" y="{y0 + 12}" font-size="12" font-family="sans-serif">{escape(title)}</text>',
           f'<line x1="4" y1="{y0 + 26}" x2="{4 + width}" y2="{y0 + 26}" stroke="#888"/>']
    for t in times:
        x = 4 + width * t / span
        out.append(f'<line x1="{x:.1f}" y1="{y0 + 18}" x2="{x:.1f}" y2="{y0 + 34}" stroke="#08519c" stroke-width="2">'
                   f'<title>{t:.2f} s</title></line>')
    out.append(f'<text x="{8 + width}" y="{y0 + 30}" font-size="10" font-family="sans-serif">{span:.1f} s</text>')
    return out, width + 60, 44


def svg_report(sessions: list[dict[str, Any]]) -> str:
    """One SVG document: a heatmap per grid domain, then timelines for sessions without a grid.

    Args:
        sessions: Evaluated sessions (from :func:`coachbot.evaluate.logs.evaluate_logs` with
            ``with_domain=True``; without it, grids fall back to the utterance squares' bounding box).
    """
    groups: dict[tuple[str, str], dict[str, Any]] = {}
    timelines: list[dict] = []
    for s in sessions:
        if s.get("coach_cells") and _has_grid(s["scenario"]):
            g = groups.setdefault((s["scenario"], s.get("domain") or "?"),
                                  {"counts": {}, "sessions": 0, "toml": s.get("domain_toml")})
            g["sessions"] += 1
            for r, c in s["coach_cells"]:
                g["counts"][(r, c)] = g["counts"].get((r, c), 0) + 1
        else:
            timelines.append(s)
    parts: list[str] = []
    y, width = 4, 300
    for (scenario, domain), g in groups.items():
        title = f"{scenario} / {domain}: where the coach spoke ({g['sessions']} sessions)"
        body, w, h = _heatmap(title, world_grid(scenario, g["toml"]), g["counts"], y)
        parts += body
        y += h
        width = max(width, w, 8 * len(title))
    for s in timelines[:MAX_TIMELINES]:
        title = f"{s['scenario']} seed {s.get('seed')} ({s['condition']}): {len(s.get('coach_times', []))} utterances"
        body, w, h = _timeline(title, s.get("coach_times", []), y)
        parts += body
        y += h
        width = max(width, w)
    if not parts:
        parts.append('<text x="4" y="18" font-size="13" font-family="sans-serif">no coach utterances</text>')
        y = 30
    head = (f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{y + 4}" '
            f'viewBox="0 0 {width} {y + 4}">')
    return "\n".join([head, *parts, "</svg>"]) + "\n"


def html_report(result: dict[str, Any]) -> str:
    """A standalone HTML page: the pooled table, the per-session table and the SVG report."""
    pooled = result["pooled"]
    cols = [c for c in dict.fromkeys(k for r in pooled for k in r) if c != "outcomes"]

    def table(rows: list[dict], columns: list[str]) -> str:
        head = "".join(f"<th>{escape(c)}</th>" for c in columns)
        body = "".join("<tr>" + "".join(f"<td>{escape(_fmt(r.get(c)))}</td>" for c in columns) + "</tr>" for r in rows)
        return f"<table><tr>{head}</tr>{body}</table>"

    from coachbot.evaluate.commands import SESSION_COLUMNS

    errors = "".join(f"<li>{escape(e['path'])}: {escape(e['error'])}</li>" for e in result["errors"])
    return ("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>coachbot eval</title><style>"
            "body{font-family:sans-serif}table{border-collapse:collapse;margin:1em 0}"
            "td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}</style></head><body>"
            f"<h1>coachbot eval: {len(result['sessions'])} sessions</h1>"
            f"<p>truncated logs: {result['truncated']}; unreadable: {len(result['errors'])}</p>"
            + (f"<ul>{errors}</ul>" if errors else "")
            + "<h2>Pooled per scenario and condition</h2>" + table(pooled, cols)
            + "<h2>Where the coach spoke</h2>" + svg_report(result["sessions"])
            + "<h2>Sessions</h2>" + table(result["sessions"], SESSION_COLUMNS)
            + "</body></html>\n")


def _fmt(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)
