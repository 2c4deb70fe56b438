"""Limits on sizes and counts in coachbot's inputs, checked before any work starts.

Every number a user can give (a domain file's key, a CLI option, a number in a chat line) is
bounded, so that no accepted value runs for ever or takes gigabytes: a value past a limit is a
one-line error naming the file and key (exit status 2). The domain formats state the limits that
apply to them in their header comments; docs/errors.md lists them all.
"""

from __future__ import annotations

#: The largest input file read (domain files, transcripts, keys, phrase and explanation files).
MAX_INPUT_BYTES = 4 * 1024 * 1024
#: The most rows, and the most columns, of any map (domain files and ``generate --size``).
MAX_MAP_SIDE = 200
#: The most steps of an episode (``max_steps``), turns of a game (``max_turns``) or beats (``max_beats``).
MAX_STEPS = 10_000
#: The most exploration episodes of the evacuee (``coach.exploration_episodes``).
MAX_EPISODES = 1_000
#: The most steps per exploration episode (``coach.exploration_steps``).
MAX_EXPLORATION_STEPS = 10_000
#: The most drones, and the most squares a drone flies per move.
MAX_DRONES = 50
MAX_SPEED = 50
#: The most rooms, hallways, exits or fires ``generate`` is asked for.
MAX_GENERATED = 10_000
#: Digits of a number on the command line (a seed fits in 20).
MAX_DIGITS = 20
#: PARSEC's shuffled trials per explanation and method (``parsec``, ``eval parsec``: 100 by default).
MAX_TRIALS = 10_000
