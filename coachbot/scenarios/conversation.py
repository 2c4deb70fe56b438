"""The conversation base every scenario's session stands on: how the coach says a line, the
intents every scenario answers the same way, and the log's metadata built from the domain.

:class:`Conversation` sits on :class:`~coachbot.session.base.EventStream` (the turn counter, the
output buffer, ``step``). A scenario's session calls ``super().__init__(domain, seed=, condition=,
templates=)`` first (the condition is checked against the scenario's registry entry), then spawns
its own random streams, one of which it keeps as ``_rng_talk`` (the varied lines draw on it and on
nothing else).

Shared intents (:meth:`Conversation._common`): "why?" and "where are you?" go to the scenario's
``why`` and ``where``; "repeat" says the last line again; "help" says the scenario's
:meth:`~Conversation.help_line`; "quit" ends the episode (:meth:`~Conversation._end_by_quit`) and says
goodbye; a stray "yes" or "no" is met with ``yes_no_nothing``.

What a session offers the answering modules (``scenarios/<family>/*questions.py``) and the front
ends is public: :meth:`say`, :meth:`fixed`, :meth:`emit`, ``templates``, ``domain``, ``condition``,
``last_line``.
"""

from __future__ import annotations

from abc import abstractmethod
from functools import lru_cache
from typing import Any

import numpy as np

from coachbot import __version__
from coachbot.dialogue.intents import Parser
from coachbot.dialogue.templates import Templates, Utterance
from coachbot.dialogue.vocabulary import vocabulary_for
from coachbot.errors import CoachbotError
from coachbot.registry import SCENARIOS
from coachbot.session.events import Event
from coachbot.session.base import EventStream

@lru_cache(maxsize=32)
def intent_parser(scenario: str, domain: Any) -> Parser:
    """The full intent parser of a scenario and its loaded domain: the vocabulary its registry entry
    names (the domain's own names: exits, colours, rooms, objects), built once per domain."""
    return Parser(vocabulary_for(scenario, domain))


#: The intents :meth:`Conversation._common` answers.
COMMON_INTENTS = ("why", "where_are_you", "repeat", "help", "quit", "yes", "no")


class Conversation(EventStream):
    """A session that talks: its lines, the shared intents and the log's metadata.

    Attributes:
        domain: The loaded domain file (its ``path``, ``name`` and ``source`` go into the log).
        seed: The session's seed.
        condition: The study condition, checked against the scenario's own list.
        templates: The dialogue files' phrasebook.
        last_line: What the coach said last (for "repeat"), or None.
        warm_modules: Modules the front end may import ahead of the first turn (heavy models).
    """

    warm_modules: tuple[str, ...] = ()
    _rng_talk: np.random.Generator

    def __init__(self, domain: Any, *, seed: int, condition: str, templates: Templates) -> None:
        super().__init__()  # the turn counter, output buffer and turn manager
        self._check_condition(condition, self.conditions())
        self.domain = domain
        self.seed = int(seed)
        self.condition = condition
        self.templates = templates
        self.last_line: str | None = None
        self._parser: Parser | None = None

    @classmethod
    def conditions(cls) -> tuple[str, ...]:
        """The conditions this scenario accepts, the default first (its registry entry's)."""
        return SCENARIOS[cls.scenario].conditions

    @property
    def parser(self) -> Parser:
        """The intent parser of this scenario and domain, built once (:func:`intent_parser`, shared by
        the sessions of one domain when the domain object is hashable; the tabletop's is not)."""
        if self._parser is None:
            try:
                hash(self.domain)
            except TypeError:
                self._parser = Parser(vocabulary_for(self.scenario, self.domain))
            else:
                self._parser = intent_parser(self.scenario, self.domain)
        return self._parser

    # ----------------------------------------------------------------- the log
    @property
    def domain_name(self) -> str:
        """The domain's name as the log's metadata gives it."""
        return self.domain.name

    def extra_metadata(self) -> dict[str, str]:
        """What this scenario adds to the log's metadata (default: nothing)."""
        return {}

    def metadata(self) -> dict[str, str]:
        return {"scenario": self.scenario, "domain": self.domain.path, "domain_name": self.domain_name,
                "seed": str(self.seed), "condition": self.condition, "coachbot_version": __version__,
                **self.extra_metadata()}

    def source_appendix(self) -> str:
        """Text appended to the attached domain file so that the log replays on its own (default: none)."""
        return ""

    def attachments(self) -> dict[str, bytes]:
        return {"domain.toml": (self.domain.source + self.source_appendix()).encode("utf-8")}

    def _begin(self, **extra: Any) -> None:
        """Mark the session started and emit ``session_started`` (raises if it already was)."""
        if self._started:
            raise CoachbotError("session already started")
        self._started = True
        self._emit("session_started", {"scenario": self.scenario, "domain": self.domain_name, "seed": self.seed,
                                       "condition": self.condition, **extra})

    # ----------------------------------------------------------------- saying things
    def emit(self, kind: str, data: dict[str, Any]) -> None:
        """Append an event to this turn's output."""
        self._emit(kind, data)

    def fixed(self, key: str, **fields: Any) -> str:
        """A fixed phrase from the dialogue files: the first variant, no randomness spent (it goes
        inside a varied line)."""
        return self.templates.fixed(key, **fields)

    def say_key(self, key: str) -> str:
        """The key actually said for ``key`` (a scenario may swap a line in a condition)."""
        return key

    def say(self, key: str, *, intent: str | None = None, highlight: Any = (), remember: bool = True,
            **fields: Any) -> Utterance:
        """Say a varied line of ``key`` (drawn with ``_rng_talk``)."""
        utterance = self.templates.render(self.say_key(key), self._rng_talk, **fields)
        return self.utter(utterance, intent=intent, highlight=highlight, remember=remember)

    def utter(self, utterance: Utterance, *, intent: str | None = None, highlight: Any = (),
              remember: bool = True) -> Utterance:
        """Emit ``utterance`` as a coach line; ``intent`` marks it as an answer, ``highlight`` the cells it
        names (a set is written sorted); remembered for "repeat" unless ``remember`` is false."""
        data: dict[str, Any] = {"text": utterance.text, "template": utterance.template}
        if intent is not None:
            data["intent"] = intent
        if highlight:
            cells = sorted(highlight) if isinstance(highlight, (set, frozenset)) else highlight
            data["highlight"] = [list(c) for c in cells]
        self._emit("coach_utterance", data)
        if remember:
            self.last_line = utterance.text
        return utterance


    # ----------------------------------------------------------------- the shared intents
    def help_line(self) -> tuple[str, dict[str, Any]]:
        """The key and fields of the answer to "help" (default: ``help`` with the suggestions and keys)."""
        return "help", {"suggestions": self.suggestions(), "keys": self.fixed("keys")}

    def suggestions(self) -> str:
        """What can be asked here (default: the ``suggestions`` phrase)."""
        return self.fixed("suggestions")

    @abstractmethod
    def why(self) -> None:
        """Answer "why?" about what the coach said or did last."""

    @abstractmethod
    def where(self) -> None:
        """Answer "where are you?": where the player is, and where the episode stands."""

    @abstractmethod
    def _end_by_quit(self) -> None:
        """End the running episode because the person quit (its ``episode_end``)."""

    #: The key of the line said on "quit".
    goodbye_key = "goodbye"

    def _quit(self) -> None:
        if not self.finished:
            self._end_by_quit()
        self.say(self.goodbye_key, intent="quit")

    def _repeat(self) -> None:
        if self.last_line is None:
            self.say("repeat_nothing", intent="repeat")
        else:
            self.say("repeat", intent="repeat", remember=False, text=self.last_line)

    def _didnt_catch(self) -> None:
        self.say("didnt_catch", intent="unknown", suggestions=self.suggestions())

    def _common(self, name: str) -> bool:
        """Answer one of :data:`COMMON_INTENTS`; False for any other intent."""
        if name == "why":
            self.why()
        elif name == "where_are_you":
            self.where()
        elif name == "repeat":
            self._repeat()
        elif name == "help":
            key, fields = self.help_line()
            self.say(key, intent="help", **fields)
        elif name == "quit":
            self._quit()
        elif name in ("yes", "no"):
            self.say("yes_no_nothing", intent=name)
        else:
            return False
        return True

    @property
    @abstractmethod
    def finished(self) -> bool:
        """The episode is over."""

    @abstractmethod
    def start(self) -> list[Event]:
        """Begin the session: its first events."""
