"""Where coachbot's data is: ``domains/``, ``dialogues/``, ``transcripts/`` and the TUI stylesheet.

The data root (the folder holding the three data folders) is, in this order:

1. ``$COACHBOT_HOME``, if set (a copy of the data kept elsewhere);
2. the checkout: the repository root next to the ``coachbot`` package, when coachbot runs from
   a clone or an editable install;
3. the installed package: ``importlib.resources.files("coachbot") / "_data"``, where the wheel's
   build step (setup.py) puts the three folders.

``$COACHBOT_DOMAINS`` (or ``coachbot --domains DIR``) points at a user's own domains folder
instead of the shipped one; it must be laid out the same way (``<scenario>/<name>.toml``).
"""

from __future__ import annotations

import os
from pathlib import Path

from coachbot.errors import CoachbotError

#: The environment variables that move the data (``--domains`` sets ``COACHBOT_DOMAINS``).
HOME_ENV = "COACHBOT_HOME"
DOMAINS_ENV = "COACHBOT_DOMAINS"

#: The dialogue files the TUI loads by name; each scenario's own are its registry entry's ``dialogues``
#: (:func:`dialogue_names` is both; tests keep it in step with dialogues/).
DIALOGUES: tuple[str, ...] = ("tabletop_view", "tui")
#: Domain files that are not a scenario's default domain but that studies and sessions read.
SHARED_DOMAIN_FILES: tuple[str, ...] = ("rare/compliance.toml", "participants_search.toml")

_PACKAGE = Path(__file__).resolve().parent


class MissingData(CoachbotError):
    """A data file or folder coachbot ships is not where it should be."""


def _checkout() -> Path | None:
    """The repository root, when this package is the one in a checkout (not an installed copy)."""
    root = _PACKAGE.parent
    if (root / "domains").is_dir() and (root / "dialogues" / "common.toml").is_file():
        return root
    return None


def _installed() -> Path:
    from importlib.resources import files

    data = files("coachbot") / "_data"
    if not isinstance(data, Path):  # e.g. a zipped install: the loaders need real files
        raise MissingData(f"coachbot's data is inside {data} and not on disk; install coachbot unzipped "
                          f"or set {HOME_ENV} to a folder holding domains/, dialogues/ and transcripts/")
    return data


def data_source() -> tuple[str, Path]:
    """``(where, root)``: ``where`` is ``"$COACHBOT_HOME"``, ``"checkout"`` or ``"installed"``."""
    env = os.environ.get(HOME_ENV)
    if env:
        return f"${HOME_ENV}", Path(env)
    checkout = _checkout()
    if checkout is not None:
        return "checkout", checkout
    return "installed", _installed()


def project_root() -> Path:
    """The data root (the folder holding ``domains/``, ``dialogues/`` and ``transcripts/``)."""
    return data_source()[1]


def domains_dir() -> Path:
    return Path(os.environ.get(DOMAINS_ENV) or project_root() / "domains")


def dialogues_dir() -> Path:
    return project_root() / "dialogues"


def transcripts_dir() -> Path:
    return project_root() / "transcripts"


def stylesheet() -> Path:
    """The TUI's stylesheet, ``coachbot/tui/app.tcss`` (shipped as package data)."""
    return _PACKAGE / "tui" / "app.tcss"


def where(path: Path | str) -> str:
    """A hint for a missing file: which data folder it was looked for in, and how to check or move it."""
    path = Path(path)
    try:
        source, root = data_source()
    except MissingData:
        return ""
    env = os.environ.get(DOMAINS_ENV)
    if env and path.is_relative_to(Path(env)):
        return f" (looked in ${DOMAINS_ENV}={env}; `coachbot doctor` checks the data)"
    if path.is_relative_to(root):
        return f" (looked in coachbot's data, {source}: {root}; `coachbot doctor` checks it)"
    return ""


def dialogue_names() -> tuple[str, ...]:
    """Every dialogue file coachbot loads: the TUI's and each registered scenario's, sorted."""
    from coachbot.registry import SCENARIOS

    return tuple(sorted({*DIALOGUES, *(name for s in SCENARIOS.values() for name in s.dialogues)}))


def data_problems() -> list[str]:
    """What is missing from coachbot's data, one line each (empty when everything is there)."""
    from coachbot.registry import SCENARIOS

    try:
        source, root = data_source()
    except MissingData as exc:
        return [str(exc)]
    problems: list[str] = []
    for folder in (domains_dir(), dialogues_dir(), transcripts_dir()):
        if not folder.is_dir():
            problems.append(f"{folder}: folder not found")
    if problems:
        return problems
    wanted = [domains_dir() / s.id / f"{s.default_domain}.toml" for s in SCENARIOS.values()]
    wanted += [domains_dir() / f for f in SHARED_DOMAIN_FILES]
    wanted += [dialogues_dir() / f"{name}.toml" for name in dialogue_names()]
    wanted.append(stylesheet())
    problems += [f"{p}: not found" for p in wanted if not p.is_file()]
    if not any(transcripts_dir().glob("*.toml")):
        problems.append(f"{transcripts_dir()}: holds no transcripts (*.toml)")
    return problems


def shipped(path: str | Path, folder: str | None = None) -> Path:
    """``path`` if it exists; else, for a relative path, the same file in coachbot's data.

    So ``coachbot replay transcripts/x.toml`` and ``--explanations domains/tabletop/x.tsv`` work from
    any folder with an installed coachbot. ``folder`` (``"transcripts"``) also finds a bare name
    there, with or without ``.toml``. A path found nowhere is returned as given (the caller reports it).
    """
    path = Path(path)
    if path.exists() or path.is_absolute():
        return path
    try:
        root = project_root()
    except MissingData:
        return path
    candidates = [root / path]
    if folder:
        candidates += [root / folder / path, root / folder / path.with_suffix(".toml")]
    return next((c for c in candidates if c.is_file()), path)


def default_log_path(scenario: str, seed: int) -> Path:
    """``$COACHBOT_LOG_DIR`` (default ``./logs``) / ``<scenario>-<UTC time>-seed<N>.mcap``.

    Here rather than beside the log writer, so ``coachbot play`` names its log without importing
    numpy and mcap before the TUI's first frame.
    """
    from datetime import datetime, timezone  # noqa: PLC0415

    folder = Path(os.environ.get("COACHBOT_LOG_DIR", "logs"))
    stamp = datetime.now(timezone.utc).strftime("%Y%m%dT%H%M%S%fZ")
    return folder / f"{scenario}-{stamp}-seed{seed}.mcap"
