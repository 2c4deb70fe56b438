"""``coachbot study soak --sessions N [--workers W] [--seed S]``: many headless sessions, no errors, flat memory.

Session ``i`` plays scenario ``i mod k`` (all k scenarios in :data:`coachbot.registry.SCENARIOS`)
in a random condition with a random seed, and feeds it random but deterministic user turns
(``default_rng([seed, i])``): mostly ticks, questions ("why?", "help", "where are you?"..., and
every line typed in the scenario's transcripts: its own why-not, what-if and policy questions),
nonsense, empty text, and the moves the scenario takes (directions, "dig", "stage red",
explanations and yes/no for the tabletop). Every session runs through
:class:`~coachbot.session.runner.SessionRunner` into an MCAP log, which is read back and
compared with the events returned (then deleted, so disk use stays flat).

Any exception is an error: it is counted, with the scenario, seed, turn and a traceback summary.
Memory: each worker reports its peak (``ru_maxrss``) and current (``/proc/self/statm``) resident
size after each session; the rows give both at 25%, 50%, 75% and 100% of the sessions, so growth
with the session count would show as rising rows.
"""

from __future__ import annotations

import os
import resource
import tempfile
import traceback
import warnings
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from coachbot.errors import read_text
from coachbot.scenarios.study_args import StudyArgs

MAX_TURNS = 60  # turns per session at most (most sessions end sooner)
AFTER_END = 2  # turns typed after the session finished: they must be answered, not crash
COMMON = ("why?", "help", "repeat", "where are you?", "what do you do when the fire spreads?", "why not the north exit?",
          "what if I go left?", "yes", "no", "asdf qwerty", "", "???", "🙂 zut alors", "why didn't you warn me?")
#: Scenarios whose registry entry names no ``soak_turns`` get directions and a few generic commands.
OTHER_MOVES = ("north", "south", "east", "west", "up", "left", "wait", "go to the exit", "stop")


def _soak_turns(scenario: str) -> tuple[str, ...]:
    """The scenario's typed moves for the soak (the registry's ``soak_turns``; empty: none)."""
    from coachbot.registry import spec

    entry = spec(scenario)
    return entry.soak_turns if entry is not None else ()


def _rss_kb() -> int:
    """Current resident set size in KiB (Linux ``/proc``; 0 elsewhere)."""
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * (os.sysconf("SC_PAGE_SIZE") // 1024)
    except (OSError, ValueError, IndexError):
        return 0


def _mismatch(recorded: list, returned: list) -> str:
    """Say where a log read back differs from the events the session returned."""
    if len(recorded) != len(returned):
        return f"the log has {len(recorded)} events, the session returned {len(returned)}"
    i, (a, b) = next((i, p) for i, p in enumerate(zip(recorded, returned)) if p[0] != p[1])
    body = b.to_json()
    nan = b"NaN" in body or b"Infinity" in body
    return (f"logged event {i} ({b.kind}, turn {b.turn}) does not read back equal"
            + (": it holds NaN/Infinity, which is not JSON" if nan else ""))


@lru_cache(maxsize=None)
def scenario_questions(scenario: str) -> tuple[str, ...]:
    """Every line typed in the scenario's transcripts: its own why-not / what-if / policy questions."""
    import tomllib

    from coachbot.paths import transcripts_dir

    lines: list[str] = []
    for path in sorted(transcripts_dir().glob("*.toml")):
        try:
            t = tomllib.loads(read_text(path))
        except (OSError, tomllib.TOMLDecodeError):
            continue  # the transcript tests report broken files; the soak just types fewer lines
        if str(t.get("transcript", {}).get("scenario", "")).split(":")[0] == scenario:
            lines += [turn["say"] for turn in t.get("turn", []) if isinstance(turn.get("say"), str)]
    return tuple(dict.fromkeys(lines))


def _turn(rng: np.random.Generator, scenario: str):
    from coachbot.session.turns import UserTurn

    u = rng.random()
    if u < 0.55:
        return UserTurn.tick()
    pool = (_soak_turns(scenario) or OTHER_MOVES) if u < 0.7 else COMMON
    if 0.7 <= u < 0.85:
        pool = scenario_questions(scenario) or COMMON
    return UserTurn.say(pool[int(rng.integers(len(pool)))])


def run_one(task: tuple[int, int, str]) -> dict[str, Any]:
    """One soak session (runs in a worker): returns its counts, any error, and the worker's memory."""
    from coachbot.registry import SCENARIOS, open_scenario
    from coachbot.session.runner import SessionRunner
    from coachbot.session.reader import read_log

    index, seed, folder = task
    rng = np.random.default_rng([seed, index])
    ids = list(SCENARIOS)
    scenario = ids[index % len(ids)]
    conditions = SCENARIOS[scenario].conditions
    condition = conditions[int(rng.integers(len(conditions)))]
    session_seed = int(rng.integers(2**31))
    out: dict[str, Any] = {"index": index, "scenario": scenario, "condition": condition, "seed": session_seed,
                           "turns": 0, "events": 0, "error": None}
    # the client's temporary folder, or this worker's own when it runs elsewhere (a Dask worker)
    here = Path(folder) if Path(folder).is_dir() else Path(tempfile.gettempdir())
    log = here / f"soak-{os.getpid()}-{index:06d}.mcap"
    caught = warnings.catch_warnings(record=True)
    seen = caught.__enter__()
    warnings.simplefilter("always")
    try:
        session = open_scenario(scenario, seed=session_seed, condition=condition)
        with SessionRunner(session, log) as runner:
            runner.start()
            after = 0
            while out["turns"] < MAX_TURNS and after <= AFTER_END:
                runner.step(_turn(rng, scenario))
                out["turns"] += 1
                after += runner.finished
        recorded = [e for _, e in read_log(log).events]
        out["events"] = len(runner.events)
        if recorded != runner.events:
            raise AssertionError(_mismatch(recorded, runner.events))
    except Exception as exc:  # the soak's job is to count every failure, whatever it is
        frames = traceback.extract_tb(exc.__traceback__)[-3:]
        where = " <- ".join(f"{Path(f.filename).name}:{f.lineno} {f.name}" for f in reversed(frames))
        out["error"] = f"session #{index}: {scenario} seed {session_seed} ({condition}) turn {out['turns']}: " \
                       f"{type(exc).__name__}: {exc} [{where}]"
    finally:
        caught.__exit__(None, None, None)
        log.unlink(missing_ok=True)
    # Warnings are not errors, but they are reported: each one names where it came from.
    out["warnings"] = [f"{scenario} seed {session_seed} ({condition}): {Path(w.filename).name}:{w.lineno} "
                       f"{w.category.__name__}: {w.message}" for w in seen]
    out["pid"] = os.getpid()
    out["peak_kb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    out["rss_kb"] = _rss_kb()
    return out


def run_soak(sessions: int, seed: int = 0, workers: int | None = None) -> list[dict[str, Any]]:
    """Run ``sessions`` soak sessions on ``workers`` processes; results in session order."""
    workers = workers or os.cpu_count() or 1
    with tempfile.TemporaryDirectory(prefix="coachbot-soak-") as folder:
        tasks = [(i, seed, folder) for i in range(sessions)]
        from coachbot.pool import pool_map

        return pool_map(run_one, tasks, workers, chunksize=max(1, min(8, sessions // (workers * 4))),
                        label="study soak: sessions")


def memory_rows(results: list[dict[str, Any]], fractions=(0.25, 0.5, 0.75, 1.0)) -> list[dict[str, Any]]:
    """Memory after the first 25/50/75/100% of sessions: peak and current RSS, worst worker."""
    rows = []
    n = len(results)
    for f in fractions:
        k = max(1, int(round(f * n)))
        done = results[:k]
        last: dict[int, dict] = {}
        for r in done:
            last[r["pid"]] = r  # each worker's latest report
        rows.append({"sessions_done": k, "percent": int(round(100 * f)),
                     "errors": sum(1 for r in done if r["error"]),
                     "warnings": sum(len(r["warnings"]) for r in done),
                     "peak_rss_mb": round(max(r["peak_kb"] for r in done) / 1024, 1),
                     "current_rss_mb": round(max(r["rss_kb"] for r in last.values()) / 1024, 1),
                     "workers": len(last)})
    return rows


def soak(args: StudyArgs) -> dict[str, Any]:
    """The ``coachbot study soak`` entry (STUDIES registry)."""
    import time

    sessions = getattr(args, "sessions", None) or 1000
    seed = getattr(args, "seed", 0) or 0
    t = time.perf_counter()
    results = run_soak(sessions, seed, getattr(args, "workers", None))
    seconds = time.perf_counter() - t
    errors = [r["error"] for r in results if r["error"]]
    warned = sorted({w.split(": ", 1)[1] for r in results for w in r["warnings"]})
    per: dict[str, int] = {}
    for r in results:
        per[r["scenario"]] = per.get(r["scenario"], 0) + 1
    first, last = memory_rows(results)[0], memory_rows(results)[-1]
    growth = round(last["current_rss_mb"] - first["current_rss_mb"], 1)
    return {
        "study": "soak",
        "settings": {"sessions": sessions, "seed": seed, "workers": getattr(args, "workers", None) or os.cpu_count()},
        "rows": memory_rows(results),
        "errors": errors,
        "warnings": [w for r in results for w in r["warnings"]],
        "ok": not errors,
        "notes": [f"{sessions} sessions in {seconds:.1f} s: " + ", ".join(f"{k} {v}" for k, v in per.items())
                  + f"; {sum(r['turns'] for r in results)} turns, {sum(r['events'] for r in results)} events",
                  f"errors: {len(errors)}" + ("" if not errors else " — FAILURE: " + errors[0]),
                  f"warnings: {sum(len(r['warnings']) for r in results)}" + ("" if not warned else
                                                                           " (distinct: " + "; ".join(warned) + ")"),
                  f"current RSS of the worst worker from 25% to 100% of the sessions: {growth:+.1f} MB "
                  "(peak RSS is a high-water mark: flat rows mean no growth)",
                  "Inputs of the participant model: none is used; the turns are random (a stress test), and "
                  "nothing here is a result to compare with the thesis."],
    }
