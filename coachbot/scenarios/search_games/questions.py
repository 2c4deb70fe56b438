"""The search coach's answers to contrastive and policy questions, for minesweeper and treasure.

``why_not`` / ``what_if`` / ``why_didnt_you`` with a named alternative (a square, a direction,
an area, "dig here", "the mine") roll it out against the recommendation on the shared PMF
(:mod:`coachbot.search.alternatives`) and say moves, the chance at the goal square, and in
Minesweeper the risk of setting a mine off on the way and the expected score. ``why_didnt_you``
without one explains the last silence (or justification) from the decision's V(J) and C(J).
``when_do_you`` / ``what_do_you_do_when`` answer Hayes and Shah's queries about the
recommendation policy with SPEAR-IP descriptions over predicates of the search state
(:mod:`coachbot.search.policy_questions`); "when do you explain?" states the VOI rule. Each
answer logs a ``question`` event with its numbers before the sentence, which comes from
``dialogues/search.toml``.
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np

from coachbot.dialogue.intents import QUESTION_INTENTS, Intent, Parser
from coachbot.dialogue.search_moves import parse_situation
from coachbot.search import alternatives as alt
from coachbot.search import policy_questions as pq
from coachbot.search.grid import MOVE_NAMES
from coachbot.search.mars import rollout_to_goal
from coachbot.scenarios.answers import Speaker
from coachbot.scenarios.answers import cover_numbers as _cover_numbers
from coachbot.scenarios.answers import dnf as _dnf
from coachbot.scenarios.answers import fixed as _fixed
from coachbot.scenarios.answers import join as _join
from coachbot.scenarios.answers import over as _over
from coachbot.scenarios import follow_ups


#: What the answers here read of a session besides :class:`~coachbot.scenarios.answers.Speaker`; each
#: session that answers through this module has them all (tests/test_answering_protocol.py).
USES = ("decision_count", "example_square", "goal", "goal_past", "human_model", "justification_mode", "justified_count",
        "rec", "scanned", "settled", "spoken", "target_word", "voi", "voi_count", "why_justification", "world")


#: Intents answered here (the rest stay in SearchGameSession._answer).
HANDLED = (*QUESTION_INTENTS, *follow_ups.FOLLOW_UP_INTENTS)
#: Words that make a question about the coach's explanations rather than its suggestions.
ABOUT_EXPLAINING = re.compile(r"\b(justif\w*|explain\w*|explanation\w*|tell me why|say why)\b")


def answer(s: Speaker, intent: Intent) -> None:
    """Answer one of :data:`HANDLED` for session ``s``."""
    name = intent.name
    if name == "where_goal":
        where_goal(s)
        return
    if name in follow_ups.FOLLOW_UP_INTENTS:
        follow_ups.answer(s, intent)
        return
    target = target_of(s, intent)
    if name == "why_didnt_you" and target is None:
        s.why_justification(intent="why_didnt_you", didnt=True)
        return
    if name == "when_do_you" and ABOUT_EXPLAINING.search(intent.text.lower()):
        _when_explain(s, intent)
        return
    if s.finished or s.rec is None:
        s.say("session_over", intent=name)
        return
    ANSWERS[name](s, name, intent, target)


# ---------------------------------------------------------------------- naming the alternative
def target_of(s: Speaker, intent: Intent) -> tuple[str, Any] | None:
    """What the question names: ``cell`` (1-based row, col), ``area``, ``likeliest``, ``direction``, ``here``."""
    slots = intent.slots
    cell = slots.get("cell") or Parser._cell(intent.text, True).get("cell")
    if cell:
        r, c = (int(v) for v in cell.split(","))
        return "cell", (r, c)
    kind, ident = slots.get("kind"), slots.get("alternative")
    if slots.get("region") or kind == "region":
        return "area", slots.get("region") or ident
    if slots.get("object") or kind == "object":
        return "likeliest", None
    direction = slots.get("direction") or (ident if kind == "direction" else None)
    if direction is None and slots.get("action") in MOVE_NAMES:
        direction = slots["action"]
    if direction in MOVE_NAMES:
        return "direction", direction
    if slots.get("action") == s.goal or slots.get("direction") == s.goal:
        return "here", None
    return None


def check_cell(s: Speaker, rc: tuple[int, int], key_intent: str) -> int | None:
    """The state of a spoken (1-based) square, or None after saying why it cannot be one."""
    r, c = rc
    m = s.world.map
    h, w = m.shape
    if not (1 <= r <= h and 1 <= c <= w):
        s.say("alt_off_map", intent=key_intent, row=r, col=c, rows=h, cols=w)
        return None
    if not m.passable[r - 1, c - 1]:
        s.say("alt_wall", intent=key_intent, row=r, col=c)
        return None
    return m.state_of((r - 1, c - 1))


# ---------------------------------------------------------------------- why not / what if
def _contrast(s: Speaker, name: str, intent: Intent, target) -> None:
    w = s.world
    if target is None:
        s.say("alt_unknown", intent=name, goal=s.goal, target=s.target_word, **s.example_square())
        return
    mdp = s.human_model()
    mine = alt.recommended(w, mdp, s.rec)
    named = named_plan(s, name, target, mdp)
    if named is None:
        return
    plan, label = named
    kind, what = target
    beta = s.domain.planner.human.beta
    gap = (mine.value - plan.value) / beta if beta > 0 else 0.0
    same = plan.path == mine.path and plan.goal == mine.goal
    d = s.domain
    _record(s, name, intent, target=[kind, target_id(what)], alternative=plan.to_data(w.map.cell_of),
            recommendation=mine.to_data(w.map.cell_of),
            points={"alternative": round(plan.expected_points(d.found_points, d.lost_points), 4),
                    "recommendation": round(mine.expected_points(d.found_points, d.lost_points), 4)},
            value_gap_targets=round(gap, 4), same=same)
    fields = dict(label=label, alt=plan_words(s, plan, mine), rec=plan_words(s, mine, plan), target=s.target_word)
    if name == "what_if":
        s.say("what_if_mine" if same else "what_if", intent=name, **fields)
        return
    key, how = _why_not_key(plan, mine, gap, same)
    s.say(key, intent=name, how=_fixed(s, how) if how else "", costs=_fixed(s, costs_key(plan, mine)), **fields)


def named_plan(s: Speaker, name: str, target, mdp, toward: int | None = None) -> tuple[alt.Plan, str] | None:
    """The plan a question names and its label, or None after saying why there is none.

    A direction is one move and then the recommendation's policy, an area its best square by the
    plan's value; in a map-only condition (``toward``: the hottest square) a direction is one move
    and then the careful route to ``toward``, an area its hottest square. A square, "here" and
    "the mine" are the careful route to that square in both."""
    w = s.world
    kind, what = target
    if kind == "direction":
        plan = (alt.step_then(w, mdp, what, s.rec, s.domain.planner.max_path) if toward is None
                else alt.step_to(w, mdp, what, toward))
        if plan is None:
            s.say("alt_blocked", intent=name, direction=what, **s.spoken(w.human))
            return None
        return plan, _fixed(s, "label_direction", direction=what)
    if kind == "area":
        states = alt.area_states(w.map, what)
        if toward is None:
            plan = alt.best_in(w, mdp, states)
        else:
            best = alt.likeliest(w, states)
            plan = None if best is None else alt.to_square(w, mdp, best)
        area = _fixed(s, f"area_{what}")
        if plan is None:
            s.say("alt_area_empty", intent=name, area=area)
            return None
        return plan, _fixed(s, "label_area", area=area)
    if kind == "cell":
        state = check_cell(s, what, name)
        if state is None:
            return None
    elif kind == "here":
        state = w.human
    else:
        state = alt.likeliest(w)
    if state is None or float(w.pmf[state]) <= 0.0:
        s.say("alt_settled", intent=name, goal_past=s.goal_past, **s.spoken(state if state is not None else w.human))
        return None
    plan = alt.to_square(w, mdp, state)
    if plan is None:  # a square walled off from the human
        s.say("alt_wall", intent=name, **s.spoken(state))
        return None
    label = (_fixed(s, "label_here", goal_ing=_goal_ing(s)) if state == w.human
             else _fixed(s, "label_likeliest", target=s.target_word) if kind == "likeliest"
             else _fixed(s, "label_cell", goal_ing=_goal_ing(s), **s.spoken(state)))
    return plan, label


def _why_not_key(plan: alt.Plan, mine: alt.Plan, gap: float, same: bool) -> tuple[str, str | None]:
    """Which contrast to draw (the same plan, a near tie, worse on every count, a better square that
    costs more, or a quicker / safer one less likely to pay off), and the "how" phrase of the last.

    The plan's value in the human MDP decides a tie (``gap``, in targets: the value gap over the
    goal reward beta); otherwise the contrast is drawn on the numbers the human sees."""
    if same:
        return "why_not_mine", None
    if gap < 0.01:
        return "why_not_tie", None
    if alt.above(plan.p_goal, mine.p_goal):
        return "why_not_farther", None
    how = how_better(plan, mine)
    return ("why_not_weaker", how) if how else ("why_not_worse", None)


def risk_shown(a: float, b: float) -> tuple[str, str]:
    """Risks ``a`` and ``b`` as said side by side: whole percents, or as many decimals (up to two)
    as it takes for two different risks not to read the same ("1.2" and "0.9", not "1" and "1").

    Example:
        >>> risk_shown(0.3, 0.1), risk_shown(0.012, 0.009), risk_shown(0.0031, 0.0042), risk_shown(0.01, 0.01)
        (('30', '10'), ('1.2', '0.9'), ('0.3', '0.4'), ('1', '1'))
    """
    x, y = pct(a), pct(b)
    for places in (1, 2):
        if x != y or alt.same_chance(a, b):
            break
        x, y = f"{100 * a:.{places}f}", f"{100 * b:.{places}f}"
    return x, y


def riskier(plan: alt.Plan, other: alt.Plan) -> bool:
    """``plan`` runs more risk on the way than ``other``, and the risks as said (:func:`risk_shown`)
    show it: the words never call a way riskier while the numbers beside them read the same."""
    x, y = risk_shown(plan.p_hazard, other.p_hazard)
    return alt.above(plan.p_hazard, other.p_hazard) and x != y


def how_better(plan: alt.Plan, other: alt.Plan) -> str | None:
    """The "how" phrase of what ``plan`` has over ``other`` (quicker, safer, both), or None."""
    quicker = plan.actions < other.actions
    safer = riskier(other, plan)
    if quicker or safer:
        return "how_both" if quicker and safer else ("how_quicker" if quicker else "how_safer")
    return None


def costs_key(plan: alt.Plan, mine: alt.Plan) -> str:
    """What the alternative costs more of: moves, risk or both; with neither, what Eq. 5.3 charges
    it for is leaving a likely square behind (and later finds are discounted)."""
    longer = plan.actions > mine.actions
    more_risk = riskier(plan, mine)
    if longer or more_risk:
        return "costs_both" if longer and more_risk else ("costs_riskier" if more_risk else "costs_longer")
    return "costs_leaves"


def plan_words(s: Speaker, plan: alt.Plan, against: alt.Plan | None = None) -> str:
    """A plan in words: moves, the goal square and its chance, and in Minesweeper the risk on the way
    (said as precisely as it takes to differ from the risk of the plan it is ``against``)."""
    w = s.world
    moves = _fixed(s, "moves_one") if plan.moves == 1 else _fixed(s, "moves_many", n=plan.moves)
    if plan.goal is None:
        text = _fixed(s, "plan_no_goal", moves=moves, goal=s.goal)
    elif plan.moves == 0:
        text = _fixed(s, "plan_here", goal=s.goal, target=s.target_word, p=pct(plan.p_goal))
    else:
        text = _fixed(s, "plan_goal", moves=moves, goal=s.goal, target=s.target_word, p=pct(plan.p_goal),
                      **s.spoken(plan.goal))
    if w.detonate_on_leave:
        points = f"{plan.expected_points(s.domain.found_points, s.domain.lost_points):+.1f}"
        risk = pct(plan.p_hazard) if against is None else risk_shown(plan.p_hazard, against.p_hazard)[0]
        text += (_fixed(s, "plan_risk", risk=risk, points=points) if plan.p_hazard > 0
                 else _fixed(s, "plan_no_risk", points=points))
    return text


# ---------------------------------------------------------------------- policy queries
def _names(s: Speaker) -> tuple[str, ...]:
    return (*MOVE_NAMES, s.goal)


def action_words(s: Speaker, action: str) -> str:
    return _fixed(s, "action_goal", goal=s.goal) if action == s.goal else _fixed(s, "action_move", action=action)


def _predicates(s: Speaker):
    w = s.world
    found = [w.map.state_of(c) for c, how in s.settled.items() if how == "hit"]
    return pq.search_predicates(w, s.scanned, found, s.templates,
                                words=dict(target=s.target_word, goal_past=s.goal_past))


def _when_do_you(s: Speaker, name: str, intent: Intent, target) -> None:
    w, policy = s.world, s.rec.policy
    if policy is None:
        s.say("policy_none", intent=name)
        return
    n = w.map.n_states
    if target is not None and target[0] in ("direction", "here"):
        action = target[1] if target[0] == "direction" else s.goal
        yes, no = pq.states_taking(policy, _names(s).index(action), n)
        fields: dict[str, Any] = dict(act=action_words(s, action))
        prefix, over_key = "when_action", "desc_over_except"
    elif target is not None:
        kind, what = target
        if kind == "cell":
            state = check_cell(s, what, name)
            if state is None:
                return
            goals, place = [state], _fixed(s, "pred_square", **s.spoken(state))
        elif kind == "area":
            goals, place = alt.area_states(w.map, what).tolist(), _fixed(s, f"area_{what}")
        else:
            best = alt.likeliest(w)
            if best is None:  # every square settled: no likeliest square left to aim at
                s.say("when_nothing_open", intent=name, goal=s.goal)
                return
            goals, place = [best], _fixed(s, "pred_square", **s.spoken(best))
        yes, no = pq.states_aiming(w, policy, goals, s.domain.planner.max_path)
        fields = dict(place=place, goal=s.goal, act=_fixed(s, "action_goal", goal=s.goal))
        prefix, over_key = "when_aim", "desc_over_except"
    else:
        s.say("when_what", intent=name, goal=s.goal)
        return
    if not yes or not no:
        _record(s, name, intent, target=[target[0], target_id(target[1])], yes=len(yes), no=len(no))
        s.say(prefix + ("_never" if not yes else "_always"), intent=name, **fields)
        return
    # Hayes and Shah describe the smaller side: "everywhere except X" when most squares qualify.
    except_ = len(yes) > len(no)
    described, rest = (no, yes) if except_ else (yes, no)
    update = pq.describe(w, _predicates(s), described, rest, s.templates)
    _record(s, name, intent, target=[target[0], target_id(target[1])], complement=except_,
            **_cover_numbers(update, described, rest))
    over = _over(s, update, rest, over_key if except_ else "desc_over", act=fields["act"])
    s.say(prefix + ("_except" if except_ else ""), intent=name, dnf=_dnf(s, update), n=len(yes),
           m=len(yes) + len(no), over=over, **fields)


def situation(s: Speaker, intent: Intent, target) -> tuple[list[int], str] | None:
    """The squares a "what do you do when ..." question describes, and how to say them."""
    w = s.world
    if target is not None and target[0] == "area":
        return alt.area_states(w.map, target[1]).tolist(), _fixed(s, f"area_{target[1]}")
    sit = parse_situation(intent.text)
    if sit is None:
        return None
    kind, level = sit
    pmf = w.pmf
    if kind == "at_least":
        return np.flatnonzero(pmf >= level - 1e-9).tolist(), _fixed(s, "place_at_least", level=_level(level))
    if kind == "under":
        return np.flatnonzero(pmf < level).tolist(), _fixed(s, "place_under", level=_level(level))
    if kind == "near_found":
        found = [w.map.state_of(c) for c, how in s.settled.items() if how == "hit"]
        near = {int(x) for f in found for x in w.map.succ[:, f]} - set(found)
        return sorted(near), _fixed(s, "place_near_found", target=s.target_word)
    if kind == "hot":
        return np.flatnonzero(pmf >= pq.HOT).tolist(), _fixed(s, "place_hot", level=_level(pq.HOT))
    if kind == "here":
        return [w.human], ""
    settled = {w.map.state_of(c) for c in s.settled}
    if kind == "settled":
        return sorted(settled), _fixed(s, "place_settled", goal_past=s.goal_past)
    scanned = set(np.flatnonzero(s.scanned).tolist()) - settled
    if kind == "scanned":
        return sorted(scanned), _fixed(s, "place_scanned")
    return sorted(set(range(w.map.n_states)) - scanned - settled), _fixed(s, "place_unscanned")


def _what_do_you_do(s: Speaker, name: str, intent: Intent, target) -> None:
    w, policy = s.world, s.rec.policy
    if policy is None:
        s.say("policy_none", intent=name)
        return
    if target is not None and target[0] == "cell":
        state = check_cell(s, target[1], name)
        if state is None:
            return
        states, place = [state], ""
    else:
        found = situation(s, intent, target)
        if found is None:
            s.say("wdydw_what", intent=name, target=s.target_word, **s.example_square())
            return
        states, place = found
    where = _fixed(s, "where_in" if target is not None and target[0] == "area" else "where_on", place=place)
    if len(states) == 1 and not place:
        _from_square(s, intent, states[0])
        return
    if not states:
        s.say("wdydw_none", intent=name, place=place)
        return
    by_action = pq.actions_in(policy, states, _names(s))
    actions = list(by_action)
    if len(actions) == 1:
        _record(s, name, intent, place=place, actions={a: len(v) for a, v in by_action.items()})
        s.say("wdydw_one", intent=name, where=where, n=len(states), act=action_words(s, actions[0]))
        return
    top = by_action[actions[0]]
    rest = [x for a in actions[1:] for x in by_action[a]]
    update = pq.describe(w, _predicates(s), top, rest, s.templates)
    _record(s, name, intent, place=place, actions={a: len(v) for a, v in by_action.items()},
            **_cover_numbers(update, top, rest))
    others = _join(s, [_fixed(s, "action_count", act=action_words(s, a), n=len(by_action[a])) for a in actions[1:]])
    s.say("wdydw", intent=name, where=where, act=action_words(s, actions[0]), dnf=_dnf(s, update),
           n=len(top), m=len(states), others=others, over=_over(s, update, rest))


def _from_square(s: Speaker, intent: Intent, state: int) -> None:
    """What the policy would recommend from one square: its rollout to the next goal action."""
    w = s.world
    states, _, reached = rollout_to_goal(w.map.succ, s.rec.policy, state, s.domain.planner.max_path)
    mdp = s.human_model()
    plan = alt.score(w, mdp, tuple(states), states[-1] if reached else None)
    _record(s, "what_do_you_do_when", intent, square=list(w.map.cell_of(state)), plan=plan.to_data(w.map.cell_of))
    s.say("wdydw_from", intent="what_do_you_do_when", plan=plan_words(s, plan), **s.spoken(state))


def _when_explain(s: Speaker, intent: Intent) -> None:
    """The coach's other policy: when it justifies a change of suggestion (Eq. 6.3-6.4)."""
    rule = pq.justification_rule(s.voi)
    k, n, v = s.justified_count, s.decision_count, s.voi_count
    _record(s, "when_do_you", intent, about="justification", rule=rule, justified=k,
            decisions=n, voi_above_cost=v)
    mode = s.justification_mode()
    if mode == "none":
        s.say("when_justify_never", intent="when_do_you", v=v, n=n, C=f"{rule['cost']:g}")
    elif s.voi.timing == "always":
        s.say("when_justify_always", intent="when_do_you", k=k, n=n)
    elif s.voi.timing == "every":
        s.say("when_justify_every", intent="when_do_you", every=s.voi.every, k=k, n=n)
    else:
        s.say("when_justify_voi", intent="when_do_you", alpha=f"{s.voi.alpha:g}", beta=f"{s.voi.beta:g}",
               gamma=f"{s.voi.gamma:g}", kappa=f"{s.voi.kappa:g}", C=f"{rule['cost']:g}", d=f"{rule['d_alone']:g}",
               t=f"{rule['t_alone']:g}", t1=f"{rule['t_at_d1']:.2f}", k=k, n=n)


# ---------------------------------------------------------------------- the record and the words
def _record(s: Speaker, intent: str, said: Intent, **numbers: Any) -> None:
    """Log the figures an answer is phrased from, so an evaluation can check it (event ``question``)."""
    s.emit("question", {"intent": intent, "slots": dict(said.slots), "numbers": numbers})


def _goal_ing(s: Speaker) -> str:
    """The goal action as a gerund ("digging"), from the dialogue file."""
    key = f"goal_ing_{s.goal}"
    return _fixed(s, key) if s.templates.has(key) else s.goal


def target_id(what: Any) -> str | None:
    if what is None:
        return None
    return f"{what[0]},{what[1]}" if isinstance(what, tuple) else str(what)


def pct(p: float) -> str:
    """A probability as whole percent, "<1" for a small non-zero one."""
    v = 100.0 * float(p)
    return "<1" if 0 < v < 0.5 else f"{v:.0f}"


def _level(p: float) -> str:
    return f"{100 * p:g}"


def where_goal(s: Speaker) -> None:
    """"Where is the mine?": the likeliest square on the shared map, its chance, and how many share it."""
    pmf = s.world.pmf
    if not pmf.any():
        s.say("where_goal_none", intent="where_goal", target=s.target_word)
        return
    tied = np.flatnonzero(np.isclose(pmf, pmf.max()))
    state = int(tied[np.argmin(s.world.map.hops(s.world.human)[tied])])  # of equals, the nearest
    ties = len(tied)
    key = "where_goal" if ties == 1 else "where_goal_tied"
    s.say(key, intent="where_goal", target=s.target_word, p=pct(pmf[state]), ties=ties, **s.spoken(state))


#: The answer to each question intent: ``answer(s, name, intent, target)``.
ANSWERS = {"why_not": _contrast, "what_if": _contrast, "why_didnt_you": _contrast,
           "what_do_you_do_when": _what_do_you_do, "when_do_you": _when_do_you}
