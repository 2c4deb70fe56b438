"""The colour-Sudoku coach's answers to contrastive questions, policy questions and "why were you quiet?".

``what_if`` ("what if I put blue in row 2, column 3?", colours also by number: "5" is the fifth)
and ``why_not`` ("why not blue?", about your next cell unless one is named) check the block
against the true rules and the board's completions (:mod:`coachbot.sim.sudoku.alternatives`):
the rule it would break and the block it would clash with, or whether the board could still be
finished and in how many of the ways to finish it that cell holds that colour, against the
colours that keep the board finishable there. ``why_didnt_you`` contrasts a named colour, or
explains the last silence with the decision's numbers.

"When do you ...?" / "what do you do when ...?" are answered with the coach's own intervention
rule (a one-step rule in place of the RARE-POMDP: interrupt when a staged block dooms the board and the expected gain beats the
cost of interrupting) and its counts so far. A SPEAR-IP region of states does not apply here:
the states are whole boards, and no predicate vocabulary over boards is a shorter description
than the rule itself. Every sentence comes from ``dialogues/sudoku.toml``; every answer with
numbers logs a ``question`` event first.
"""

from __future__ import annotations

import re
from typing import Any

from coachbot.dialogue.intent_rules import CELL_PATTERNS
from coachbot.dialogue.intents import QUESTION_INTENTS, Intent
from coachbot.scenarios.answers import Speaker
from coachbot.scenarios.answers import fixed as _fixed
from coachbot.scenarios.answers import record as _record
from coachbot.scenarios.rare_games.words import join_names, percent
from coachbot.sim.sudoku.alternatives import (
    Completions,
    check_placement,
    count_completions,
    safe_colours,
)
from coachbot.sim.sudoku.rules import EMPTY, SIZE, cell_index
from coachbot.scenarios import follow_ups
from coachbot.scenarios.rare_games.observing import answer_alike


#: What the answers here read of a session besides :class:`~coachbot.scenarios.answers.Speaker`; each
#: session that answers through this module has them all (tests/test_answering_protocol.py).
USES = ("cell_words", "colour_words", "colours_words", "completions", "decisions", "doomed_seen", "game", "guess",
        "interruptions", "last_decision", "last_warning", "reason", "warning_rule", "watch_key")


#: Intents answered here (the rest stay in SudokuSession._answer).
HANDLED = (*QUESTION_INTENTS, *follow_ups.FOLLOW_UP_INTENTS, "guess")


def answer(s: Speaker, intent: Intent) -> None:
    """Answer one of :data:`HANDLED` for session ``s``."""
    name, slots = intent.name, intent.slots
    if name == "rules":  # the board's own rules, as its factors word them
        rules = [f.factor.phrase for f in s.domain.factors if not f.factor.imagined]
        s.say("rules_sudoku", intent=name, rules="; ".join(rules))
        return
    if answer_alike(s, intent):
        return
    if name in ("when_do_you", "what_do_you_do_when"):
        _policy(s, name)
    elif name == "why_didnt_you" and "colour" not in slots and slots.get("kind") != "colour":
        why_silent(s, intent=name, didnt=True)
    else:
        _contrast(s, name, slots, intent.text)


# ---------------------------------------------------------------------- silences
def why_silent(s: Speaker, *, intent: str = "why", didnt: bool = False) -> None:
    """Explain the last decision to stay quiet with its numbers (the warning, for "why didn't you?")."""
    ld = s.last_decision
    if didnt and s.last_warning is not None and s.warning_rule is not None and (ld is None or ld["speak"]):
        w = s.last_warning
        factor, p_missing = s.warning_rule
        s.say(s.watch_key("sd_why_didnt_warned"), intent=intent, factor=s.domain.factors[factor].factor.name,
               p_missing=percent(p_missing), reason=s.reason(w.breakage),
               benefit=f"{w.intervention.benefit:.0f}", cost=f"{w.intervention.cost:g}")
        return
    if ld is None:
        s.say("why_quiet_nothing", intent=intent, guess=s.guess())  # nothing staged yet (by this player)
        return
    d, reason = ld["decision"], ld["reason"]
    inter = d.intervention
    c = inter.correction
    fields: dict[str, Any] = {"colour": ld["colour"], "cell": s.cell_words(ld["cell"]), "benefit": f"{inter.benefit:.0f}",
                                  "cost": f"{inter.cost:g}", "failure": f"{s.domain.costs.failure:g}",
                                  "p": percent(float(ld["posterior"][c.estimate])), "guess": s.guess()}
    if c.factor is not None:
        fields["factor"] = s.domain.factors[c.factor].factor.name
    if reason == "estimate_fine" and d.doomed:
        reason = "estimate_fine_doomed"  # the block dooms the board, but a correction would not help h*
    key = f"sd_silent_{reason}"
    s.say(key if s.templates.has(key) else "sd_silent_benefit_below_cost", intent=intent, **fields)


# ---------------------------------------------------------------------- contrasts
def _contrast(s: Speaker, name: str, slots: dict[str, str], text: str = "") -> None:
    fraction = _FRACTION.search(text)
    if fraction:  # "2.5" would otherwise be read as the colour 2
        s.say("sd_not_whole", intent=name, number=fraction.group(0), n=len(s.domain.colours), size=SIZE)
        return
    cell = None
    if "cell" in slots:  # a cell off the board first: "row 0" is the mistake, whatever the colour
        r, c = (int(v) - 1 for v in slots["cell"].split(","))
        if not (0 <= r < SIZE and 0 <= c < SIZE):
            s.say("sd_bad_cell", intent=name, row=r + 1, col=c + 1, size=SIZE)
            return
        cell = (r, c)
    ident = slots.get("colour") or (slots.get("alternative") if slots.get("kind") == "colour" else None)
    colours = [c.lower() for c in s.domain.colours]
    if ident is None or ident not in colours:
        number = _stray_number(text)
        if number is not None:
            s.say("sd_no_such_colour", intent=name, number=number, n=len(colours), colours=s.colours_words())
        else:
            s.say("sd_alt_unknown", intent=name, colours=s.colours_words(), n=len(colours))
        return
    colour = colours.index(ident)
    if cell is not None:
        index = cell_index(cell)
    elif s.game.human_cell is not None:
        index = s.game.human_cell
    else:
        s.say("sd_which_cell", intent=name, colour=s.colour_words(colour))
        return
    board = s.game.board
    if board[index] != EMPTY:
        s.say("sd_occupied", intent=name, cell=s.cell_words(index), colour=s.colour_words(board[index]))
        return
    check = check_placement(board, index, colour, before=_before(s, board))
    safe = safe_colours(board, index)
    _record(s, name, slots, check=check.to_data(), safe=[s.colour_words(x) for x in safe],
            empty_after=board.count(EMPTY) - 1)
    fields: dict[str, Any] = {"colour": s.colour_words(colour), "cell": s.cell_words(index), "safe": _colour_list(s, safe),
                                  "before": _count(s, check.before), "after": _count(s, check.after),
                                  "empty": board.count(EMPTY) - 1}
    if check.breaks:
        kind, _other = check.breaks[0]
        fields["rule"] = _rule_name(s, kind)
        fields["reason"] = s.reason(check.breakage)
        outcome = "breaks"
    elif check.after.count == 0 and check.after.exact:
        fields["reason"] = s.reason(check.breakage)
        outcome = "doomed"
    else:
        fields["share"] = percent(check.after.count / check.before.count) if check.before.count else "0"
        outcome = "fine"
    prefix = "sd_what_if" if name == "what_if" else "sd_why_not"
    if (outcome == "fine" and prefix == "sd_why_not" and s.game.staged not in (None, colour)
            and index == s.game.human_cell):
        fields["staged"] = s.colour_words(s.game.staged)
        outcome = "fine_staged"
    s.say(s.watch_key(f"{prefix}_{outcome}"), intent=name, highlight=[divmod(index, SIZE)], **fields)


_FRACTION = re.compile(r"[-+]?\d+[.,]\d+")


def _stray_number(text: str) -> str | None:
    """A number in ``text`` outside its cell ("9" in "what if I put 9 in row 2, column 3?")."""
    low = text.lower()
    for pattern in CELL_PATTERNS:
        low = pattern.sub(" ", low)
    m = re.search(r"[-+]?\d+", low)
    return m.group(0) if m else None


def _before(s: Speaker, board) -> Completions:
    # Counting the completions of the current board is the slow part; it changes only with the board.
    cached = s.completions
    if cached is None or cached[0] != board:
        s.completions = (board, count_completions(board))
    return s.completions[1]


def _count(s: Speaker, c: Completions) -> str:
    return f"{c.count:,}" if c.exact else _fixed(s, "sd_more_than", n=f"{c.count:,}")


def _colour_list(s: Speaker, colours) -> str:
    if not colours:
        return _fixed(s, "sd_no_colour")
    return join_names(s.templates, [s.colour_words(c) for c in colours])


# ---------------------------------------------------------------------- the coach's own policy
def _policy(s: Speaker, name: str) -> None:
    staged = s.decisions
    _record(s, name, {}, decisions=staged, interruptions=s.interruptions, doomed_seen=s.doomed_seen,
            cost=s.domain.costs.interrupt, failure=s.domain.costs.failure, condition=s.condition)
    s.say("sd_policy", intent=name, cost=f"{s.domain.costs.interrupt:g}", failure=f"{s.domain.costs.failure:g}",
           staged=staged, doomed=s.doomed_seen, interruptions=s.interruptions)


# ---------------------------------------------------------------------- helpers
def _rule_name(s: Speaker, kind: str) -> str:
    return next((f.factor.name for f in s.domain.factors if f.kind == kind), kind)

