"""The search games as sessions: MARS guidance, VOI-timed counterfactual justifications, typed moves.

Each game turn is one human action, typed (``say "east"``, ``"n"``, ``"dig"``, ``"defuse"``) or
taken from the coach's suggestion (``tick``, or ``say "follow"``). A turn runs Algorithm 7:
the human's action settles or reveals a square (line 10-11), the drones fly and scan (lines 3-6),
the human MDP is re-solved into a new recommendation (lines 7-8), value of information decides
whether the change deserves a justification (Eq. 6.1-6.5) and the chooser or the condition picks
its type (6.5.1, 6.8.1), and the guidance is given (line 9). Moves into a wall or off the map are
answered and cost nothing. "Why?" is answered from the recorded V(J), C(J) and the choice made.

A condition that shows no suggestion (Minesweeper's ``heatmap``, :attr:`shows_suggestion` false)
still plans every turn (the recommendation is logged), but the coach never speaks of it: changes
are not justified, a tick takes the step of a player reading the map (:func:`coachbot.search.
alternatives.map_step`) and questions are answered from the map (:mod:`coachbot.scenarios.search_games.map_questions`).

Subclasses (:mod:`coachbot.scenarios.search_games.minesweeper`, :mod:`coachbot.scenarios.search_games.treasure`) set the words,
the guidance style and how the justification type is chosen.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from coachbot.dialogue.templates import Templates, load_templates
from coachbot.registry import SCENARIOS
from coachbot.explain.justify import (
    TYPES,
    Competence,
    Justification,
)
from coachbot.explain.voi import Assessment, VOIParams
from coachbot.planning.mdp import TabularMDP
from coachbot.search import alternatives as alt
from coachbot.search.belief import mean_entropy, uniform_prior
from coachbot.search.grid import MOVE_NAMES, SearchMap
from coachbot.search.mars import FlatMARS, Recommendation
from coachbot.search.partition import partition
from coachbot.search.turn import drones_act
from coachbot.search.world import SearchWorld, Sensor
from coachbot.scenarios.search_games import map_questions
from coachbot.scenarios.conversation import Conversation
from coachbot.scenarios.search_games.coach import VOICoach
from coachbot.scenarios.search_games.talk import SearchTalk
from coachbot.session.events import Event
from coachbot.scenarios.search_games.questions import pct as _pct
from coachbot.sim.search_domain import SearchDomain

Cell = tuple[int, int]
HOT_LEVEL = 0.3  # "hot" squares in the heatmap line (and, in Minesweeper, leaving one undefused asks first): 30%


@dataclass(frozen=True)
class SearchView:
    """What a world view needs to draw a search game (a snapshot)."""

    scenario: str
    name: str
    passable: np.ndarray
    pmf: np.ndarray  # [H, W], NaN on walls
    old_pmf: np.ndarray | None  # the heatmap the human's expectation was built from
    human: Cell
    drones: tuple[Cell, ...]
    path: tuple[Cell, ...]
    goal: Cell | None
    guidance: str  # arrow | heatmap | combined | path
    justification: Justification | None
    settled: dict[Cell, str]  # hit | miss | boom
    found: int
    lost: int
    turn: int
    max_turns: int
    n_targets: int
    finished: bool
    revealed: tuple[Cell, ...]  # where targets were left, shown once the game is over


class SearchGameSession(SearchTalk, VOICoach, Conversation):
    """One search game with a coach. See the module docstring."""

    scenario = "search"
    capability = "voi"
    target_word = "target"
    targets_word = "targets"
    goal_past = "searched"
    hot_level = HOT_LEVEL

    def __init__(self, domain: SearchDomain, *, seed: int, condition: str | None = None,
                 templates: Templates | None = None, timing: str | None = None):
        super().__init__(domain, seed=seed, condition=condition or self.conditions()[0],
                         templates=templates or load_templates("common", "spear", "search"))
        self.goal = domain.planner.goal_action
        voi = domain.voi
        if timing is not None:
            voi = VOIParams(voi.alpha, voi.beta, voi.gamma, voi.kappa, voi.cost, voi.discount, timing, voi.every)
        self.voi = voi
        self._rng_place, self._rng_sensor, self._rng_talk = np.random.default_rng(self.seed).spawn(3)
        self.planner = FlatMARS(domain.planner)
        self.world = self._new_world()
        self.played = 0  # game turns (human actions)
        self.competence = Competence()
        self.rec: Recommendation | None = None
        self.expected: Recommendation | None = None  # the human's policy: the last recommendation they received
        self.expected_pmf: np.ndarray | None = None
        self.assessment: Assessment | None = None
        self.justification: Justification | None = None
        self.justification_turn = -1
        self._justified_from: np.ndarray | None = None
        self.kind_reason = ""
        self.competence_ratio = math.inf
        self.settled: dict[Cell, str] = {}
        self.scanned = np.zeros(self.world.map.n_states, dtype=bool)  # squares a drone has read
        self.decision_count = self.justified_count = self.voi_count = 0  # changes assessed / justified / VOI > C
        self.pending: str | None = None  # the move the coach asked the human to confirm (yes / no)
        self.outcome: str | None = None
        self.score = 0.0

    # ----------------------------------------------------------------- set-up
    def _new_world(self) -> SearchWorld:
        d = self.domain
        m = SearchMap(d.passable)
        targets = np.zeros(m.n_states, dtype=bool)
        if d.targets:
            targets[[m.state_of(c) for c in d.targets]] = True
        else:
            human = m.state_of(d.human_start)
            reachable = np.flatnonzero(np.isfinite(m.hops(human)) & (np.arange(m.n_states) != human))
            targets[self._rng_place.choice(reachable, size=min(d.n_targets, len(reachable)), replace=False)] = True
        segments = partition(m, d.drones).labels % d.drones if d.drones > 1 else None
        return SearchWorld(m, targets, uniform_prior(m.n_states, d.n_targets), m.state_of(d.human_start),
                           [m.state_of(c) for c in d.drone_starts], Sensor(d.fp, d.fn), int(targets.sum()),
                           segments=segments, detonate_on_leave=SCENARIOS[self.scenario].detonates)

    # ----------------------------------------------------------------- driver interface
    def extra_metadata(self) -> dict[str, str]:
        return {"timing": self.voi.timing}

    @property
    def finished(self) -> bool:
        return self.outcome is not None

    def start(self) -> list[Event]:
        self._begin()
        self._intro()
        self._emit_pmf()
        rec = self.planner.recommend(self.world)
        self._recommend(rec, first=True)
        return self._flush()

    def _on_tick(self) -> None:
        self.pending = None  # a question the coach asked lapses when the game moves on
        self._follow()

    def _on_say(self, text: str) -> None:
        self._answer(text)

    @property
    def shows_suggestion(self) -> bool:
        """Whether the human sees the coach's suggestion (false in a map-only condition)."""
        return True

    # ----------------------------------------------------------------- the game
    def _follow(self) -> None:
        """A tick or "follow": the suggested step, or in a map-only condition the map reader's step."""
        if self.finished:
            self.say("session_over")
            return
        if self.shows_suggestion:
            action = self.rec.next_action if self.rec is not None else None
        else:
            action = alt.map_step(self.world, self.human_model(), self.goal, self.hot_level)
        if action is None:
            self.say("nothing_to_follow" if self.shows_suggestion else map_questions.nothing_open_key(self.world))
            return
        self._act(action)

    def human_model(self) -> TabularMDP:
        """The human MDP of Eq. 5.2-5.5 on the current PMF (what plans are valued in)."""
        return alt.human_model(self.world, self.domain.planner.human, self.goal)

    def _end_by_quit(self) -> None:
        self.outcome = "quit"
        self._end_event()

    def _try_move(self, direction: str, confirmed: bool = False) -> None:
        w = self.world
        a = MOVE_NAMES.index(direction)
        if int(w.map.succ[a, w.human]) == w.human:
            r, c = w.map.cell_of(w.human)
            dr, dc = {"north": (-1, 0), "south": (1, 0), "east": (0, 1), "west": (0, -1)}[direction]
            h, wd = w.map.shape
            edge = not (0 <= r + dr < h and 0 <= c + dc < wd)
            self.say("bump_edge" if edge else "bump_wall", direction=direction, **self.spoken(w.human))
            return
        p = float(w.pmf[w.human])
        if not confirmed and w.detonate_on_leave and p >= self.hot_level:
            # Leaving a likely mine undefused sets it off if it is there: ask first (answered by yes / no).
            self.pending = direction
            self._emit("question", {"intent": "confirm_leave", "slots": {"direction": direction},
                                    "numbers": {"p_mine": round(p, 4), "level": self.hot_level}})
            self.say("confirm_leave", p=_pct(p), direction=direction, **self.spoken(w.human))
            return
        self._act(direction)

    def _act(self, action: str) -> None:
        """One game turn: the human's action, then the drones, then new guidance."""
        w = self.world
        before = w.human
        recommended_goal = self.rec.goal if self.rec is not None else None
        self.played += 1
        reward = 0.0
        info: dict[str, Any] = {"action": action, "step": self.played}
        if action == self.goal:
            baseline = w.goals_left / max(1, w.map.n_states - len(self.settled))
            hit = w.human_goal_action()
            cell = w.map.cell_of(before)
            self.settled[cell] = "hit" if hit else "miss"
            if recommended_goal == before:
                self.competence = self.competence.record(hit)
            self.competence_ratio = self.competence.ratio(self.domain.chooser, baseline)
            reward = self.domain.found_points if hit else 0.0
            info.update(hit=hit)
        else:
            res = w.human_move(MOVE_NAMES.index(action))
            if res["detonated"]:
                self.settled[w.map.cell_of(before)] = "boom"
                reward = self.domain.lost_points
            info.update(detonated=res["detonated"])
        self.score += reward
        info.update(position=list(w.map.cell_of(w.human)), reward=reward, found=w.found, lost=w.lost)
        self._emit("world_step", info)
        self._after_action(info, before)
        if w.goals_left == 0:
            self.outcome = "cleared"
        elif self.played >= self.domain.max_turns:
            self.outcome = "timeout"
        if self.finished:
            self._finish()
            return
        scans = drones_act(w, self.planner, self.domain.speed, self._rng_sensor)
        self.scanned[[sc.state for sc in scans]] = True
        self._emit("observation", {"what": "drone_scan", "cells": [list(w.map.cell_of(s.state)) for s in scans],
                                   "drones": [s.drone for s in scans], "readings": [s.reading for s in scans]})
        self._emit_pmf()
        self._recommend(self.planner.recommend(w))

    def _after_action(self, info: dict, before: int) -> None:
        """Say what the action did (subclasses word it)."""

    def _finish(self) -> None:
        self._end_event()
        self._over()

    def _end_event(self) -> None:
        w = self.world
        self._emit("episode_end", {"outcome": self.outcome, "steps": self.played, "return": self.score,
                                   "found": w.found, "lost": w.lost})

    # ----------------------------------------------------------------- guidance and justification

    def _guide(self, rec: Recommendation) -> None:
        """Line 9: give the recommendation in this session's guidance style (subclasses)."""

    def no_better_than_average(self, rec: Recommendation) -> bool:
        """The recommended goal square is no likelier than the open squares on average (at the
        start every square is), or its chance reads the same as the average's in whole percents:
        acting there is not suggested; the line says nothing stands out yet. The
        recommendation itself, logged and drawn, is unchanged."""
        if rec.goal is None:
            return False
        pmf = self.world.pmf
        open_p = pmf[pmf > 0]
        if not open_p.size:
            return False
        average = float(open_p.mean())
        # No likelier, or no likelier as said: "9%" on a square when squares average 9% stands out not at all.
        return not alt.above(rec.goal_prob, average) or _pct(rec.goal_prob) == _pct(average)

    def _guide_average(self, rec: Recommendation, moves: str) -> None:
        """The line for a suggestion at only the average chance: no square stands out; explore."""
        p = _pct(rec.goal_prob)
        arrow = "_arrow" if self.guidance() == "arrow" else ""  # arrow guidance shows no chances
        if moves:
            self.say("guide_average" + arrow, moves=moves, p=p, goal=self.goal, targets=self.targets_word)
        else:
            self.say("guide_average_here" + arrow, p=p, goal=self.goal, targets=self.targets_word)

    # ----------------------------------------------------------------- questions

    def _intro(self) -> None:
        """The opening line (subclasses)."""

    def _over(self) -> None:
        """The closing line (subclasses)."""

    # ----------------------------------------------------------------- view and helpers
    def view(self) -> SearchView:
        w = self.world
        m = w.map
        rec = self.rec if self.shows_suggestion and not self.finished else None  # a hidden suggestion is never drawn
        just = self.justification if self.justification_turn == self.turn and self.turn > 0 else None
        revealed = tuple(m.cell_of(s) for s in np.flatnonzero(w.targets)) if self.finished else ()
        return SearchView(
            self.scenario, self.domain.name, m.passable, m.grid_values(w.pmf),
            m.grid_values(self._justified_from) if just is not None else None,
            m.cell_of(w.human), tuple(m.cell_of(d) for d in w.drones),
            tuple(m.cell_of(s) for s in rec.path) if rec is not None else (),
            m.cell_of(rec.goal) if rec is not None and rec.goal is not None else None,
            self.guidance(), just, dict(self.settled), w.found, w.lost, self.played, self.domain.max_turns,
            w.n_targets, self.finished, revealed)

    def guidance(self) -> str:
        return "path"

    def _emit_pmf(self) -> None:
        self._emit("pmf", {"values": [round(float(p), 4) for p in self.world.pmf],
                           "entropy": round(mean_entropy(self.world.pmf), 4)})

__all__ = ["SearchGameSession", "SearchView", "TYPES"]
