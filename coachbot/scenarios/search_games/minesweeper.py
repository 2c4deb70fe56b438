"""The Minesweeper session (5.5.3): a human defusing mines with a drone's MARS guidance.

Conditions (5.5.1): ``arrow`` (prescriptive: the suggested moves up to and including the next
defuse), ``heatmap`` (descriptive: the PMF, on a log colour scale in the TUI) and ``combined``.
Changes of suggestion are justified when value of information says so; the chooser picks the
type from the coach's competence estimate (6.8.1). In ``heatmap`` no suggestion is shown, so none
is justified or spoken of: the coach names the map's hottest square, a tick walks there (defusing
a likely square before leaving it) and questions are answered from the map. The map line is said
when the map has changed noticeably since it was last said (another hottest square, its chance
moved by :data:`MAP_CHANGE` or more, or another count of likely squares), not after every move.
"""

from __future__ import annotations

from coachbot.search import alternatives as alt
from coachbot.search.mars import Recommendation
from coachbot.scenarios.search_games import map_questions
from coachbot.scenarios.search_games.session import SearchGameSession, _pct

#: How far the hottest square's chance must move (5 points) before the heatmap line is said again.
MAP_CHANGE = 0.05


class MinesweeperSession(SearchGameSession):
    scenario = "minesweeper"
    target_word = "mine"
    targets_word = "mines"
    goal_past = "defused"
    _map_said: tuple[int, float, int] | None = None  # (hottest square, its chance, likely squares) last said

    def guidance(self) -> str:
        return self.condition

    @property
    def shows_suggestion(self) -> bool:
        return self.condition != "heatmap"

    def _intro(self) -> None:
        d = self.domain
        self.say("intro_minesweeper", n=self.world.n_targets, rows=d.height, cols=d.width, speed=d.speed)

    def _guide(self, rec: Recommendation) -> None:
        moves = self._moves_phrase(rec)
        if self.condition == "heatmap":
            self._guide_map()
        elif rec.goal is None:
            self.say("guide_none")
        elif self.no_better_than_average(rec):
            self._guide_average(rec, moves)
        elif self.condition == "arrow":
            self.say("guide_arrow", moves=moves, goal=self.goal) if moves else self.say("guide_arrow_here", goal=self.goal)
        elif moves:
            self.say("guide_combined", moves=moves, goal=self.goal, p=_pct(rec.goal_prob))
        else:
            self.say("guide_combined_here", goal=self.goal, p=_pct(rec.goal_prob))

    def _guide_map(self) -> None:
        """The heatmap line: the square a tick heads for (ties: the nearest), when it has changed noticeably."""
        w = self.world
        best = alt.likeliest(w)
        if best is None:
            self._map_said = None
            self.say(map_questions.nothing_open_key(w))
            return
        now = (best, float(w.pmf[best]), int((w.pmf >= self.hot_level).sum()))
        last = self._map_said
        if last is not None and last[0] == now[0] and last[2] == now[2] and abs(last[1] - now[1]) < MAP_CHANGE:
            return
        self._map_said = now
        ties = alt.tied_with(w, best)
        self.say("guide_heatmap_tied" if ties > 1 else "guide_heatmap", **self.spoken(best), p=_pct(now[1]),
                  hot=now[2], level=_pct(self.hot_level), ties=ties)

    def _after_action(self, info: dict, before: int) -> None:
        w = self.world
        if info["action"] == self.goal:
            self.say("defused_mine" if info["hit"] else "defused_empty", left=w.goals_left)
        elif info.get("detonated"):
            self.say("detonated", **self.spoken(before), points=f"{self.domain.lost_points:g}", left=w.goals_left)

    def _over(self) -> None:
        w = self.world
        if self.outcome == "cleared":
            self.say("over_minesweeper", n=w.n_targets, found=w.found, lost=w.lost, moves=self.played,
                      score=f"{self.score:g}")
        else:
            self.say("over_turns_minesweeper", found=w.found, lost=w.lost, left=w.goals_left, score=f"{self.score:g}")
