"""What every simulated study takes (``coachbot study NAME``): its size, workers, seed and log folder.

A study is a function ``study(args: StudyArgs) -> {"study": NAME, "rows": [...], "notes": [...]}``
named in :mod:`coachbot.studies`; the CLI and :mod:`coachbot.figures` build the arguments with
:meth:`StudyArgs.of`.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any


@dataclass(frozen=True)
class StudyArgs:
    """The options of a study.

    Attributes:
        participants: Simulated participants (or runs); None: the study's own number.
        sessions: Sessions, for the soak run; None: its own number.
        workers: Local worker processes; None: all cores.
        seed: The seed of the whole study.
        logs: A folder to write each session's MCAP log into (studies that play sessions), or None.
    """

    participants: int | None = None
    sessions: int | None = None
    workers: int | None = None
    seed: int = 0
    logs: str | None = None

    @classmethod
    def of(cls, options: Any) -> StudyArgs:
        """The study arguments among ``options`` (a parsed command line, or any object with those names)."""
        return cls(**{f.name: getattr(options, f.name) for f in fields(cls) if hasattr(options, f.name)})
