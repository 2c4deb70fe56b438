"""``coachbot study rare``: simulated players in the colour Sudoku under the study's three conditions.

Each simulated participant gets a board (one of the standard boards in ``domains/sudoku``, by
turn) and lacks one real factor chosen at random; it is Boltzmann-rational on what it knows. The
same participant (same seed: same board, same missing factor, same random draws) plays once per
condition, ``none``, ``control`` and ``justification``, through the real
:class:`~coachbot.scenarios.rare_games.sudoku.SudokuSession`, so the conditions differ only in what the coach
says. How a player reacts to a warning is the compliance model of ``domains/rare/compliance.toml``:
players heed a warning more often, and learn the missing rule, when it comes with a reason. That
model, not the simulation, produces the direction of the result.

Games run in a local process pool (``--workers``) or on a Dask cluster (``--cluster``, :mod:`coachbot.pool`);
results do not depend on the number of workers or where they run.
"""

from __future__ import annotations

import os

from coachbot.paths import domains_dir
from coachbot.pool import finish_part, log_path, part_path, pool_map
from coachbot.sim.rare_params import compliance_path, load_compliance
from coachbot.sim.sudoku.board import load_sudoku
from coachbot.scenarios.study_args import StudyArgs

CONDITIONS = ("none", "control", "justification")
BOARDS = ("thesis", "crowded", "corners")
DEFAULT_PARTICIPANTS = 200


def play_one(task: tuple[int, str, str, int]) -> dict:
    """Play one participant's game in one condition; return its counts (runs in a worker)."""
    from coachbot.session.runner import SessionRunner
    from coachbot.scenarios.rare_games.sudoku import SudokuSession
    from coachbot.session.turns import UserTurn

    index, condition, board, seed, *log_dir = task  # optional 5th item: folder for the game's MCAP log
    domain = load_sudoku(domains_dir() / "sudoku" / f"{board}.toml")
    domain = domain.with_compliance(_compliance())
    session = SudokuSession(domain, seed=seed, condition=condition, backend="numpy")
    # log_path: on a cluster worker a local folder whose logs go back to the client (coachbot.pool)
    log = log_path(log_dir[0], f"rare-{index:05d}-{condition}.mcap") if log_dir and log_dir[0] else None
    # written as .part and renamed when whole: an interrupted study leaves no half-written .mcap
    with SessionRunner(session, part_path(log) if log else None) as runner:
        events = runner.start()
        while not session.finished:
            events += runner.step(UserTurn.tick())
    if log:
        finish_part(log)
    end = next(e.data for e in reversed(events) if e.kind == "episode_end")
    reactions = [e.data for e in events if e.kind == "observation" and e.data.get("what") == "reaction"]
    doomed_staged = sum(1 for e in events if e.kind == "decision" and e.data["numbers"].get("doomed"))
    return {"index": index, "condition": condition, "board": board,
            "lacks": list(domain.space.missing(_initial(session))),
            "outcome": end["outcome"], "interruptions": end["interruptions"], "moves": end["moves"],
            "beats": end["steps"], "heeded": sum(r["heeds"] for r in reactions), "warnings": len(reactions),
            "learned": sum(r["learned"] for r in reactions), "doomed_staged": doomed_staged}


def _initial(session) -> int:
    """The simulated player's comprehension at the start (before any learning)."""
    h = session.player.comprehension
    for f in session.player.learned:
        h &= ~(1 << f)
    return h


_COMPLIANCE = None


def _compliance():
    global _COMPLIANCE
    if _COMPLIANCE is None:
        _COMPLIANCE = load_compliance()
    return _COMPLIANCE


def run_games(participants: int, seed: int = 0, workers: int | None = None, logs: str | None = None) -> list[dict]:
    """Every participant in every condition, in a process pool; sorted by (participant, condition).

    With ``logs`` (a folder), every game's session is also written there as an MCAP log.
    """
    tasks = [(i, c, BOARDS[i % len(BOARDS)], seed * 1_000_003 + i, logs) for i in range(participants) for c in CONDITIONS]
    n = workers or os.cpu_count() or 1
    results = pool_map(play_one, tasks, workers, chunksize=max(1, len(tasks) // (n * 8)), serial_below=8,
                       label="study rare: games", logs=logs)
    return sorted(results, key=lambda r: (r["index"], CONDITIONS.index(r["condition"])))


def summarise(results: list[dict]) -> list[dict]:
    """One row per condition: terminations, completions, interruptions and moves."""
    rows = []
    for c in CONDITIONS:
        rs = [r for r in results if r["condition"] == c]
        n = max(len(rs), 1)
        warnings = sum(r["warnings"] for r in rs)
        rows.append({
            "condition": c, "participants": len(rs),
            "terminations": sum(r["outcome"] == "unsolvable" for r in rs),
            "completions": sum(r["outcome"] == "solved" for r in rs),
            "timeouts": sum(r["outcome"] == "timeout" for r in rs),
            "interruptions": sum(r["interruptions"] for r in rs),
            "interruptions_per_game": round(sum(r["interruptions"] for r in rs) / n, 3),
            "heeded": round(sum(r["heeded"] for r in rs) / warnings, 3) if warnings else None,
            "moves_per_game": round(sum(r["moves"] for r in rs) / n, 2),
        })
    return rows


def study(args: StudyArgs) -> dict:
    """``coachbot study rare [--participants N] [--workers W] [--seed S] [--json]``."""
    participants = getattr(args, "participants", None) or DEFAULT_PARTICIPANTS
    seed = getattr(args, "seed", 0) or 0
    results = run_games(participants, seed, getattr(args, "workers", None), getattr(args, "logs", None))
    model = _compliance()
    by_lack: dict[str, dict[str, int]] = {}
    for r in results:
        if r["condition"] == "none":
            for f in r["lacks"]:
                by_lack.setdefault(f, {"players": 0})
                by_lack[f]["players"] += 1
    return {
        "study": "rare",
        "settings": {"participants": participants, "seed": seed, "boards": list(BOARDS),
                     "compliance": {"file": str(compliance_path()), "heed_control": model.heed_control,
                                    "heed_justification": model.heed_justification,
                                    "learn_control": model.learn_control,
                                    "learn_justification": model.learn_justification}},
        "rows": summarise(results),
        "notes": [
            f"{participants} simulated participants, each playing the same board with the same missing factor "
            "in all three conditions (paired); players lacking each factor: "
            + ", ".join(f"{k} {v['players']}" for k, v in sorted(by_lack.items())),
            f"Inputs of the participant model: the compliance model (assumed, {compliance_path().name}): "
            f"heed {model.heed_control:g} without a reason, "
            f"{model.heed_justification:g} with one; learn the missing rule {model.learn_control:g} / "
            f"{model.learn_justification:g}",
            "The direction of the result (fewer terminations with justification than with control or no "
            "interruption) is produced by this compliance model, not discovered by the simulation.",
            "Thesis 3.1.4 for comparison: warnings without a reason ended 8 of 10 games in failure, with a reason 2 of 10.",
        ],
    }
