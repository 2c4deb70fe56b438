"""Simulated studies (``coachbot study NAME``): a registry of ``module:function`` entries.

Each function takes the parsed ``argparse.Namespace`` (``participants``, ``sessions``, ``workers``,
``seed``) and returns ``{"study": NAME, "rows": [...], "notes": [...]}``; the CLI prints the rows
as a table, or the whole object with ``--json``.
"""

from __future__ import annotations

STUDIES: dict[str, tuple[str, str]] = {}
