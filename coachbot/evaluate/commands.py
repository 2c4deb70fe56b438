"""``coachbot eval LOG... [--json] [--svg FILE] [--html FILE]``: the thesis's measures from session logs.

Prints a rich table per session and one pooled per scenario x condition, or with ``--json``
one object ``{"sessions": [...], "pooled": [...], "truncated": N, "errors": [...]}``. Truncated
logs are evaluated as far as they go and counted; unreadable files among readable ones are listed in
``errors``. A target that does not exist, a folder without logs, or no readable log at all is an
error (exit status 2).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from coachbot.errors import CoachbotError

SESSION_COLUMNS = ["path", "scenario", "condition", "seed", "outcome", "moves", "compliance", "compliance_justified",
                   "seconds_per_move", "seconds_per_move_justified", "targets_found", "interruptions", "terminations",
                   "justifications", "updates_spoken", "questions_per_repair", "return", "coach_utterances", "truncated"]
POOLED_COLUMNS = ["scenario", "condition", "sessions", "truncated", "moves", "compliance", "compliance_justified",
                  "seconds_per_move", "seconds_per_move_justified", "targets_found", "interruptions",
                  "interruptions_per_session", "heeded", "terminations", "justifications", "updates_spoken",
                  "questions_per_repair", "return", "outcomes"]


def _expand(targets: list[str]) -> list[Path]:
    """Log files; a directory stands for the ``*.mcap`` files in it (sorted).

    Raises:
        CoachbotError: A target does not exist, or is a folder with no ``.mcap`` file in it.
    """
    out: list[Path] = []
    for t in targets:
        p = Path(t)
        if p.is_dir():
            logs = sorted(p.glob("*.mcap"))
            if not logs:
                raise CoachbotError(f"{t}: no .mcap session logs in this folder")
            out.extend(logs)
        elif p.exists():
            out.append(p)
        else:
            raise CoachbotError(f"{t}: no such file or folder (expected a .mcap session log, or a folder of them)")
    return out


#: Short column headers, so the tables fit a terminal.
HEADERS = {"path": "log", "condition": "cond", "compliance": "compl", "compliance_justified": "compl J",
           "seconds_per_move": "s/move", "seconds_per_move_justified": "s/move J", "targets_found": "found",
           "interruptions": "interr", "interruptions_per_session": "interr/sess", "terminations": "term",
           "justifications": "justif", "questions_per_repair": "q/repair", "coach_utterances": "said",
           "truncated": "trunc", "sessions": "n", "updates_spoken": "updates", "heeded": "heeded"}


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.3g}"
    if isinstance(value, dict):
        return ", ".join(f"{k} {v}" for k, v in value.items())
    return str(value)


def _print_tables(result: dict[str, Any]) -> None:
    from rich.console import Console

    from coachbot.errors import markup_safe
    from coachbot.tables import print_table

    # log contents and names are data: markup escaped, control characters shown as \xNN

    console = Console()
    text = {"path", "scenario", "condition", "outcome", "outcomes"}

    def show(title: str, rows: list[dict], columns: list[str]) -> None:
        # Only the columns some row has; the log, or scenario and condition, repeated in every part
        # when the rest needs more than one 80-column table (coachbot.tables).
        used = [c for c in columns if any(r.get(c) not in (None, {}) for r in rows)]
        rows = [{**r, "path": Path(r["path"]).name} if "path" in r else r for r in rows]
        print_table(console, title, rows, used, keys=[c for c in ("path", "scenario", "condition") if c in used][:2],
                    headers=HEADERS, cell=lambda c, v: markup_safe(_cell(v)), right=lambda c: c not in text)

    show("sessions", result["sessions"], SESSION_COLUMNS)
    show("pooled per scenario x condition", result["pooled"], POOLED_COLUMNS)
    console.print(f"truncated logs: {result['truncated']} (evaluated up to the break)")
    for s in result["sessions"]:
        if s["truncated"]:
            console.print(f"[yellow]{markup_safe(s['path'])}: {markup_safe(s['error'])}[/yellow]")
    for e in result["errors"]:
        console.print(f"[red]{markup_safe(e['error'])}[/red]")


def _check_target(flag: str, path: str, overwrite: bool, inputs: list[Path]) -> None:
    """Refuse, before any work, a report path that is a folder, one of the logs read, or (without
    ``--overwrite``) any existing file: nothing is replaced silently."""
    p = Path(path)
    if not path:
        raise CoachbotError(f"{flag}: empty path; expected a file to write the report to")
    if p.is_dir():
        raise CoachbotError(f"{flag} {path}: is a folder; expected a file path for the report")
    if p.exists():
        if any(p.resolve() == q.resolve() for q in inputs):
            raise CoachbotError(f"{flag} {path}: is one of the session logs being evaluated; "
                                "refusing to overwrite it (give another path)")
        if not overwrite:
            raise CoachbotError(f"{flag} {path}: a file is already there; refusing to overwrite it "
                                "(give a new path, or --overwrite to replace it)")


def _write(flag: str, path: str, text: str) -> None:
    try:
        Path(path).write_text(text, encoding="utf-8")
    except OSError as exc:
        raise CoachbotError(f"{flag} {path}: cannot write the report: {exc.strerror or exc}") from exc


def eval_command(args) -> int:
    """Entry point for ``coachbot eval LOG...`` (see the module docstring)."""
    from coachbot.evaluate.logs import evaluate_logs
    from coachbot.evaluate.report import html_report, svg_report

    paths = _expand(list(args.targets))
    for flag in ("svg", "html"):
        if getattr(args, flag, None) is not None:
            _check_target(f"--{flag}", getattr(args, flag), getattr(args, "overwrite", False), paths)
    want_report = bool(getattr(args, "svg", None) or getattr(args, "html", None))
    result = evaluate_logs(paths, workers=getattr(args, "workers", None), with_domain=want_report)
    if not result["sessions"]:
        raise CoachbotError("no session log could be read: " + "; ".join(e["error"] for e in result["errors"]))
    if getattr(args, "svg", None):
        _write("--svg", args.svg, svg_report(result["sessions"]))
    if getattr(args, "html", None):
        _write("--html", args.html, html_report(result))
    for s in result["sessions"]:
        s.pop("domain_toml", None)
    if getattr(args, "json", False):
        sys.stdout.write(json.dumps(result, sort_keys=True) + "\n")
    else:
        _print_tables(result)
    return 0
