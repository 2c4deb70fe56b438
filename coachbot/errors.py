"""One error root for coachbot, with small specific subclasses.

Every message names where the problem is (file, line, key or turn) and what was expected, so a
user can fix the input without reading code.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

_T = TypeVar("_T")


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


class NotText(DomainError):
    """An input file is not UTF-8 text, too big, or not a regular file (a FIFO, a device).

    A :class:`DomainError` (path, line), so loaders that word their own file errors need no change.
    """


#: The input file :func:`read_text` read last: the CLI's last-resort error line names it when a
#: parser fails in a way no loader words (e.g. ``RecursionError`` from 100,000 nested TOML tables).
LAST_READ: str | None = None


def decode_utf8(data: bytes, name: str | Path) -> str:
    """``data`` as UTF-8 text; bad bytes raise :class:`NotText` naming ``name``, the line and the offset."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise NotText(name, f"not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start}); "
                            "expected a UTF-8 encoded file", line=line) from None


def read_text(path: str | Path) -> str:
    """Read a UTF-8 text input file: one line naming the file for bad bytes, never a traceback or a hang.

    A FIFO or device is refused before it is opened (reading one would block for ever). ``OSError``
    (missing file, no permission) propagates as from :meth:`Path.read_text`, for the caller to word.
    """
    import stat

    global LAST_READ
    p = Path(path)
    LAST_READ = str(p)
    try:
        mode = p.stat().st_mode
    except OSError:
        mode = None  # let read_bytes raise the real error
    if mode is not None and not stat.S_ISREG(mode) and not stat.S_ISDIR(mode):
        raise NotText(p, "not a regular file (a FIFO, socket or device); expected a text file")
    from coachbot.limits import MAX_INPUT_BYTES

    if mode is not None and stat.S_ISREG(mode) and p.stat().st_size > MAX_INPUT_BYTES:
        raise NotText(p, f"is {p.stat().st_size} bytes; input files are at most {MAX_INPUT_BYTES} bytes "
                         "(coachbot.limits)")
    return decode_utf8(p.read_bytes(), p)


def load_input(path: str | Path, parse: Callable[[str, str], _T], error: Callable[[Path, str], CoachbotError]) -> _T:
    """Read the input file at ``path`` (:func:`read_text`) and ``parse(text, path)`` it; an ``OSError``
    (missing file, no permission) is raised as ``error(path, "cannot read: <reason>")``."""
    p = Path(path)
    try:
        text = read_text(p)
    except OSError as exc:
        raise error(p, f"cannot read: {exc.strerror}") from exc
    return parse(text, str(p))


_CONTROL = {c: f"\\x{c:02x}" for c in (*range(0x00, 0x09), *range(0x0b, 0x20), 0x7f, *range(0x80, 0xa0))}


def printable(text: object) -> str:
    """``text`` safe to print on a terminal: control characters (ESC, BEL, CR, C1 ...) shown as ``\\xNN``.

    A log or a file name is data, not terminal commands: printed raw, ``\\x1b]0;title\\x07`` would set
    the window title and ``\\x1b[2J`` clear the screen. Tabs and newlines are kept.
    """
    return str(text).translate(_CONTROL)


def markup_safe(text: object) -> str:
    """``text`` for a Rich markup string: :func:`printable`, then ``[`` escaped (``rich.markup.escape``)."""
    from rich.markup import escape

    return escape(printable(text))
