"""Where coachbot's data folders are: ``domains/``, ``dialogues/`` and ``transcripts/``.

They sit at the repository root, next to the ``coachbot`` package. ``COACHBOT_HOME`` overrides the
root (for an installed copy whose data lives elsewhere).
"""

from __future__ import annotations

import os
from pathlib import Path


def project_root() -> Path:
    env = os.environ.get("COACHBOT_HOME")
    if env:
        return Path(env)
    return Path(__file__).resolve().parent.parent


def domains_dir() -> Path:
    return Path(os.environ.get("COACHBOT_DOMAINS") or project_root() / "domains")


def dialogues_dir() -> Path:
    return project_root() / "dialogues"


def transcripts_dir() -> Path:
    return project_root() / "transcripts"
