"""The tabletop session: watch the skill fail, say what went wrong, answer PARSEC's questions.

The session drives the PARSEC generator (:func:`coachbot.parsec.loop.parsec`) with the user's
turns. A run is animated one pose per ``tick``; when it ends the coach describes the failure and
asks "What went wrong?". The typed explanation ranks the tree; then come the yes/no questions and,
for a lifted constraint, the value question; then the repaired run plays. A ``tick`` while a
question is open lets the simulated person at the table (the task's oracle) answer instead, so
``tick`` alone plays the whole repair (the headless demo, and ``n`` in the TUI).

Conditions: ``bayes`` (the default: ours, the most informative question under a prior from the
words, :mod:`coachbot.parsec.bayes`) and the three methods of thesis 4.4.1, ``tree-nlp`` (PARSEC),
``tree`` and ``nlp``.
The tree's child order is shuffled once from the seed (ties between equal scores), and the
template variants come from a second generator: same seed and turns, same events.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from coachbot.dialogue.templates import Templates, load_templates
from coachbot.parsec.loop import (
    AskValue,
    Confirm,
    Explain,
    Note,
    ParsecResult,
    Ranked,
    Run,
    parsec,
)
from coachbot.scenarios.conversation import Conversation
from coachbot.scenarios.tabletop.talk import TabletopTalk
from coachbot.session.events import Event
from coachbot.scenarios.tabletop.words import (
    action,
    fixed,
    joined,
    outcome_line,
    question,
    thing,
    value_question,
)
from coachbot.sim.tabletop.domain import Pose, TabletopDomain
from coachbot.sim.tabletop.repair import prepare
from coachbot.sim.tabletop.skills import Outcome

_END = {"repaired": "repaired", "already_fine": "already_fine", "exhausted": "exhausted", "rounds": "gave_up"}


@dataclass(frozen=True)
class TabletopView:
    """A snapshot for drawing: the run being shown, how far it has played, and the constraints."""

    domain: TabletopDomain
    poses: tuple[Pose, ...]
    distances: tuple[float, ...]
    frame: int
    round: int
    failure: Any
    played: bool
    constraints: tuple[str, ...]
    phase: str


def _num(x: float) -> str:
    """A number as the coach says it: at most one decimal (30.48 -> 30.5, 40.0 -> 40)."""
    return f"{round(x, 1):g}"


class TabletopSession(TabletopTalk, Conversation):
    """One repair session on a tabletop task. See the module docstring."""

    scenario = "tabletop"
    capability = "parsec"

    def __init__(self, domain: TabletopDomain, *, seed: int, condition: str = "bayes",
                 templates: Templates | None = None):
        super().__init__(domain, seed=seed, condition=condition,
                         templates=templates or load_templates("common", "tabletop"))
        self._rng_tree, self._rng_talk = np.random.default_rng(self.seed).spawn(2)
        self.repair = prepare(domain)
        self.oracle = self.repair.oracle()
        self.loop = None
        self.pending: Any = None
        self.phase = "new"
        self.run: Run | None = None
        self.frame = 0
        self.ranking: Ranked | None = None
        self.result: ParsecResult | None = None
        self.asked = 0
        self.answered: dict[str, str] = {}  # node id -> "yes" / "no" / "unsure", for "why not ...?"

    # ----------------------------------------------------------------- driver interface
    @property
    def domain_name(self) -> str:
        return self.domain.task

    def extra_metadata(self) -> dict[str, str]:
        return {"wordnet": "yes" if self.repair.wordnet else "no"}

    @property
    def finished(self) -> bool:
        return self.phase == "done"

    @property
    def awaiting_answer(self) -> bool:
        """A question is open (the TUI pauses its autoplay and opens the input line)."""
        return self.phase == "asking"

    def start(self) -> list[Event]:
        d = self.domain
        self._begin()
        key = f"intro_{d.task}"
        self.say(key if self.templates.has(key) else "intro", task=d.task)
        if not self.repair.wordnet:
            self.say("no_wordnet")
        self.loop = parsec(self.repair.tree.shuffled(self._rng_tree), d.vocabulary, self.repair.task.check,
                           self.repair.processor, method=self.condition, epsilon=d.epsilon, max_rounds=d.max_rounds,
                           useless=self.repair.task.useless)
        self._advance(None)
        return self._flush()

    def _on_tick(self) -> None:
        self._tick()

    def _on_say(self, text: str) -> None:
        self._hear(text)

    def view(self) -> TabletopView:
        run = self.run
        outcome: Outcome | None = run.outcome if run is not None else None
        return TabletopView(self.domain, outcome.poses if outcome else (), outcome.distances if outcome else (),
                            self.frame, run.round if run else 0, outcome.failure if outcome else None,
                            self.phase != "watching", tuple(self.describe(c) for c in (run.constraints if run else ())),
                            self.phase)

    # ----------------------------------------------------------------- the PARSEC generator
    def _advance(self, answer: Any) -> None:
        """Send ``answer`` and handle what PARSEC yields until it waits for the user or a run."""
        assert self.loop is not None
        while True:
            try:
                item = self.loop.send(answer)
            except StopIteration as stop:
                self._finish(stop.value)
                return
            answer = None
            if isinstance(item, Run):
                self._start_run(item)
                return
            if isinstance(item, Ranked):
                self._ranked(item)
            elif isinstance(item, Note):
                self._note(item)
            else:
                self.pending = item
                self.phase = "asking"
                self._ask(item)
                return

    def _start_run(self, run: Run) -> None:
        self.run, self.frame, self.phase = run, 0, "watching"
        o = run.outcome
        self._emit("parsec_run", {"round": run.round, "constraints": [self.describe(c) for c in run.constraints],
                                  **o.to_data()})
        if not o.planned or len(o.poses) <= 1:
            self._run_done()
            return
        self._emit_pose()

    def _emit_pose(self) -> None:
        run = self.run
        assert run is not None
        x, y, z, tilt = run.outcome.poses[self.frame]
        self._emit("world_step", {"position": [int(round(x)), int(round(y))], "action": "move", "reward": 0.0,
                                  "step": self.frame, "height": z, "tilt": tilt,
                                  "distance": run.outcome.distances[self.frame], "round": run.round})

    def _run_done(self) -> None:
        assert self.run is not None
        key, fields = outcome_line(self.domain, self.run.outcome)
        if self.run.outcome.planned:
            self.say(key, **fields)
        self.phase = "between"
        self._advance(None)

    def _ranked(self, item: Ranked) -> None:
        self.ranking = item
        ev = item.evidence
        self._emit("parsec_ranking", {
            "round": item.round, "explanation": ev.text, "guessing": item.guessing, "wordnet": ev.wordnet,
            "matches": {k: {"value": round(m.value, 4), "word": m.word, "how": m.how}
                        for k, m in ev.values.items() if m.value > 0},
            "top": [[n, round(s, 4)] for n, s in item.top],
            "could_change_plan": None if item.useful is None else sorted(item.useful),
            **({} if item.entropy is None else {"entropy_bits": round(item.entropy, 4)})})
        if not item.uses_explanation:
            self.say("tree_order")
        elif item.guessing:
            self.say("guessing_bayes" if self.condition == "bayes" else "guessing")

    def _note(self, note: Note) -> None:
        c = note.data.get("constraint")
        if note.kind == "added":
            self._emit("parsec_constraint", {"constraint": self.describe(c), "signature": c.signature,
                                             "numbers": [[p, n] for p, n in c.numbers]})
            self.say("added", action=action(self.templates, self.domain, c))
        elif note.kind == "infeasible" and c.numbers:  # each number planning cannot keep is said once
            units = self.domain.vocabulary.units()
            self.say("value_infeasible", value=joined([_num(n) for _, n in c.numbers]),
                     unit=units.get(c.args[c.numbers[0][0]], ""))
        elif note.kind == "infeasible":
            self.say("infeasible")
        elif note.kind == "withdrawn":
            self.say("withdrawn", action=action(self.templates, self.domain, c))
        elif note.kind == "stated":
            unit = self.domain.vocabulary.units().get(c.args[note.data["position"]], "")
            self.say("value_stated", value=_num(note.data["value"]), unit=unit)
        elif note.kind == "exhausted":
            self.say("exhausted")
        elif note.kind == "gave_up":
            self.say("gave_up", rounds=note.data["rounds"])

    def _ask(self, item: Any) -> None:
        if isinstance(item, Explain):
            self._emit("parsec_question", {"kind": "explain", "round": item.round, "number": self.asked})
            ran = self.run is not None and self.run.round == item.round - 1
            # after a round with no new run (a "yes" taken back, numbers no motion keeps) nothing was retried
            self.say("what_went_wrong" if item.round == 1 else "still_wrong" if ran else "what_else")
            return
        self.asked += 1
        if isinstance(item, Confirm):
            self._emit("parsec_question", {"kind": "confirm", "number": self.asked, "node": item.node.id,
                                           "score": None if item.score is None else round(item.score, 4),
                                           "again": item.again,
                                           **({} if item.probability is None else {"probability": item.probability})})
            key, fields = question(self.templates, self.domain, item.node, item.again)
            self.say(key, **fields)
            return
        assert isinstance(item, AskValue)
        t = item.type
        self._emit("parsec_question", {"kind": "value", "number": self.asked, "node": item.constraint.signature,
                                       "position": item.position, "problem": item.problem})
        if item.problem == "out_of_range":
            self.say("value_out_of_range", said=item.said, value=_num(item.parsed), unit=t.unit,
                      low=_num(t.minimum), high=_num(t.maximum))
            return  # it says what to give: the question is not asked a second time
        if item.problem == "infeasible":  # why was said with the number (the infeasible note)
            self.say("value_try_another", type=t.name)
            return
        if item.problem == "unparsed":
            self.say("value_unparsed")
            return
        if item.problem == "dont_know":
            self.say("value_dont_know")
        key, fields = value_question(self.domain, item.constraint, item.position)
        self.say(key, **fields)

    def _finish(self, result: ParsecResult) -> None:
        self.result, self.phase, self.pending = result, "done", None
        self._emit("repair_end", {"outcome": _END[result.reason], "questions": result.questions,
                                  "value_questions": result.value_questions, "rounds": result.rounds,
                                  "constraints": [self.describe(c) for c in result.constraints]})
        if result.reason == "repaired":
            actions = joined([action(self.templates, self.domain, c) for c in result.constraints])
            n = result.questions
            self.say("repaired", actions=actions,
                      questions=fixed(self.templates, "n_questions_one" if n == 1 else "n_questions", n=n))
        elif result.reason == "already_fine":
            self.say("already_fine")

    # ----------------------------------------------------------------- user turns
    def _tick(self) -> None:
        if self.phase == "watching":
            self.frame += 1
            self._emit_pose()
            if self.frame >= len(self.run.outcome.poses) - 1:
                self._run_done()
        elif self.phase == "asking":
            text = self._simulated_answer(self.pending)
            self._emit("system_message", {"text": self.templates.render("simulated_answer", self._rng_talk,
                                                                        text=text).text})
            self._answer(text, by="simulated")
        else:
            self.say("session_over")

    # ----------------------------------------------------------------- helpers
    def _entry_phrase(self, key: str) -> str:
        kind, _, name = key.partition(":")
        if kind == "function":
            return fixed(self.templates, f"tt_fn_{name}")
        vocab = self.domain.vocabulary
        return vocab.type(name).phrase if kind == "type" else thing(self.domain, name)

    def describe(self, c) -> str:
        return c.describe(self.domain.vocabulary.units())

