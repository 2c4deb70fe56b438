"""What the coach says, from ``dialogues/*.toml``: templates with variants, never the same twice in a row.

A dialogue file maps a template key to a list of variant strings with ``{field}`` slots::

    [warn_fire]
    text = ["Careful: your route goes through {region}, and there's fire there."]

A slot spelled with a capital first letter (``{Region}``) gets the value with its first letter
capitalised, for use at the start of a sentence.

Plain by default, numbers on request: a key ``K`` may have a companion ``K_details`` saying the
same with its figures. Rendering ``K`` fills the companion too (same fields, the variant of the same
index or the first, no randomness spent), kept as :attr:`Templates.last_details`, which the
"details" / "how do you know?" follow-up says (``coachbot/scenarios/follow_ups.py``)::

    [why_justified]
    text = ["I explained the change because the new route is much better than the old one."]

    [why_justified_details]
    text = ["The reward gap D was {D} and the path gap T {T}, so V(J) = {V} beat its cost C(J) = {C}."]
"""

from __future__ import annotations

import string
import tomllib
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

from coachbot.errors import DomainError, read_text
from coachbot.paths import dialogues_dir

if TYPE_CHECKING:  # only the generator's type: the TUI paints without numpy
    import numpy as np


class _Formatter(string.Formatter):
    def get_value(self, key, args, kwargs):
        if isinstance(key, str) and key not in kwargs and key[:1].isupper() and key[:1].lower() + key[1:] in kwargs:
            value = str(kwargs[key[:1].lower() + key[1:]])
            return value[:1].upper() + value[1:]
        return super().get_value(key, args, kwargs)


_FORMATTER = _Formatter()


@dataclass(frozen=True)
class Utterance:
    """A rendered line and the template variant it came from (``key.index``)."""

    text: str
    template: str


@dataclass
class Templates:
    """Template variants by key, with the memory that stops a variant repeating back to back."""

    variants: dict[str, tuple[str, ...]]
    sources: dict[str, str] = field(default_factory=dict)
    _last: str | None = field(default=None, repr=False)
    #: The figures behind the last line rendered from a key with a ``_details`` companion: (key, text).
    last_details: tuple[str, str] | None = field(default=None, repr=False)

    def render(self, key: str, rng: np.random.Generator, **fields: Any) -> Utterance:
        """Fill a variant of ``key`` chosen with ``rng``, never the variant used just before.

        Raises:
            KeyError: ``key`` is not in any loaded dialogue file.
        """
        options = self.variants.get(key)
        if not options:
            raise KeyError(f"no dialogue template {key!r} (loaded from {sorted(set(self.sources.values()))})")
        choices = [i for i in range(len(options)) if f"{key}.{i}" != self._last] or [0]
        index = choices[int(rng.integers(len(choices)))] if len(choices) > 1 else choices[0]
        template_id = f"{key}.{index}"
        self._last = template_id
        try:
            text = _FORMATTER.format(options[index], **fields)
        except (KeyError, IndexError) as exc:
            raise DomainError(self.sources.get(key, "<dialogues>"), f"template needs slot {exc}", key=template_id) from exc
        details = self.variants.get(f"{key}_details")
        if details:
            figures = details[index] if index < len(details) else details[0]
            try:
                self.last_details = (key, _FORMATTER.format(figures, **fields))
            except (KeyError, IndexError) as exc:
                raise DomainError(self.sources.get(key, "<dialogues>"), f"template needs slot {exc}",
                                  key=f"{key}_details") from exc
        return Utterance(text, template_id)

    def has(self, key: str) -> bool:
        return key in self.variants

    def fixed(self, key: str, **fields: Any) -> str:
        """The first variant of ``key`` filled with ``fields``: a fixed phrase, deterministic (no
        rng spent, no variant memory), with the capitalising formatter (``{Slot}`` capitalises ``slot``).

        Raises:
            KeyError: ``key`` is not in any loaded dialogue file, or a slot is missing.

        Example:
            >>> Templates({"hi": ("hello {name}", "hi {name}")}).fixed("hi", name="Ann")
            'hello Ann'
        """
        options = self.variants.get(key)
        if not options:
            raise KeyError(f"no dialogue template {key!r} (loaded from {sorted(set(self.sources.values()))})")
        return _FORMATTER.format(options[0], **fields)


def parse_templates(text: str, path: str) -> dict[str, tuple[str, ...]]:
    """Parse one dialogue file; raise :class:`DomainError` naming the file, line and key on any problem."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        line = getattr(exc, "lineno", None)
        raise DomainError(path, f"not valid TOML: {exc}", line=line) from exc
    out: dict[str, tuple[str, ...]] = {}
    for key, table in data.items():
        line = _line_of(text, f"[{key}]")
        if not isinstance(table, dict) or set(table) != {"text"}:
            raise DomainError(path, "expected a table with exactly one key `text`, a list of strings", line=line, key=key)
        variants = table["text"]
        if isinstance(variants, str):
            variants = [variants]
        if not variants or not all(isinstance(v, str) and v.strip() for v in variants):
            raise DomainError(path, f"expected a non-empty list of non-empty strings, got {variants!r}",
                              line=line, key=f"{key}.text")
        for v in variants:
            try:
                list(_FORMATTER.parse(v))
            except ValueError as exc:
                raise DomainError(path, f"bad {{slot}} syntax in {v!r}: {exc}", line=line, key=f"{key}.text") from exc
        out[key] = tuple(variants)
    return out


def _line_of(text: str, needle: str) -> int | None:
    for number, line in enumerate(text.splitlines(), start=1):
        if line.strip().startswith(needle):
            return number
    return None


def load_templates(*names: str, directory: Path | None = None) -> Templates:
    """Load and merge dialogue files by name (``common``, ``evacuation``...); later files override earlier."""
    root = directory or dialogues_dir()
    variants: dict[str, tuple[str, ...]] = {}
    sources: dict[str, str] = {}
    for name in names:
        path = root / f"{name}.toml"
        if not path.is_file():
            raise DomainError(path, "dialogue file not found")
        parsed = parse_templates(read_text(path), str(path))
        variants.update(parsed)
        sources.update({k: str(path) for k in parsed})
    return Templates(variants, sources)


@lru_cache(maxsize=1)
def spear_templates() -> Templates:
    """The templates of ``dialogues/spear.toml`` alone, read once per process: the phrasebook for
    SPEAR's predicate phrases and joiners (``coachbot.explain`` takes it as an argument)."""
    return load_templates("spear")
