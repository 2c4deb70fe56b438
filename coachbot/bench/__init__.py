"""Side-by-side benchmarks. Each entry is ``module:function`` so nothing heavy is imported until used."""

from __future__ import annotations

import importlib
import json
import sys

BENCHMARKS: dict[str, tuple[str, str]] = {
    "mdp": ("coachbot.bench.mdp:run", "value iteration: vectorised vs a naive per-state loop, 1k-100k states"),
    "spear": ("coachbot.bench.spear:run", "SPEAR-IP set cover: runtime vs predicate count; vs Quine-McCluskey"),
    "spear-reward": ("coachbot.bench.spear_reward:run",
                     "SPEAR updates vs silence per style: improved, worse, trapped; 200 generated buildings a variant"),
    "mars": ("coachbot.bench.mars:run", "per-turn planning time: flat MARS vs H-MARS, 1k-100k states"),
    "hmars-human": ("coachbot.bench.hmars_human:run",
                    "H-MARS human phase 2: search bounded by what can still win vs the whole map, 10k-100k"),
    "rare": ("coachbot.bench.rare:run", "RARE belief update per move over 2^n hypotheses, n=3-10: exact vs pruned"),
    "parsec": ("coachbot.bench.parsec:run", "PARSEC WordNet similarity: NLTK's wup per call vs per-synset caching"),
    "eval": ("coachbot.bench.eval:run", "evaluating 1,000 session logs: process pool vs one process"),
    "tui": ("coachbot.bench.tui:run",
            "the real TUI per scenario: time to first paint, turn latency p50/p95, cold and warm"),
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
    """Print ``result["rows"]`` as tables that fit 80 columns, with the settings as caption and notes below.

    The text columns (method, condition, task...) say what a row is and are repeated in every part
    when the numbers need more than one table (coachbot.tables).
    """
    from rich.console import Console

    from coachbot.tables import print_table

    rows = result["rows"]
    columns = list(dict.fromkeys(k for r in rows for k in r))
    settings = ", ".join(f"{k}={v}" for k, v in result.get("settings", {}).items())
    words = {c for c in columns if any(isinstance(r.get(c), str) for r in rows)}
    keys = [c for c in columns if c in words][:2]
    console = Console()
    print_table(console, title, rows, columns, keys=keys, headers=HEADERS, cell=lambda c, v: _cell(v),
                right=lambda c: c not in words, caption=settings or None)
    for note in result.get("notes", []):
        console.print(f"[dim]{note}[/dim]")


#: Short headers, so that more columns fit in 80.
HEADERS = {"participants": "n", "interruptions": "interr", "interruptions_per_game": "interr/game",
           "terminations": "term", "completions": "done", "moves_per_game": "moves/game", "seconds": "s",
           "precompute_seconds": "precomp s", "amortised_seconds": "amort s", "build_seconds": "build s",
           "solve_seconds": "solve s", "iterations": "iters", "compliance": "compl", "justifications": "justif",
           "mean_questions": "mean q", "value_questions": "value q", "repaired_trials": "repaired",
           "explanations": "expl", "reward_before": "before", "reward_after": "after", "logs_per_second": "logs/s"}


def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)
