"""Replaying sessions: a log's recorded user turns, or a transcript's scripted ones.

``replay_log`` rebuilds the session from the log alone (the domain file is attached, the seed and
condition are in the metadata), feeds it the recorded user turns, and compares every event it
produces with the recorded one. ``run_transcript`` plays a transcript and compares the coach's
lines with those it expects.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from coachbot.errors import LogError, decode_utf8, printable
from coachbot.registry import SCENARIOS, create_session, load_domain, open_scenario
from coachbot.session.runner import SessionRunner
from coachbot.session.events import INPUT_KIND, Event
from coachbot.session.reader import read_log
from coachbot.session.transcript import Transcript
from coachbot.session.turns import UserTurn


@dataclass
class ReplayReport:
    """The outcome of replaying a log.

    Attributes:
        identical: Every recorded event was reproduced exactly.
        recorded: Events in the log.
        compared: Events compared (all of them unless the log was truncated mid-turn).
        user_turns: User turns re-fed.
        first_difference: ``{"index", "expected", "got"}`` at the first mismatch, else None.
        truncated: The reader's note on where the log broke, if it did.
    """

    path: str
    identical: bool
    recorded: int
    compared: int
    user_turns: int
    first_difference: dict[str, Any] | None = None
    truncated: str | None = None
    #: Set when the log was recorded with WordNet available and it is not here (or the other way
    #: round): name grounding falls back to WordNet, so answers may differ for that reason.
    wordnet_note: str | None = None

    def to_json(self) -> dict[str, Any]:
        return dict(self.__dict__)


def _event_json(e: Event) -> dict[str, Any]:
    return {"kind": e.kind, "turn": e.turn, "data": e.data}


#: The most digits a seed in a log's metadata may have (seeds are 64-bit at most).
MAX_SEED_DIGITS = 20


def _seed(path: str | Path, meta: dict[str, str]) -> int:
    """The session seed from the metadata, checked before int(): a whole number of at most 20 digits."""
    value = meta.get("seed")
    if not isinstance(value, str) or not value.isascii() or not value.isdigit() or len(value) > MAX_SEED_DIGITS:
        shown = printable(value if len(str(value)) <= 40 else f"{str(value)[:40]}...")
        raise LogError(f"{path}: metadata key 'seed' is {shown!r}; expected a whole number of at most "
                       f"{MAX_SEED_DIGITS} digits")
    return int(value)


def _user_turn(path: str | Path, event: Event) -> UserTurn:
    """A recorded user turn; a damaged one (kind not tick or say, text not a string) is a LogError."""
    d = event.data
    kind, text = d.get("kind"), d.get("text", "")
    if kind not in ("tick", "say") or not isinstance(text, str):
        raise LogError(f"{path}: the user turn recorded at turn {event.turn} is damaged (kind "
                       f"{printable(repr(kind))[:40]}, text of type {type(text).__name__}); expected kind 'tick' "
                       "or 'say' with a text string")
    return UserTurn.from_data(d)


def replay_log(path: str | Path) -> ReplayReport:
    """Re-run the user turns recorded in ``path`` and check every event comes out identical.

    Raises:
        LogError: The log lacks the metadata or attached domain that replay needs.
    """
    contents = read_log(path)
    meta = contents.metadata.get("coachbot")
    if meta is None:
        raise LogError(f"{path}: no 'coachbot' metadata record; was it written by coachbot?")
    scenario = SCENARIOS.get(meta.get("scenario", ""))
    if scenario is None:
        raise LogError(f"{path}: unknown scenario {meta.get('scenario')!r} in metadata; known: {sorted(SCENARIOS)}")
    source = contents.attachments.get("domain.toml")
    if source is None:
        damage = contents.damaged_attachments.get("domain.toml")
        if damage is not None:
            raise LogError(f"{path}: the attached domain file is damaged ({damage}); replay needs it whole")
        raise LogError(f"{path}: the domain file is not attached (attachment 'domain.toml')")
    text = decode_utf8(source, f"{path} (attachment domain.toml)")
    domain = load_domain(scenario, text, meta.get("domain", "<log>"))
    session = create_session(scenario, domain, seed=_seed(path, meta), condition=meta.get("condition"))
    recorded = [e for _, e in contents.events]
    produced = list(session.start())
    turns = 0
    for event in recorded:
        if event.kind == INPUT_KIND:
            turns += 1
            produced.extend(session.step(_user_turn(path, event)))
    n = len(recorded)
    report = ReplayReport(str(path), True, n, n, turns, truncated=contents.error)
    from coachbot.session.runner import wordnet_status  # noqa: PLC0415

    then, now = meta.get("wordnet"), wordnet_status()
    if then is not None and then != now:
        report.wordnet_note = (f"recorded with WordNet {'available' if then == 'yes' else 'missing'}, "
                               f"replayed with it {'available' if now == 'yes' else 'missing'}")
    for i, (want, got) in enumerate(zip(recorded, produced)):
        if want.to_json() != got.to_json() or want.kind != got.kind:
            report.identical = False
            report.first_difference = {"index": i, "expected": _event_json(want), "got": _event_json(got)}
            report.compared = i + 1
            return report
    if contents.complete and len(produced) != n:
        report.identical = False
        report.first_difference = {"index": min(n, len(produced)), "expected": f"{n} events",
                                   "got": f"{len(produced)} events"}
    return report


#: Safety cap for ``tick = "end"``; every session ends by its own step limit long before this.
_TICK_CAP = 100_000


@dataclass
class TurnResult:
    """One transcript turn played: the coach lines expected (None: unchecked) and those produced."""

    number: int  # 0 for the session start
    label: str
    expected: tuple[str, ...] | None
    got: list[str]
    events: list[Event] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return self.expected is None or tuple(self.got) == self.expected


def coach_lines(events: list[Event]) -> list[str]:
    return [e.data["text"] for e in events if e.kind == "coach_utterance"]


def run_transcript(transcript: Transcript, log_path: str | Path | None,
                   clock: Callable[[], int] | None = None) -> Iterator[TurnResult]:
    """Play a transcript, yielding one :class:`TurnResult` per turn (the start is turn 0).

    The caller decides what to do at a divergence (``--check`` stops at the first).
    """
    session = open_scenario(transcript.scenario, seed=transcript.seed, condition=transcript.condition)
    kwargs = {} if clock is None else {"clock": clock}
    runner = SessionRunner(session, log_path, **kwargs)
    try:
        events = runner.start()
        yield TurnResult(0, "start", transcript.start, coach_lines(events), events)
        for number, turn in enumerate(transcript.turns, start=1):
            events = []
            if turn.kind == "say":
                events = runner.step(UserTurn.say(turn.text))
                label = f"say {turn.text!r}"
            else:
                done = 0
                while (not runner.finished if turn.count == 0 else done < turn.count) and done < _TICK_CAP:
                    events += runner.step(UserTurn.tick())
                    done += 1
                label = "tick until the end" if turn.count == 0 else f"tick {turn.count}"
            yield TurnResult(number, label, turn.expect, coach_lines(events), events)
    finally:
        runner.close()
