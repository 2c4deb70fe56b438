"""The evacuation session: a coach watching a simulated evacuee, as an event stream.

``start()`` runs the evacuee's exploration (which the coach observes) and the coach's first
decision. Each ``tick`` moves the evacuee one step under the true dynamics, then the coach decides
again whether to warn. Each ``say`` is answered. Every output is an :class:`Event`; the same seed
and the same turns always give the same events.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from coachbot.scenarios.evacuation.coach import STYLES, Decision, decide, utterance
from coachbot.dialogue.templates import Templates, Utterance, load_templates, spear_templates
from coachbot.explain.predicates import building_predicates, exit_predicates, with_composites
from coachbot.planning.rollout import step as mdp_step
from coachbot.scenarios import answers
from coachbot.scenarios.conversation import Conversation
from coachbot.scenarios.map_view import MapView
from coachbot.session.events import Event
from coachbot.sim.evacuation.building import Building, Cell
from coachbot.sim.evacuation.evacuee import (
    EvacueeState,
    Exploration,
    explore,
    initial_state,
)
from coachbot.sim.evacuation.world import Belief, EvacuationWorld

#: How the coach speaks: ``coach`` a relaxed cover in natural words (C3, the default); ``baseline``
#: the same cover in the thesis's template ("There's a bad reward in ..."); ``exact`` an exact cover
#: (C2); ``raw`` the states themselves (C1); ``silent`` never interrupts (the no-update baseline).
#: Largest intersection of base predicates offered to SPEAR-IP ("the north half of the kitchen").
COMPOSITE_SIZE = 2


@dataclass(frozen=True)
class EvacuationView(MapView):
    """What a world view needs to draw the evacuation: the map view's, the building, and the exits and
    fires the evacuee knows of."""

    building: Building
    known_exits: frozenset[str]
    believed_fires: frozenset[Cell]


class EvacuationSession(Conversation):
    """One evacuation episode with a coach. See the module docstring."""

    scenario = "evacuation"
    capability = "evacuation"

    def __init__(self, building: Building, *, seed: int, condition: str = "coach", templates: Templates | None = None):
        super().__init__(building, seed=seed, condition=condition,
                         templates=templates or load_templates("common", "spear", "evacuation"))
        self.building = building
        self.world = EvacuationWorld(building)
        spear = spear_templates()
        self.predicates = with_composites(building_predicates(building, self.world.grid, templates=spear),
                                          COMPOSITE_SIZE, templates=spear)
        self.exit_words = exit_predicates(building, self.world.grid)
        # The fifth stream samples the rollouts behind "what if ...?", so asking never changes the episode.
        rngs = np.random.default_rng(self.seed).spawn(5)
        self._rng_explore, self._rng_world, self._rng_talk, self._rng_coach, self.rng_ask = rngs
        self.exploration: Exploration | None = None
        self.evacuee: EvacueeState | None = None
        self.estimate: Belief | None = None  # the coach's estimate of the evacuee's belief
        self.decision: Decision | None = None
        self.last_warning: Decision | None = None
        self.trail: list[Cell] = []
        self.highlight: frozenset[Cell] = frozenset()
        self.plan: tuple[Cell, ...] = ()  # the evacuee's plan as the coach now estimates it

    # ----------------------------------------------------------------- driver interface
    @property
    def finished(self) -> bool:
        return self.evacuee is not None and self.evacuee.finished

    def start(self) -> list[Event]:
        """Begin the session: exploration, the coach's first estimate and decision."""
        self._begin()
        self.exploration = explore(self.building, self._rng_explore)
        self.evacuee = initial_state(self.building, self.exploration)
        self.trail = [self.evacuee.position]
        self._emit("observation", {"what": "exploration", "episodes": self.exploration.episodes,
                                   "visited": self.exploration.visited, "exits": list(self.exploration.exits),
                                   "fallback": self.exploration.fallback})
        # The coach watched the exploration: its estimate is what the evacuee could have seen.
        self.estimate = Belief(frozenset(self.exploration.exits))
        self.say("intro_silent" if self.condition == "silent" else "intro", n_exits=len(self.exploration.exits))
        self._coach_decides()
        return self._flush()

    def view(self) -> EvacuationView:
        """Return a snapshot for drawing the world."""
        assert self.evacuee is not None, "start() first"
        ev = self.evacuee
        return EvacuationView(position=ev.position, trail=tuple(self.trail), plan=() if self.finished else self.plan,
                              highlight=self.highlight, steps=ev.steps, score=ev.total, outcome=ev.outcome,
                              building=self.building, known_exits=ev.belief.exits, believed_fires=ev.belief.fires)

    # ----------------------------------------------------------------- world
    def _on_tick(self) -> None:
        ev = self.evacuee
        assert ev is not None
        if ev.finished:
            self.say("session_over")
            return
        grid = self.world.grid
        state = grid.state_of(ev.position)
        action = int(self.world.policy(ev.belief)[state])
        nxt, reward, outcome = mdp_step(grid.mdp, state, action, self._rng_world)
        cell = grid.cell_of(nxt)
        ev = replace(ev, position=cell, steps=ev.steps + 1, total=ev.total + reward)
        if cell in ev.belief.fires and not self.world.is_fire(cell):
            # A slip put them in a cell they were told burns: they see it doesn't (so does the coach, watching).
            ev = replace(ev, belief=ev.belief.without_fire(cell))
            self.estimate = self.estimate.without_fire(cell) if self.estimate is not None else None
        self.trail.append(cell)
        self._emit("world_step", {"position": list(cell), "action": grid.mdp.action_names[action],
                                  "reward": reward, "slipped": outcome != action and grid.mdp.probs.shape[2] > 1,
                                  "step": ev.steps})
        if self.world.exit_at(cell) is not None:
            ev = replace(ev, outcome="exit")
        elif self.world.is_fire(cell):
            ev = replace(ev, outcome="fire")
        elif ev.steps >= self.building.dynamics.max_steps:
            ev = replace(ev, outcome="timeout")
        self.evacuee = ev
        if ev.finished:
            self._finish()
        else:
            self._coach_decides()

    def _finish(self) -> None:
        ev = self.evacuee
        assert ev is not None and ev.outcome is not None
        self.highlight = frozenset()
        self._emit("episode_end", {"outcome": ev.outcome, "steps": ev.steps, "return": ev.total})
        score, steps = f"{ev.total:g}", answers.steps(self, ev.steps)
        if ev.outcome == "exit":
            exit_ = self.world.exit_at(ev.position)
            self.say("escaped", exit=exit_.phrase if exit_ else "an exit", steps=steps, score=score)
        elif ev.outcome == "fire":
            self.say("burned", place=self.place(ev.position), steps=steps, score=score)
        else:
            self.say("timed_out", steps=steps, score=score)

    # ----------------------------------------------------------------- coach
    def _coach_decides(self) -> None:
        ev, estimate = self.evacuee, self.estimate
        assert ev is not None and estimate is not None
        decision = decide(self.world, self.predicates, estimate, ev.position, style=STYLES.get(self.condition, "C3"),
                          rng=self._rng_coach, exits=self.exit_words, horizon=self.building.dynamics.max_steps - ev.steps)
        if self.condition == "silent" and decision.speak:  # the log keeps what it would have said
            decision = replace(decision, speak=False, reason="condition_silent")
        self.decision = decision
        self.plan = decision.plan
        self._emit("decision", decision.to_data())
        if not decision.speak:
            return
        self.last_warning = decision
        cells = frozenset(decision.claimed) - {ev.position}  # they can see their own cell is not burning
        self.highlight = cells
        said = utterance(decision, self.templates, self._rng_talk, baseline=self.condition == "baseline")
        self.utter(said, highlight=cells)
        # The simulated evacuee hears the update and re-plans; the coach updates its estimate the same way.
        self.evacuee = replace(ev, belief=ev.belief.with_fires(cells).with_exits(decision.exits))
        self.estimate = estimate.with_fires(cells).with_exits(decision.exits)
        plan = self.world.rollout_in_truth(self.estimate, ev.position)
        self.plan = tuple(self.world.cell(s) for s in plan.states)
        self._emit("belief", {"known_exits": sorted(self.estimate.exits),
                              "known_fires": [list(c) for c in sorted(self.estimate.fires)],
                              "plan": [list(c) for c in self.plan],
                              "plan_return": round(plan.total, 3)})

    def _on_say(self, text: str) -> None:
        from coachbot.scenarios.evacuation import questions  # noqa: PLC0415  (its own module)

        intent = self.parser.parse(text)
        if intent.name in questions.HANDLED:
            questions.answer(self, intent)
        elif not self._common(intent.name):
            self._didnt_catch()

    def suggestions(self) -> str:
        from coachbot.scenarios.evacuation import questions  # noqa: PLC0415  (its own module)

        return questions.suggestions(self)

    def where(self) -> None:
        ev = self.evacuee
        assert ev is not None
        exit_ = self.world.exit_at(ev.position)
        if exit_ is not None:
            self.say("where_out", intent="where_are_you", exit=exit_.phrase, steps=answers.steps(self, ev.steps))
            return
        self.say("where", intent="where_are_you", place=self.place(ev.position), row=ev.position[0] + 1,
                  col=ev.position[1] + 1, steps=answers.steps(self, ev.steps))  # spoken from 1, as in every scenario

    def _end_by_quit(self) -> None:
        ev = self.evacuee
        assert ev is not None
        self.evacuee = replace(ev, outcome="quit")
        self._emit("episode_end", {"outcome": "quit", "steps": ev.steps, "return": ev.total})

    def why(self, intent: str = "why") -> None:
        if self.condition == "silent":  # the control condition: what it would have said stays in the log only
            self.say("why_observing", intent=intent)
            return
        warning = self.last_warning
        if warning is not None:
            n = warning.numbers
            exit_ = next((e for e in self.building.exits if e.id == n.get("safe_exit")), None)
            shown = self.join([self.building.exit_by_id(e).phrase for e in warning.exits])
            if warning.update is None:
                key = "why_update_exit"
            elif n["fire_step"] is None:  # stochastic: the most likely route is safe, but too many are not
                key = "why_update_risk"
            elif not n.get("after_escapes", True):  # it helps, but it does not get them out: never say it does
                key = "why_update_short"
            else:
                key = "why_update_raw" if warning.update.style == "C1" else "why_update"
            said = self.templates.render(
                key, self._rng_talk, risky=n["risky_rollouts"], rollouts=len(n["rollout_returns"]),
                worst=f"{min(n['rollout_returns']):g}", dnf=warning.update.dnf if warning.update else "",
                exits=shown, fire_steps=answers.steps(self, n["fire_step"] or 0),
                plan_return=f"{n['plan_return']:g}", after_return=f"{n['after_return']:g}",
                safe_exit=exit_.phrase if exit_ else "another exit", safe_steps=answers.steps(self, n["safe_steps"]),
                safe_return=f"{n['safe_return']:g}", claimed=n["claimed"], targets=answers.count(self, "cells", n["targets"]))
            self.utter(Utterance(said.text + self._why_checked(warning, shown), said.template), intent=intent)
            return
        decision = self.decision
        if decision is not None and decision.reason == "no_improvement":
            tried = decision.numbers["guard"]
            self.say("why_quiet_guard", intent=intent, plan_return=f"{decision.numbers['before_return']:g}",
                      tried=answers.count(self, "updates", len(tried)),
                      best_after=f"{max(t['after_return'] for t in tried):g}")
            return
        if decision is None or decision.reason != "plan_safe":
            self.say("why_quiet_lost", intent=intent)
            return
        exit_ = self.world.exit_at(decision.plan[-1])
        self.say("why_quiet", intent=intent, exit=exit_.phrase if exit_ else "an exit",
                  steps=answers.steps(self, decision.numbers["plan_steps"]), plan_return=f"{decision.numbers['plan_return']:g}")

    def _why_checked(self, warning: Decision, shown: str) -> str:
        """What "why?" adds after the reasons: the shorter updates the guard turned down, and the exit shown."""
        n, extra = warning.numbers, ""
        guard = n.get("guard", [])
        rejected = guard[:next((i for i, t in enumerate(guard) if t.get("chosen")), 0)]
        if rejected:
            if not any(t["improves"] for t in rejected):
                key = "why_guard_fallback"
            else:
                key = "why_guard_fallback_short" if not any(t.get("reaches_goal") for t in rejected) \
                    else "why_guard_fallback_mixed"
            extra += self.fixed(key, n=answers.count(self, "shorter", len(rejected)),
                                it="it" if len(rejected) == 1 else "they",
                                best=f"{max(t['after_return'] for t in rejected):g}")
        if warning.exits and warning.update is not None:
            extra += self.fixed("why_also_exit" if n.get("exit_needed") else "why_also_better_exit", exits=shown)
        return extra

    # ----------------------------------------------------------------- helpers
    def place(self, cell: Cell) -> str:
        region = self.building.region_of(cell)
        return region.phrase if region is not None else self.fixed("unnamed_place")

    def join(self, items: list[str]) -> str:
        return answers.join(self, items)

    def say_key(self, key: str) -> str:
        return "session_over_observing" if key == "session_over" and self.condition == "silent" else key
