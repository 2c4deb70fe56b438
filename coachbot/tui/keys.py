"""Remappable keys: an optional TOML file mapping action -> key, checked before the app starts.

The file is ``$COACHBOT_KEYS`` if set, else ``$XDG_CONFIG_HOME/coachbot/keys.toml`` (``XDG_CONFIG_HOME``
defaults to ``~/.config``; a relative one is ignored, as the XDG spec says); absent: the defaults.
It has one table::

    [keys]
    play = "p"          # instead of space
    step = "s,n"        # several keys, comma-separated
    inspector = "f6"

The actions are :data:`ACTIONS` (binding ids of the app and the world view). Anything else, or a
value that is not a key name, is a :class:`~coachbot.errors.DomainError` naming the file and key.
"""

from __future__ import annotations

import os
import re
import tomllib
from pathlib import Path

from coachbot.errors import DomainError, read_text

#: Action -> what it does (the remappable binding ids).
ACTIONS = {
    "play": "play or pause autoplay", "step": "one world step", "faster": "faster autoplay",
    "slower": "slower autoplay", "talk": "focus the chat input", "quit_map": "quit (from the map)",
    "quit": "quit (anywhere)", "help": "F1 help", "inspector": "toggle the inspector", "theme": "light/dark theme",
}
_KEY = re.compile(r"^[a-z0-9_]+(\+[a-z0-9_]+)*$")


def keys_path() -> Path:
    """Where the key file is looked for."""
    env = os.environ.get("COACHBOT_KEYS")
    if env:
        return Path(env)
    xdg = os.environ.get("XDG_CONFIG_HOME", "")
    config = Path(xdg) if xdg and Path(xdg).is_absolute() else Path.home() / ".config"
    return config / "coachbot" / "keys.toml"


def parse_keys(text: str, path: str | Path) -> dict[str, str]:
    """The keymap (binding id -> keys) of a key file's text.

    Raises:
        DomainError: Bad TOML, no ``[keys]`` table, an unknown action or a malformed key.

    Example:
        >>> parse_keys('[keys]\\nplay = "p"', "keys.toml")
        {'play': 'p'}
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DomainError(path, f"not valid TOML: {exc}") from None
    table = data.get("keys")
    if not isinstance(table, dict):
        raise DomainError(path, "expected a [keys] table mapping actions to keys", key="keys")
    keymap = {}
    for action, value in table.items():
        if action not in ACTIONS:
            raise DomainError(path, f"unknown action {action!r}; expected one of {', '.join(ACTIONS)}",
                              key=f"keys.{action}")
        keys = [k.strip() for k in value.split(",")] if isinstance(value, str) else []
        if not keys or not all(_KEY.match(k) for k in keys):
            raise DomainError(path, f"expected a key name such as \"p\", \"f6\" or \"ctrl+s\" (comma-separated "
                              f"for several), got {value!r}", key=f"keys.{action}")
        keymap[action] = ",".join(keys)
    return keymap


def load_keys(path: str | Path | None = None) -> dict[str, str]:
    """The keymap of ``path`` (default :func:`keys_path`); empty when the default file is absent."""
    p = Path(path) if path is not None else keys_path()
    if not p.is_file():
        if path is not None or os.environ.get("COACHBOT_KEYS"):
            raise DomainError(p, "key file not found")
        return {}
    return parse_keys(read_text(p), p)
