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

from coachbot.dialogue.search_moves import looks_like_move, parse_move
from coachbot.dialogue.templates import Templates, load_templates
from coachbot.errors import CoachbotError
from coachbot.registry import SCENARIOS
from coachbot.explain.justify import (
    POLICY_TYPES,
    TYPES,
    Competence,
    Justification,
    build,
    choose,
)
from coachbot.explain.voi import Assessment, VOIParams, assess
from coachbot.planning.mdp import TabularMDP
from coachbot.search import alternatives as alt
from coachbot.search.belief import mean_entropy, uniform_prior
from coachbot.search.grid import MOVE_NAMES, SearchMap
from coachbot.search.mars import FlatMARS, Recommendation, rollout_to_goal
from coachbot.search.partition import partition
from coachbot.search.turn import drones_act
from coachbot.search.world import SearchWorld, Sensor
from coachbot.scenarios.search_games import map_questions
from coachbot.scenarios.search_games import questions
from coachbot.scenarios.conversation import Conversation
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


def _apart(a: float, b: float, digits: int) -> tuple[str, str] | None:
    """``a`` and ``b`` to ``digits`` decimals, or one more if that is what tells them apart; None
    if neither does (a difference too small to be worth a number).

    Example:
        >>> _apart(4.0, 3.96, 1), _apart(4.0, 3.999, 1), _apart(12.2, 11.6, 0)
        (('4.00', '3.96'), None, ('12.2', '11.6'))
    """
    for places in (digits, digits + 1):
        x, y = f"{a:.{places}f}", f"{b:.{places}f}"
        if x != y:
            return x, y
    return None


class SearchGameSession(Conversation):
    """One search game with a coach. See the module docstring."""

    scenario = "search"
    capability = "voi"
    CONDITIONS: tuple[str, ...] = ()
    target_word = "target"
    targets_word = "targets"
    goal_past = "searched"
    hot_level = HOT_LEVEL

    def __init__(self, domain: SearchDomain, *, seed: int, condition: str | None = None,
                 templates: Templates | None = None, timing: str | None = None):
        super().__init__(domain, seed=seed, condition=condition or self.CONDITIONS[0], conditions=self.CONDITIONS,
                         templates=templates or load_templates("common", "spear", "search"))
        self.parser = questions.parser_for(self.scenario)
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
        if self._started:
            raise CoachbotError("session already started")
        self._started = True
        self._emit("session_started", {"scenario": self.scenario, "domain": self.domain.name, "seed": self.seed,
                                       "condition": self.condition})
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
    def _recommend(self, rec: Recommendation, first: bool = False) -> None:
        w = self.world
        if not first and self.expected is not None:
            self._decide_justification(rec)
        self.rec = rec
        self._emit("recommendation", {"path": [list(w.map.cell_of(s)) for s in rec.path], "actions": list(rec.actions),
                                      "goal": list(w.map.cell_of(rec.goal)) if rec.goal is not None else None,
                                      "goal_prob": round(rec.goal_prob, 4), "value": round(rec.value, 4),
                                      "shown": self.shows_suggestion})  # false: logged for analysis, never on screen
        self._guide(rec)
        # Line 9 of Algorithm 7: the human has now received this recommendation.
        self.expected = rec
        self.expected_pmf = w.pmf.copy()

    def _expected_path(self) -> tuple[list[int], bool]:
        """psi-hat: the human's expected policy (the last recommendation) rolled out from where they are now."""
        old, w = self.expected, self.world
        assert old is not None
        if old.policy is None:
            return list(old.path), old.goal is not None
        states, _, reached = rollout_to_goal(w.map.succ, old.policy, w.human, self.domain.planner.max_path)
        return states, reached

    def _decide_justification(self, new: Recommendation) -> None:
        w, old = self.world, self.expected
        assert old is not None and self.expected_pmf is not None
        old_states, old_reached = self._expected_path()
        e_human = float(old.values[w.human]) if old.values is not None else old.value
        cells = w.map.cells
        human_cell = cells[w.human]
        a = assess(new.value, e_human, cells[list(new.path)], cells[old_states], human_cell, self.played, self.voi)
        mode = self.justification_mode()
        kind = None
        if mode == "none":
            speak, reason = False, "condition_none"
        elif not self.shows_suggestion:  # no suggestion on screen, so no change of one to justify
            speak, reason = False, "condition_map_only"
        else:
            speak, reason = a.justify, a.reason
        if speak:
            if mode == "auto":
                kind = choose(self.competence_ratio, self.domain.chooser)
                self.kind_reason = "competence"
            else:
                kind = mode
                self.kind_reason = "condition"
        self.assessment = a
        self.decision_count += 1
        self.justified_count += bool(speak and kind is not None)
        self.voi_count += bool(a.voi)
        numbers = a.to_data()
        numbers.update(kind=kind, competence=round(self.competence_ratio, 4) if math.isfinite(self.competence_ratio)
                       else None, hit_rate=round(self.competence.hit_rate(self.domain.chooser), 4))
        self._emit("decision", {"speak": speak, "reason": reason, "numbers": numbers})
        if not speak or kind is None:
            return
        old_goal_state = old_states[-1] if old_reached else None
        old_goal = w.map.cell_of(old_goal_state) if old_goal_state is not None else None
        new_goal = w.map.cell_of(new.goal) if new.goal is not None else None
        prev = self.expected_pmf
        j = build(kind, old_path=[w.map.cell_of(s) for s in old_states], new_path=[w.map.cell_of(s) for s in new.path],
                  old_goal=old_goal, new_goal=new_goal,
                  old_goal_then=float(prev[old_goal_state]) if old_goal_state is not None else 0.0,
                  old_goal_now=float(w.pmf[old_goal_state]) if old_goal_state is not None else 0.0,
                  new_goal_then=float(prev[new.goal]) if new.goal is not None else 0.0,
                  new_goal_now=float(new.goal_prob), found=w.found,
                  turns_left=self.domain.max_turns - self.played, mean_entropy=mean_entropy(w.pmf),
                  goals_left=w.goals_left)
        self.justification = j
        self.justification_turn = self.turn
        self._justified_from = prev  # the heatmap the old recommendation was made from, for the view
        self._emit("justification", j.to_data())
        self._say_justification(j)

    def justification_mode(self) -> str:
        """``auto`` (the chooser), ``none``, or a fixed justification type."""
        return "auto"

    def _say_justification(self, j: Justification) -> None:
        n = j.numbers
        words = dict(target=self.target_word, targets=self.targets_word, goal=self.goal)
        # The figures are said to as many decimals as tell them apart; when none do (both capped at
        # the targets still hidden, say), the line says so and gives the decision's own D instead.
        d = f"{self.assessment.d:.2f}" if self.assessment is not None else "0.00"
        if j.kind == "global_policy":
            apart = _apart(n["new"], n["old"], 1)
            if apart is None:
                self.say("justify_global_policy_even", new=f"{n['new']:.1f}", D=d, **words)
            else:
                self.say("justify_global_policy", new=apart[0], old=apart[1], **words)
        elif j.kind == "local_policy":
            if n["new"] is None:
                self.say("justify_local_policy_new_never", old=f"{n['old'] or 0:.0f}", **words)
            elif n["old"] is None:
                self.say("justify_local_policy_old_never", new=f"{n['new']:.0f}", **words)
            elif (apart := _apart(n["new"], n["old"], 0)) is None:
                self.say("justify_local_policy_even", new=f"{n['new']:.0f}", D=d, **words)
            else:
                self.say("justify_local_policy", new=apart[0], old=apart[1], **words)
        else:
            self.say(f"justify_{j.kind}", old_then=_pct(n["old_then"]), old_now=_pct(n["old_now"]),
                      new_then=_pct(n["new_then"]), new_now=_pct(n["new_now"]), **words)

    def _guide(self, rec: Recommendation) -> None:
        """Line 9: give the recommendation in this session's guidance style (subclasses)."""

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

    # ----------------------------------------------------------------- questions
    def why(self) -> None:
        rec = self.rec
        if rec is not None and rec.goal is not None and not self.finished:
            # Arrow guidance shows no chances: the one given here is said as the coach's own reason.
            self.say("why_recommend_arrow" if self.guidance() == "arrow" else "why_recommend", intent="why", goal=self.goal,
                      **self.spoken(rec.goal), p=_pct(rec.goal_prob), target=self.target_word)
        elif not self.finished:
            self.say("why_recommend_none", intent="why")
        self.why_justification()

    def why_justification(self, intent: str = "why", didnt: bool = False) -> None:
        """Why the last change of suggestion was (or was not) justified, from the decision's V(J), C(J)."""
        a = self.assessment
        if a is None:
            self.say("why_start", intent=intent)
            return
        nums = dict(V=f"{a.v:.2f}", C=f"{a.cost:.2f}", D=f"{a.d:.2f}", T=f"{a.t:.2f}")
        mode = self.justification_mode()
        schedule = {"always": "every turn", "every": f"every {self.voi.every} turns", "voi": "by value of information"}
        if mode == "none":
            self.say("why_condition_none", intent=intent, **nums)
        elif a.justify and self.justification_turn >= 0 and self.justification is not None:
            kind = self.justification.kind.replace("_", " ")
            if didnt:
                self.say("why_didnt_already", intent=intent, kind=kind, **nums)
            elif self.kind_reason == "condition":
                self.say("why_justified_fixed", intent=intent, kind=kind, **nums)
            elif a.strategy != "voi":
                self.say("why_strategy", intent=intent, schedule=schedule[a.strategy], **nums)
            else:
                ratio = self.competence_ratio
                level = "high" if self.justification.kind in POLICY_TYPES else "low"
                self.say("why_justified", intent=intent, kind=kind, level=level,
                          competence="unbounded" if not math.isfinite(ratio) else f"{ratio:.1f}", **nums)
        elif a.strategy == "voi":
            # T = 0: the new path is the one the human already expected; there was no change to explain.
            self.say("why_not_justified_same" if a.t == 0 else "why_not_justified", intent=intent, **nums)
        else:
            self.say("why_not_strategy", intent=intent, schedule=schedule[a.strategy], **nums)

    def where(self) -> None:
        w = self.world
        lost_part = f", {w.lost} detonated" if SCENARIOS[self.scenario].detonates else ""
        self.say("where_search", intent="where_are_you", **self.spoken(w.human), turn=self.played, turns=self.domain.max_turns,
                  found=w.found, lost_part=lost_part)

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



__all__ = ["SearchGameSession", "SearchView", "TYPES"]
