"""How the tabletop coach words PARSEC's questions, constraints and the runs' outcomes.

Pure functions from domain objects to a template key and its fields; the session renders them.
Phrases used inside other lines (``constraint_*``, ``when_pouring``) take their first variant,
so they spend no randomness.
"""

from __future__ import annotations

from typing import Any

from coachbot.dialogue.templates import Templates
from coachbot.parsec.tree import Node
from coachbot.parsec.vocabulary import Constraint
from coachbot.sim.tabletop.domain import TabletopDomain
from coachbot.sim.tabletop.skills import Outcome


def fixed(templates: Templates, key: str, **fields: Any) -> str:
    """The first variant of ``key`` filled in (for phrases inside other lines)."""
    return templates.fixed(key, **fields)


def thing(domain: TabletopDomain, name: str) -> str:
    """How the coach names a value: "the cup", "you", "a distance"."""
    return domain.vocabulary.value(name).phrase


def joined(parts: list[str]) -> str:
    """``a``, ``a and b``, ``a, b and c``."""
    return parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " and " + parts[-1]


def action(templates: Templates, domain: TabletopDomain, c: Constraint) -> str:
    """The constraint as something the robot does: "keep the cup above the bowl while I pour"."""
    fields: dict[str, Any] = {f"a{i}": thing(domain, a) for i, a in enumerate(c.args)}
    fields["when"] = fixed(templates, "when_pouring") if domain.skill.constrain_while == "pouring" else ""
    fields["signature"] = c.signature
    numbers = [(i, n) for i, n in enumerate(c.args) if c.number(i) is not None]
    if numbers:
        i = numbers[0][0]
        fields["n"] = f"{round(c.number(i), 1):g} {domain.vocabulary.type(domain.vocabulary.value(c.args[i]).type).unit}"
        key = f"constraint_{c.function}_n"
        if key in templates.variants:
            return fixed(templates, key, **fields)
    key = f"constraint_{c.function}"
    return fixed(templates, key if key in templates.variants else "constraint_generic", **fields)


def question(templates: Templates, domain: TabletopDomain, node: Node, again: bool = False) -> tuple[str, dict]:
    """The template key and fields of the yes/no question about ``node``."""
    if node.kind == "type":
        return "ask_type", {"phrase": domain.vocabulary.type(node.type).phrase}
    if node.kind == "params":
        return "ask_values", {"phrase": joined([thing(domain, v) for v in node.values])}
    return ("ask_again" if again else "ask_constraint"), {"action": action(templates, domain, node.constraint)}


def value_question(domain: TabletopDomain, c: Constraint, position: int) -> tuple[str, dict]:
    """The template key and fields asking for lifted argument ``position`` of ``c``."""
    fields: dict[str, Any] = {f"a{i}": thing(domain, a) for i, a in enumerate(c.args)}
    ptype = domain.vocabulary.type(domain.vocabulary.value(c.args[position]).type)
    fields.update(type=ptype.name, unit=ptype.unit)
    key = {"min_distance": "value_min_distance", "max_tilt": "value_max_tilt"}.get(c.function, "value_generic")
    return key, fields


def outcome_line(domain: TabletopDomain, outcome: Outcome) -> tuple[str, dict]:
    """The template key and fields describing how a run went."""
    f = outcome.failure
    if f is None:
        return "run_ok", {}
    n = dict(f.numbers)
    fields: dict[str, Any] = {"step": f.step + 1}
    if f.kind == "spilled":
        fields.update(tilt=f"{n['tilt']:g}", spill_angle=f"{n['spill_angle']:g}")
    elif f.kind == "missed":
        onto = n.get("onto", "table")
        fields.update(onto=thing(domain, onto) if onto in domain.world.things else onto,
                      target=thing(domain, domain.skill.pour_into), distance=f"{n['distance']:.0f}")
    elif f.kind == "too_close":
        fields.update(distance=f"{n['distance']:.0f}")
    return f"failed_{f.kind}", fields
