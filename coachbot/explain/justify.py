"""What to say when justifying: the four counterfactual justification types (6.5.1) and the chooser (6.8.1).

Every justification contrasts the recommendation the human expects (the old one, rolled out from
where they stand now) with the new one, both judged on the *current* PMF:

- ``global_policy``: "following the new path finds about X targets overall, against Y on the old
  one". X = found + p + max(0, turns_left - L) * (p / L) * (1 - H): the targets already found, the
  chance p of a target where the path ends, and the rest of the game at this path's rate of
  p targets per L moves, scaled down by the PMF's mean cell entropy H (0..1 bits): the less is
  settled, the less a rate seen now can be counted on (the thesis's heuristic of "the computed
  odds over the recommendation combined with the overall entropy of the PMF"); never more than
  the targets still hidden.
- ``local_policy``: "X moves to the next target against Y": L / p, the expected number of moves per
  target if paths like this one were repeated (infinite when p = 0).
- ``global_environment``: the old and new heatmaps, with the two goal squares' probabilities then
  and now.
- ``local_environment``: only the two goal squares' probabilities.

The chooser: policy-based justifications when the coach's competence is high, environment-based
ones when it is low (6.8.1). The competence estimate (see ``docs/search.md``) is the posterior mean
hit rate of the goal actions it recommended, Beta(prior_hits, prior_misses) updated with each
dig or defuse taken where it recommended one, divided by the hit rate of an unguided goal action
(targets left / unsettled squares). A ratio at or above ``threshold`` means its advice beats the
human's own chances by that factor: high competence.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

TYPES = ("global_policy", "local_policy", "global_environment", "local_environment")
POLICY_TYPES = TYPES[:2]


@dataclass(frozen=True)
class ChooserParams:
    """The chooser's settings (domain file ``[chooser]``)."""

    threshold: float = 2.0
    prior_hits: float = 1.0
    prior_misses: float = 1.0
    scope: str = "global"

    def __post_init__(self) -> None:
        if self.scope not in ("global", "local"):
            raise ValueError(f"scope must be 'global' or 'local', got {self.scope!r}")
        if self.prior_hits <= 0 or self.prior_misses <= 0:
            raise ValueError("prior_hits and prior_misses must be > 0")


@dataclass(frozen=True)
class Competence:
    """The coach's record of its own recommended goal actions."""

    hits: int = 0
    misses: int = 0

    def record(self, hit: bool) -> "Competence":
        return Competence(self.hits + int(hit), self.misses + int(not hit))

    def hit_rate(self, p: ChooserParams) -> float:
        return (self.hits + p.prior_hits) / (self.hits + self.misses + p.prior_hits + p.prior_misses)

    def ratio(self, p: ChooserParams, baseline: float) -> float:
        """Posterior hit rate over the unguided hit rate ``baseline`` (inf if the baseline is 0)."""
        return self.hit_rate(p) / baseline if baseline > 0 else math.inf


def choose(ratio: float, p: ChooserParams) -> str:
    """Policy-based when competence is high (``ratio >= threshold``), environment-based when low.

    Example:
        >>> choose(3.0, ChooserParams()), choose(1.2, ChooserParams(scope="local"))
        ('global_policy', 'local_environment')
    """
    kind = "policy" if ratio >= p.threshold else "environment"
    return f"{p.scope}_{kind}"


def expected_targets(found: int, goal_prob: float, length: int, turns_left: int, mean_entropy: float,
                     goals_left: int | None = None) -> float:
    """The global-policy counterfactual X (see the module docstring), at most ``found + goals_left``.

    Example:
        >>> round(expected_targets(2, 0.5, 5, 25, 0.2), 3)  # 2 + 0.5 + 20 * 0.1 * 0.8
        4.1
        >>> expected_targets(2, 0.5, 5, 25, 0.2, goals_left=1)
        3.0
    """
    length = max(1, int(length))
    rest = max(0, int(turns_left) - length)
    more = goal_prob + rest * (goal_prob / length) * (1.0 - mean_entropy)
    if goals_left is not None:
        more = min(more, float(goals_left))
    return float(found + more)


def moves_per_target(goal_prob: float, length: int) -> float:
    """The local-policy counterfactual: L / p moves per target (inf when p = 0).

    Example:
        >>> moves_per_target(0.25, 3)
        12.0
    """
    return float(max(1, int(length)) / goal_prob) if goal_prob > 0 else math.inf


@dataclass(frozen=True)
class Justification:
    """A justification ready to be said and drawn.

    Attributes:
        kind: One of :data:`TYPES`.
        numbers: What the sentence says (X and Y, or the goal probabilities).
        old_path, new_path: Cells of the two paths (drawn grey and in colour).
        old_goal, new_goal: Their goal cells (None if a path has none).
        show_heatmaps: ``global_environment`` shows both whole heatmaps, old and new.
    """

    kind: str
    numbers: dict
    old_path: tuple[tuple[int, int], ...]
    new_path: tuple[tuple[int, int], ...]
    old_goal: tuple[int, int] | None
    new_goal: tuple[int, int] | None

    @property
    def show_heatmaps(self) -> bool:
        return self.kind == "global_environment"

    def to_data(self) -> dict:
        return {"kind": self.kind, "numbers": self.numbers, "old_path": [list(c) for c in self.old_path],
                "new_path": [list(c) for c in self.new_path],
                "old_goal": list(self.old_goal) if self.old_goal else None,
                "new_goal": list(self.new_goal) if self.new_goal else None}


def build(kind: str, *, old_path, new_path, old_goal, new_goal, old_goal_then: float, old_goal_now: float,
          new_goal_then: float, new_goal_now: float, found: int, turns_left: int, mean_entropy: float,
          goals_left: int | None = None) -> Justification:
    """Compute the counterfactual numbers of a justification of type ``kind``.

    ``*_then`` are probabilities on the PMF the old recommendation was made from, ``*_now`` on the
    current one. Path lengths count moves and the goal action.
    """
    if kind not in TYPES:
        raise ValueError(f"unknown justification type {kind!r}; expected one of {', '.join(TYPES)}")
    l_new, l_old = max(1, len(new_path)), max(1, len(old_path))
    r = lambda x: round(float(x), 4)  # noqa: E731
    numbers: dict[str, float | None]
    if kind == "global_policy":
        numbers = {"new": r(expected_targets(found, new_goal_now, l_new, turns_left, mean_entropy, goals_left)),
                   "old": r(expected_targets(found, old_goal_now, l_old, turns_left, mean_entropy, goals_left))}
    elif kind == "local_policy":
        x, y = moves_per_target(new_goal_now, l_new), moves_per_target(old_goal_now, l_old)
        numbers = {"new": r(x) if math.isfinite(x) else None, "old": r(y) if math.isfinite(y) else None}
    else:
        numbers = {"old_then": r(old_goal_then), "old_now": r(old_goal_now), "new_then": r(new_goal_then),
                   "new_now": r(new_goal_now)}
    return Justification(kind, numbers, tuple(old_path), tuple(new_path), old_goal, new_goal)
