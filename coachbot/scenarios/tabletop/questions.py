"""The tabletop coach's answers to contrastive and policy questions about its repair.

``why_not`` ("why not keep it away from the laptop?") and ``why_didnt_you`` find the constraint
the question names: the question is scored like an explanation (PARSEC's feedback processing and
node score), restricted to the constraint functions its relation words name (the domain's
``[vocabulary.function_words]``). If no constraint takes every thing the
question names, the vocabulary cannot express it and the answer says what the functions take;
otherwise it compares that constraint's score under the user's explanation with the one being
asked about (or says it was already rejected). ``what_if`` ("what if you kept the cup 30 cm
from me?") replans the skill with that constraint added to the current ones and says whether
the run would succeed, and how it would fail if not. "When do you ...?" and "what do you do
when ...?" are answered with the repair's own procedure and its counts. Every sentence comes
from ``dialogues/tabletop.toml``; every answer with numbers logs a ``question`` event first.
"""

from __future__ import annotations

import re
from typing import Any

from coachbot.dialogue.intents import QUESTION_INTENTS, Intent
from coachbot.parsec.loop import AskValue, Confirm
from coachbot.parsec.scoring import score_tree
from coachbot.parsec.tree import Node
from coachbot.parsec.units import parse_quantity
from coachbot.scenarios.answers import Speaker
from coachbot.scenarios.tabletop.words import (
    action,
    fixed,
    joined,
    outcome_line,
    thing,
)
from coachbot.scenarios import follow_ups


#: What the answers here read of a session besides :class:`~coachbot.scenarios.answers.Speaker`; each
#: session that answers through this module has them all (tests/test_answering_protocol.py).
USES = ("answered", "asked", "describe", "pending", "ranking", "repair", "result", "run")


#: Intents answered here; the rest stay in TabletopSession._hear.
HANDLED = (*QUESTION_INTENTS, *follow_ups.FOLLOW_UP_INTENTS)


def handles(s: Speaker, intent: Intent) -> bool:
    """True for a question to answer here. "Why not?" alone is left to the session (after a
    question it is a plain "why"); so is a "why didn't you ...?" that names nothing I know."""
    if intent.name not in HANDLED:
        return False
    if intent.name in ("when_do_you", "what_do_you_do_when", *follow_ups.FOLLOW_UP_INTENTS):
        return True
    if s.repair.processor.process(_resolve_pronoun(s, intent.text)).informative:
        return True
    return intent.name != "why_didnt_you" and len(intent.text.split()) > 2


def answer(s: Speaker, intent: Intent) -> None:
    """Answer one of :data:`HANDLED` for session ``s``; an open question stays open."""
    if intent.name in follow_ups.FOLLOW_UP_INTENTS:
        follow_ups.answer(s, intent)
        return
    if intent.name in ("when_do_you", "what_do_you_do_when"):
        _procedure(s, intent.name)
        return
    text = _resolve_pronoun(s, intent.text)
    if not s.repair.processor.process(text).informative:
        _record(s, intent.name, {"leaf": None, "things": [], "functions": []}, expressible=False)
        d = s.domain
        names = joined(sorted({thing(d, v.name) for v in d.vocabulary.values if not v.lifted}))
        can = joined([fixed(s.templates, f"tt_fn_{f.name}") if s.templates.has(f"tt_fn_{f.name}") else f.name
                      for f in d.vocabulary.functions])
        s.say("tt_alt_unknown", intent=intent.name, things=names, can=can)
        _remind(s)
        return
    found = find_constraint(s, text)
    if found["leaf"] is None:
        _not_expressible(s, intent.name, found)
    elif intent.name == "what_if":
        _what_if(s, text, found)
    else:
        _why_not(s, intent.name, found)
    _remind(s)


# ---------------------------------------------------------------------- which constraint is meant
_PRONOUN = re.compile(r"\b(it|its|it's)\b", re.IGNORECASE)


def _resolve_pronoun(s: Speaker, text: str) -> str:
    """"Keep *it* away from the laptop": in a question about the robot's motion, "it" is what the
    robot holds, when the question names nothing the robot holds. (The domain files no longer list
    "it" as a word of the cup: in an explanation it names the robot, the run or the bowl as often.)"""
    held = s.domain.vocabulary.value(s.domain.world.held)
    words = held.entry.exact
    if not words or not _PRONOUN.search(text):
        return text
    ev = s.repair.processor.process(text)
    if ev.value(f"value:{held.name}") > 0:
        return text
    return _PRONOUN.sub(words[0], text)


def find_constraint(s: Speaker, text: str) -> dict[str, Any]:
    """The constraint leaf ``text`` names, by PARSEC's node score of ``text`` among the leaves of
    the functions its relation words name (all functions if it names none).

    Returns a dict: ``leaf`` (a :class:`Node` or None when no leaf takes every named thing),
    ``score`` (of the leaf under ``text``), ``things`` (value names ``text`` matched, the held
    object left out when only a pronoun named it), ``functions`` (function names matched).
    ``text`` has its pronouns resolved already (:func:`answer`).
    """
    d = s.domain
    ev = s.repair.processor.process(text)
    scores = score_tree(s.repair.tree, ev, d.epsilon)
    functions = [f.name for f in d.vocabulary.functions if ev.function_value(f.name) > 0]
    lifted = {v.name for v in d.vocabulary.values if v.lifted}
    # Every value named must be an argument: "away" names a distance, so only min_distance fits it.
    named = {k.partition(":")[2] for k, m in ev.values.items() if m.value > 0 and k.startswith("value:")}
    things = sorted(named - lifted)
    if not functions and named & lifted:
        types = {d.vocabulary.value(v).type for v in named & lifted}
        functions = [f.name for f in d.vocabulary.functions if types & set(f.args)]
    leaves = [n for n in s.repair.tree.nodes.values() if n.is_leaf and (not functions or n.constraint.function in functions)]
    fits = [n for n in leaves if named <= set(n.values)]
    held = d.world.held
    tokens = text.lower().replace("?", " ").replace(",", " ").split()
    said_at = {k.partition(":")[2]: tokens.index(m.word) for k, m in ev.values.items()
               if m.value > 0 and m.word in tokens}

    def order(n: Node) -> tuple:
        # Best score first; then arguments in the order they were said ("the bowl above the cup"),
        # then the held object as the subject ("keep it above the bowl" is the cup above it).
        at = [said_at[v] for v in n.values if v in said_at]
        return -round(scores[n.id], 9), at != sorted(at), n.values[0] != held

    fits.sort(key=order)
    leaf = fits[0] if fits else None
    closest = sorted(leaves, key=order)
    return {"leaf": leaf, "score": scores[leaf.id] if leaf else 0.0, "things": things, "functions": functions,
            "closest": closest[0] if closest else None}


# ---------------------------------------------------------------------- answers
def _not_expressible(s: Speaker, name: str, found: dict[str, Any]) -> None:
    d = s.domain
    things = joined([thing(d, t) for t in found["things"]]) if found["things"] else fixed(s.templates, "tt_nothing")
    takes = [_takes(s, f) for f in (found["functions"] or [f.name for f in d.vocabulary.functions])]
    closest = found["closest"]
    _record(s, name, found, expressible=False)
    s.say("tt_not_expressible", intent=name, things=things, takes=joined(takes),
           closest=action(s.templates, d, closest.constraint) if closest else fixed(s.templates, "tt_nothing"))


def _takes(s: Speaker, function: str) -> str:
    f = s.domain.vocabulary.function(function)
    types = joined([s.domain.vocabulary.type(t).phrase for t in f.args])
    return fixed(s.templates, "tt_function_takes", function=function, types=types)


def _why_not(s: Speaker, name: str, found: dict[str, Any]) -> None:
    d, leaf = s.domain, found["leaf"]
    alt = action(s.templates, d, leaf.constraint)
    fields: dict[str, Any] = {"alt": alt}
    if isinstance(s.pending, AskValue) and s.pending.constraint.signature == leaf.id:
        _record(s, name, found, expressible=True, answered=s.answered.get(leaf.id), needs="number")
        s.say("tt_why_not_number", intent=name, **fields)  # confirmed, but not added without its number
        return
    if leaf.id in s.answered:
        _record(s, name, found, expressible=True, answered=s.answered[leaf.id])
        said = s.answered[leaf.id]
        key = "tt_why_not_rejected" if said == "no" else ("tt_why_not_unsure" if said == "unsure" else "tt_why_not_added")
        s.say(key, intent=name, **fields)
        return
    if s.ranking is None:
        _record(s, name, found, expressible=True)
        s.say("tt_why_not_no_explanation", intent=name, **fields)
        return
    mine = _current_node(s)
    alt_score = s.ranking.scores.get(leaf.id, 0.0)
    fields["alt_score"] = f"{alt_score:.2f}"
    if mine is None:
        _record(s, name, found, expressible=True, alt_score=alt_score)
        s.say("tt_why_not_score", intent=name, **fields)
        return
    my_score = s.ranking.scores.get(mine.id, 0.0)
    fields.update(mine=_node_phrase(s, mine), my_score=f"{my_score:.2f}")
    useful = s.ranking.useful
    changes = None if useful is None else leaf.id in useful
    _record(s, name, found, expressible=True, alt_score=alt_score, current=mine.id, current_score=my_score,
            could_change_plan=changes)
    if mine.id == leaf.id:
        s.say("tt_why_not_this", intent=name, **fields)
    elif mine.kind != "constraint" and leaf.id in s.repair.tree.below.get(mine.id, frozenset()):
        s.say("tt_why_not_asking", intent=name, **fields)
    elif s.condition == "tree":
        s.say("tt_why_not_tree_order", intent=name, **fields)
    elif round(alt_score, 2) < round(my_score, 2):
        s.say("tt_why_not_lower", intent=name, **fields)
    elif round(alt_score, 2) > round(my_score, 2):
        s.say("tt_why_not_higher", intent=name, **fields)
    elif changes is False:
        s.say("tt_why_not_no_effect", intent=name, **fields)
    else:
        s.say("tt_why_not_tie", intent=name, **fields)


def _what_if(s: Speaker, text: str, found: dict[str, Any]) -> None:
    d, c = s.domain, found["leaf"].constraint
    for i, arg in enumerate(c.args):
        v = d.vocabulary.value(arg)
        if v.lifted and c.number(i) is None:
            t = d.vocabulary.type(v.type)
            n = parse_quantity(text, t.unit)
            if n is None:
                _record(s, "what_if", found, expressible=True, needs=t.name)
                s.say("tt_what_if_number", intent="what_if", alt=action(s.templates, d, c), unit=t.unit)
                return
            c = c.grounded(i, n)
    current = tuple(s.run.constraints) if s.run is not None else ()
    if s.result is not None:
        current = tuple(s.result.constraints)
    constraints = current if c in current else (*current, c)
    outcome = s.repair.task.check(constraints)
    _record(s, "what_if", found, expressible=True, constraints=[s.describe(x) for x in constraints],
            planned=outcome.planned, success=outcome.success, steps=len(outcome.poses),
            failure=None if outcome.failure is None else {"kind": outcome.failure.kind, "step": outcome.failure.step,
                                                          "numbers": outcome.failure.numbers})
    fields = {"alt": action(s.templates, d, c), "steps": len(outcome.poses)}
    if not outcome.planned:
        s.say("tt_what_if_unplanned", intent="what_if", **fields)
    elif outcome.success:
        s.say("tt_what_if_ok", intent="what_if", **fields)
    else:
        key, ff = outcome_line(d, outcome)
        s.say("tt_what_if_fails", intent="what_if", failure=fixed(s.templates, key, **ff), **fields)


def _procedure(s: Speaker, name: str) -> None:
    asked = s.asked
    added = len(s.result.constraints) if s.result is not None else len(s.run.constraints) if s.run else 0
    _record(s, name, {"leaf": None, "things": [], "functions": []}, questions=asked, constraints=added,
            round=s.run.round if s.run else 0, condition=s.condition)
    key = {"tree": "tt_procedure_tree", "bayes": "tt_procedure_bayes"}.get(s.condition, "tt_procedure")
    s.say(key, intent=name, questions=asked,
           constraints=added)


# ---------------------------------------------------------------------- helpers
def _current_node(s: Speaker) -> Node | None:
    item = s.pending
    if isinstance(item, Confirm):
        return item.node
    if isinstance(item, AskValue):
        return s.repair.tree.nodes.get(item.constraint.signature)
    return None


def _node_phrase(s: Speaker, node: Node) -> str:
    if node.kind == "constraint":
        return fixed(s.templates, "tt_node_constraint", action=action(s.templates, s.domain, node.constraint))
    if node.kind == "type":
        return s.domain.vocabulary.type(node.type).phrase
    return joined([thing(s.domain, v) for v in node.values])


def _remind(s: Speaker) -> None:
    """After an answer, the open question is still open: say so (once, briefly)."""
    if isinstance(s.pending, (Confirm, AskValue)):
        s.say("tt_still_asking", remember=False)


def _record(s: Speaker, intent: str, found: dict[str, Any], **numbers: Any) -> None:
    """Log the figures an answer is phrased from (event ``question``)."""
    leaf = found.get("leaf")
    s.emit("question", {"intent": intent, "slots": {"things": found.get("things", []),
                                                     "functions": found.get("functions", [])},
                         "numbers": {"constraint": leaf.id if leaf else None,
                                     "score": round(found.get("score", 0.0), 4), **numbers}})
