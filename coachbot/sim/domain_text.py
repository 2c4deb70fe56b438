"""What every domain file's type keeps of the file it was read from.

The loaders (:mod:`coachbot.sim.domain_file` for the SPEAR tasks, :mod:`coachbot.sim.rare_params`
for the RARE games, and the evacuation and tabletop formats) check the ``[scenario]`` table and
fill these four fields; each domain type adds its own world after them.
"""

from __future__ import annotations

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
