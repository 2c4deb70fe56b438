"""``coachbot figures [--quick] [--out DIR] [--json]`` and ``--plot`` on ``study``, ``bench`` and ``eval parsec``."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

DEFAULT_OUT = "figures"


def figures_command(args) -> int:
    """Run each figure's source, write ``DIR/<id>.svg``, print a summary (or the specs with ``--json``)."""
    from coachbot import progress
    from coachbot.errors import CoachbotError
    from coachbot.figures.draw import write_svg
    from coachbot.figures.run import SOURCES, build

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise CoachbotError(f"--out {args.out}: is a file; expected a folder for the figures")
    wanted = list(SOURCES) if not args.only else args.only.split(",")
    unknown = [f for f in wanted if f not in SOURCES]
    if unknown:
        raise CoachbotError(f"--only: unknown figure {unknown[0]!r}; expected some of {', '.join(SOURCES)}")
    listed: list[dict[str, Any]] = []
    for fig_id in wanted:
        with progress.task(f"figures: {fig_id} ({SOURCES[fig_id][0]})"):
            spec = build(fig_id, quick=args.quick, workers=args.workers, seed=args.seed)
        path = write_svg(spec, out / f"{fig_id}.svg")
        listed.append({"id": spec["id"], "title": spec["title"], "path": str(path), "thesis": spec["thesis"],
                       "caption": spec["caption"], "inputs": spec["inputs"], "source": spec["source"],
                       "panels": spec["panels"], "data": spec["data"]})
        if not args.json:
            print(f"{path}: {spec['title']}", flush=True)
    if args.json:
        sys.stdout.write(json.dumps({"figures": listed, "quick": args.quick, "out": str(out)}, sort_keys=True,
                                    default=str) + "\n")
    return 0


def check_plot(command: str, name: str) -> None:
    """Refuse ``--plot`` up front (before a long run) where ``command name`` draws no figure."""
    from coachbot.errors import CoachbotError
    from coachbot.figures.charts import PLOTS

    if (command, name) not in PLOTS:
        have = sorted(f"{c} {n}" for c, n in PLOTS)
        raise CoachbotError(f"--plot: {command} {name} draws no figure; these do: {', '.join(have)}")


def plot(command: str, name: str, result: dict, *, to_stderr: bool = False) -> None:
    """``--plot``: draw the figure(s) of ``command name`` from its result in the terminal (on stderr with --json,
    so stdout stays one JSON object)."""
    import shutil

    from coachbot.figures.charts import figures_for
    from coachbot.figures.draw import terminal

    width = max(60, min(140, shutil.get_terminal_size((100, 24)).columns))
    for spec in figures_for(command, name, result):
        print(terminal(spec, width=width), file=sys.stderr if to_stderr else sys.stdout, flush=True)
