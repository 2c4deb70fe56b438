"""Side-by-side benchmarks. Each entry is ``module:function`` so nothing heavy is imported until used."""

from __future__ import annotations

import importlib
import json
import sys

from coachbot.tables import HEADERS, print_rows  # noqa: F401  (print_rows lives with the tables)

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
    "scale": ("coachbot.bench.scale:run",
              "study games per second: 1 and 2 local workers vs Dask with 2 workers on loopback; what a session costs"),
}


def run_benchmark(name: str, *, json_output: bool = False, quick: bool = False, after=None) -> int:
    """Run a benchmark by name and print its table (rich) or one JSON object; then ``after(result)`` if given
    (``--plot`` draws the benchmark's figure from the same result)."""
    entry, _ = BENCHMARKS[name]
    module, _, func = entry.partition(":")
    result = getattr(importlib.import_module(module), func)(quick=quick)
    if json_output:
        sys.stdout.write(json.dumps(result, sort_keys=True) + "\n")
    else:
        print_rows(f"coachbot bench {name}", result)
    if after is not None:
        after(result)
    return 0
