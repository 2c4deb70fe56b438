"""The treasure hunt (6.6.2): dig up as many of 25 treasures in an 18x27 maze as you can in 60 turns.

Rules: each turn the human moves to an adjacent open square or digs where they stand (earning
the treasure if one is there). A team of drones, each assigned its own segment of the maze (a
METIS partition into as many parts as drones), flies several squares per turn reading a noisy
treasure detector over every square. The coach recommends a path and a dig target. The file
format is :mod:`coachbot.sim.search_domain`'s, with 'T' for a treasure.
"""

from __future__ import annotations

from coachbot.sim.search_domain import SearchDomain, parse_search_domain

GOAL_ACTION = "dig"

DEFAULTS = {
    "targets": {"count": 25},
    "sensor": {"false_positive": 0.1, "false_negative": 0.1},
    "drones": {"count": 3, "speed": 3},
    "game": {"max_turns": 60, "found_points": 1.0, "lost_points": 0.0},
    "mars": {"robot_alpha": 10.0, "robot_beta": 0.05, "robot_gamma": 0.9, "human_alpha": 0.02, "human_beta": 10.0,
             "human_gamma": 0.9, "outside": 0.2},
    "voi": {"alpha": 0.5, "beta": 1.0, "gamma": 0.3, "kappa": 0.7, "cost": 1.5, "discount": 0.7, "timing": "voi",
            "every": 4},
    "chooser": {"threshold": 2.0, "prior_hits": 1.0, "prior_misses": 1.0, "scope": "global"},
}


def parse_treasure(text: str, path: str) -> SearchDomain:
    """Parse a treasure-hunt domain file (raises :class:`~coachbot.errors.DomainError`)."""
    return parse_search_domain(text, path, scenario="treasure", goal_action=GOAL_ACTION, defaults=DEFAULTS)
