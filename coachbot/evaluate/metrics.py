"""The thesis's measures of one session, computed from its logged events alone (pure: no I/O).

A log is ``(log_time_ns, Event)`` pairs in file order (what :func:`coachbot.session.reader.read_log`
returns). Every measure is derived from events, never from session internals, so a log written
months ago by another build evaluates the same way:

- **moves**: human actions that changed the world: ``world_step`` events not made by the robot
  (RARE: ``episode_end.moves`` when the episode ended, as the study counts them; tabletop: none,
  only the robot moves there).
- **compliance** (search games): the share of moves equal to the first action of the last
  ``recommendation`` before them. **Compliance during justification**: the same over the moves
  made in the user turn right after a turn that gave a ``justification`` (condition ``none``:
  after a turn whose ``decision`` says VOI would have justified), as in
  :mod:`coachbot.scenarios.search_games.studies`. RARE: the share of warnings heeded (``reaction``).
- **seconds per move**: log time of the move's turn minus log time of the turn before it (the
  runner stamps all events of a turn at once, after the coach answered), so it measures the
  human's time plus the coach's; **during justification** over the justified moves only.
- **interruptions** (RARE): ``episode_end.interruptions``, else speaking ``decision`` events;
  **terminations**: episodes ending ``unsolvable``; **questions per repair**: ``repair_end``.
- **justifications**: ``justification`` events (search), warnings with a reason (RARE condition
  ``justification``), spoken updates (the SPEAR scenarios: evacuation, navigation, fire rescue,
  cleaning; also counted as **updates spoken**).
- **where the coach spoke** (``coach_cells``): the human's (or agent's) square at each utterance;
  utterances before the first known square are put on it (the start); Sudoku: the highlighted square.

Example:
    >>> from coachbot.session.events import Event
    >>> log = [(0, Event("session_started", 0, {"scenario": "treasure", "seed": 1, "condition": "auto"})),
    ...        (0, Event("recommendation", 0, {"path": [[0, 0], [0, 1]], "actions": ["east"], "goal": [0, 1]})),
    ...        (2_000_000_000, Event("world_step", 1, {"action": "east", "position": [0, 1], "reward": 0, "step": 1}))]
    >>> m = session_metrics({}, log)
    >>> m["moves"], m["compliance"], m["seconds_per_move"]
    (1, 1.0, 2.0)
"""

from __future__ import annotations

from typing import Any

from coachbot.registry import spec
from coachbot.session.events import Event

#: Which measures apply is the registry's ``family`` (``search``, ``rare``, ``spear``: a spoken
#: ``decision`` is a corrective update, evacuation's warnings included; ``parsec``: repairs), with
#: its flags ``avatar`` (False: Sudoku) and ``human_moves`` (False: tabletop).
NS = 1e9


def _mean(xs: list[float]) -> float | None:
    return sum(xs) / len(xs) if xs else None


def _cell(value: Any) -> tuple[int, int] | None:
    if isinstance(value, (list, tuple)) and len(value) == 2 and all(isinstance(v, (int, float)) for v in value):
        return int(value[0]), int(value[1])
    return None


def session_metrics(metadata: dict[str, str], events: list[tuple[int, Event]]) -> dict[str, Any]:
    """Every measure that applies to one session (None where it does not).

    Args:
        metadata: The log's ``"coachbot"`` metadata (scenario, condition, seed...); the
            ``session_started`` event fills in whatever is missing.
        events: ``(log_time_ns, event)`` in file order; may stop anywhere (truncated logs).

    Returns:
        A flat dict: identity (scenario, condition, seed, domain), counts and rates, plus
        ``coach_cells`` (where in the world each coach utterance was made, grid scenarios) and
        ``coach_times`` (seconds since the start of each utterance, every scenario).
    """
    started = next((e.data for _, e in events if e.kind == "session_started"), {})
    scenario = metadata.get("scenario") or started.get("scenario") or "?"
    condition = metadata.get("condition") or started.get("condition") or "?"
    seed = metadata.get("seed", started.get("seed"))
    entry = spec(scenario)
    family = entry.family if entry is not None else ""
    avatar = entry.avatar if entry is not None else True
    human_moves = entry.human_moves if entry is not None else True
    t0 = events[0][0] if events else 0
    turn_time: dict[int, int] = {}
    justified_turns: set[int] = set()  # turns whose output justified (the next move is "during justification")
    last_rec: list[str] | None = None
    moves = complied = j_moves = j_complied = 0
    seconds: list[float] = []
    j_seconds: list[float] = []
    counts = dict(user_turns=0, questions=0, coach_utterances=0, decisions=0, spoken=0, justifications=0,
                  held_back=0, dropped=0)
    warnings = heeded = learned = 0
    repairs: list[dict] = []
    end: dict | None = None
    position: tuple[int, int] | None = None
    coach_cells: list[list[int]] = []
    coach_times: list[float] = []
    unplaced = 0  # utterances made before the first known position

    def moved(cell: tuple[int, int] | None) -> tuple[int, int] | None:
        nonlocal unplaced
        if cell is not None and unplaced:
            coach_cells[:0] = [list(cell)] * unplaced
            unplaced = 0
        return cell
    for log_time, e in events:
        turn_time.setdefault(e.turn, log_time)
        kind, d = e.kind, e.data
        if kind == "user_turn":
            counts["user_turns"] += 1
            counts["questions"] += d.get("kind") == "say"
        elif kind == "coach_utterance":
            counts["coach_utterances"] += 1
            coach_times.append(round((log_time - t0) / NS, 3))
            highlight = [_cell(c) for c in d.get("highlight", []) or []]
            first = highlight[0] if highlight and highlight[0] is not None else None
            # Sudoku has no avatar: the coach speaks about a square. Elsewhere it speaks where the
            # human (or agent) stands; before the first position is known, at the start square.
            where = position if avatar else first
            if where is not None:
                coach_cells.append(list(where))
            elif avatar:
                unplaced += 1
        elif kind == "decision":
            counts["decisions"] += 1
            if d.get("speak"):
                counts["spoken"] += 1
                if family != "search":
                    justified_turns.add(e.turn)
            elif family == "search" and condition == "none" and (d.get("numbers") or {}).get("voi"):
                justified_turns.add(e.turn)
        elif kind == "turn_plan":  # the turn manager: interventions that had to wait, or went stale
            counts["held_back"] += sum(1 for x in d.get("deferred", []) if x.get("turn") == e.turn)
            counts["dropped"] += len(d.get("dropped", []))
        elif kind == "justification":
            counts["justifications"] += 1
            justified_turns.add(e.turn)
        elif kind == "recommendation":
            last_rec = list(d.get("actions") or [])
            position = moved(_cell((d.get("path") or [None])[0])) or position
        elif kind == "world_step":
            if d.get("by") == "robot" or not human_moves:
                continue  # the robot's own steps (sudoku placements, tabletop skill runs) are not moves
            cell = _cell(d.get("position"))
            if avatar and cell is not None:
                position = moved(cell)
            moves += 1
            justified = (e.turn - 1) in justified_turns
            ok = last_rec is not None and bool(last_rec) and d.get("action") == last_rec[0]
            complied += ok
            dt = None
            if e.turn > 0 and (e.turn - 1) in turn_time:
                dt = (turn_time[e.turn] - turn_time[e.turn - 1]) / NS
                seconds.append(dt)
            if justified:
                j_moves += 1
                j_complied += ok
                if dt is not None:
                    j_seconds.append(dt)
        elif kind == "observation" and d.get("what") == "reaction":
            warnings += 1
            heeded += bool(d.get("heeds"))
            learned += bool(d.get("learned"))
        elif kind == "belief" and position is None and d.get("plan"):
            position = moved(_cell(d["plan"][0]))  # evacuation: the plan starts where the evacuee stands
        elif kind == "repair_end":
            repairs.append(d)
        elif kind == "episode_end":
            end = d
    search = family == "search"
    rare = family == "rare"
    if rare and end is not None and "moves" in end:
        moves = int(end["moves"])
    if rare:
        interruptions = int(end["interruptions"]) if end is not None and "interruptions" in end else counts["spoken"]
        justifications = interruptions if condition == "justification" else 0
    else:
        interruptions = None
        justifications = counts["justifications"] if search else (counts["spoken"] if family == "spear" else None)
    questions = [int(r.get("questions", 0)) for r in repairs]
    return {
        "scenario": scenario, "condition": condition, "seed": None if seed is None else int(seed),
        "domain": metadata.get("domain_name") or started.get("domain"),
        "events": len(events), **counts,
        "moves": moves if human_moves else None,
        "compliance": (complied / moves if moves else None) if search else (heeded / warnings if rare and warnings else None),
        "compliance_justified": (j_complied / j_moves if j_moves else None) if search else None,
        "complied": complied if search else (heeded if rare else None),
        "justified_moves": j_moves if search else None, "justified_complied": j_complied if search else None,
        "seconds_per_move": _mean(seconds), "seconds_per_move_justified": _mean(j_seconds),
        "targets_found": end.get("found") if search and end is not None else None,
        "lost": end.get("lost") if search and end is not None else None,
        "interruptions": interruptions,
        "warnings": warnings if rare else None, "learned": learned if rare else None,
        "terminations": (int(end is not None and end.get("outcome") == "unsolvable")) if rare else None,
        "justifications": justifications,
        "updates_spoken": counts["spoken"] if family == "spear" else None,
        "repairs": len(repairs) if family == "parsec" else None,
        "questions_per_repair": _mean(questions) if repairs else None,
        "repair_outcomes": [r.get("outcome") for r in repairs] if repairs else None,
        "outcome": end.get("outcome") if end is not None else (repairs[-1].get("outcome") if repairs else None),
        "return": end.get("return") if end is not None else None,
        "steps": end.get("steps") if end is not None else None,
        "coach_cells": coach_cells, "coach_times": coach_times,
    }


#: Pooled columns: (name, how). "mean" averages the sessions that have the measure; "sum" adds them;
#: "ratio:A/B" divides pooled sums (as the studies pool compliance during justification).
POOLED: tuple[tuple[str, str], ...] = (
    ("moves", "mean"), ("compliance", "mean"), ("compliance_justified", "ratio:justified_complied/justified_moves"),
    ("seconds_per_move", "mean"), ("seconds_per_move_justified", "mean"), ("targets_found", "mean"),
    ("interruptions", "sum"), ("interruptions_per_session", "per:interruptions"), ("heeded", "ratio:complied/warnings"),
    ("terminations", "sum"), ("justifications", "mean"), ("updates_spoken", "mean"),
    ("questions_per_repair", "ratio:questions_total/repairs"), ("return", "mean"),
)


def pool(sessions: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per (scenario, condition), in first-seen order.

    Example:
        >>> row = pool([{"scenario": "sudoku", "condition": "none", "terminations": 1, "moves": 4, "outcome": "unsolvable"},
        ...             {"scenario": "sudoku", "condition": "none", "terminations": 0, "moves": 6, "outcome": "solved"}])[0]
        >>> row["sessions"], row["terminations"], row["moves"], row["outcomes"]
        (2, 1, 5.0, {'unsolvable': 1, 'solved': 1})
    """
    groups: dict[tuple[str, str], list[dict]] = {}
    for s in sessions:
        groups.setdefault((s["scenario"], s["condition"]), []).append(s)
    rows = []
    for (scenario, condition), ss in groups.items():
        row: dict[str, Any] = {"scenario": scenario, "condition": condition, "sessions": len(ss),
                               "truncated": sum(1 for s in ss if s.get("truncated"))}
        for name, how in POOLED:
            if how == "mean":
                vals = [s[name] for s in ss if s.get(name) is not None]
                row[name] = _mean(vals)
            elif how == "sum":
                vals = [s[name] for s in ss if s.get(name) is not None]
                row[name] = sum(vals) if vals else None
            elif how.startswith("per:"):
                vals = [s[how[4:]] for s in ss if s.get(how[4:]) is not None]
                row[name] = sum(vals) / len(vals) if vals else None
            else:
                num, den = how[6:].split("/")
                if num == "questions_total":
                    n = sum((s.get("questions_per_repair") or 0) * (s.get("repairs") or 0) for s in ss)
                else:
                    n = sum(s.get(num) or 0 for s in ss)
                dd = sum(s.get(den) or 0 for s in ss)
                row[name] = n / dd if dd else None
        outcomes: dict[str, int] = {}
        for s in ss:
            if s.get("outcome") is not None:
                outcomes[s["outcome"]] = outcomes.get(s["outcome"], 0) + 1
        row["outcomes"] = outcomes
        rows.append(row)
    return rows
