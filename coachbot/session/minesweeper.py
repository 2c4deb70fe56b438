"""The Minesweeper session (5.5.3): a human defusing mines with a drone's MARS guidance.

Conditions (5.5.1): ``arrow`` (prescriptive: the suggested moves up to and including the next
defuse), ``heatmap`` (descriptive: the PMF, on a log colour scale in the TUI) and ``combined``.
Changes of suggestion are justified when value of information says so; the chooser picks the
type from the coach's competence estimate (6.8.1).
"""

from __future__ import annotations

from coachbot.search.mars import Recommendation
from coachbot.session.search_game import HOT_LEVEL, SearchGameSession, _pct

CONDITIONS = ("combined", "arrow", "heatmap")


class MinesweeperSession(SearchGameSession):
    scenario = "minesweeper"
    CONDITIONS = CONDITIONS
    target_word = "mine"
    targets_word = "mines"
    goal_past = "defused"

    def guidance(self) -> str:
        return self.condition

    def _intro(self) -> None:
        d = self.domain
        self._say("intro_minesweeper", n=self.world.n_targets, rows=d.height, cols=d.width, speed=d.speed)

    def _guide(self, rec: Recommendation) -> None:
        w = self.world
        moves = self._moves_phrase(rec)
        if self.condition == "heatmap":
            best = int(w.pmf.argmax())
            self._say("guide_heatmap", **self._spoken(best), p=_pct(w.pmf[best]), hot=int((w.pmf >= HOT_LEVEL).sum()),
                      level=_pct(HOT_LEVEL))
        elif rec.goal is None:
            self._say("guide_none")
        elif self.condition == "arrow":
            self._say("guide_arrow", moves=moves, goal=self.goal) if moves else self._say("guide_arrow_here", goal=self.goal)
        elif moves:
            self._say("guide_combined", moves=moves, goal=self.goal, p=_pct(rec.goal_prob))
        else:
            self._say("guide_combined_here", goal=self.goal, p=_pct(rec.goal_prob))

    def _after_action(self, info: dict, before: int) -> None:
        w = self.world
        if info["action"] == self.goal:
            self._say("defused_mine" if info["hit"] else "defused_empty", left=w.goals_left)
        elif info.get("detonated"):
            self._say("detonated", **self._spoken(before), points=f"{self.domain.lost_points:g}", left=w.goals_left)

    def _over(self) -> None:
        w = self.world
        if self.outcome == "cleared":
            self._say("over_minesweeper", n=w.n_targets, found=w.found, lost=w.lost, moves=self.played,
                      score=f"{self.score:g}")
        else:
            self._say("over_turns_minesweeper", found=w.found, lost=w.lost, left=w.goals_left, score=f"{self.score:g}")
