"""The treasure-hunt session (6.6.2): a path and a dig target from a team of drones, with justifications.

Conditions (6.6.1): the four justification types, ``global_policy``, ``local_policy``,
``global_environment``, ``local_environment``, the control ``none`` (value of information is still
computed and recorded, but never acted on), and ``auto`` (the default), where the competence-based
chooser of 6.8.1 picks the type.
"""

from __future__ import annotations

from coachbot.search.mars import Recommendation
from coachbot.scenarios.search_games.session import SearchGameSession, _pct



class TreasureSession(SearchGameSession):
    scenario = "treasure"
    target_word = "treasure"
    targets_word = "treasures"
    goal_past = "dug"

    def justification_mode(self) -> str:
        return self.condition

    def _intro(self) -> None:
        d = self.domain
        self.say("intro_treasure", n=self.world.n_targets, turns=d.max_turns, drones=d.drones)

    def _guide(self, rec: Recommendation) -> None:
        moves = self._moves_phrase(rec)
        if rec.goal is None:
            self.say("guide_none")
        elif self.no_better_than_average(rec):
            self._guide_average(rec, moves)
        elif moves:
            self.say("guide_path", moves=moves, p=_pct(rec.goal_prob))
        else:
            self.say("guide_path_here", p=_pct(rec.goal_prob))

    def _after_action(self, info: dict, before: int) -> None:
        if info["action"] == self.goal:
            self.say("dug_treasure" if info["hit"] else "dug_nothing", found=self.world.found)

    def _over(self) -> None:
        w = self.world
        key = "over_cleared_treasure" if self.outcome == "cleared" else "over_treasure"
        self.say(key, n=w.n_targets, found=w.found, moves=self.played)
