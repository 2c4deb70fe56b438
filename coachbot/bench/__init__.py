"""Side-by-side benchmarks. Each entry is ``module:function`` so nothing heavy is imported until used."""

from __future__ import annotations

import importlib
import json
import sys

BENCHMARKS: dict[str, tuple[str, str]] = {
    "mdp": ("coachbot.bench.mdp:run", "value iteration: vectorised vs a naive per-state loop, 1k-100k states"),
    "spear": ("coachbot.bench.spear:run", "SPEAR-IP set cover: runtime vs predicate count; vs Quine-McCluskey"),
    "mars": ("coachbot.bench.mars:run", "per-turn planning time: flat MARS vs H-MARS, 1k-100k states"),
    "hmars-human": ("coachbot.bench.hmars_human:run",
                    "H-MARS human phase 2: search bounded by what can still win vs the whole map, 10k-100k"),
    "rare": ("coachbot.bench.rare:run", "RARE belief update per move over 2^n hypotheses, n=3-10: exact vs pruned"),
    "parsec": ("coachbot.bench.parsec:run", "PARSEC WordNet similarity: NLTK's wup per call vs per-synset caching"),
    "eval": ("coachbot.bench.eval:run", "evaluating 1,000 session logs: process pool vs one process"),
    "log": ("coachbot.bench.log:run", "session log writer per turn: chunked, indexed, Foxglove topics vs the old one"),
}


def run_benchmark(name: str, *, json_output: bool = False, quick: bool = False) -> int:
    """Run a benchmark by name and print its table (rich) or one JSON object."""
    entry, _ = BENCHMARKS[name]
    module, _, func = entry.partition(":")
    result = getattr(importlib.import_module(module), func)(quick=quick)
    if json_output:
        sys.stdout.write(json.dumps(result, sort_keys=True) + "\n")
        return 0
    print_rows(f"coachbot bench {name}", result)
    return 0


def print_rows(title: str, result: dict) -> None:
    """Print ``result["rows"]`` as a rich table, with the settings as caption and notes below."""
    from rich.console import Console
    from rich.table import Table

    rows = result["rows"]
    columns = list(dict.fromkeys(k for r in rows for k in r))
    settings = ", ".join(f"{k}={v}" for k, v in result.get("settings", {}).items())
    table = Table(title=title, caption=settings or None)
    for c in columns:
        words = [v for r in rows if isinstance(v := r.get(c), str)]
        # names (task, method, quality) stay whole on a narrow terminal; the numbers give way
        table.add_column(c, justify="left" if words or c == "method" else "right",
                         min_width=min(20, max(map(len, words))) if words else None, no_wrap=bool(words))
    for r in rows:
        table.add_row(*[_cell(r.get(c)) for c in columns])
    console = Console()
    console.print(table)
    for note in result.get("notes", []):
        console.print(f"[dim]{note}[/dim]")


def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)
