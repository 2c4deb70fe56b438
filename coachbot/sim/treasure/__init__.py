"""The treasure hunt (6.6.2): dig up as many of 25 treasures in an 18x27 maze as you can in 60 turns.

Rules: each turn the human moves to an adjacent open square or digs where they stand (earning
the treasure if one is there). A team of drones, each assigned its own segment of the maze (a
METIS partition into as many parts as drones), flies several squares per turn reading a noisy
treasure detector over every square. The coach recommends a path and a dig target. The file
format is :mod:`coachbot.sim.search_domain`'s, with 'T' for a treasure.
"""

from __future__ import annotations

from coachbot.sim.search_domain import COACH_DEFAULTS, MARS_DEFAULTS, SearchDomain, parse_search_domain

GOAL_ACTION = "dig"

DEFAULTS = {
    "targets": {"count": 25},
    "sensor": {"false_positive": 0.1, "false_negative": 0.1},
    "drones": {"count": 3, "speed": 3},
    "game": {"max_turns": 60, "found_points": 1.0, "lost_points": 0.0},
    "mars": {**MARS_DEFAULTS, "human_alpha": 0.02, "outside": 0.2},
    **COACH_DEFAULTS,
}


def parse_treasure(text: str, path: str) -> SearchDomain:
    """Parse a treasure-hunt domain file (raises :class:`~coachbot.errors.DomainError`)."""
    return parse_search_domain(text, path, scenario="treasure", goal_action=GOAL_ACTION, defaults=DEFAULTS)
