"""Tables that fit the terminal (80 columns at least), and the same data as CSV.

:func:`print_table` chooses what fits: the key columns (what a row is: method, condition, log)
are kept in every part, and the other columns go into as many parts as it takes, each one a table
no wider than the console; a cell too long for its column wraps, never ends in "…". :func:`to_csv`
writes a command's JSON result as CSV (``--csv``). rich is imported only when a table is printed.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Callable, Sequence
from typing import Any

#: Every table is laid out for at least this many columns (a pipe gets exactly this).
MIN_WIDTH = 80


def _width(console) -> int:
    return max(MIN_WIDTH, console.width) if console.is_terminal else MIN_WIDTH


def _groups(widths: dict[str, int], keys: list[str], others: list[str], room: int) -> list[list[str]]:
    """``others`` split into runs that fit ``room`` characters beside the key columns (3 per column border)."""
    base = 1 + sum(widths[k] + 3 for k in keys)
    groups: list[list[str]] = [[]]
    used = base
    for c in others:
        need = widths[c] + 3
        if groups[-1] and used + need > room:
            groups.append([])
            used = base
        groups[-1].append(c)
        used += need
    return groups


def print_table(console, title: str | None, rows: Sequence[dict], columns: Sequence[str], *,
                keys: Sequence[str] = (), headers: dict[str, str] | None = None,
                cell: Callable[[str, Any], str] = lambda c, v: "" if v is None else str(v),
                right: Callable[[str], bool] = lambda c: False, caption: str | None = None) -> None:
    """Print ``rows`` (dicts) as one or more tables that fit the console, at least 80 columns wide.

    Args:
        columns: Which keys of the rows to show, in order.
        keys: Columns repeated in every part (they say which row is which).
        headers: Short header for a column (default: its name).
        cell: The text of a value.
        right: Right-justify this column (numbers).
    """
    from rich.table import Table

    headers = headers or {}
    room = _width(console)
    text = [{c: cell(c, r.get(c)) for c in columns} for r in rows]
    widths = {c: max([len(headers.get(c, c))] + [len(t[c]) for t in text]) for c in columns}
    keys = [k for k in keys if k in columns]
    # Key columns take at most half the width together (the widest gives way first); a long one wraps.
    cap = room // 2 - 3 * len(keys) - 1
    for k in sorted(keys, key=lambda k: -widths[k]):
        excess = sum(widths[k] for k in keys) - cap
        if excess <= 0:
            break
        widths[k] = max(8, widths[k] - excess)
    others = [c for c in columns if c not in keys]
    for c in others:  # a single column wider than the room wraps inside it
        widths[c] = min(widths[c], room - 1 - sum(widths[k] + 3 for k in keys) - 3)
    groups = _groups(widths, keys, others, room) if others else [[]]
    for i, group in enumerate(groups):
        part = f" ({i + 1}/{len(groups)})" if len(groups) > 1 else ""
        table = Table(title=(title or "") + part if (title or part) else None)
        for c in [*keys, *group]:
            table.add_column(headers.get(c, c), justify="right" if right(c) else "left", overflow="fold",
                             max_width=widths[c] if c in keys else None)
        for t in text:
            table.add_row(*[t[c] for c in [*keys, *group]])
        console.print(table, width=room)
    if caption:  # below the last part, wrapped at the same width (a table caption would wrap at the table's)
        console.print(caption, style="dim", width=room, overflow="fold")


# --------------------------------------------------------------------------- CSV
def _value(v: Any) -> Any:
    if v is None:
        return ""
    if isinstance(v, (dict, list, tuple)):
        return json.dumps(v, sort_keys=True, default=str)
    return v


#: Columns that say what a row is come first in CSV output.
FIRST = ("table", "id", "name", "path", "study", "benchmark", "scenario", "task", "domain", "method", "condition",
         "quality", "variant", "strategy")


def csv_rows(obj: Any) -> list[dict[str, Any]]:
    """The rows of a command's JSON result.

    ``rows`` (bench, study, parsec, eval parsec), ``scenarios``, ``checks`` (doctor), a list
    (parse --file), or ``sessions`` and ``pooled`` (eval logs: one ``table`` column says which);
    any other object is one row. Nested values are JSON text.
    """
    if isinstance(obj, list):
        return [r if isinstance(r, dict) else {"value": r} for r in obj]
    if not isinstance(obj, dict):
        return [{"value": obj}]
    if "sessions" in obj and "pooled" in obj:
        return ([{"table": "session", **r} for r in obj["sessions"]]
                + [{"table": "pooled", **r} for r in obj["pooled"]])
    for name in ("rows", "scenarios", "checks"):
        if isinstance(obj.get(name), list) and all(isinstance(r, dict) for r in obj[name]):
            return obj[name]
    return [obj]


def to_csv(obj: Any) -> str:
    """CSV text (header row first) of a command's JSON result; see :func:`csv_rows`."""
    rows = csv_rows(obj)
    columns = list(dict.fromkeys(k for r in rows for k in r))
    columns.sort(key=lambda c: FIRST.index(c) if c in FIRST else len(FIRST))  # stable: the rest keep their order
    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    for r in rows:
        writer.writerow({k: _value(r.get(k)) for k in columns})
    return out.getvalue()


def print_rows(title: str, result: dict) -> None:
    """Print ``result["rows"]`` as tables that fit 80 columns, with the settings as caption and notes below.

    The text columns (method, condition, task...) say what a row is and are repeated in every part
    when the numbers need more than one table (coachbot.tables).
    """
    from rich.console import Console

    rows = result["rows"]
    columns = list(dict.fromkeys(k for r in rows for k in r))
    settings = ", ".join(f"{k}={v}" for k, v in result.get("settings", {}).items())
    words = {c for c in columns if any(isinstance(r.get(c), str) for r in rows)}
    keys = [c for c in columns if c in words][:2]
    console = Console()
    print_table(console, title, rows, columns, keys=keys, headers=HEADERS, cell=lambda c, v: _bench_cell(v),
                right=lambda c: c not in words, caption=settings or None)
    for note in result.get("notes", []):
        console.print(f"[dim]{note}[/dim]")


#: Short headers, so that more columns fit in 80.
HEADERS = {"participants": "n", "interruptions": "interr", "interruptions_per_game": "interr/game",
           "terminations": "term", "completions": "done", "moves_per_game": "moves/game", "seconds": "s",
           "precompute_seconds": "precomp s", "amortised_seconds": "amort s", "build_seconds": "build s",
           "solve_seconds": "solve s", "iterations": "iters", "compliance": "compl", "justifications": "justif",
           "mean_questions": "mean q", "value_questions": "value q", "repaired_trials": "repaired",
           "explanations": "expl", "reward_before": "before", "reward_after": "after", "logs_per_second": "logs/s",
           "sessions_per_second": "sess/s", "peak_rss_mb": "peak MB", "core_seconds_per_session": "core s/sess",
           "game_seconds_per_session": "game s/sess"}


def _bench_cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)
