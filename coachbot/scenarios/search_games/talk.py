"""What the person types in a search game, and how the coach names squares.

:class:`SearchTalk` is a part of :class:`~coachbot.scenarios.search_games.session.SearchGameSession`:
a typed move ("north", "follow", "dig"), the yes/no to the coach's "are you sure?", and every
other line, which goes to the answering modules (:mod:`~coachbot.scenarios.search_games.questions`
with a suggestion on screen, :mod:`~coachbot.scenarios.search_games.map_questions` with the map alone)
or to the shared intents of :class:`~coachbot.scenarios.conversation.Conversation`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from coachbot.dialogue.search_moves import looks_like_move, parse_move
from coachbot.registry import SCENARIOS
from coachbot.search.mars import Recommendation
from coachbot.scenarios.search_games import map_questions
from coachbot.scenarios.search_games import questions


class SearchTalk:
    """The person's typed lines, and the phrases that name squares."""

    def _answer(self, text: str) -> None:
        pending, self.pending = self.pending, None
        move = parse_move(text)
        if move is not None:
            if self.finished:
                self.say("session_over")
            elif move.kind == "follow":
                self._follow()
            elif move.kind == "goal":
                if self.world.map.cell_of(self.world.human) in self.settled:
                    self.say("already_settled", goal_past=self.goal_past)
                else:
                    self._act(self.goal)
            else:
                self._try_move(move.direction, confirmed=move.direction == pending)  # the same move again: yes
            return
        intent = self.parser.parse(text)
        name = intent.name
        if name in questions.HANDLED or name in ("why", "where_are_you", "repeat", "help"):
            self.pending = pending  # a question in between keeps the coach's yes/no question open
        if name in questions.HANDLED:
            (questions if self.shows_suggestion else map_questions).answer(self, intent)
        elif name == "why" and not self.shows_suggestion:
            map_questions.why(self)
        elif name in ("yes", "no") and pending is not None and not self.finished:
            if name == "yes":
                self._try_move(pending, confirmed=True)
            else:
                self.say("confirm_stay", intent="no", **self.spoken(self.world.human))
        elif self._common(name):
            pass
        elif looks_like_move(text):
            self.say("unknown_move" if self.shows_suggestion else "unknown_move_map", intent="unknown", goal=self.goal)
        else:
            self._didnt_catch()

    def help_line(self) -> tuple[str, dict[str, Any]]:
        keys = self.fixed("search_keys" if self.shows_suggestion else "search_keys_map")
        return "help", {"suggestions": self.suggestions(), "keys": keys}

    def _moves_phrase(self, rec: Recommendation) -> str:
        moves = [a for a in rec.actions if a != self.goal]
        if not moves:
            return ""
        runs: list[list] = []
        for m in moves:
            if runs and runs[-1][0] == m:
                runs[-1][1] += 1
            else:
                runs.append([m, 1])
        parts = [f"{m}" if k == 1 else f"{m} x{k}" for m, k in runs]
        return ", ".join(parts)

    def where(self) -> None:
        w = self.world
        lost_part = f", {w.lost} detonated" if SCENARIOS[self.scenario].detonates else ""
        self.say("where_search", intent="where_are_you", **self.spoken(w.human), turn=self.played, turns=self.domain.max_turns,
                  found=w.found, lost_part=lost_part)

    def spoken(self, state: int) -> dict[str, int]:
        """``row``/``col`` fields for a sentence: counted from 1, as every other scenario says cells
        (events and the view keep the 0-based cell)."""
        r, c = self.world.map.cell_of(state)
        return {"row": r + 1, "col": c + 1}

    def example_square(self) -> dict[str, int]:
        """``row``/``col`` (1-based) of a real square of this map, two moves from the start, for examples."""
        m = self.world.map
        start = m.state_of(self.domain.human_start)
        near = np.flatnonzero(m.hops(start) == 2)
        return self.spoken(int(near[0]) if len(near) else start)

    def suggestions(self) -> str:
        """What can be asked, with a real square of this map in the example."""
        return self.fixed("search_suggestions", goal=self.goal, **self.example_square())
