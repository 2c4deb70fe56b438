"""Where in the world the coach spoke, and how the sessions are spread: hand-written SVG and HTML reports.

Grid scenarios (evacuation, sudoku, two-rewards, treasure, minesweeper, navigation, fire rescue)
get one heatmap per domain and condition: the world drawn from the ``domain.toml`` attached to
the logs (walls, exits, fires, goals, coloured cells, filled Sudoku cells) behind the squares,
each shaded by how many coach utterances were made while the human (or the agent) stood there,
with row and column numbers and a legend. Sessions without a grid (tabletop, cleaning) get a
timeline each, one tick per coach utterance by seconds since start; a session in which the coach
never spoke gets no timeline (it is counted in one line instead). The HTML page adds per-condition
panels with the distribution of every measure over sessions (each session a dot, the quartiles as a
box, the mean as a diamond), not only the pooled means. No dependencies: the SVG is built as
strings, and text is escaped.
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
        for cell in getattr(domain, "targets", ()) or ():  # minesweeper, treasure: hidden during play
            cells[tuple(cell)] = "target (hidden in play)"
        for f in getattr(domain, "factors", ()) or ():  # two-rewards: the reward cells
            cells[tuple(f.cell)] = "reward cell"
        if getattr(domain, "start", None) is not None:
            cells[tuple(domain.start)] = "start"
    elif hasattr(domain, "terrain"):  # navigation, fire rescue: a character map (colours by their letter)
        letters = {col.key: col.name for col in getattr(domain, "colours", ())}
        for r, row in enumerate(domain.terrain):
            for c, ch in enumerate(row):
                cells[(r, c)] = letters.get(ch) or _TERRAIN.get(ch, "floor")
        for r, c in getattr(domain, "fires", ()):
            cells[(r, c)] = "fire"
    return cells or None


def _has_grid(scenario: str) -> bool:
    """Whether the report draws a grid for the scenario (ids not registered: the utterance squares)."""
    from coachbot.registry import spec

    entry = spec(scenario)
    return entry is None or bool(entry.grid)


def _enumerate(array) -> list[tuple[tuple[int, int], bool]]:
    return [((r, c), bool(v)) for r, row in enumerate(array.tolist()) for c, v in enumerate(row)]


#: Map characters of the terrain formats -> square kind.
_TERRAIN = {"#": "wall", "E": "exit", "F": "fire", "G": "goal", "=": "stairs", "S": "start"}
_KINDS = {"wall": "#444", "floor": "#fafafa", "exit": "#8fd18f", "fire": "#f4a582", "goal": "#8fd18f",
          "stairs": "#c7b9e0", "start": "#fdf0b0", "target (hidden in play)": "#fdae61", "reward cell": "#e6c619"}


def _fill(kind: str) -> str:
    return _KINDS.get(kind, _COLOURS.get(kind, "#ddd"))


def _legend(kinds: list[str], top: int, x0: int, y0: int) -> tuple[list[str], int]:
    """The map's legend (each kind of square drawn) and the shading scale of utterances; returns its height."""
    out = [f'<text x="{x0}" y="{y0 + 10}" font-size="10" font-family="sans-serif" font-weight="bold">legend</text>']
    y = y0 + 16
    for kind in kinds:
        out.append(f'<rect x="{x0}" y="{y}" width="12" height="12" fill="{_fill(kind)}" stroke="#999"/>'
                   f'<text x="{x0 + 16}" y="{y + 10}" font-size="10" font-family="sans-serif">{escape(kind)}</text>')
        y += 15
    for n in sorted({1, max(1, (top + 1) // 2), top}):
        out.append(f'<rect x="{x0}" y="{y}" width="12" height="12" fill="#08519c" '
                   f'fill-opacity="{0.15 + 0.75 * n / top:.3f}"/><text x="{x0 + 16}" y="{y + 10}" font-size="10" '
                   f'font-family="sans-serif">{n} utterance{"s" if n != 1 else ""} there</text>')
        y += 15
    return out, y - y0


def _heatmap(title: str, grid: dict[tuple[int, int], str] | None, counts: dict[tuple[int, int], int],
             y0: int) -> tuple[list[str], int, int]:
    squares = set(grid or {}) | set(counts)
    if not squares:
        return [], 0, 0
    h = max(r for r, _ in squares) + 1
    w = max(c for _, c in squares) + 1
    top = max(counts.values(), default=1)
    out = [f'<text x="4" y="{y0 + 14}" font-size="13" font-family="sans-serif">{escape(title)}</text>']
    x0, gy = 4 + 24, y0 + 22 + 14  # room for the row numbers on the left and the column numbers on top
    every = 1 if max(h, w) <= 20 else 5
    for c in range(0, w, every):
        out.append(f'<text x="{x0 + c * CELL + CELL // 2}" y="{gy - 3}" font-size="8" text-anchor="middle" '
                   f'font-family="sans-serif">{c}</text>')
    for r in range(0, h, every):
        out.append(f'<text x="{x0 - 3}" y="{gy + r * CELL + CELL // 2 + 3}" font-size="8" text-anchor="end" '
                   f'font-family="sans-serif">{r}</text>')
    for (r, c) in sorted(squares):
        kind = (grid or {}).get((r, c), "floor")
        out.append(f'<rect x="{x0 + c * CELL}" y="{gy + r * CELL}" width="{CELL}" height="{CELL}" '
                   f'fill="{_fill(kind)}" stroke="#bbb" stroke-width="0.5"/>')
    for (r, c), n in sorted(counts.items()):
        out.append(f'<rect x="{x0 + c * CELL}" y="{gy + r * CELL}" width="{CELL}" height="{CELL}" fill="#08519c" '
                   f'fill-opacity="{0.15 + 0.75 * n / top:.3f}"><title>row {r}, col {c}: {n} '
                   f'utterance{"s" if n != 1 else ""}</title></rect>')
        out.append(f'<text x="{x0 + c * CELL + CELL // 2}" y="{gy + r * CELL + CELL // 2 + 4}" font-size="9" '
                   f'text-anchor="middle" fill="#fff" font-family="sans-serif">{n}</text>')
    kinds = sorted({(grid or {}).get(sq, "floor") for sq in squares})
    legend, lh = _legend(kinds, top, x0 + w * CELL + 12, gy)
    out += legend
    out.append(f'<text x="{x0}" y="{gy + h * CELL + 12}" font-size="9" font-family="sans-serif">columns along the '
               'top, rows down the side (from 0); shade: coach utterances made while the human (or agent) stood '
               'there</text>')
    return out, x0 + w * CELL + 12 + 170, 22 + 14 + max(h * CELL, lh) + 20


def _timeline(title: str, times: list[float], y0: int, width: int = 600) -> tuple[list[str], int, int]:
    span = max(times, default=0.0) or 1.0
    out = [f'<text x="4" y="{y0 + 12}" font-size="12" font-family="sans-serif">{escape(title)}</text>',
           f'<line x1="4" y1="{y0 + 26}" x2="{4 + width}" y2="{y0 + 26}" stroke="#888"/>']
    for t in times:
        x = 4 + width * t / span
        out.append(f'<line x1="{x:.1f}" y1="{y0 + 18}" x2="{x:.1f}" y2="{y0 + 34}" stroke="#08519c" stroke-width="2">'
                   f'<title>{t:.2f} s</title></line>')
    out.append(f'<text x="{8 + width}" y="{y0 + 30}" font-size="10" font-family="sans-serif">{span:.3g} s</text>')
    return out, width + 60, 44


def svg_report(sessions: list[dict[str, Any]]) -> str:
    """One SVG document: a heatmap per grid domain, then timelines for sessions without a grid.

    Args:
        sessions: Evaluated sessions (from :func:`coachbot.evaluate.logs.evaluate_logs` with
            ``with_domain=True``; without it, grids fall back to the utterance squares' bounding box).
    """
    groups: dict[tuple[str, str, str], dict[str, Any]] = {}
    timelines: list[dict] = []
    silent: list[dict] = []
    for s in sessions:
        if _has_grid(s["scenario"]) and (s.get("coach_cells") or world_grid(s["scenario"], s.get("domain_toml"))):
            g = groups.setdefault((s["scenario"], s.get("domain") or "?", str(s.get("condition"))),
                                  {"counts": {}, "sessions": 0, "toml": s.get("domain_toml")})
            g["sessions"] += 1
            g["toml"] = g["toml"] or s.get("domain_toml")
            for r, c in s.get("coach_cells") or []:
                g["counts"][(r, c)] = g["counts"].get((r, c), 0) + 1
        elif s.get("coach_times"):
            timelines.append(s)
        else:
            silent.append(s)
    parts: list[str] = []
    y, width = 4, 300
    for (scenario, domain, condition), g in groups.items():
        title = (f"{scenario} / {domain}, condition {condition}: where the coach spoke "
                 f"({g['sessions']} session{'s' if g['sessions'] != 1 else ''})")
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
    if silent:
        names = ", ".join(f"{s['scenario']} seed {s.get('seed')} ({s['condition']})" for s in silent[:8])
        more = f" and {len(silent) - 8} more" if len(silent) > 8 else ""
        text = f"no timeline for {len(silent)} session(s) in which the coach never spoke: {names}{more}"
        parts.append(f'<text x="4" y="{y + 14}" font-size="11" font-family="sans-serif">{escape(text)}</text>')
        y += 22
        width = max(width, 6 * len(text))
    if not parts:
        parts.append('<text x="4" y="18" font-size="13" font-family="sans-serif">no coach utterances</text>')
        y = 30
    head = (f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{y + 4}" '
            f'viewBox="0 0 {width} {y + 4}">')
    return "\n".join([head, *parts, "</svg>"]) + "\n"


#: Per-session measures drawn as distributions (the column and the unit its axis shows).
DISTRIBUTIONS = {"return": "points", "moves": "moves", "compliance": "share of moves", "targets_found": "targets",
                 "seconds_per_move": "seconds", "interruptions": "count", "terminations": "count",
                 "justifications": "count", "updates_spoken": "count", "questions_per_repair": "questions",
                 "coach_utterances": "count"}


def _quartiles(values: list[float]) -> tuple[float, float, float]:
    v = sorted(values)

    def at(q: float) -> float:
        i = q * (len(v) - 1)
        lo = int(i)
        return v[lo] + (v[min(lo + 1, len(v) - 1)] - v[lo]) * (i - lo)

    return at(0.25), at(0.5), at(0.75)


def distribution_svg(title: str, unit: str, by_condition: dict[str, list[float]], width: int = 520) -> str:
    """One panel: a row per condition, each session a dot, the quartiles a box, min-max a line, the mean a diamond."""
    values = [v for vs in by_condition.values() for v in vs]
    lo, hi = min(values), max(values)
    if hi == lo:
        lo, hi = lo - 1, hi + 1
    left, right, row = 110, 16, 26
    plot_w = width - left - right
    sx = lambda v: left + plot_w * (v - lo) / (hi - lo)  # noqa: E731
    height = 34 + row * len(by_condition) + 40
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" class="figure" width="{width}" height="{height}" '
           f'viewBox="0 0 {width} {height}" role="img" aria-label="{escape(title)}">',
           f'<text x="4" y="14" font-size="12" font-family="sans-serif">{escape(title)}</text>']
    y = 30
    for k, (condition, vs) in enumerate(by_condition.items()):
        cy = y + row * k + row // 2
        out.append(f'<text x="{left - 6}" y="{cy + 4}" font-size="10" text-anchor="end" '
                   f'font-family="sans-serif">{escape(condition)} (n={len(vs)})</text>')
        q1, med, q3 = _quartiles(vs)
        out.append(f'<line x1="{sx(min(vs)):.1f}" y1="{cy}" x2="{sx(max(vs)):.1f}" y2="{cy}" stroke="#888"/>')
        out.append(f'<rect x="{sx(q1):.1f}" y="{cy - 7}" width="{max(1.0, sx(q3) - sx(q1)):.1f}" height="14" '
                   f'fill="#c6dbef" stroke="#08519c"/>')
        out.append(f'<line x1="{sx(med):.1f}" y1="{cy - 7}" x2="{sx(med):.1f}" y2="{cy + 7}" stroke="#08519c" '
                   'stroke-width="2"/>')
        for i, v in enumerate(vs):
            jitter = ((i * 7) % 9 - 4) * 0.8
            out.append(f'<circle cx="{sx(v):.1f}" cy="{cy + jitter:.1f}" r="2.5" fill="#d62728" fill-opacity="0.7">'
                       f'<title>{escape(condition)}: {v:.4g}</title></circle>')
        mean = sum(vs) / len(vs)
        m = sx(mean)
        out.append(f'<path d="M{m:.1f},{cy - 6} l5,6 l-5,6 l-5,-6 z" fill="#222"><title>mean {mean:.4g}</title></path>')
    axis_y = y + row * len(by_condition) + 4
    out.append(f'<line x1="{left}" y1="{axis_y}" x2="{left + plot_w}" y2="{axis_y}" stroke="#444"/>')
    for j in range(5):
        v = lo + (hi - lo) * j / 4
        out.append(f'<line x1="{sx(v):.1f}" y1="{axis_y}" x2="{sx(v):.1f}" y2="{axis_y + 4}" stroke="#444"/>'
                   f'<text x="{sx(v):.1f}" y="{axis_y + 14}" font-size="9" text-anchor="middle" '
                   f'font-family="sans-serif">{v:.3g}</text>')
    out.append(f'<text x="{left + plot_w / 2:.0f}" y="{axis_y + 28}" font-size="10" text-anchor="middle" '
               f'font-family="sans-serif">{escape(title.split(": ")[-1])} ({escape(unit)}) per session</text>')
    out.append("</svg>")
    return "\n".join(out)


def distributions_html(sessions: list[dict[str, Any]]) -> str:
    """Per scenario, a panel per measure that has values: its distribution over sessions in each condition."""
    out = []
    for scenario in dict.fromkeys(s["scenario"] for s in sessions):
        rs = [s for s in sessions if s["scenario"] == scenario]
        panels = []
        for column, unit in DISTRIBUTIONS.items():
            by: dict[str, list[float]] = {}
            for s in rs:
                v = s.get(column)
                if isinstance(v, (int, float)) and not isinstance(v, bool):
                    by.setdefault(str(s.get("condition")), []).append(float(v))
            if by:
                panels.append(distribution_svg(f"{scenario}: {column}", unit, by))
        if panels:
            out.append(f"<h3>{escape(scenario)}</h3><div class=\"panels\">" + "".join(panels) + "</div>")
    legend = ("<p class=\"legend\">Each red dot is one session; the blue box spans the quartiles with the median "
              "as a bar; the grey line runs from the smallest to the largest value; the black diamond is the mean "
              "(the pooled table's number).</p>")
    return legend + "".join(out) if out else "<p>no per-session measures to draw</p>"


def html_report(result: dict[str, Any]) -> str:
    """A standalone HTML page: the pooled table, per-condition distributions, the maps, the per-session table."""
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
            "td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}.panels{display:flex;flex-wrap:wrap;"
            "gap:8px}.legend{font-size:90%;color:#444}</style></head><body>"
            f"<h1>coachbot eval: {len(result['sessions'])} sessions</h1>"
            f"<p>truncated logs: {result['truncated']}; unreadable: {len(result['errors'])}</p>"
            + (f"<ul>{errors}</ul>" if errors else "")
            + "<h2>Pooled per scenario and condition</h2>" + table(pooled, cols)
            + "<h2>Per condition: distributions over sessions</h2>" + distributions_html(result["sessions"])
            + "<h2>Where the coach spoke</h2>" + svg_report(result["sessions"]).replace("<svg ", '<svg class="figure" ', 1)
            + "<h2>Sessions</h2>" + table(result["sessions"], SESSION_COLUMNS)
            + "</body></html>\n")


def _fmt(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)
