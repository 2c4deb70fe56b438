"""Reading the SPEAR study domain files (navigation, fire-rescue, cleaning): typed, validated tables.

Every problem raises :class:`~coachbot.errors.DomainError` naming the file, the 1-based line and the
dotted key, and showing the bad value; unknown keys are errors (with a "did you mean" hint) so typos
fail loudly. The ``[scenario]``, ``[dynamics]`` and ``[coach]`` tables the three formats share are
parsed here too.

Example:
    >>> doc = DomainFile('[coach]\\nthreshold = -20\\n', "x.toml")
    >>> doc.section("coach", {"threshold"}).number("threshold")
    -20.0
"""

from __future__ import annotations

import difflib
import math
import re
import tomllib
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from coachbot.errors import DomainError
from coachbot.limits import MAX_MAP_SIDE, MAX_STEPS
from coachbot.sim.domain_text import DomainText, key_line, key_lines

if TYPE_CHECKING:  # pragma: no cover
    from coachbot.sim.reward_belief import Told

#: The update signs a coach may try, by name.
UPDATE_SIGNS = {"negative": -1, "positive": 1}


class DomainFile:
    """One parsed TOML domain file, with the line of every key for error messages."""

    def __init__(self, text: str, path: str):
        self.text, self.path = text, str(path)
        try:
            self.data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            # Python 3.11's error has no lineno attribute; its message ends "(at line N, column M)".
            found = re.search(r"at line (\d+)", str(exc))
            line = getattr(exc, "lineno", None) or (int(found.group(1)) if found else None)
            raise DomainError(self.path, f"not valid TOML: {exc}", line=line) from exc
        self.lines = key_lines(text)

    def line(self, key: str) -> int | None:
        """The line of dotted ``key``, or of its nearest enclosing table."""
        return key_line(self.lines, key)

    def fail(self, key: str | None, message: str):
        raise DomainError(self.path, message, line=self.line(key) if key else None, key=key)

    def top(self, allowed: set[str]) -> None:
        """Reject unknown top-level tables."""
        for name in self.data:
            if name not in allowed:
                self.fail(name, f"unknown table [{name}]{_hint(name, allowed)}; expected some of {sorted(allowed)}")

    def section(self, name: str, allowed: set[str], *, required: bool = True) -> "Section":
        """The table ``[name]`` (dotted for nested tables), with its keys checked against ``allowed``."""
        table: Any = self.data
        for part in name.split("."):
            table = table.get(part) if isinstance(table, dict) else None
            if table is None:
                break
        if table is None:
            if required:
                self.fail(name, f"missing table [{name}]")
            table = {}
        if not isinstance(table, dict):
            self.fail(name, f"{name} must be a table ([{name}]), got {table!r}")
        return Section(self, name, table, allowed)

    def tables(self, name: str, *, required: bool = True) -> dict[str, dict]:
        """The sub-tables of ``[name]`` (``[name.x]``, ``[name.y]``) by their key."""
        table = self.data.get(name)
        if table is None:
            if required:
                self.fail(name, f"missing tables [{name}.<key>]")
            return {}
        if not isinstance(table, dict) or not all(isinstance(v, dict) for v in table.values()):
            self.fail(name, f"[{name}] must hold tables [{name}.<key>], got {table!r}")
        return table


class Section:
    """Typed access to one table; every error names the file, line and key."""

    def __init__(self, doc: DomainFile, name: str, table: dict, allowed: set[str]):
        self.doc, self.name, self.table = doc, name, table
        for key in table:
            if key not in allowed:
                self.fail(key, f"unknown key {key!r} in [{name}]{_hint(key, allowed)}; "
                          f"expected some of {sorted(allowed)}")

    def key(self, key: str) -> str:
        return f"{self.name}.{key}"

    def fail(self, key: str, message: str):
        self.doc.fail(self.key(key), message)

    def has(self, key: str) -> bool:
        return key in self.table

    def value(self, key: str, default: Any = None) -> Any:
        if key not in self.table:
            if default is None:
                self.fail(key, f"missing key {key!r} in [{self.name}]")
            return default
        return self.table[key]

    def number(self, key: str, default: float | None = None, *, low: float | None = None, high: float | None = None,
               low_open: bool = False, high_open: bool = False) -> float:
        v = self.value(key, default)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            self.fail(key, f"{self.key(key)} must be a finite number, got {v!r}")
        bad_low = low is not None and (v <= low if low_open else v < low)
        bad_high = high is not None and (v >= high if high_open else v > high)
        if bad_low or bad_high:
            lo = "(-inf" if low is None else ("(" if low_open else "[") + f"{low:g}"
            hi = "inf)" if high is None else f"{high:g}" + (")" if high_open else "]")
            self.fail(key, f"{self.key(key)} must be in {lo}, {hi}, got {v!r}")
        return float(v)

    def integer(self, key: str, default: int | None = None, *, low: int = 0, high: int | None = None) -> int:
        v = self.value(key, default)
        if isinstance(v, bool) or not isinstance(v, int) or v < low or (high is not None and v > high):
            top = "" if high is None else f" and <= {high}"
            self.fail(key, f"{self.key(key)} must be an integer >= {low}{top}, got {v!r}")
        return int(v)

    def string(self, key: str, default: str | None = None, *, choices: tuple[str, ...] | None = None) -> str:
        v = self.value(key, default)
        if not isinstance(v, str) or not v.strip():
            self.fail(key, f"{self.key(key)} must be a non-empty string, got {v!r}")
        if choices is not None and v not in choices:
            self.fail(key, f"{self.key(key)} must be one of {list(choices)}, got {v!r}")
        return v

    def boolean(self, key: str, default: bool) -> bool:
        v = self.table.get(key, default)
        if not isinstance(v, bool):
            self.fail(key, f"{self.key(key)} must be true or false, got {v!r}")
        return v

    def strings(self, key: str, default: tuple[str, ...] = ()) -> tuple[str, ...]:
        v = self.table.get(key, list(default))
        if not isinstance(v, list) or not all(isinstance(x, str) and x.strip() for x in v):
            self.fail(key, f"{self.key(key)} must be a list of non-empty strings, got {v!r}")
        return tuple(v)

    def rows(self, key: str) -> tuple[str, ...]:
        """A character map: a multi-line string (blank first/last lines dropped) of equal-length rows."""
        v = self.value(key)
        if not isinstance(v, str):
            self.fail(key, f"{self.key(key)} must be a multi-line string of map rows, got {v!r}")
        rows = [r for r in v.replace("\r\n", "\n").split("\n")]
        skipped = 0
        while rows and not rows[0].strip():
            rows.pop(0)
            skipped += 1
        while rows and not rows[-1].strip():
            rows.pop()
        if not rows:
            self.fail(key, f"{self.key(key)} is empty; expected rows of map characters")
        self._row_offset = {**getattr(self, "_row_offset", {}), key: skipped}
        widths = sorted({len(r) for r in rows})
        if len(rows) > MAX_MAP_SIDE or widths[-1] > MAX_MAP_SIDE:  # coachbot.limits
            self.fail(key, f"{self.key(key)} is {len(rows)} rows of up to {widths[-1]} characters; maps are at "
                           f"most {MAX_MAP_SIDE}x{MAX_MAP_SIDE}")
        if len(widths) != 1:
            self.fail(key, f"{self.key(key)}: every row must have the same length, got lengths {widths}")
        return tuple(rows)

    def row_line(self, key: str, row: int) -> int | None:
        """The file line of map row ``row`` of the multi-line string ``key`` (read with :meth:`rows`)."""
        base = self.doc.line(self.key(key))
        if base is None:
            return None
        raw = self.doc.text.splitlines()[base - 1]
        opens_alone = re.search(r'=\s*("""|\'\'\')\s*$', raw) is not None  # TOML drops that first newline
        return base + int(opens_alone) + getattr(self, "_row_offset", {}).get(key, 0) + row

    def fail_row(self, key: str, row: int, message: str):
        """Fail pointing at map row ``row`` of ``key``."""
        raise DomainError(self.doc.path, message, line=self.row_line(key, row), key=self.key(key))


def _hint(name: str, allowed) -> str:
    close = difflib.get_close_matches(name, sorted(allowed), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


# --------------------------------------------------------------------------------- shared tables
@dataclass(frozen=True)
class Dynamics:
    """``[dynamics]``: slip (chance a move goes another way), discount, episode cap."""

    slip: float
    gamma: float
    max_steps: int


@dataclass(frozen=True)
class CoachParams:
    """``[coach]``: SPEAR's threshold R_L, the updates it may give (tried in order), rollouts.

    ``rollouts`` is Algorithm 2's k: sampled rollouts in a stochastic world (slip > 0), or, with
    ``retrain``, the most rollouts of a deterministic one, each retrained on R_h* so far, so that one
    update can name every mistake on the way (see ``coachbot.explain.spear.divergent_states``).
    """

    threshold: float
    signs: tuple[int, ...]
    rollouts: int
    retrain: bool


@dataclass(frozen=True, eq=False)
class SpearTask(DomainText):
    """A SPEAR task's domain file (navigation, fire rescue, cleaning): beyond its world, its ``[dynamics]``
    and ``[coach]`` tables and what the agent takes a state it is told is bad, or good, to be worth."""

    dynamics: Dynamics
    coach: CoachParams
    told_bad: Told
    told_good: Told


def parse_scenario(doc: DomainFile, scenario_id: str) -> dict[str, str]:
    """``[scenario]``: check its ``id`` is ``scenario_id``; the :class:`DomainText` fields of ``doc``."""
    sc = doc.section("scenario", {"id", "name", "description"})
    if sc.value("id") != scenario_id:
        sc.fail("id", f"scenario.id must be {scenario_id!r} for this format, got {sc.value('id')!r}")
    description = sc.table.get("description", "")
    if not isinstance(description, str):
        sc.fail("description", f"scenario.description must be a string, got {description!r}")
    return {"path": doc.path, "source": doc.text, "name": sc.string("name"), "description": description}


def parse_dynamics(doc: DomainFile, *, max_steps: int, slip: bool = True) -> Dynamics:
    d = doc.section("dynamics", {"slip", "gamma", "max_steps"} if slip else {"gamma", "max_steps"}, required=False)
    # gamma < 1: with no goal in sight a believed world must still have finite values.
    return Dynamics(d.number("slip", 0.0, low=0.0, high=1.0, high_open=True) if slip else 0.0,
                    d.number("gamma", 0.95, low=0.0, high=1.0, low_open=True, high_open=True),
                    d.integer("max_steps", max_steps, low=1, high=MAX_STEPS))


def parse_coach(doc: DomainFile, *, default_updates: tuple[str, ...]) -> CoachParams:
    c = doc.section("coach", {"threshold", "updates", "rollouts", "retrain"})
    updates = c.strings("updates", default_updates)
    if not updates or len(set(updates)) != len(updates) or not set(updates) <= set(UPDATE_SIGNS):
        c.fail("updates", f"coach.updates must list some of {list(UPDATE_SIGNS)} once each, got {list(updates)!r}")
    return CoachParams(c.number("threshold"), tuple(UPDATE_SIGNS[u] for u in updates),
                       c.integer("rollouts", 10, low=1, high=100), c.boolean("retrain", False))
