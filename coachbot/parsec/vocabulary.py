"""PARSEC's domain knowledge: constraint functions C, parameter types S, values P, dictionary D.

A *lifted* type (``distance``, ``angle``) has one value named like the type; it stands for a number
the user gives at the end, when a constraint using it has been chosen (thesis 4.3.2). The
dictionary D = S ∪ P gives every type and value an entry with exact-match words E_i and
similarity words N_i (4.3.3); entries are keyed ``type:<name>`` and ``value:<name>``.

Example:
    >>> cup = Value("cup", "objects", "the cup", Entry(("cup", "mug"), ("cup",)))
    >>> Constraint("upright", ("cup",)).signature
    'upright(cup)'
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

_CALL = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*\(\s*(.*?)\s*\)\s*$")


@dataclass(frozen=True)
class Entry:
    """A dictionary entry d_i: exact-match words E_i and WordNet-similarity words N_i (lower case)."""

    exact: tuple[str, ...] = ()
    similar: tuple[str, ...] = ()


@dataclass(frozen=True)
class ParamType:
    """A parameter type s in S, e.g. ``objects`` or the lifted ``distance`` (unit ``cm``).

    Attributes:
        minimum, maximum: The accepted range of a lifted value, in ``unit``.
    """

    name: str
    phrase: str
    entry: Entry
    lifted: bool = False
    unit: str | None = None
    minimum: float | None = None
    maximum: float | None = None


@dataclass(frozen=True)
class Value:
    """A parameter value in P (``cup``), or the lifted placeholder of a lifted type (``distance``)."""

    name: str
    type: str
    phrase: str
    entry: Entry
    lifted: bool = False


@dataclass(frozen=True)
class Function:
    """A constraint function signature in C, e.g. ``min_distance(objects, humans, distance)``.

    Attributes:
        entry: Words that name the relation itself ("upright", "level"; "above", "over"). The
            thesis's dictionary is S ∪ P only; these words add to the score of the function's
            leaves (see :func:`~coachbot.parsec.scoring.score_tree`), and an empty entry is the
            thesis exactly.
    """

    name: str
    args: tuple[str, ...]
    entry: Entry = field(default_factory=Entry)


@dataclass(frozen=True)
class Constraint:
    """A parameterised constraint: a tree leaf, with numbers for its lifted arguments once grounded.

    Attributes:
        function: The function name.
        args: Value names in call order (lifted arguments are the placeholder, e.g. ``distance``).
        numbers: The grounded number of each lifted argument, by argument position.
    """

    function: str
    args: tuple[str, ...]
    numbers: tuple[tuple[int, float], ...] = field(default=())

    @property
    def signature(self) -> str:
        """The leaf's name, e.g. ``min_distance(cup, user, distance)``."""
        return f"{self.function}({', '.join(self.args)})"

    def number(self, position: int) -> float | None:
        return dict(self.numbers).get(position)

    def grounded(self, position: int, number: float) -> "Constraint":
        numbers = dict(self.numbers)
        numbers[position] = float(number)
        return Constraint(self.function, self.args, tuple(sorted(numbers.items())))

    def describe(self, units: dict[str, str] | None = None) -> str:
        """The constraint with its numbers, e.g. ``min_distance(cup, user, 40 cm)``."""
        parts = []
        for i, a in enumerate(self.args):
            n = self.number(i)
            parts.append(a if n is None else f"{n:g} {(units or {}).get(a, '')}".strip())
        return f"{self.function}({', '.join(parts)})"


def parse_call(text: str) -> tuple[str, tuple[str, ...]]:
    """Split ``"above(cup, receptacle)"`` into ``("above", ("cup", "receptacle"))``.

    Raises:
        ValueError: ``text`` is not ``name(arg, ...)``.
    """
    m = _CALL.match(text)
    if not m:
        raise ValueError(f"expected a call like name(arg, ...), got {text!r}")
    args = tuple(a.strip() for a in m.group(2).split(",")) if m.group(2).strip() else ()
    if any(not a for a in args):
        raise ValueError(f"empty argument in {text!r}")
    return m.group(1), args


@dataclass(frozen=True)
class Vocabulary:
    """C, S and P of Algorithm 6, in domain-file order (which is the tree's unshuffled order)."""

    functions: tuple[Function, ...]
    types: tuple[ParamType, ...]
    values: tuple[Value, ...]

    def type(self, name: str) -> ParamType:
        return next(t for t in self.types if t.name == name)

    def value(self, name: str) -> Value:
        return next(v for v in self.values if v.name == name)

    def function(self, name: str) -> Function | None:
        return next((f for f in self.functions if f.name == name), None)

    def values_of(self, type_name: str) -> tuple[Value, ...]:
        return tuple(v for v in self.values if v.type == type_name)

    def entries(self) -> dict[str, Entry]:
        """The dictionary D = S ∪ P, keyed ``type:<name>`` and ``value:<name>``."""
        out = {f"type:{t.name}": t.entry for t in self.types}
        out.update({f"value:{v.name}": v.entry for v in self.values})
        return out

    def function_entries(self) -> dict[str, Entry]:
        """The functions' own words, keyed ``function:<name>`` (only functions that have words)."""
        return {f"function:{f.name}": f.entry for f in self.functions if f.entry.exact or f.entry.similar}

    def units(self) -> dict[str, str]:
        """Unit of each lifted value (``{"distance": "cm"}``)."""
        return {v.name: self.type(v.type).unit or "" for v in self.values if v.lifted}

    def constraint(self, text: str) -> Constraint:
        """Parse ``"above(cup, receptacle)"`` against this vocabulary.

        Raises:
            ValueError: Unknown function or value, wrong number or types of arguments.
        """
        name, args = parse_call(text)
        fn = self.function(name)
        if fn is None:
            raise ValueError(f"unknown constraint function {name!r}; known: {', '.join(f.name for f in self.functions)}")
        if len(args) != len(fn.args):
            raise ValueError(f"{name} takes {len(fn.args)} arguments ({', '.join(fn.args)}), got {len(args)}")
        names = {v.name for v in self.values}
        for a, t in zip(args, fn.args):
            if a not in names:
                raise ValueError(f"unknown value {a!r} in {text!r}")
            if self.value(a).type != t:
                raise ValueError(f"{a!r} is of type {self.value(a).type!r}, but {name} expects {t!r} there")
        return Constraint(name, args)
