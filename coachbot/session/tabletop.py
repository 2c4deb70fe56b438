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

import re
from dataclasses import dataclass
from typing import Any

import numpy as np

from coachbot import __version__
from coachbot.dialogue.intents import normalise, parse
from coachbot.dialogue.templates import Templates, load_templates
from coachbot.errors import CoachbotError
from coachbot.parsec.answers import is_unsure, yes_no
from coachbot.parsec.loop import (
    METHODS,
    AskValue,
    Confirm,
    Explain,
    Note,
    ParsecResult,
    Ranked,
    Run,
    parsec,
)
from coachbot.parsec.search import NO, UNSURE
from coachbot.session import tabletop_questions as questions
from coachbot.session.events import Event
from coachbot.session.stream import EventStream
from coachbot.session.tabletop_words import (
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

CONDITIONS = METHODS
_BARE_WHY_NOT = re.compile(r"\s*why\s+not\s*[?!.]*\s*")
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


class TabletopSession(EventStream):
    """One repair session on a tabletop task. See the module docstring."""

    scenario = "tabletop"
    capability = "parsec"

    def __init__(self, domain: TabletopDomain, *, seed: int, condition: str = "bayes",
                 templates: Templates | None = None):
        super().__init__()  # the turn counter, output buffer and turn manager
        self._check_condition(condition, CONDITIONS)
        self.domain = domain
        self.seed = int(seed)
        self.condition = condition
        self.templates = templates or load_templates("common", "tabletop")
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
        self._parser = None  # the full intent parser (tabletop_questions.parser_for)
        self.last_line: str | None = None

    # ----------------------------------------------------------------- driver interface
    def metadata(self) -> dict[str, str]:
        return {"scenario": self.scenario, "domain": self.domain.path, "domain_name": self.domain.task,
                "seed": str(self.seed), "condition": self.condition, "coachbot_version": __version__,
                "wordnet": "yes" if self.repair.wordnet else "no"}

    def attachments(self) -> dict[str, bytes]:
        return {"domain.toml": self.domain.source.encode("utf-8")}

    @property
    def finished(self) -> bool:
        return self.phase == "done"

    @property
    def awaiting_answer(self) -> bool:
        """A question is open (the TUI pauses its autoplay and opens the input line)."""
        return self.phase == "asking"

    def start(self) -> list[Event]:
        if self._started:
            raise CoachbotError("session already started")
        self._started = True
        d = self.domain
        self._emit("session_started", {"scenario": self.scenario, "domain": d.task, "seed": self.seed,
                                       "condition": self.condition})
        key = f"intro_{d.task}"
        self._say(key if self.templates.has(key) else "intro", task=d.task)
        if not self.repair.wordnet:
            self._say("no_wordnet")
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
                            self.phase != "watching", tuple(self._describe(c) for c in (run.constraints if run else ())),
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
        self._emit("parsec_run", {"round": run.round, "constraints": [self._describe(c) for c in run.constraints],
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
            self._say(key, **fields)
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
            self._say("tree_order")
        elif item.guessing:
            self._say("guessing_bayes" if self.condition == "bayes" else "guessing")

    def _note(self, note: Note) -> None:
        c = note.data.get("constraint")
        if note.kind == "added":
            self._emit("parsec_constraint", {"constraint": self._describe(c), "signature": c.signature,
                                             "numbers": [[p, n] for p, n in c.numbers]})
            self._say("added", action=action(self.templates, self.domain, c))
        elif note.kind == "infeasible" and not c.numbers:
            self._say("infeasible")  # a lifted value is asked again instead, saying why
        elif note.kind == "withdrawn":
            self._say("withdrawn", action=action(self.templates, self.domain, c))
        elif note.kind == "stated":
            unit = self.domain.vocabulary.units().get(c.args[note.data["position"]], "")
            self._say("value_stated", value=_num(note.data["value"]), unit=unit)
        elif note.kind == "exhausted":
            self._say("exhausted")
        elif note.kind == "gave_up":
            self._say("gave_up", rounds=note.data["rounds"])

    def _ask(self, item: Any) -> None:
        if isinstance(item, Explain):
            self._emit("parsec_question", {"kind": "explain", "round": item.round, "number": self.asked})
            self._say("what_went_wrong" if item.round == 1 else "still_wrong")
            return
        self.asked += 1
        if isinstance(item, Confirm):
            self._emit("parsec_question", {"kind": "confirm", "number": self.asked, "node": item.node.id,
                                           "score": None if item.score is None else round(item.score, 4),
                                           "again": item.again,
                                           **({} if item.probability is None else {"probability": item.probability})})
            key, fields = question(self.templates, self.domain, item.node, item.again)
            self._say(key, **fields)
            return
        assert isinstance(item, AskValue)
        t = item.type
        self._emit("parsec_question", {"kind": "value", "number": self.asked, "node": item.constraint.signature,
                                       "position": item.position, "problem": item.problem})
        if item.problem == "out_of_range":
            self._say("value_out_of_range", said=item.said, value=_num(item.parsed), unit=t.unit,
                      low=_num(t.minimum), high=_num(t.maximum))
        elif item.problem == "infeasible":
            self._say("value_infeasible", value=_num(item.parsed), unit=t.unit)
        elif item.problem in ("unparsed", "dont_know"):
            self._say(f"value_{item.problem}")
        key, fields = value_question(self.domain, item.constraint, item.position)
        self._say(key, **fields)

    def _finish(self, result: ParsecResult) -> None:
        self.result, self.phase, self.pending = result, "done", None
        self._emit("repair_end", {"outcome": _END[result.reason], "questions": result.questions,
                                  "value_questions": result.value_questions, "rounds": result.rounds,
                                  "constraints": [self._describe(c) for c in result.constraints]})
        if result.reason == "repaired":
            actions = joined([action(self.templates, self.domain, c) for c in result.constraints])
            n = result.questions
            self._say("repaired", actions=actions,
                      questions=fixed(self.templates, "n_questions_one" if n == 1 else "n_questions", n=n))
        elif result.reason == "already_fine":
            self._say("already_fine")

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
            self._say("session_over")

    def _hear(self, text: str) -> None:
        full = questions.parser_for(self).parse(text)
        # a question asked while the run plays is answered, never taken as "finish the run now"
        if questions.handles(self, full) or (self.phase == "watching" and full.name in questions.HANDLED):
            questions.answer(self, full)
            return
        intent = parse(text).name
        if intent == "quit":
            self._quit()
            return
        if full.name in ("why_not", "what_if", "why_didnt_you"):  # a question naming nothing I know
            if isinstance(self.pending, (Confirm, AskValue)) and _BARE_WHY_NOT.fullmatch(text.lower()):
                self._control("why")  # "why not?" after a question: why this question
            else:
                self._say("question_unclear", intent=full.name)  # never taken as an explanation or answer
            return
        if isinstance(self.pending, Explain) and intent in ("yes", "no") \
                and not self.repair.processor.process(text).informative:
            self._say("explain_in_words")  # "yes" is no explanation: do not start guessing on it
            return
        if self.phase == "asking":
            item = self.pending
            control = intent in ("help", "repeat", "where_are_you") or normalise(text) in ("why", "why ?", "?")
            if isinstance(item, Confirm):
                control = control and yes_no(text) is None
            if isinstance(item, AskValue):
                control = control and not any(ch.isdigit() for ch in text)
            if control:
                self._control(intent if intent in ("help", "repeat", "where_are_you") else "why")
            else:
                self._answer(text, by="user")
            return
        if self.phase == "watching" and intent not in ("help", "repeat", "why", "where_are_you"):
            if not self.repair.processor.process(text).informative:
                # nothing to go on ("whyy", "yes"): the run keeps playing at its own pace
                self._control(intent) if intent in ("yes", "no") else self._say("watching_unclear")
                return
            self._say("watching")
            while self.phase == "watching":
                self._tick()
            # Someone who describes the failure before the run ends ("you spilled it!") has answered
            # the question the run ends with: take it, rather than ask them to type it again.
            if isinstance(self.pending, Explain):
                self._say("taking_early_explanation", text=text)
                self._answer(text, by="user")
            else:  # the run went fine (or the repair is over): say so rather than drop what was said
                self._say("early_unused", text=text)
            return
        self._control(intent)

    def _answer(self, text: str, *, by: str) -> None:
        item = self.pending
        if isinstance(item, Explain):
            self.pending = None
            self._advance(text)
            return
        if isinstance(item, Confirm):
            answer = yes_no(text)
            if answer is None:
                self._say("answer_yes_no")
                return
        elif is_unsure(text):
            answer = UNSURE
        elif yes_no(text) == NO and not any(ch.isdigit() for ch in text):
            answer = NO  # "no", "never mind": the user takes back the constraint
        else:
            answer = text
        self._emit("parsec_answer", {"number": self.asked, "answer": answer, "by": by})
        if isinstance(item, Confirm):
            self.answered[item.node.id] = str(answer)
        if isinstance(item, Confirm) and answer == UNSURE:
            self._say("unsure_leaf" if item.node.is_leaf else "unsure_node")
        self.pending = None
        self._advance(answer)

    def _simulated_answer(self, item: Any) -> str:
        reply = self.oracle.answer(item)
        return str(reply) if reply is not None else ""

    def _control(self, intent: str) -> None:
        if intent == "help":
            self._say("help_tabletop", intent="help", keys=self.templates.fixed("keys"))
        elif intent == "repeat":
            if self.last_line is None:
                self._say("repeat_nothing", intent="repeat")
            else:
                self._say("repeat", intent="repeat", remember=False, text=self.last_line)
        elif intent == "why":
            self._why()
        elif intent == "where_are_you":
            self._where()
        elif intent in ("yes", "no") and self.phase != "done":
            self._say("yes_no_nothing", intent=intent)
        elif self.phase == "done":
            self._say("session_over")
        else:
            self._say("didnt_catch", intent="unknown", suggestions=self.templates.fixed("suggestions"))

    def _why(self) -> None:
        item = self.pending
        if self.phase == "done":
            self._say("why_done", intent="why")
        elif self.phase == "watching" or item is None:
            self._say("why_watching", intent="why")
        elif isinstance(item, Explain):
            self._say("why_explain", intent="why")
        elif self.condition == "tree":
            self._say("why_tree", intent="why")
        elif self.ranking is None or self.ranking.guessing:
            self._say("why_guessing_bayes" if self.condition == "bayes" else "why_guessing", intent="why")
            self._why_probability(item)
        else:
            node_id = item.node.id if isinstance(item, Confirm) else item.constraint.signature
            node = self.repair.tree.nodes[node_id]
            ev = self.ranking.evidence
            hits = [(k, ev.values[k]) for k in node.keys() if ev.values[k].value > 0]
            score = self.ranking.scores.get(node_id, 0.0)
            if not hits:
                self._say("why_low_score", intent="why", score=f"{score:.2f}")
                self._why_probability(item)
                return
            # a leaf's function word ("level" for upright) counts too (PARSEC's function entries)
            fn = node.constraint.function if node.constraint is not None else None
            said = ev.functions.get(f"function:{fn}") if fn is not None else None
            if said is not None and said.value > 0 and self.templates.has(f"tt_fn_{fn}"):
                hits.append((f"function:{fn}", said))
            words = joined([f"“{m.word}”" for _, m in hits])
            things = joined([self._entry_phrase(k) for k, _ in hits])
            self._say("why_question", intent="why", words=words, things=things, score=f"{score:.2f}")
            self._why_probability(item)

    def _why_probability(self, item: Any) -> None:
        """The bayes method's reason: how likely a yes is (its questions split what is left)."""
        if isinstance(item, Confirm) and item.probability is not None:
            self._say("why_bayes", intent="why", percent=f"{100 * item.probability:.0f}")

    def _where(self) -> None:
        """Where the cup is, and where in the repair we are (round, questions, constraints, what is open)."""
        run = self.run
        cup = ""
        if run is not None and run.outcome.poses:
            x, y, z, tilt = run.outcome.poses[self.frame]
            cup = fixed(self.templates, "where_cup", x=f"{x:g}", y=f"{y:g}", z=f"{z:g}", tilt=f"{tilt:g}",
                        distance=f"{run.outcome.distances[self.frame]:.0f}")
        constraints = tuple(self.result.constraints) if self.result is not None else (run.constraints if run else ())
        trying = (joined([action(self.templates, self.domain, c) for c in constraints]) if constraints
                  else fixed(self.templates, "where_no_constraints"))
        step = fixed(self.templates, f"where_phase_{self.phase}" if self.phase != "asking" else
                     ("where_phase_explain" if isinstance(self.pending, Explain) else "where_phase_asking"))
        self._emit("question", {"intent": "where_are_you", "slots": {},
                                "numbers": {"round": run.round if run else 0, "questions": self.asked,
                                            "frame": self.frame, "phase": self.phase,
                                            "constraints": [self._describe(c) for c in constraints]}})
        self._say("where_repair", intent="where_are_you", run=run.round + 1 if run else 0, questions=self.asked,
                  trying=trying, step=step, cup=cup)

    def _quit(self) -> None:
        if self.phase != "done":
            self.phase, self.pending = "done", None
            self._emit("repair_end", {"outcome": "quit", "questions": self.asked, "value_questions": 0,
                                      "rounds": self.run.round if self.run else 0, "constraints": []})
        self._say("quit_repair", intent="quit")

    # ----------------------------------------------------------------- helpers
    def _entry_phrase(self, key: str) -> str:
        kind, _, name = key.partition(":")
        if kind == "function":
            return fixed(self.templates, f"tt_fn_{name}")
        vocab = self.domain.vocabulary
        return vocab.type(name).phrase if kind == "type" else thing(self.domain, name)

    def _describe(self, c) -> str:
        return c.describe(self.domain.vocabulary.units())

    def _say(self, key: str, *, intent: str | None = None, remember: bool = True, **fields: Any) -> None:
        utterance = self.templates.render(key, self._rng_talk, **fields)
        data: dict[str, Any] = {"text": utterance.text, "template": utterance.template}
        if intent is not None:
            data["intent"] = intent
        self._emit("coach_utterance", data)
        if remember:
            self.last_line = utterance.text

