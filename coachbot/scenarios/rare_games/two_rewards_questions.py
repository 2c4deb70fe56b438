"""The two-rewards coach's answers to contrastive and policy questions, and to "why were you quiet?".

``why_not`` / ``what_if`` roll the named alternative (a reward, a direction or a cell) out against
the coach's recommendation, the optimal route of the true grid
(:mod:`coachbot.sim.gridworld.questions`), and say where each ends, after how many steps and for
how many points. ``when_do_you`` ("when do you go up?", "when do you go to the +100?") and
``what_do_you_do_when`` ("... when you're next to the +10?", "... in row 2, column 3?") are Hayes
and Shah's policy queries about that optimal policy, answered with SPEAR-IP descriptions
(:func:`coachbot.explain.policy_queries.describe_states`) over rows, columns, halves and the cells next
to each reward. ``why_didnt_you`` contrasts a named alternative, or explains the last silence
with the decision's numbers (RARE's benefit against the cost of interrupting). Every sentence
comes from ``dialogues/rare.toml``; every answer with numbers logs a ``question`` event first.
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np

from coachbot.dialogue.intent_rules import CELL_PATTERNS
from coachbot.dialogue.intents import QUESTION_INTENTS, Intent
from coachbot.dialogue.templates import spear_templates
from coachbot.explain.policy_queries import describe_states
from coachbot.scenarios.answers import Speaker
from coachbot.scenarios.answers import cover_numbers as _cover_numbers
from coachbot.scenarios.answers import dnf as _dnf
from coachbot.scenarios.answers import fixed as _fixed
from coachbot.scenarios.answers import join as _join
from coachbot.scenarios.answers import over as _over
from coachbot.scenarios.answers import record as _record
from coachbot.scenarios.rare_games.words import join_names, percent
from coachbot.sim.gridworld import questions as q
from coachbot.scenarios import follow_ups
from coachbot.scenarios.rare_games.observing import answer_alike


#: What the answers here read of a session besides :class:`~coachbot.scenarios.answers.Speaker`; each
#: session that answers through this module has them all (tests/test_answering_protocol.py).
USES = ("cell_words", "dir_words", "guess", "key_for", "last_decision", "last_warning", "mode", "points", "position",
        "question_predicates", "rng_questions", "steps", "steps_phrase")


#: Intents answered here (the rest stay in TwoRewardsSession._answer).
HANDLED = (*QUESTION_INTENTS, *follow_ups.FOLLOW_UP_INTENTS, "guess")


def answer(s: Speaker, intent: Intent) -> None:
    """Answer one of :data:`HANDLED` for session ``s``."""
    name, slots = intent.name, intent.slots
    if answer_alike(s, intent):
        return
    unknown = _unknown_reward(s, intent.text)
    if unknown is not None:  # "the +1000" is not the +100, "the -10" not the +10
        s.say("grid_no_such_reward", intent=name, reward=unknown, rewards=_rewards(s))
        return
    if name == "why_didnt_you" and not _has_target(slots):
        why_silent(s, intent=name, didnt=True)
        return
    if name in ("why_not", "what_if", "why_didnt_you") and s.finished:
        s.say(s.key_for("grid_session_over"), intent=name)
    else:
        ANSWERS[name](s, name, slots, _target(s, slots))


# ---------------------------------------------------------------------- why, and silences
def why_silent(s: Speaker, *, intent: str = "why", didnt: bool = False) -> None:
    """Explain the last decision to stay quiet with its numbers (or the warning, for "why didn't you?")."""
    if didnt and s.last_warning is not None and (s.last_decision is None or s.last_decision["speak"]):
        f = s.domain.factors[s.last_warning.intervention.correction.factor]
        s.say("grid_why_didnt_warned", intent=intent, them=_fixed(s, f"grid_them_{s.mode}"), factor=f.factor.name,
               numbers=_fixed(s, "grid_why_numbers", **_benefit(s.last_warning.intervention)))
        return
    ld = s.last_decision
    if ld is None:
        reason = _fixed(s, "grid_silent_no_moves")
    else:
        inter = ld["decision"].intervention
        c = inter.correction
        fields: dict[str, Any] = dict(who=_fixed(s, f"grid_who_{s.mode}"), them=_fixed(s, f"grid_them_{s.mode}"),
                                      **_benefit(inter))
        if c.factor is not None:
            fields["factor"] = s.domain.factors[c.factor].factor.name
        fields.update(hypothesis=_hypothesis(s, c.estimate), p=percent(float(ld["posterior"][c.estimate])),
                      value_estimate=s.points(c.value_estimate), gain=s.points(c.value_corrected - c.value_estimate))
        reason = _fixed(s, f"grid_silent_{ld['reason']}", **fields)
    s.say("grid_why_silent", intent=intent, reason=reason, guess=s.guess())


def _benefit(inter) -> dict[str, str]:
    return {"benefit": f"{inter.benefit:.0f}", "cost": f"{inter.cost:g}"}


def _unknown_reward(s: Speaker, text: str) -> str | None:
    """A reward value named in ``text`` that no reward of the grid has ("+1000", "-10"), as typed.

    Numbers inside a cell ("row 2, column 3") are not rewards; "+10", "10" and "10 points" all
    name a +10, but "-10" does not."""
    low = text.lower()
    for pattern in CELL_PATTERNS:
        low = pattern.sub(" ", low)
    values = {float(f.reward) for f in s.domain.factors}
    for m in _NUMBER.finditer(low):
        if float(m.group(0)) not in values:
            return m.group(0)
    return None


_NUMBER = re.compile(r"(?<![\w.])[-+]?\d+(?:\.\d+)?(?!\w|\.\d|\s+(?:steps?|moves?|times)\b)")


def _hypothesis(s: Speaker, h: int) -> str:
    real = [i for i, f in enumerate(s.domain.factors) if not f.factor.imagined]
    known = [s.domain.factors[i].factor.name for i in real if h >> i & 1]
    if len(known) == len(real):
        return _fixed(s, "grid_hyp_all")
    if not known:
        return _fixed(s, "grid_hyp_none")
    return _fixed(s, "grid_hyp_knows", known=join_names(s.templates, known))


# ---------------------------------------------------------------------- contrasts
def _has_target(slots: dict[str, str]) -> bool:
    return any(k in slots for k in ("alternative", "reward", "direction", "action", "cell"))


def _target(s: Speaker, slots: dict[str, str]) -> tuple[str, Any] | None:
    """(kind, what): ``reward`` (factor index), ``direction`` (action name) or ``cell`` (0-based);
    ``("bad_cell", (r, c))`` for a cell off the grid; None when nothing usable was named."""
    kind, ident = slots.get("kind"), slots.get("alternative")
    if ident is None:
        for k in ("reward", "action", "direction"):
            if k in slots:
                kind, ident = k, slots[k]
                break
    if kind == "reward":  # an imagined one too: "why not go to the pit?" is a place to roll out to
        i = next((i for i, f in enumerate(s.domain.factors) if f.factor.id == ident), None)
        if i is not None:
            return "reward", i
    if kind in ("direction", "action"):
        return "direction", ident
    if "cell" in slots:
        r, c = (int(v) - 1 for v in slots["cell"].split(","))
        h, w = s.domain.passable.shape
        if not (0 <= r < h and 0 <= c < w) or not s.domain.passable[r, c]:
            return "bad_cell", (r, c)
        return "cell", (r, c)
    return None


def _target_id(s: Speaker, kind: str, what: Any) -> str:
    if kind == "reward":
        return s.domain.factors[what].factor.id
    return f"{what[0] + 1},{what[1] + 1}" if kind in ("cell", "bad_cell") else str(what)


def _contrast(s: Speaker, name: str, slots: dict[str, str], target: tuple[str, Any] | None) -> None:
    if target is None:
        s.say("grid_alt_unknown", intent=name, rewards=_rewards(s))
        return
    kind, what = target
    if kind == "bad_cell":
        _bad_cell(s, name, what)
        return
    d = s.domain
    if kind == "reward":
        phases, label = q.via_factor(d, what), _fixed(s, "grid_label_reward", place=d.factors[what].factor.name)
    elif kind == "cell":
        phases, label = q.via_cell(d, what), _fixed(s, "grid_label_cell", cell=s.cell_words(what))
    else:
        phases, label = q.via_direction(d, what), _fixed(s, "grid_label_direction", direction=s.dir_words(what))
    left = d.max_steps - s.steps
    rng = s.rng_questions
    other = q.simulate(d, phases, s.position, left, rng)
    mine = q.simulate(d, q.recommendation(d), s.position, left, rng)
    _record(s, name, slots, target=[kind, _target_id(s, kind, what)], alternative=_stats(other),
            recommendation=_stats(mine))
    fields = {"label": label, "route": _route(s, other), "mine": _route(s, mine),
              "diff": s.points(mine.total - other.total)}
    if name == "what_if":
        key = "grid_what_if"
    elif other.total > mine.total + 0.5:
        key = "grid_why_not_better"  # only possible with slip (sampling noise) or a step cap
    else:
        key = "grid_why_not_same" if other.total >= mine.total - 0.5 else "grid_why_not_worse"
    s.say(key, intent=name, highlight=[other.end], **fields)


def _route(s: Speaker, r: q.RouteStats) -> str:
    if r.factor is not None:
        f = s.domain.factors[r.factor]
        end = _fixed(s, "grid_end_reward", place=f.place, value=f"{f.reward:g}")
    else:
        end = s.cell_words(r.end)
    key = "grid_route_risk" if r.samples > 1 else "grid_route"
    return _fixed(s, key, end=end, steps=s.steps_phrase(r.steps), total=s.points(r.total),
                  p_reward=percent(r.p_reward), samples=r.samples)


def _stats(r: q.RouteStats) -> dict[str, Any]:
    return {"total": round(r.total, 3), "steps": round(r.steps, 3), "end": list(r.end), "p_reward": r.p_reward,
            "samples": r.samples}


def _bad_cell(s: Speaker, name: str, cell) -> None:
    h, w = s.domain.passable.shape
    s.say("grid_bad_cell", intent=name, cell=s.cell_words(cell), rows=h, cols=w)


# ---------------------------------------------------------------------- policy queries
def _when_do_you(s: Speaker, name: str, slots: dict[str, str], target: tuple[str, Any] | None) -> None:
    d = s.domain
    policy = q.optimal_policy(d)
    if target is None or target[0] in ("cell", "bad_cell"):
        s.say("grid_when_what", intent=name, reward=d.factors[-1].factor.name)
        return
    kind, what = target
    if kind == "direction":
        yes, no = q.states_taking(d, policy, what)
        prefix, fields = "grid_when_action", {"direction": s.dir_words(what)}
    else:
        yes, no = q.states_reaching(d, policy, what)
        prefix, fields = "grid_when_reward", {"place": d.factors[what].factor.name}
    if not yes or not no:
        _record(s, name, slots, target=[kind, _target_id(s, kind, what)], targets=len(yes), others=len(no))
        s.say(prefix + ("_never" if not yes else "_always"), intent=name, **fields)
        return
    except_ = len(yes) > len(no)  # Hayes and Shah: describe the smaller side
    described, rest = (no, yes) if except_ else (yes, no)
    update = _describe(s, described, rest)
    _record(s, name, slots, target=[kind, _target_id(s, kind, what)], complement=except_,
            **_cover_numbers(update, described, rest))
    over = _over(s, update, rest, "grid_desc_over_except" if except_ else "grid_desc_over")
    s.say(prefix + ("_except" if except_ else ""), intent=name, dnf=_dnf(s, update, "grid_cells_phrase"), n=len(yes),
           m=len(yes) + len(no), over=over, highlight=[d.true_grid.cell_of(x) for x in yes], **fields)


def _what_do_you_do(s: Speaker, name: str, slots: dict[str, str], target: tuple[str, Any] | None) -> None:
    d = s.domain
    if target is None or target[0] == "direction":
        s.say("grid_wdydw_what", intent=name, reward=d.factors[0].factor.name)
        return
    kind, what = target
    if kind == "bad_cell":
        _bad_cell(s, name, what)
        return
    if kind == "cell":
        cells, place = [what], _fixed(s, "grid_place_cell", cell=s.cell_words(what))
        place_in = _fixed(s, "grid_place_cell_in", cell=s.cell_words(what))
        f = next((f for f in d.factors if f.cell == what and f.terminal), None)
        if f is not None:
            s.say("grid_wdydw_terminal", intent=name, place=s.cell_words(what), value=f"{f.reward:g}")
            return
    else:
        fc = d.factors[what].cell
        h, w = d.passable.shape
        cells = [(r, c) for r in range(max(fc[0] - 1, 0), min(fc[0] + 2, h))
                 for c in range(max(fc[1] - 1, 0), min(fc[1] + 2, w)) if (r, c) != fc and d.passable[r, c]]
        place = _fixed(s, "grid_place_near", place=d.factors[what].factor.name)
        place_in = _fixed(s, "grid_place_near_in", place=d.factors[what].factor.name)
    by_action = q.actions_in(d, q.optimal_policy(d), cells)
    actions = list(by_action)
    numbers = dict(target=[kind, _target_id(s, kind, what)], actions={a: len(v) for a, v in by_action.items()})
    if len(actions) <= 1:
        _record(s, name, slots, **numbers)
    if not actions:  # no cell there where the agent still chooses (walls all round, or only the reward)
        s.say("grid_wdydw_none", intent=name, place=place)
        return
    if len(actions) == 1:
        s.say("grid_wdydw_one", intent=name, place=place, place_in=place_in,
               action=s.dir_words(actions[0]))
        return
    top, rest = by_action[actions[0]], [x for a in actions[1:] for x in by_action[a]]
    update = _describe(s, top, rest)
    _record(s, name, slots, **numbers, **_cover_numbers(update, top, rest))
    others = _join(s, [_fixed(s, "grid_action_count", action=s.dir_words(a), n=len(by_action[a])) for a in actions[1:]],
                  "grid_list_and")
    s.say("grid_wdydw", intent=name, place=place, place_in=place_in, action=s.dir_words(actions[0]),
           dnf=_dnf(s, update, "grid_cells_phrase"), n=len(top), m=len(top) + len(rest), others=others,
           over=_over(s, update, rest, "grid_desc_over"))


def _describe(s: Speaker, targets: list[int], avoid: list[int]):
    """SPEAR-IP's description of ``targets`` keeping off ``avoid`` (the cells themselves when the
    cover would claim more wrong cells than right ones)."""
    coords = np.asarray(s.domain.true_grid.cells) + 1  # cells are said 1-based
    return describe_states(s.question_predicates(), targets, avoid, coords=coords, templates=spear_templates())


# ---------------------------------------------------------------------- helpers
def _rewards(s: Speaker) -> str:
    return join_names(s.templates, [f.factor.name for f in s.domain.factors if not f.factor.imagined])


#: The answer to each question intent: ``answer(s, name, slots, target)``.
ANSWERS = {"why_not": _contrast, "what_if": _contrast, "why_didnt_you": _contrast,
           "what_do_you_do_when": _what_do_you_do, "when_do_you": _when_do_you}
