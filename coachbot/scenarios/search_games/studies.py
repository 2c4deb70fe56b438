"""The search-game studies (``coachbot study voi-timing | justification | hmars``), on a local process pool.

- ``voi-timing`` (6.4.3): 21-turn treasure-hunt playthroughs by a participant who follows every
  suggestion, once per timing strategy (always, every 4 turns, VOI) on the same seed, counting the
  justifications each strategy gives (the thesis had 21, 5 and 5) and the mean V(J) on the turns
  each one justified.
- ``justification`` (6.6-6.7.1): simulated participants (:mod:`coachbot.search.participants`) play
  the 60-turn treasure hunt in each condition; per condition the mean compliance rate,
  compliance during justification (on the turns right after a justification; in ``none`` the
  turns VOI would have justified, as in the thesis), targets found, moves, and simulated seconds
  per move.
- ``map-reader``: tick-only Minesweeper games on fields A-C, in ``heatmap`` (a tick is the map
  reader's step, :func:`coachbot.search.alternatives.map_step`) and in ``combined`` (a tick follows
  MARS) on the same seeds: mines found, set off, score and moves per game, and how often the map
  reader's action was MARS's (the figures in ``docs/search.md``, "The heatmap condition").
- ``hmars`` (5.7.3, Fig. 5.6): targets found within a fixed step budget on generated maps of
  increasing size, for H-MARS, H-MARS without phase 1, flat MARS and limited-horizon A*.

Every run is a task with its own seed; tasks run on ``--workers`` processes and the rows are
aggregated in task order, so the tables do not depend on the number of workers.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from coachbot.errors import read_text
from coachbot.paths import domains_dir
from coachbot.pool import finish_part, log_path, part_path, pool_map
from coachbot.scenarios.study_args import StudyArgs

TIMING_TURNS = 21
STRATEGIES = ("always", "every", "voi")
JUSTIFICATION_CONDITIONS = ("global_policy", "local_policy", "global_environment", "local_environment", "none", "auto")
HMARS_SIZES = (1_000, 3_000, 10_000, 30_000, 100_000)
HMARS_RUNS = {1_000: 10, 3_000: 10, 10_000: 6, 30_000: 3, 100_000: 3}  # runs per size unless --participants
FLAT_MAX_STATES = 30_000  # flat MARS is left out of the study above this (its turns take seconds; see the bench)


def _treasure(seed: int, condition: str = "auto", timing: str | None = None):
    from coachbot.registry import SCENARIOS, load_domain
    from coachbot.scenarios.search_games.treasure import TreasureSession

    scenario = SCENARIOS["treasure"]
    path = scenario.default_path()
    domain = load_domain(scenario, read_text(path), str(path))
    return TreasureSession(domain, seed=seed, condition=condition, timing=timing)


# --------------------------------------------------------------------------- voi-timing
def _timing_task(task: tuple[int, str]) -> dict:
    from coachbot.session.turns import UserTurn

    seed, strategy = task
    s = _treasure(seed, "auto", strategy)
    s.start()
    justified, values, vj = 0, [], []
    for _ in range(TIMING_TURNS):
        for e in s.step(UserTurn.tick()):
            if e.kind == "decision":
                values.append(e.data["numbers"]["V"])
                if e.data["speak"]:
                    justified += 1
                    vj.append(e.data["numbers"]["V"])
        if s.finished:
            break
    return {"seed": seed, "strategy": strategy, "justifications": justified, "mean_v": float(np.mean(values)),
            "mean_v_justified": float(np.mean(vj)) if vj else 0.0}


def voi_timing(args: StudyArgs) -> dict:
    n = args.participants or 10
    tasks = [(args.seed * 1000 + i, st) for i in range(n) for st in STRATEGIES]
    results = pool_map(_timing_task, tasks, args.workers)
    rows = []
    for st in STRATEGIES:
        rs = [r for r in results if r["strategy"] == st]
        counts = [r["justifications"] for r in rs]
        rows.append({"strategy": st, "playthroughs": len(rs), "turns": TIMING_TURNS,
                     "justifications": round(float(np.mean(counts)), 2), "min": int(min(counts)), "max": int(max(counts)),
                     "mean_V_when_justified": round(float(np.mean([r["mean_v_justified"] for r in rs])), 3),
                     "mean_V_all_turns": round(float(np.mean([r["mean_v"] for r in rs])), 3)})
    return {"study": "voi-timing", "rows": rows,
            "notes": ["21-turn treasure-hunt playthroughs following every suggestion; thesis (6.4.3): always 21, "
                      "every 4 turns 5, VOI 5 justifications.",
                      "Inputs of the participant model: the participant follows every suggestion (no compliance "
                      "model), so the counts follow from the coach's VOI threshold and cost in domains/treasure; "
                      "Table 6.1's usefulness ratings (experts, 1-5) are not simulated.",
                      "the same seeds for every strategy, so each strategy sees the same playthroughs."]}


# --------------------------------------------------------------------------- map-reader
MAP_READER_FIELDS = ("field_a", "field_b", "field_c")
MAP_READER_PLAYERS = {"heatmap": "map reader (heatmap)", "combined": "MARS follower (combined)"}


def _map_reader_task(task: tuple[int, str, str]) -> dict:
    from coachbot.registry import open_scenario
    from coachbot.session.turns import UserTurn

    seed, field, condition = task
    s = open_scenario(f"minesweeper:{field}", seed=seed, condition=condition)
    s.start()
    same = turns = 0
    while not s.finished:
        recommended = s.rec.next_action if s.rec is not None else None
        action = next((e.data["action"] for e in s.step(UserTurn.tick()) if e.kind == "world_step"), None)
        if action is None:  # nothing left to head for
            break
        turns += 1
        same += action == recommended
    w = s.world
    return {"condition": condition, "found": w.found, "lost": w.lost, "score": s.score, "moves": s.played,
            "turns": turns, "same": same}


def map_reader(args: StudyArgs) -> dict:
    n = args.participants or 5
    tasks = [(args.seed * 1000 + i, f, c) for i in range(n) for f in MAP_READER_FIELDS for c in MAP_READER_PLAYERS]
    results = pool_map(_map_reader_task, tasks, args.workers)
    rows = []
    for c, player in MAP_READER_PLAYERS.items():
        rs = [r for r in results if r["condition"] == c]
        mean = lambda k: round(float(np.mean([r[k] for r in rs])), 2)
        rows.append({"player": player, "games": len(rs), "mines_found": mean("found"), "set_off": mean("lost"),
                     "score": mean("score"), "moves": mean("moves"),
                     "same_as_mars": round(sum(r["same"] for r in rs) / max(1, sum(r["turns"] for r in rs)), 3)})
    return {"study": "map-reader", "rows": rows,
            "notes": [f"tick-only games on {', '.join(MAP_READER_FIELDS)}, {n} seeds each, both players on the same seeds.",
                      "Inputs of the participant model: the map reader's rule (coachbot.search.alternatives."
                      "map_step) and a MARS follower who takes every suggestion; neither is fitted to people.",
                      "same_as_mars: the share of turns whose action was the (hidden, in heatmap) MARS suggestion's."]}


# --------------------------------------------------------------------------- justification
def _participant_task(task: tuple[int, str, str]) -> dict:
    from coachbot.search.grid import MOVE_NAMES
    from coachbot.search.participants import Participant, load_participants
    from coachbot.session.runner import SessionRunner
    from coachbot.session.turns import UserTurn

    seed, condition, model_path, logs = task
    s = _treasure(seed, condition)
    # With ``logs``, the session is written as an MCAP log whose clock is the participant's simulated
    # time, so `coachbot eval` recomputes every column of the table (seconds per move included).
    clock = [0.0]
    log = None if logs is None else log_path(logs, f"justification-{condition}-{seed}.mcap")
    # written as .part and renamed when whole: an interrupted study leaves no half-written .mcap
    runner = SessionRunner(s, None if log is None else part_path(log), clock=lambda: round(clock[0] * 1e9))
    runner.start()
    # the model by name, found in this worker's domains (on a cluster: the client's, shipped)
    person = Participant(load_participants(domains_dir() / model_path), np.random.default_rng([seed, 7]))
    w = s.world
    moves = complied = j_moves = j_complied = 0
    seconds = 0.0
    while not s.finished:
        rec = s.rec
        d = s.assessment
        justified = s.justification.kind if (s.justification is not None and s.justification_turn == s.turn
                                             and s.turn > 0) else None
        voi_turn = bool(d is not None and d.voi) if condition == "none" else justified is not None
        changed = bool(d is not None and d.t > 0)
        here = w.map.cell_of(w.human)
        legal = [m for i, m in enumerate(MOVE_NAMES) if int(w.map.succ[i, w.human]) != w.human]
        path = [w.map.cell_of(x) for x in rec.path] if rec is not None else []
        actions = list(rec.actions) if rec is not None else []
        action, _, secs = person.decide(here, path, actions, changed, justified, s.goal, here in s.settled, legal)
        # Compliance as an observer (and `coachbot eval`) sees it: the move is the one recommended,
        # whether the participant chose to follow or their own plan happened to agree.
        ok = bool(actions) and action == actions[0]
        at_goal = rec is not None and rec.goal is not None and rec.goal == w.human
        found = w.found
        clock[0] += secs
        runner.step(UserTurn.say(action))
        if action == s.goal:
            person.after_dig(at_goal, w.found > found)
        moves += 1
        complied += ok
        seconds += secs
        if voi_turn:
            j_moves += 1
            j_complied += ok
    runner.close()
    if log is not None:
        finish_part(log)
    return {"condition": condition, "seed": seed, "moves": s.played, "found": w.found,
            "compliance": complied / max(1, moves), "j_moves": j_moves, "j_complied": j_complied,
            "seconds": seconds / max(1, moves), "trust": person.trust}


def justification(args: StudyArgs) -> dict:
    n = args.participants or 20
    model = "participants_search.toml"
    logs = getattr(args, "logs", None)
    tasks = [(args.seed * 1000 + i, c, model, logs) for c in JUSTIFICATION_CONDITIONS for i in range(n)]
    results = pool_map(_participant_task, tasks, args.workers, logs=logs)
    rows = []
    for c in JUSTIFICATION_CONDITIONS:
        rs = [r for r in results if r["condition"] == c]
        jm = sum(r["j_moves"] for r in rs)
        rows.append({"condition": c, "participants": len(rs),
                     "compliance": round(float(np.mean([r["compliance"] for r in rs])), 3),
                     "compliance_during_justification": round(sum(r["j_complied"] for r in rs) / jm, 3) if jm else None,
                     "targets_found": round(float(np.mean([r["found"] for r in rs])), 2),
                     "moves": round(float(np.mean([r["moves"] for r in rs])), 1),
                     "seconds_per_move": round(float(np.mean([r["seconds"] for r in rs])), 2),
                     "final_trust": round(float(np.mean([r["trust"] for r in rs])), 3)})
    return {"study": "justification", "rows": rows,
            "notes": ["simulated participants: model and parameters in domains/participants_search.toml "
                      "(docs/search.md); seconds per move are the model's, not measured.",
                      "Inputs of the participant model: compliance, trust and seconds per move come from "
                      "domains/participants_search.toml, whose parameters were chosen so that the order of the "
                      "conditions matches the thesis's Table 6.3 (policy > environment > none): that order is an "
                      "input of this study, not a finding of it.",
                      "compliance during justification: moves right after a justification ('none': after the "
                      "turns VOI would have justified).",
                      "compliance is observed: the move typed is the one recommended (as `coachbot eval` counts it "
                      "from the logs written with --logs)."]}


# --------------------------------------------------------------------------- hmars
def _hmars_task(task: tuple[int, int, int, str, int]) -> dict:
    from coachbot.search.astar import LimitedAStar
    from coachbot.search.episode import EpisodeSettings, run_episode, task_config, task_world
    from coachbot.search.hmars import HMARS
    from coachbot.search.mars import FlatMARS

    states, seed, k, method, steps = task
    settings = EpisodeSettings(steps=steps)
    world = task_world(states, k, settings, seed=seed)  # the same map, targets and sensor noise for every method
    cfg = task_config(world)
    planner = {"hmars": lambda: HMARS(cfg), "hmars-no-phase1": lambda: HMARS(cfg, phase1=False),
               "mars": lambda: FlatMARS(cfg), "astar": lambda: LimitedAStar(cfg)}[method]()
    r = run_episode(world, planner, settings, np.random.default_rng([seed, states, k]))
    return {"method": method, "states": r.states, "size": states, "task": k, "targets": r.targets,
            "found": r.found, "fraction": r.fraction, "turn_seconds": float(np.median(r.turn_seconds))}


def hmars(args: StudyArgs) -> dict:
    steps = 100
    sizes = HMARS_SIZES if args.sessions is None else HMARS_SIZES[: max(1, args.sessions)]
    methods = ("hmars", "hmars-no-phase1", "mars", "astar")
    runs = {n: args.participants or HMARS_RUNS[n] for n in sizes}
    tasks = [(n, args.seed, k, m, steps) for n in sizes for m in methods for k in range(runs[n])
             if not (m == "mars" and n > FLAT_MAX_STATES)]
    results = pool_map(_hmars_task, tasks, args.workers)
    rows = []
    for n in sizes:
        flat = {r["task"]: r["found"] for r in results if r["size"] == n and r["method"] == "mars"}
        for m in methods:
            rs = [r for r in results if r["size"] == n and r["method"] == m]
            if not rs:
                continue
            found = np.array([r["found"] for r in rs], dtype=float)
            row = {"method": m, "states": int(np.mean([r["states"] for r in rs])), "runs": len(rs),
                   "targets": int(np.mean([r["targets"] for r in rs])),
                   "found": round(float(found.mean()), 2),
                   "found_sd": round(float(found.std(ddof=1)), 2) if len(rs) > 1 else 0.0,
                   "percent_found": round(100 * float(np.mean([r["fraction"] for r in rs])), 2),
                   "seconds_per_turn": round(float(np.mean([r["turn_seconds"] for r in rs])), 4)}
            if flat and m != "mars":
                d = np.array([r["found"] - flat[r["task"]] for r in rs])
                row["vs_flat"] = f"{int((d > 0).sum())}/{int((d == 0).sum())}/{int((d < 0).sum())}"
            rows.append(row)
    return {"study": "hmars", "rows": rows,
            "notes": [f"{steps} human steps per run, 4 drones at 3 squares per step, targets at 1% density, "
                      "sensor 5% false positives / 5% false negatives; a fully compliant simulated human.",
                      "Inputs of the participant model: the simulated human follows every recommendation; the "
                      "planners are ranked under that assumption.",
                      "every method plays the same tasks (map, targets, sensor noise per square and visit); "
                      "vs_flat = wins/ties/losses against flat MARS task by task.",
                      f"flat MARS is not run above {FLAT_MAX_STATES} states here (see `coachbot bench mars`); "
                      "--sessions N limits the study to the first N sizes; --participants sets runs per size "
                      f"(default {', '.join(f'{n}: {r}' for n, r in HMARS_RUNS.items())})."]}


__all__: list[Any] = ["voi_timing", "justification", "hmars"]
