"""What the person types during a tabletop repair, phase by phase: an explanation of the failure, a
yes/no or a value for PARSEC's question, a question of their own, or one of the shared intents.

:class:`TabletopTalk` is a part of :class:`~coachbot.scenarios.tabletop.session.TabletopSession`;
the questions about the repair are answered in :mod:`~coachbot.scenarios.tabletop.questions`.
"""

from __future__ import annotations

import re
from typing import Any

from coachbot.dialogue.intents import normalise, parse
from coachbot.parsec.answers import is_unsure, yes_no
from coachbot.parsec.loop import (
    AskValue,
    Confirm,
    Explain,
)
from coachbot.parsec.search import NO, UNSURE
from coachbot.scenarios.tabletop import questions
from coachbot.scenarios.tabletop.words import (
    action,
    fixed,
    joined,
)


_BARE_WHY_NOT = re.compile(r"\s*why\s+not\s*[?!.]*\s*")


class TabletopTalk:
    """The person's typed lines in each phase of the repair."""

    def _hear(self, text: str) -> None:
        full = self.parser.parse(text)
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
                self.say("question_unclear", intent=full.name)  # never taken as an explanation or answer
            return
        if isinstance(self.pending, Explain) and intent in ("yes", "no") \
                and not self.repair.processor.process(text).informative:
            self.say("explain_in_words")  # "yes" is no explanation: do not start guessing on it
            return
        if self.phase == "asking":
            item = self.pending
            # "why?", a typo of it ("wyh?") or a longer why ("why do you ask?"): why this question
            control = intent in ("help", "repeat", "where_are_you") or full.name == "why" \
                or normalise(text) in ("why", "why ?", "?")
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
                self._control(intent) if intent in ("yes", "no") else self.say("watching_unclear")
                return
            self.say("watching")
            while self.phase == "watching":
                self._tick()
            # Someone who describes the failure before the run ends ("you spilled it!") has answered
            # the question the run ends with: take it, rather than ask them to type it again.
            if isinstance(self.pending, Explain):
                self.say("taking_early_explanation", text=text)
                self._answer(text, by="user")
            else:  # the run went fine (or the repair is over): say so rather than drop what was said
                self.say("early_unused", text=text)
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
                self.say("answer_yes_no")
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
            self.say("unsure_leaf" if item.node.is_leaf else "unsure_node")
        self.pending = None
        self._advance(answer)

    def _simulated_answer(self, item: Any) -> str:
        reply = self.oracle.answer(item)
        return str(reply) if reply is not None else ""

    def _control(self, intent: str) -> None:
        if self.phase == "done" and intent not in ("help", "repeat", "why", "where_are_you"):
            self.say("session_over")
        elif not self._common(intent):
            self._didnt_catch()

    def help_line(self) -> tuple[str, dict[str, Any]]:
        return "help_tabletop", {"keys": self.fixed("keys")}

    def why(self) -> None:
        item = self.pending
        if self.phase == "done":
            self.say("why_done", intent="why")
        elif (self.phase == "watching" or item is None) and self.run is not None and self.run.constraints:
            # a run after a repair: not the motion it was trained on
            actions = joined([action(self.templates, self.domain, c) for c in self.run.constraints])
            self.say("why_watching_repaired", intent="why", actions=actions)
        elif self.phase == "watching" or item is None:
            self.say("why_watching", intent="why")
        elif isinstance(item, Explain):
            self.say("why_explain", intent="why")
        elif self.condition == "tree":
            self.say("why_tree", intent="why")
        elif self.ranking is None or self.ranking.guessing:
            self.say("why_guessing_bayes" if self.condition == "bayes" else "why_guessing", intent="why")
            self._why_probability(item)
        else:
            node_id = item.node.id if isinstance(item, Confirm) else item.constraint.signature
            node = self.repair.tree.nodes[node_id]
            ev = self.ranking.evidence
            hits = [(k, ev.values[k]) for k in node.keys() if ev.values[k].value > 0]
            score = self.ranking.scores.get(node_id, 0.0)
            # a leaf's function word ("level" for upright) counts too (PARSEC's function entries); for
            # bayes even alone ("keep it straight"), as it does in bayes's prior
            fn = node.constraint.function if node.constraint is not None else None
            said = ev.functions.get(f"function:{fn}") if fn is not None else None
            if (said is not None and said.value > 0 and self.templates.has(f"tt_fn_{fn}")
                    and (hits or self.condition == "bayes")):
                hits.append((f"function:{fn}", said))
            if not hits:
                self.say("why_low_score", intent="why", score=f"{score:.2f}")
                self._why_probability(item)
                return
            words = joined([f"“{m.word}”" for _, m in hits])
            things = joined([self._entry_phrase(k) for k, _ in hits])
            self.say("why_question", intent="why", words=words, things=things, score=f"{score:.2f}")
            self._why_probability(item)

    def _why_probability(self, item: Any) -> None:
        """The bayes method's reason: how likely a yes is (its questions split what is left)."""
        if isinstance(item, Confirm) and item.probability is not None:
            p = item.probability
            if p >= 1.0:
                self.say("why_bayes_only", intent="why")
                return
            percent = f"{100 * p:.0f}" if p < 0.995 else "over 99"
            self.say("why_bayes_sure" if p >= 0.985 else "why_bayes", intent="why", percent=percent)

    def where(self) -> None:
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
                                            "constraints": [self.describe(c) for c in constraints]}})
        self.say("where_repair", intent="where_are_you", run=run.round + 1 if run else 0, questions=self.asked,
                  trying=trying, step=step, cup=cup)

    goodbye_key = "quit_repair"

    def _end_by_quit(self) -> None:
        self.phase, self.pending = "done", None
        self._emit("repair_end", {"outcome": "quit", "questions": self.asked, "value_questions": 0,
                                  "rounds": self.run.round if self.run else 0, "constraints": []})
