"""The evacuation coach's answers to contrastive and policy questions.

``why_not`` / ``what_if`` roll the named alternative out against the recommendation in the true
building (:mod:`coachbot.sim.evacuation.alternatives`) and say expected score, steps and the
chance of a fire. ``what_do_you_do_when`` / ``when_do_you`` answer Hayes and Shah's queries about
the evacuee's policy (as the coach estimates it) with SPEAR-IP descriptions
(:mod:`coachbot.sim.evacuation.policy_questions`). ``why_didnt_you`` contrasts a named
alternative, or explains a silence. Every sentence comes from ``dialogues/evacuation.toml``.
"""

from __future__ import annotations

import re
from typing import Any

from coachbot.dialogue.intents import QUESTION_INTENTS, Intent
from coachbot.dialogue.templates import spear_templates
from coachbot.explain.describe import describe_cells
from coachbot.scenarios.answers import Speaker
from coachbot.scenarios.answers import cover_numbers as _cover_numbers
from coachbot.scenarios.answers import dnf as _dnf
from coachbot.scenarios.answers import fixed as _fixed
from coachbot.scenarios.answers import join as _join
from coachbot.scenarios.answers import over as _over
from coachbot.scenarios.answers import record as _record
from coachbot.scenarios.answers import steps as _steps
from coachbot.sim.evacuation import alternatives as alt
from coachbot.sim.evacuation import policy_questions as pq
from coachbot.scenarios import follow_ups


#: What the answers here read of a session besides :class:`~coachbot.scenarios.answers.Speaker`; each
#: session that answers through this module has them all (tests/test_answering_protocol.py).
USES = ("building", "estimate", "evacuee", "last_warning", "place", "predicates", "rng_ask", "world")


#: Intents answered here (the rest stay in EvacuationSession._on_say).
HANDLED = (*QUESTION_INTENTS, *follow_ups.FOLLOW_UP_INTENTS)


def answer(s: Speaker, intent: Intent) -> None:
    """Answer one of :data:`HANDLED` for session ``s``."""
    name, slots = intent.name, intent.slots
    if name in follow_ups.FOLLOW_UP_INTENTS:
        follow_ups.answer(s, intent)
        return
    if name == "why_didnt_you" and not _has_target(slots):
        _why_didnt(s)
        return
    if s.evacuee is None or s.finished:
        s.say("session_over", intent=name)
        return
    if s.condition == "silent" and name in ("why_not", "what_if", "why_didnt_you"):
        s.say("observing_contrast", intent=name)  # the control condition compares nothing aloud
        return
    target = _target(s, slots)
    if _no_such_exit(s, intent, target):
        return
    ANSWERS[name](s, name, slots, target)


# ---------------------------------------------------------------------- contrasts
def _has_target(slots: dict[str, str]) -> bool:
    return any(k in slots for k in ("alternative", "region", "exit", "direction", "action", "cell"))


def _target(s: Speaker, slots: dict[str, str]) -> tuple[str, Any] | None:
    b = s.building
    kind, ident = slots.get("kind"), slots.get("alternative")
    if ident is None:
        for k in ("action", "exit", "region", "direction"):
            if k in slots:
                kind, ident = k, slots[k]
                break
    if kind == "direction" and b.exit_by_id(ident) is not None:
        kind = "exit"  # "why not north?" in a building with a north exit (but "when do you go north?" is an action)
    kind = "direction" if kind == "action" else kind
    if kind == "exit" and b.exit_by_id(ident) is not None:
        return "exit", b.exit_by_id(ident)
    if kind == "region" and b.region_by_id(ident) is not None:
        return "region", b.region_by_id(ident)
    if kind == "direction" and ident in s.world.grid.mdp.action_names:
        return "direction", ident
    if "cell" in slots:  # said counted from 1, as the coach says cells
        r, c = (int(v) - 1 for v in slots["cell"].split(","))
        if b.in_bounds((r, c)) and not b.is_wall((r, c)):
            return "cell", (r, c)
    return None


def _cell_label(s: Speaker, cell) -> str:
    """A cell in words, counted from 1 like every scenario says cells (events keep it 0-based)."""
    return _fixed(s, "alt_label_cell", row=cell[0] + 1, col=cell[1] + 1)


#: "the north exit", "the east door": a direction said as an exit's name.
_EXIT_WORDS = r"(?:exit|door|doorway|entrance|way out|staircase|stairs)"


def _no_such_exit(s: Speaker, intent: Intent, target: tuple[str, Any] | None) -> bool:
    """"Why not the north exit?" where no exit is the north one: say so and name the exits, rather
    than answer for a step north."""
    if target is None or target[0] != "direction":
        return False
    m = re.search(rf"\b{target[1]}(?:ern)?\s+{_EXIT_WORDS}\b", intent.text.lower())
    if m is None:
        return False
    _record(s, intent.name, intent.slots, unknown=m.group(0))
    s.say("no_such_exit", intent=intent.name, name=m.group(0), exits=_join(s, [e.phrase for e in s.building.exits]))
    return True


def _contrast(s: Speaker, name: str, slots: dict[str, str], target: tuple[str, Any] | None) -> None:
    if target is None:
        s.say("alt_unknown", intent=name, known=_known(s))
        return
    kind, what = target
    w, here = s.world, s.evacuee.position
    if kind == "exit":
        phases, label = alt.via_exit(w, what), _fixed(s, "alt_label_exit", exit=what.phrase)
    elif kind == "region":
        phases, label = alt.via_cells(w, what.cells), _fixed(s, "alt_label_region", region=what.phrase)
    elif kind == "cell":
        phases, label = alt.via_cells(w, [what]), _cell_label(s, what)
    else:
        phases, label = alt.via_direction(w, what), _fixed(s, "alt_label_direction", direction=what)
    rng = s.rng_ask  # its own stream: asking never changes the episode
    other = alt.simulate(w, phases, here, rng)
    rec = alt.simulate(w, alt.recommendation(w), here, rng)
    clear, numbers = _clear_of_fire(s, what, other) if kind == "region" else ("", {})
    theirs = alt.simulate(w, [alt.Phase(w.policy(s.estimate))], here, rng)  # where they are going now
    _record(s, name, slots, target=[kind, _target_id(kind, what)], alternative=_stats(other),
            recommendation=_stats(rec), theirs=_stats(theirs), **numbers)
    route = _route(s, "route_alt", other, label=label)
    mine = _route(s, "route_rec", rec)
    if abs(theirs.expected_return - rec.expected_return) > 0.5 and name != "what_if":
        mine = f"{mine} {_route(s, 'route_theirs', theirs)}"  # compare with the route they are really on
    fields = dict(route=f"{route} {clear}" if clear else route, mine=mine)
    if name == "what_if":
        key = "what_if"
    else:
        key = "why_not_same" if other.expected_return >= rec.expected_return - 0.5 else "why_not_worse"
    s.say(key, intent=name, **fields)


def _clear_of_fire(s: Speaker, region, r: alt.RouteStats) -> tuple[str, dict[str, Any]]:
    """"The fire in the lobby is only at (9, 12-13) (row, column), and that route keeps clear of it":
    a route through a region the coach may have warned about, that does not burn there, says where
    in it the fire is, so the answer does not seem to contradict the warning."""
    w = s.world
    burning = [c for c in region.cells if w.is_fire(c)]
    if not burning or len(burning) == len(region.cells) or r.p_fire >= 1.0:
        return "", {}
    cells = describe_cells([w.grid.state_of(c) for c in burning], w.grid.cells + 1,  # spoken from 1
                           templates=spear_templates())
    key = "alt_clear_of_fire" if r.p_fire == 0 else "alt_clear_of_fire_mostly"
    text = _fixed(s, key, region=region.phrase, cells=cells, clear=f"{1.0 - r.p_fire:.0%}")
    return text, {"region_fire": [list(c) for c in burning]}


def _route(s: Speaker, key: str, r: alt.RouteStats, **fields: Any) -> str:
    exit_ = s.building.exit_by_id(r.exit_id) if r.exit_id else None
    risky = r.samples > 1
    if risky:
        end = ""
    elif r.fire_cell is not None:
        end = _fixed(s, "alt_end_fire", place=s.place(r.fire_cell))
    elif exit_ is not None:
        end = _fixed(s, "alt_end_exit", exit=exit_.phrase)
    else:
        end = _fixed(s, "alt_end_none")
    return _fixed(s, key + ("_risk" if risky else ""), score=f"{round(r.expected_return, 1):g}",
                  steps=_steps(s, round(r.steps, 1)), fire=f"{r.p_fire:.0%}", samples=r.samples, end=end,
                  exit=exit_.phrase if exit_ else _fixed(s, "no_exit"), **fields)


def _why_didnt(s: Speaker) -> None:
    warning = s.last_warning
    if warning is not None and warning.update is not None:
        s.say("why_didnt_warned", intent="why_didnt_you", dnf=warning.update.dnf)
        return
    s.why(intent="why_didnt_you")


# ---------------------------------------------------------------------- policy queries
def _policy(s: Speaker):
    """The evacuee's policy as the coach estimates it, and the believed fires' states (no choice there)."""
    w = s.world
    fires = {w.grid.state_of(c) for c in s.estimate.fires}
    return w.policy(s.estimate), fires


def _when_do_you(s: Speaker, name: str, slots: dict[str, str], target: tuple[str, Any] | None) -> None:
    w = s.world
    policy, fires = _policy(s)
    if target is None:
        s.say("when_do_you_what", intent=name, exit=s.building.exits[0].phrase)
        return
    kind, what = target
    if kind == "direction":
        yes, no = pq.states_taking(w, policy, what, fires)
        fields: dict[str, Any] = dict(action=what)
        prefix = "when_do_you_action"
    else:
        cells = [what.cell] if kind == "exit" else (what.cells if kind == "region" else [what])
        yes, no = pq.states_routing(w, policy, cells, fires)
        place = what.phrase if kind != "cell" else _cell_label(s, what)
        fields = dict(place=place)
        prefix = "when_do_you_exit" if kind == "exit" else "when_do_you_route"
    if not yes:
        s.say(prefix + "_never", intent=name, **fields)
        return
    if not no:
        s.say(prefix + "_always", intent=name, **fields)
        return
    # Hayes and Shah describe the smaller side: "everywhere except X" when most states qualify.
    except_ = len(yes) > len(no)
    described, rest = (no, yes) if except_ else (yes, no)
    update = pq.describe_states(w, s.predicates, described, rest, templates=s.templates)
    _record(s, name, slots, target=[kind, _target_id(kind, what)], complement=except_,
            **_cover_numbers(update, described, rest))
    over = _over(s, update, rest, "desc_over_except" if except_ else "desc_over")
    s.say(prefix + ("_except" if except_ else ""), intent=name, dnf=_dnf(s, update), n=len(yes),
           m=len(yes) + len(no), over=over, **fields)


def _what_do_you_do(s: Speaker, name: str, slots: dict[str, str], target: tuple[str, Any] | None) -> None:
    w = s.world
    policy, fires = _policy(s)
    if target is None or target[0] == "direction":
        s.say("wdydw_what", intent=name, region=_first_region(s))
        return
    kind, what = target
    if kind == "exit":
        s.say("wdydw_exit", intent=name, exit=what.phrase)
        return
    cells = what.cells if kind == "region" else [what]
    place = what.phrase if kind == "region" else _cell_label(s, what)
    by_action = pq.actions_in(w, policy, cells, fires)
    if not by_action:
        s.say("wdydw_none", intent=name, place=place)
        return
    actions = list(by_action)
    if len(actions) == 1:
        s.say("wdydw_one", intent=name, place=place, action=actions[0])
        return
    top = by_action[actions[0]]
    rest = [x for a in actions[1:] for x in by_action[a]]
    update = pq.describe_states(w, s.predicates, top, rest, templates=s.templates)
    _record(s, name, slots, target=[kind, _target_id(kind, what)],
            actions={a: len(st) for a, st in by_action.items()}, **_cover_numbers(update, top, rest))
    others = _join(s, [_fixed(s, "action_count", action=a, n=len(by_action[a])) for a in actions[1:]])
    key = "wdydw_mostly" if update.dnf == place else "wdydw"  # the cover is the place itself: don't say it twice
    s.say(key, intent=name, place=place, action=actions[0], dnf=_dnf(s, update), n=len(top),
           m=len(top) + len(rest), others=others, over=_over(s, update, rest))


# ---------------------------------------------------------------------- the record behind an answer
def _target_id(kind: str, what: Any) -> str:
    if kind in ("exit", "region"):
        return what.id
    return f"{what[0]},{what[1]}" if kind == "cell" else str(what)


def _stats(r: alt.RouteStats) -> dict[str, Any]:
    return {"expected_return": round(r.expected_return, 3), "steps": round(r.steps, 3), "p_fire": r.p_fire,
            "p_exit": r.p_exit, "exit": r.exit_id, "fire_cell": list(r.fire_cell) if r.fire_cell else None,
            "samples": r.samples}


# ---------------------------------------------------------------------- phrasing helpers
def _known(s: Speaker) -> str:
    b = s.building
    names = [e.phrase for e in b.exits] + [r.phrase for r in b.regions]
    return _join(s, names[:8])


def _first_region(s: Speaker) -> str:
    return s.building.regions[0].phrase if s.building.regions else _fixed(s, "unnamed_place")


def suggestions(s: Speaker) -> str:
    """What can be asked, with this building's own names in the examples."""
    b = s.building
    return _fixed(s, "evacuation_suggestions", exit=b.exits[0].phrase, region=_first_region(s))


#: The answer to each question intent: ``answer(s, name, slots, target)``.
ANSWERS = {"why_not": _contrast, "what_if": _contrast, "why_didnt_you": _contrast,
           "what_do_you_do_when": _what_do_you_do, "when_do_you": _when_do_you}
