"""``coachbot bench tui``: time to first paint and coach-turn latency of the real TUI, per scenario.

Each scenario runs in a fresh Python process (a cold start, as a person gets it), where the real
:class:`~coachbot.tui.app.CoachApp` is run headless with Textual's ``run_test`` at 80x24, the
session made by the app behind its "getting ready…" screen as ``coachbot play`` does:

- ``paint_s``: from launching the process to the first frame handed to the (headless) driver:
  imports, the domain file and the app, not the session's models (with ``eager``, as before issue
  16, those too). Not Pilot's ``pause()``, which also waits for the process to be idle (up to 1 s)
  and so counted the models loading on the worker thread;
- ``ready_s``: from launching the process until the session has started (its models loaded);
- ``first_tick_ms`` / ``first_question_ms``: the first world step and the first "why?" once ready
  (cold: whatever the warm-up has not loaded yet is loaded by them);
- ``warm_first_move_ms``: the first move after the warm-up thread has finished;
- ``tick_p50_ms`` / ``tick_p95_ms`` and ``question_p50_ms`` / ``question_p95_ms``: warm turns, from
  putting the turn on the queue to its result shown in the chat.

The goals: paint under 1 s, warm p95 under 100 ms, first move after warm-up under 300 ms.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import time
from typing import Any

SCENARIOS = ("evacuation", "tabletop", "minesweeper", "treasure", "sudoku", "two-rewards", "navigation",
             "fire-rescue", "cleaning")
QUESTIONS = ("why?", "where are you?", "help", "why?", "what happens next?")

CHILD = r"""
import asyncio, json, os, sys, threading, time
T0 = float(os.environ["COACHBOT_BENCH_T0"])
from coachbot.cli import tui_session_maker
from coachbot.session.turns import UserTurn
from coachbot.tui.app import CoachApp
import tempfile, pathlib

scenario, ticks, questions = sys.argv[1], int(sys.argv[2]), json.loads(sys.argv[3])
painted = {}


_display = CoachApp._display


def _timed_display(self, screen, renderable):
    # The first frame: the first screen update handed to the driver (headless here, a terminal in
    # `coachbot play`). Not Pilot's pause(), which also waits for the process to go idle (up to 1 s).
    if renderable is not None and "paint" not in painted and not self._batch_count:
        painted["paint"] = time.time() - T0
    _display(self, screen, renderable)


CoachApp._display = _timed_display

async def turn(app, t):
    start = time.perf_counter()
    app.play_turn(t)
    await app.turns_settled()
    return (time.perf_counter() - start) * 1000

async def main():
    make, _ = tui_session_maker(scenario, 0, None)
    if os.environ.get("COACHBOT_BENCH_EAGER"):  # the old way: the session made before the app
        made = make()
        make = made
    folder = tempfile.mkdtemp()
    app = CoachApp(make, pathlib.Path(folder) / "b.mcap")
    out = {}
    async with app.run_test(size=(80, 24)) as pilot:
        while not app.ready:
            await pilot.pause(0.01)
        out["ready_s"] = time.time() - T0
        await app.turns_settled()
        await pilot.pause()
        out["paint_s"] = painted.get("paint")
        out["first_tick_ms"] = await turn(app, UserTurn.tick())
        out["first_question_ms"] = await turn(app, UserTurn.say("why?"))
        for t in threading.enumerate():
            if t.name in ("coachbot-warm-up", "rare-warm-up"):
                await asyncio.to_thread(t.join, 120)
        out["warm_first_move_ms"] = await turn(app, UserTurn.tick())
        tick_ms, ask_ms = [], []
        for i in range(ticks):
            if app.finished:
                break
            tick_ms.append(await turn(app, UserTurn.tick()))
        for q in questions:
            ask_ms.append(await turn(app, UserTurn.say(q)))
        out["ticks"], out["questions"] = tick_ms, ask_ms
        await pilot.press("ctrl+q")
    print("BENCH " + json.dumps(out))

asyncio.run(main())
"""


def _pct(values: list[float], q: float) -> float | None:
    if not values:
        return None
    if len(values) == 1:
        return values[0]
    return statistics.quantiles(values, n=100, method="inclusive")[int(q) - 1]


def measure(scenario: str, ticks: int, questions: tuple[str, ...], *, eager: bool = False) -> dict[str, Any]:
    """One cold process: the numbers of the module docstring for ``scenario``.

    ``eager``: make the session before the app, as ``coachbot play`` used to (a baseline).
    """
    env = dict(os.environ)
    if eager:
        env["COACHBOT_BENCH_EAGER"] = "1"
    env["COACHBOT_BENCH_T0"] = repr(time.time())
    done = subprocess.run([sys.executable, "-c", CHILD, scenario, str(ticks), json.dumps(list(questions))],
                          capture_output=True, text=True, env=env, timeout=600)
    line = next((ln for ln in done.stdout.splitlines() if ln.startswith("BENCH ")), None)
    if line is None:
        raise RuntimeError(f"bench tui {scenario}: {done.stderr.strip()[-2000:]}")
    raw = json.loads(line[6:])
    ms = lambda v: None if v is None else round(v, 1)  # noqa: E731
    return {"scenario": scenario, "paint_s": round(raw["paint_s"], 2), "ready_s": round(raw["ready_s"], 2),
            "first_tick_ms": ms(raw["first_tick_ms"]), "first_question_ms": ms(raw["first_question_ms"]),
            "warm_first_move_ms": ms(raw["warm_first_move_ms"]),
            "tick_p50_ms": ms(_pct(raw["ticks"], 50)), "tick_p95_ms": ms(_pct(raw["ticks"], 95)),
            "question_p50_ms": ms(_pct(raw["questions"], 50)), "question_p95_ms": ms(_pct(raw["questions"], 95))}


def run(quick: bool = False) -> dict[str, Any]:
    ticks = 5 if quick else 30
    questions = QUESTIONS[:2] if quick else QUESTIONS
    rows = [measure(s, ticks, questions) for s in SCENARIOS]
    return {"rows": rows, "settings": {"ticks": ticks, "questions": len(questions), "size": "80x24"},
            "notes": ["paint: launch to first frame; ready: launch to session started; turns in ms, warm "
                      "unless 'first'. Goals: paint < 1 s, warm p95 < 100 ms, first move after warm-up < 300 ms."]}
