"""Simulated studies (``coachbot study NAME``): a registry of ``module:function`` entries.

Each function takes a :class:`~coachbot.scenarios.study_args.StudyArgs` (``participants``,
``sessions``, ``workers``, ``seed``, ``logs``) and returns ``{"study": NAME, "rows": [...],
"notes": [...]}``; the CLI prints the rows as a table, or the whole object with ``--json``.
"""

from __future__ import annotations

STUDIES: dict[str, tuple[str, str]] = {
    "voi-timing": ("coachbot.scenarios.search_games.studies:voi_timing",
                   "justifications per timing strategy (always / every 4 turns / VOI) over 21-turn treasure hunts"),
    "justification": ("coachbot.scenarios.search_games.studies:justification",
                      "treasure hunt per justification condition: compliance, targets found, moves"),
    "rare": ("coachbot.scenarios.rare_games.study:study",
             "colour Sudoku per condition (none / control / justification): terminations, interruptions, moves"),
    "soak": ("coachbot.evaluate.soak:soak",
             "headless sessions across all scenarios with random turns: errors (must be none) and peak memory"),
    "map-reader": ("coachbot.scenarios.search_games.studies:map_reader",
                   "tick-only Minesweeper: the heatmap condition's map reader against following MARS"),
    "hmars": ("coachbot.scenarios.search_games.studies:hmars",
              "targets found in a fixed step budget vs map size: H-MARS, no phase 1, flat MARS, A*"),
    "spear-scenarios": ("coachbot.scenarios.reward_tasks.studies:study",
                        "episodic reward before/after SPEAR updates in navigation, fire rescue and cleaning (C3/C2/C1)"),
}

#: The studies that play sessions and can write each one's log (``--logs DIR``).
WRITES_LOGS = frozenset({"rare", "justification"})
