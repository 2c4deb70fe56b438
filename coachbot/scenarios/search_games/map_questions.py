"""The search coach's answers where the human sees only the map (Minesweeper's ``heatmap`` condition).

There the coach shows the PMF and no suggestion, so no answer may speak of one. The reference is
what the map shows: the hottest open square (ties: the nearest), reached by the careful route
(:func:`coachbot.search.alternatives.to_likeliest`), which is also where a tick walks.

- "why?": the map's hottest square, how many squares are likely, how much the drone has scanned.
- ``why_not`` / ``what_if`` / ``why_didnt_you`` with an alternative: the named plan (a square,
  "here", a direction then the way to the hottest square, an area's hottest square) against the
  hottest square's plan, in chance, moves, risk on the way and expected score (:func:`_map_key`);
  "the mine" is the hottest square itself, said as such. A "why didn't you ...?" answer first says
  the coach gives no advice in this condition.
- ``when_do_you`` / ``what_do_you_do_when``: the coach gives no advice in this condition, so it
  says so and gives the map's numbers for what was asked (the hottest square of an area, a
  square's chance, the hottest square as seen from a named square).
- "why didn't you explain?" / "when do you explain?": nothing is suggested, so nothing is justified.

A square is named with its chance and, when several reachable open squares of the map (or of the
area or situation asked about) share it, as the nearest of them (:func:`coachbot.search.
alternatives.tied_with`). With no open square to head for, the answer says whether every square is
settled or the open ones are walled off (:func:`nothing_open_key`).

Each answer logs a ``question`` event with its numbers before the sentence (``dialogues/search.toml``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from coachbot.dialogue.intents import Intent
from coachbot.search import alternatives as alt
from coachbot.scenarios.search_games import questions as sq
from coachbot.scenarios.answers import Speaker
from coachbot.scenarios.answers import fixed as _fixed
from coachbot.scenarios.answers import record as _record
from coachbot.scenarios import follow_ups



#: What the answers here read of a session besides :class:`~coachbot.scenarios.answers.Speaker`; each
#: session that answers through this module has them all (tests/test_answering_protocol.py).
USES = ("decision_count", "example_square", "goal", "hot_level", "human_model", "scanned", "spoken", "target_word", "world")


def why(s: Speaker) -> None:
    """ "Why?": what the map says now (there is no suggestion to explain)."""
    w = s.world
    hot = _hottest(s)
    if s.finished or hot is None:
        s.say("session_over" if s.finished else nothing_open_key(w), intent="why")
        return
    scanned = int(np.count_nonzero(s.scanned))
    likely = int(np.count_nonzero(w.pmf >= s.hot_level))
    _record(s, "why", {}, hottest=hot.to_data(w.map.cell_of), ties=alt.tied_with(w, hot.goal), scanned=scanned,
            squares=w.map.n_states, likely=likely, level=s.hot_level)
    s.say("why_map", intent="why", square=_square(s, hot.goal), away=_away(s, hot), scanned=scanned,
           n=w.map.n_states, likely=likely, level=sq.pct(s.hot_level), target=s.target_word)


def answer(s: Speaker, intent: Intent) -> None:
    """Answer one of :data:`coachbot.scenarios.search_games.questions.HANDLED` from the map."""
    name = intent.name
    if name == "where_goal":
        sq.where_goal(s)
        return
    if name in follow_ups.FOLLOW_UP_INTENTS:
        follow_ups.answer(s, intent)
        return
    target = sq.target_of(s, intent)
    if name == "why_didnt_you" and target is None:
        s.say("map_why_didnt", intent=name)
        return
    if name == "when_do_you" and sq.ABOUT_EXPLAINING.search(intent.text.lower()):
        _record(s, name, intent.slots, about="justification", justified=0, decisions=s.decision_count)
        s.say("map_when_explain", intent=name)
        return
    if s.finished:
        s.say("session_over", intent=name)
        return
    hot = _hottest(s)
    if hot is None:
        s.say(nothing_open_key(s.world), intent=name)
    elif name in ("why_not", "what_if", "why_didnt_you"):
        _contrast(s, name, intent, target, hot)
    elif name == "what_do_you_do_when":
        _situation(s, intent, target, hot)
    else:
        _when(s, intent, target, hot)


# ---------------------------------------------------------------------- why not / what if
def _contrast(s: Speaker, name: str, intent: Intent, target, hot: alt.Plan) -> None:
    w = s.world
    if target is None:
        s.say("map_alt_unknown", intent=name, goal=s.goal, target=s.target_word, **s.example_square())
        return
    named = sq.named_plan(s, name, target, s.human_model(), toward=hot.goal)
    if named is None:
        return
    plan, label = named
    d = s.domain
    key, how = _map_key(plan, hot, d.found_points, d.lost_points)
    if target[0] == "likeliest":  # "the mine" is the hottest square itself: say so, not that it leads there
        key = "map_likeliest"
    _record(s, name, intent.slots, target=[target[0], sq.target_id(target[1])],
            alternative=plan.to_data(w.map.cell_of), hottest=hot.to_data(w.map.cell_of),
            points={"alternative": round(plan.expected_points(d.found_points, d.lost_points), 4),
                    "hottest": round(hot.expected_points(d.found_points, d.lost_points), 4)},
            contrast=key)
    fields = {"label": label, "alt": sq.plan_words(s, plan, hot), "hot": sq.plan_words(s, hot, plan), "target": s.target_word,
              "square": _square(s, hot.goal)}
    if name == "what_if":
        what_if = {"map_hottest": "map_what_if_hottest", "map_likeliest": "map_what_if_likeliest"}
        s.say(what_if.get(key, "map_what_if"), intent=name, **fields)
        return
    fields.update(how=_fixed(s, how) if how else "", costs=_fixed(s, sq.costs_key(plan, hot)),
                  way=_fixed(s, "map_way_shortest" if hot.moves == _hops(s, hot.goal) else "map_way_careful"))
    if name == "why_didnt_you":  # every such answer first says there was no advice to give
        s.say("map_why_didnt_alt", intent=name, answer=_fixed(s, key, **fields))
        return
    s.say(key, intent=name, **fields)


def _map_key(plan: alt.Plan, hot: alt.Plan, found_points: float, lost_points: float) -> tuple[str, str | None]:
    """Which contrast the map draws between a plan and the way to the hottest square (and its "how").

    The same goal square: the same way (or one as long and no riskier), a detour (more moves), a
    riskier way as long, or a shorter but riskier one; else a square as likely as the hottest (a
    tie, :func:`coachbot.search.alternatives.same_chance`); else a colder one, said with what it
    has for it (a better expected score, being quicker or safer) or without."""
    if plan.goal == hot.goal:
        if plan.actions > hot.actions:
            return "map_detour", None
        if plan.actions < hot.actions:
            return "map_shortcut", None
        return ("map_riskier" if sq.riskier(plan, hot) else "map_hottest"), None
    if not alt.above(hot.p_goal, plan.p_goal):
        return "map_as_hot", None
    if alt.above(plan.expected_points(found_points, lost_points), hot.expected_points(found_points, lost_points)):
        return "map_colder_scores_more", None
    how = sq.how_better(plan, hot)
    return ("map_colder_but", how) if how else ("map_colder", None)


# ---------------------------------------------------------------------- when do you / what do you do when
def _when(s: Speaker, intent: Intent, target, hot: alt.Plan) -> None:
    """ "When do you tell me to ...?": never here; the map's numbers for what was asked."""
    w = s.world
    top = _square(s, hot.goal)
    if target is None:
        s.say("when_what", intent="when_do_you", goal=s.goal)
        return
    kind, what = target
    numbers: dict[str, Any] = {"target": [kind, sq.target_id(what)], "hottest": hot.to_data(w.map.cell_of)}
    if kind in ("direction", "here"):
        action = what if kind == "direction" else s.goal
        _record(s, "when_do_you", intent.slots, **numbers)
        s.say("map_when_action", intent="when_do_you", act=sq.action_words(s, action), top=top,
               likely=int(np.count_nonzero(w.pmf >= s.hot_level)), level=sq.pct(s.hot_level))
    elif kind == "cell":
        state = sq.check_cell(s, what, "when_do_you")
        if state is None:
            return
        _record(s, "when_do_you", intent.slots, p=round(float(w.pmf[state]), 4), **numbers)
        if state == hot.goal:
            s.say("map_when_hottest", intent="when_do_you", top=top, target=s.target_word)
        else:
            s.say("map_when_square", intent="when_do_you", p=sq.pct(w.pmf[state]), top=top, **s.spoken(state))
    elif kind == "area":
        place = _fixed(s, f"area_{what}")
        area = alt.area_states(w.map, what)
        best = alt.likeliest(w, area)
        if best is None:
            s.say("alt_area_empty", intent="when_do_you", area=place)
            return
        _record(s, "when_do_you", intent.slots, area_hottest=list(w.map.cell_of(best)), **numbers)
        s.say("map_when_area", intent="when_do_you", place=place, square=_square(s, best, area), top=top)
    else:  # "the mine": the hottest square itself
        _record(s, "when_do_you", intent.slots, **numbers)
        s.say("map_when_hottest", intent="when_do_you", top=top, target=s.target_word)


def _situation(s: Speaker, intent: Intent, target, hot: alt.Plan) -> None:
    """ "What do you do when ...?": no advice here; from a square, the way to the hottest square as
    seen from there; for a set of squares, how many there are and the hottest of them."""
    w = s.world
    if target is not None and target[0] == "cell":
        state = sq.check_cell(s, target[1], "what_do_you_do_when")
        if state is None:
            return
        plan = alt.to_likeliest(w, s.human_model(), start=state)
        if plan is None:
            s.say("map_nothing_from" if w.pmf.any() else "map_nothing_open", intent="what_do_you_do_when",
                   **s.spoken(state))
            return
        _record(s, "what_do_you_do_when", intent.slots, square=list(w.map.cell_of(state)),
                plan=plan.to_data(w.map.cell_of))
        s.say("map_from", intent="what_do_you_do_when", plan=sq.plan_words(s, plan), **s.spoken(state))
        return
    found = sq.situation(s, intent, target)
    if found is None:
        s.say("wdydw_what", intent="what_do_you_do_when", target=s.target_word, **s.example_square())
        return
    states, place = found
    if not place:  # "when I'm here": the human's own square
        _record(s, "what_do_you_do_when", intent.slots, square=list(w.map.cell_of(w.human)),
                plan=hot.to_data(w.map.cell_of))
        s.say("map_from", intent="what_do_you_do_when", plan=sq.plan_words(s, hot), **s.spoken(w.human))
        return
    if not states:
        s.say("wdydw_none", intent="what_do_you_do_when", place=place)
        return
    where = _fixed(s, "where_in" if target is not None and target[0] == "area" else "where_on", place=place)
    best = alt.likeliest(w, states)
    _record(s, "what_do_you_do_when", intent.slots, place=place, squares=len(states),
            hottest=list(w.map.cell_of(best)) if best is not None else None)
    if best is None:
        s.say("map_situation_settled", intent="what_do_you_do_when", where=where, n=len(states))
    else:
        s.say("map_situation", intent="what_do_you_do_when", where=where, n=len(states),
               square=_square(s, best, states))


# ---------------------------------------------------------------------- the map in words
def _hottest(s: Speaker) -> alt.Plan | None:
    return alt.to_likeliest(s.world, s.human_model())


def _square(s: Speaker, state: int, states=None) -> str:
    """The hottest square of the map (or of ``states``) and its chance ("row 2, column 5 at 99%"),
    and, when several reachable open squares there share that chance, that it is the nearest of them."""
    w = s.world
    n = alt.tied_with(w, state, states)
    key = "map_square" if n <= 1 else "map_square_tied" if states is None else "map_square_tied_in"
    return _fixed(s, key, p=sq.pct(w.pmf[state]), ties=n, **s.spoken(state))


def _hops(s: Speaker, state: int) -> int:
    """The fewest moves from the human's square to ``state`` (walls counted, risk not)."""
    return int(s.world.map.hops(s.world.human)[state])


def nothing_open_key(w) -> str:
    """The line for "no open square to head for": every square settled, or the open ones walled off."""
    return "map_nothing_reachable" if w.pmf.any() else "map_nothing_open"


def _away(s: Speaker, plan: alt.Plan) -> str:
    return (_fixed(s, "map_where_you_stand") if plan.moves == 0 else
            _fixed(s, "map_away", moves=_fixed(s, "moves_one") if plan.moves == 1
                   else _fixed(s, "moves_many", n=plan.moves)))


__all__ = ["answer", "nothing_open_key", "why"]
