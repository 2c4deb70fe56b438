"""What every domain file's type keeps of the file it was read from, and where in it each key is.

The loaders (:mod:`coachbot.sim.domain_file` for the SPEAR tasks, :mod:`coachbot.sim.rare_params`
for the RARE games, and the evacuation and tabletop formats) check the ``[scenario]`` table and
fill the four fields of :class:`DomainText`; each domain type adds its own world after them. Their
error messages name the line of the key at fault with :func:`key_lines` and :func:`key_line`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass


@dataclass(frozen=True, eq=False)
class DomainText:
    """A domain file as read.

    Attributes:
        path: The file it came from, or ``"<generated>"`` / ``"<string>"``.
        source: The raw TOML text.
        name: Display name (``[scenario] name``).
        description: One-line description (may be empty).
    """

    path: str
    source: str
    name: str
    description: str


# ---------------------------------------------------------------------------------------------
# Finding keys in the raw text, for error messages that name the line


_KEY_PART = re.compile(r'"((?:[^"\\]|\\.)*)"|\'([^\']*)\'|([A-Za-z0-9_\-]+)')


def _split_key(raw: str) -> tuple[str, ...] | None:
    """Split a TOML dotted key (``a."b.c".d``) into parts; None if it does not look like one."""
    parts: list[str] = []
    pos, raw = 0, raw.strip()
    while pos < len(raw):
        m = _KEY_PART.match(raw, pos)
        if not m:
            return None
        parts.append(next(g for g in m.groups() if g is not None))
        pos = m.end()
        while pos < len(raw) and raw[pos] in " \t":
            pos += 1
        if pos < len(raw):
            if raw[pos] != ".":
                return None
            pos += 1
            while pos < len(raw) and raw[pos] in " \t":
                pos += 1
    return tuple(parts) if parts else None


_HEADER = re.compile(r"^\s*\[\[?\s*(.*?)\s*\]\]?\s*(#.*)?$")
_KEY = r"(?:\"(?:[^\"\\]|\\.)*\"|'[^']*'|[A-Za-z0-9_\-]+)"  # a bare or quoted TOML key
_ASSIGN = re.compile(r"^\s*(" + _KEY + r"(?:\s*\.\s*" + _KEY + r")*)\s*=")


def key_lines(text: str) -> dict[str, int]:
    """Map each dotted key and table header in TOML ``text`` to the 1-based line it first appears on.

    A small line scanner, not a TOML parser: it follows ``[table]`` headers and ``key =`` lines and
    skips the bodies of multi-line strings. Keys inside inline tables are not found.
    """
    found: dict[str, int] = {}
    table: tuple[str, ...] = ()
    in_string: str | None = None
    for number, line in enumerate(text.splitlines(), 1):
        if in_string is not None:
            if line.count(in_string) % 2 == 1:
                in_string = None
            continue
        header = _HEADER.match(line)
        if header and not line.lstrip().startswith("#"):
            parts = _split_key(header.group(1))
            if parts is not None:
                table = parts
                found.setdefault(".".join(table), number)
            continue
        assign = _ASSIGN.match(line)
        if assign:
            parts = _split_key(assign.group(1))
            if parts is not None:
                found.setdefault(".".join(table + parts), number)
            rest = line[assign.end():].lstrip()
            for delim in ('"""', "'''"):
                if rest.startswith(delim) and rest.count(delim) % 2 == 1:
                    in_string = delim
                    break
    return found


def key_line(lines: dict[str, int], key: str) -> int | None:
    """The line of dotted ``key`` in ``lines`` (a :func:`key_lines` map), or of its nearest enclosing table."""
    parts = key.split(".")
    while parts:
        line = lines.get(".".join(parts))
        if line is not None:
            return line
        parts.pop()
    return None


def find_key_line(text: str, key: str) -> int | None:
    """The 1-based line of dotted ``key`` (or of its nearest enclosing table) in ``text``, or None."""
    return key_line(key_lines(text), key)
