"""Kill -9 soak for session logs (not collected by pytest; run by hand, see docs/logs.md).

    PYTHONPATH=. python tests/kill_soak.py --kills 56 [--seed 0]

Each round starts a real session in a child process (SessionRunner, scenarios in turn, the default
log writer), lets it play for a random time, and kills it with SIGKILL, mid-turn or not. The time
is uniform over the session's own duration, measured first by one unkilled run of each scenario
and seed, so kills land all over the session rather than after its end. The child
prints ``turn N`` after each turn returned (so after its flush). Checks, per round: the log's
events are exactly a prefix of the session's events (the same session replayed here), every turn
the child reported done is in it (a "lost completed turn" otherwise), and ``recover`` makes the file
readable through its indexes with every event. Prints one JSON line with the totals.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SCENARIOS = ("evacuation:building40", "minesweeper", "treasure", "navigation", "fire-rescue", "sudoku")
MAX_TURNS = 60

CHILD = """
import sys
from coachbot.registry import open_scenario
from coachbot.session.runner import SessionRunner
from coachbot.session.turns import UserTurn

target, seed, log = sys.argv[1], int(sys.argv[2]), sys.argv[3]
runner = SessionRunner(open_scenario(target, seed=seed), log)
print("started", flush=True)
runner.start()
print("turn 0", flush=True)
for turn in range(1, %d + 1):
    if runner.finished:
        break
    runner.step(UserTurn.say("why?") if turn %% 5 == 0 else UserTurn.tick())
    print(f"turn {turn}", flush=True)
runner.close()
print("closed", flush=True)
""" % MAX_TURNS


def expected_events(target: str, seed: int) -> list:
    from coachbot.registry import open_scenario
    from coachbot.session.turns import UserTurn

    session = open_scenario(target, seed=seed)
    turns = [list(session.start())]
    for turn in range(1, MAX_TURNS + 1):
        if session.finished:
            break
        turns.append(list(session.step(UserTurn.say("why?") if turn % 5 == 0 else UserTurn.tick())))
    return turns


def _duration(target: str, seed: int, log: Path, env: dict) -> float:
    """Seconds from "started" to "closed" of an unkilled run."""
    log.unlink(missing_ok=True)
    proc = subprocess.Popen([sys.executable, "-c", CHILD, target, str(seed), str(log)], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    assert proc.stdout.readline().strip() == "started"
    t0 = time.perf_counter()
    for line in proc.stdout:
        if line.strip() == "closed":
            break
    elapsed = time.perf_counter() - t0
    proc.wait(timeout=60)
    proc.stdout.close()
    return elapsed


def main() -> int:
    sys.path.insert(0, str(REPO))
    from mcap.reader import make_reader

    from coachbot.session.reader import read_log
    from coachbot.session.recover import recover_log

    ap = argparse.ArgumentParser()
    ap.add_argument("--kills", type=int, default=56)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rng = random.Random(args.seed)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")])))
    cache: dict = {}
    durations: dict = {}
    totals = {"kills": 0, "completed_turns": 0, "lost_completed_turns": 0, "not_a_prefix": 0, "partial_turns": 0,
              "finished_before_kill": 0, "recovered_fully_indexed": 0}
    with tempfile.TemporaryDirectory(prefix="coachbot-kill-") as tmp:
        for k in range(args.kills):
            target, seed = SCENARIOS[k % len(SCENARIOS)], k // len(SCENARIOS)
            log = Path(tmp) / f"{k}.mcap"
            if (target, seed) not in durations:
                durations[(target, seed)] = _duration(target, seed, Path(tmp) / "timing.mcap", env)
            proc = subprocess.Popen([sys.executable, "-c", CHILD, target, str(seed), str(log)], env=env,
                                    stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
            assert proc.stdout.readline().strip() == "started"
            time.sleep(rng.uniform(0.0, durations[(target, seed)]))
            os.kill(proc.pid, signal.SIGKILL)
            out, _ = proc.communicate(timeout=60)
            lines = out.split()
            done = [int(n) for w, n in zip(lines, lines[1:]) if w == "turn"]
            if "closed" in lines:
                totals["finished_before_kill"] += 1
            totals["kills"] += 1
            key = (target, seed)
            if key not in cache:
                cache[key] = expected_events(target, seed)
            turns = cache[key]
            flat = [e for t in turns for e in t]
            got = [e for _, e in read_log(log).events] if log.exists() and log.stat().st_size else []
            if got != flat[: len(got)]:
                totals["not_a_prefix"] += 1
            completed = (max(done) + 1) if done else 0
            totals["completed_turns"] += completed
            must = sum(len(t) for t in turns[:completed])
            if len(got) < must:
                totals["lost_completed_turns"] += sum(1 for i in range(completed)
                                                      if len(got) < sum(len(t) for t in turns[: i + 1]))
            if len(got) not in {sum(len(t) for t in turns[:i]) for i in range(len(turns) + 1)}:
                totals["partial_turns"] += 1  # a turn half in the log: never, a chunk is a whole turn
            if log.exists() and log.stat().st_size:
                fixed = Path(tmp) / f"{k}-fixed.mcap"
                try:
                    recover_log(log, fixed)
                except Exception as exc:  # noqa: BLE001 - a log killed before its header is not MCAP
                    print(f"round {k}: recover: {exc}", file=sys.stderr)
                    continue
                with open(fixed, "rb") as f:
                    reader = make_reader(f)
                    n = sum(1 for _, c, _ in reader.iter_messages() if c.topic.startswith("/coachbot/"))
                if n == len(got) and reader.get_summary().chunk_indexes is not None:
                    totals["recovered_fully_indexed"] += 1
    print(json.dumps(totals, sort_keys=True))
    return 0 if totals["lost_completed_turns"] == 0 and totals["not_a_prefix"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
