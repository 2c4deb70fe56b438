"""Minesweeper (5.5.3): find and defuse the hidden mines of a 9x5 field with a drone's help.

Rules: each turn the human goes north, south, east or west one square, or defuses the square
they stand on (revealing whether a mine was there). Leaving a mine square without defusing it
detonates the mine: a penalty, not the end of the game. The drone flies 3 squares per human
action and reads every square it flies over with a noisy sensor (10% false positives, 1% false
negatives). The game ends when every mine is defused or detonated (or at ``max_turns``).
The file format is :mod:`coachbot.sim.search_domain`'s, with 'M' for a mine.
"""

from __future__ import annotations

from coachbot.sim.search_domain import COACH_DEFAULTS, MARS_DEFAULTS, SearchDomain, parse_search_domain

GOAL_ACTION = "defuse"

DEFAULTS = {
    "targets": {"count": 4},
    "sensor": {"false_positive": 0.1, "false_negative": 0.01},
    "drones": {"count": 1, "speed": 3},
    "game": {"max_turns": 100, "found_points": 10.0, "lost_points": -20.0},
    "mars": {**MARS_DEFAULTS, "human_alpha": 0.05, "outside": 1.0},
    **COACH_DEFAULTS,
}


def parse_minefield(text: str, path: str) -> SearchDomain:
    """Parse a minesweeper domain file (raises :class:`~coachbot.errors.DomainError`)."""
    return parse_search_domain(text, path, scenario="minesweeper", goal_action=GOAL_ACTION, defaults=DEFAULTS,
                               target_char="M")
