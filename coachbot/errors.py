"""One error root for coachbot, with small specific subclasses.

Every message names where the problem is (file, line, key or turn) and what was expected, so a
user can fix the input without reading code.
"""

from __future__ import annotations

from pathlib import Path


class CoachbotError(Exception):
    """Root of every error coachbot raises on purpose."""


class DomainError(CoachbotError):
    """A domain file is missing, malformed or inconsistent.

    Args:
        path: The domain file.
        message: What is wrong and what was expected.
        line: 1-based line in the file, when known.
        key: The TOML key (dotted) the problem is under, when known.
    """

    def __init__(self, path: str | Path, message: str, *, line: int | None = None, key: str | None = None):
        self.path = str(path)
        self.line = line
        self.key = key
        self.detail = message
        where = self.path
        if line is not None:
            where += f":{line}"
        if key:
            where += f" [{key}]"
        super().__init__(f"{where}: {message}")


class UnknownScenario(CoachbotError):
    """A scenario id or file that coachbot does not know."""

    def __init__(self, name: str, available: list[str]):
        self.name = name
        self.available = available
        super().__init__(
            f"unknown scenario {name!r}; available: {', '.join(available)} (or give a path to a domain .toml file)"
        )


class InvalidTranscript(CoachbotError):
    """A transcript file is malformed; the message names the file and the turn."""

    def __init__(self, path: str | Path, message: str, *, turn: int | None = None):
        self.path = str(path)
        self.turn = turn
        where = self.path if turn is None else f"{self.path} turn {turn}"
        super().__init__(f"{where}: {message}")


class LogError(CoachbotError):
    """An MCAP session log cannot be used (not MCAP at all, or missing what replay needs)."""


class GenerationError(CoachbotError, ValueError):
    """A generator cannot build what was asked (e.g. more rooms than fit); says what to ask for instead."""


class SolverFailed(CoachbotError):
    """An optimisation solver is missing or failed; the message carries the fix."""
