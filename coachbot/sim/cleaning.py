"""Tabletop cleaning (thesis 3.2.6.3 task 5, and 3.2.9): the domain format, its world and predicates.

A robot clears trash from a table and believes every object on it is trash; some are not (the
energy drink, a mug, full cereal boxes). The coach watches and, as the robot is about to throw one
of them away, tells it: "There's a bad reward when the energy drink is in the trash" (the thesis's
wording), or naturally "Don't throw away the energy drink." The format is documented at the top of
``domains/cleaning/energy_drink.toml``.

The MDP is a chain over object-location pairs. The robot takes the objects in the order they are
listed; for object i there are three states: reaching for it, it left on the table, it in the
trash. Reaching, the robot chooses "throw away" or "leave"; from either outcome it moves on to the
next object, and after the last it is done. Entering "i in the trash" pays i's value (the trash
reward for trash, its own, lower, value otherwise). Each predicate is about the objects' places:
"the energy drink is in the trash" holds in that one state, "the cereals are in the trash" in
the in-the-trash states of every cereal, and so on for colours and colour-and-type composites.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coachbot.explain.phrasing import Phrasebook, phrase
from coachbot.explain.predicates import Predicate, PredicateSet, from_columns
from coachbot.planning import TabularMDP
from coachbot.errors import DomainError, read_text
from coachbot.sim.domain_file import DomainFile, Section, SpearTask, parse_coach, parse_dynamics, parse_scenario
from coachbot.sim.reward_belief import BeliefWorld, Told

SCENARIO_ID = "cleaning"
ACTIONS = ("throw away", "leave")
#: The three states of each object, in index order: 3 i + offset.
REACH, TABLE, TRASH = 0, 1, 2
PHASES = ("reaching", "table", "trash")
MAX_OBJECTS = 30


@dataclass(frozen=True)
class TableObject:
    """An object on the table: how it is said, its kind and colour, whether it is trash, its value."""

    id: str
    phrase: str
    type: str
    colour: str
    trash: bool
    value: float
    at: tuple[float, float]
    in_trash: bool = False


@dataclass(frozen=True, eq=False)
class CleaningDomain(SpearTask):
    """A validated cleaning domain file (see :func:`parse_cleaning`). The robot takes an object it is told
    is good to throw away to be worth the trash reward (``told_good``)."""

    objects: tuple[TableObject, ...]
    types: dict[str, str]  # type -> plural noun ("cereals")
    trash_reward: float
    step_reward: float
    trash_at: tuple[float, float]

    @property
    def n_states(self) -> int:
        return 3 * len(self.objects) + 1

    @property
    def done(self) -> int:
        return 3 * len(self.objects)

    @property
    def start(self) -> int:
        """Reaching for the first object not already in the trash (done if there is none)."""
        first = next((i for i, o in enumerate(self.objects) if not o.in_trash), None)
        return self.done if first is None else state_of(first, REACH)


def state_of(i: int, phase: int) -> int:
    return 3 * i + phase


def pair_of(state: int, n_objects: int) -> tuple[int, int]:
    """The object-location pair of a state: (object, 0 reaching | 1 on the table | 2 in the trash); done is (n, 0)."""
    return (n_objects, 0) if state >= 3 * n_objects else divmod(int(state), 3)


def parse_cleaning(text: str, path: str = "<string>") -> CleaningDomain:
    """Parse and validate a cleaning domain file; raise :class:`~coachbot.errors.DomainError` on any problem."""
    doc = DomainFile(text, path)
    doc.top({"scenario", "table", "types", "object", "rewards", "dynamics", "coach", "agent"})
    text_fields = parse_scenario(doc, SCENARIO_ID)
    rw = doc.section("rewards", {"trash", "keep", "step"})
    trash_reward = rw.number("trash", 10.0, low=0.0, low_open=True)
    keep = rw.number("keep", -50.0, high=0.0, high_open=True)
    step = rw.number("step", 0.0, high=0.0)
    table = doc.section("table", {"trash_at"}, required=False)
    trash_at = _xy(table, "trash_at", (1.0, 0.0))
    types = {}
    for key, _tab in doc.tables("types").items():
        sec = doc.section(f"types.{key}", {"plural"})
        types[key] = sec.string("plural")
    raw = doc.data.get("object")
    if not isinstance(raw, list) or not raw:
        doc.fail("object", "expected one or more [[object]] tables, one per object on the table")
    if len(raw) > MAX_OBJECTS:
        doc.fail("object", f"at most {MAX_OBJECTS} objects, got {len(raw)}")
    objects: list[TableObject] = []
    for i, item in enumerate(raw):
        sec = _object_section(doc, i, item)
        kind = sec.string("type")
        if kind not in types:
            sec.fail("type", f"type {kind!r} has no [types.{kind}] table (defined: {sorted(types)})")
        is_trash = sec.boolean("trash", True)
        value = sec.number("value", trash_reward if is_trash else keep)
        if is_trash and value <= 0 or not is_trash and value >= 0:
            sec.fail("value", f"value must be > 0 for trash and < 0 otherwise, got {value!r}")
        already = sec.boolean("in_trash", False)
        if already and objects and not objects[-1].in_trash:
            sec.fail("in_trash", "objects already in the trash must come first (the robot starts after them)")
        objects.append(TableObject(sec.string("id"), sec.string("phrase"), kind, sec.string("colour"), is_trash, value,
                                   _xy(sec, "at", (0.1 + 0.8 * i / max(1, len(raw) - 1), 0.5)), already))
    ids = [o.id for o in objects]
    if len(set(ids)) != len(ids):
        doc.fail("object", f"two objects share the id {sorted(i for i in ids if ids.count(i) > 1)[0]!r}")
    ag = doc.section("agent", {"told_bad"}, required=False)
    return CleaningDomain(**text_fields, dynamics=parse_dynamics(doc, max_steps=3 * len(objects) + 1, slip=False),
                          coach=parse_coach(doc, default_updates=("negative",)),
                          told_bad=Told(ag.number("told_bad", keep, high=0.0, high_open=True)),
                          told_good=Told(trash_reward), objects=tuple(objects), types=types, trash_reward=trash_reward,
                          step_reward=step, trash_at=trash_at)


class _ObjectSection(Section):
    """The i-th ``[[object]]`` table: errors point at its header line and say which object."""

    def __init__(self, doc: DomainFile, index: int, table: dict, line: int | None):
        self.index, self.header_line = index, line
        if not isinstance(table, dict):
            raise DomainError(doc.path, f"object {index + 1} must be a table", line=line, key="object")
        super().__init__(doc, "object", table, {"id", "phrase", "type", "colour", "trash", "value", "at", "in_trash"})

    def fail(self, key: str, message: str):
        raise DomainError(self.doc.path, f"object {self.index + 1}: {message}", line=self.header_line,
                          key=f"object.{key}")


def _object_section(doc: DomainFile, i: int, item) -> _ObjectSection:
    headers = [n for n, line in enumerate(doc.text.splitlines(), 1) if line.strip().startswith("[[object]]")]
    return _ObjectSection(doc, i, item, headers[i] if i < len(headers) else None)


def _xy(sec, key: str, default: tuple[float, float]) -> tuple[float, float]:
    v = sec.table.get(key, list(default))
    if (not isinstance(v, list) or len(v) != 2
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)):
        sec.fail(key, f"{key} must be [x, y], two numbers (metres on the table), got {v!r}")
    return float(v[0]), float(v[1])


def load_cleaning(path) -> CleaningDomain:
    from pathlib import Path

    p = Path(path)
    return parse_cleaning(read_text(p), str(p))


class CleaningWorld(BeliefWorld):
    """The chain of object-location pairs as a SPEAR world; the robot's prior: every object is trash."""

    def __init__(self, domain: CleaningDomain):
        self.domain = domain
        n, s = len(domain.objects), domain.n_states
        true_enter, prior_enter = np.zeros(s), np.zeros(s)
        for i, obj in enumerate(domain.objects):
            true_enter[state_of(i, TRASH)] = obj.value
            prior_enter[state_of(i, TRASH)] = domain.trash_reward
        terminal = np.zeros(s, dtype=bool)
        terminal[domain.done] = True
        # Successors: reaching i -> (trash i, table i); either -> reaching i + 1 (or done).
        nxt = np.empty((2, s), dtype=np.int64)
        for i in range(n):
            after = state_of(i + 1, REACH) if i + 1 < n else domain.done
            nxt[:, state_of(i, REACH)] = (state_of(i, TRASH), state_of(i, TABLE))
            nxt[:, state_of(i, TABLE)] = after
            nxt[:, state_of(i, TRASH)] = after
        nxt[:, domain.done] = domain.done
        self._next = nxt
        self._decides = np.zeros(s, dtype=bool)
        self._decides[[state_of(i, REACH) for i in range(n)]] = True
        super().__init__(true_enter, terminal, prior_enter, terminal,
                         told_bad=domain.told_bad, told_good=domain.told_good)

    def _mdp(self, enter: np.ndarray, terminal: np.ndarray) -> TabularMDP:
        s = self.domain.n_states
        ns = self._next[:, :, None]
        rewards = enter[ns] + np.where(self._decides, self.domain.step_reward, 0.0)[None, :, None]
        rewards[:, terminal, :] = 0.0
        return TabularMDP(ns.copy(), np.ones((2, s, 1)), rewards, terminal.copy(), self.domain.dynamics.gamma, ACTIONS)

    def pair(self, state: int) -> tuple[int, int]:
        return pair_of(state, len(self.domain.objects))


@dataclass(frozen=True)
class Things:
    """How a predicate is said as the objects it is about: "the energy drink" (singular), "the cereals"."""

    phrase: str
    plural: bool


def cleaning_predicates(domain: CleaningDomain, templates: Phrasebook) -> tuple[PredicateSet, tuple[Things, ...]]:
    """"<object> is in the trash" for each object, each type and colour, and colour-and-type composites.

    A group whose in-the-trash states equal an earlier predicate's is left out (the earlier, an
    object's own name, is kept). Phrases come from ``dialogues/cleaning.toml``; costs are their
    lengths. Returns the predicates and, per column, how to say its objects in natural text.

    Example:
        >>> from coachbot.dialogue.templates import load_templates
        >>> from coachbot.paths import domains_dir
        >>> d = load_cleaning(domains_dir() / "cleaning" / "cereals.toml")
        >>> ps, things = cleaning_predicates(d, load_templates("cleaning"))
        >>> ps.predicates[ps.index("type:cereal")].phrase, things[ps.index("type:cereal")].phrase
        ('the cereals are in the trash', 'the cereals')
    """
    groups: list[tuple[str, Things, tuple[int, ...], str]] = []
    for i, obj in enumerate(domain.objects):
        groups.append((f"object:{obj.id}", Things(obj.phrase, False), (i,), "object"))
    for kind, plural in domain.types.items():
        members = tuple(i for i, o in enumerate(domain.objects) if o.type == kind)
        said = Things(phrase("cleaning_type", templates, plural=plural), True)
        groups.append((f"type:{kind}", said, members, "type"))
    colours = list(dict.fromkeys(o.colour for o in domain.objects))
    for colour in colours:
        members = tuple(i for i, o in enumerate(domain.objects) if o.colour == colour)
        groups.append((f"colour:{colour}", Things(phrase("cleaning_colour", templates, colour=colour), True), members,
                       "colour"))
    for colour in colours:
        for kind, plural in domain.types.items():
            members = tuple(i for i, o in enumerate(domain.objects) if o.colour == colour and o.type == kind)
            groups.append((f"and(colour:{colour},type:{kind})",
                           Things(phrase("cleaning_colour_type", templates, colour=colour, plural=plural), True),
                           members, "composite"))
    preds, cols, things, seen = [], [], [], set()
    for pid, said, members, kind in groups:
        if not members or members in seen:
            continue
        seen.add(members)
        verb = phrase("cleaning_are" if said.plural else "cleaning_is", templates)
        preds.append(Predicate(pid, phrase("cleaning_in_trash", templates, things=said.phrase, verb=verb), kind=kind,
                               parts=tuple(pid[4:-1].split(",")) if kind == "composite" else ()))
        cols.append(np.array([state_of(i, TRASH) for i in members], dtype=np.int64))
        things.append(said)
    return from_columns(preds, cols, domain.n_states), tuple(things)
