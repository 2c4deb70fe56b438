"""Intents of user turns: what the person at the terminal is asking for.

The intent names are fixed so that evaluations can name them (:data:`ALL_INTENTS`; see
``docs/dialogue.md``). Two entry points:

* ``parse(text)`` without a vocabulary covers only the control and question intents every
  session shares (:data:`INTENTS`), exactly as sessions that know no more have always used it;
* ``parse(text, vocabulary)`` (or :class:`Parser`) knows every intent: the contrastive and policy
  questions (``why_not``, ``what_if``, ``what_do_you_do_when``, ``when_do_you``,
  ``why_didnt_you``), the scenario's ``move`` commands and PARSEC's free-text ``explain``, with
  named things grounded into slots through the scenario's
  :class:`~coachbot.dialogue.vocabulary.Vocabulary`.

Typed text is forgiving: apostrophes may be missing ("didnt"), chat spellings are expanded
("u", "wat", "r") and small typos in the question words are corrected ("whta happens").
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from coachbot.dialogue.intent_rules import (CELL_PATTERNS, KEEP, KEYWORDS, RULES, SLANG, alternative_span,
                                            condition_span)

if TYPE_CHECKING:
    from coachbot.dialogue.vocabulary import Vocabulary

_WORD = re.compile(r"[a-z0-9']+")


@dataclass(frozen=True)
class Intent:
    """A parsed user turn.

    Attributes:
        name: One of :data:`ALL_INTENTS` (``"unknown"`` included).
        slots: Grounded entities, e.g. ``{"region": "kitchen"}`` or ``{"alternative": "front"}``.
        text: The text as typed.
    """

    name: str
    slots: dict[str, str] = field(default_factory=dict)
    text: str = ""

    def to_data(self) -> dict:
        return {"intent": self.name, "slots": dict(self.slots)}


#: The intents every session shares (what ``parse(text)`` without a vocabulary returns, or unknown).
INTENTS = ("why", "where_are_you", "help", "repeat", "quit", "yes", "no")
#: The contrastive and policy questions each scenario's ``*_questions`` module answers.
QUESTION_INTENTS = ("why_not", "what_if", "what_do_you_do_when", "when_do_you", "why_didnt_you")
#: Follow-ups every scenario answers: the figures behind the last answer ("details", "how
#: do you know?"), thanks, the rules of the task, what a map symbol means, where the search target
#: probably is. Answered by :mod:`coachbot.scenarios.follow_ups`.
FOLLOW_UP_INTENTS = ("details", "thanks", "rules", "meaning", "where_goal")
#: Every intent name; evaluations name these. ``guess``: "what do you think I know?" (RARE).
ALL_INTENTS = ("why", *QUESTION_INTENTS, "where_are_you",
               "yes", "no", "help", "repeat", "quit", "explain", "move", *FOLLOW_UP_INTENTS, "guess", "unknown")

_PATTERNS: tuple[tuple[str, re.Pattern[str]], ...] = (
    ("quit", re.compile(r"^(quit|exit|bye|goodbye|q|stop the session|end( the)? session)$")),
    ("help", re.compile(r"^(help|\?|h|what can i (say|ask|do)|commands|options)\b")),
    ("repeat", re.compile(r"^(repeat|again|say (that|it) again|pardon|come again|what did you (just )?say)\b")),
    ("where_are_you", re.compile(r"^(where (are|is|am) (you|he|she|they|the evacuee|i|we))\b")),
    ("why", re.compile(r"^(why|how come|what for|explain( (that|yourself|why))?$|reason)\b")),
    ("yes", re.compile(r"^(yes|y|yeah|yep|sure|ok|okay|correct|right)$")),
    ("no", re.compile(r"^(no|n|nope|nah|wrong|not really)$")),
)


def normalise(text: str) -> str:
    """Lower-case, keep word characters and question marks, collapse spaces."""
    words = drop_fillers(_WORD.findall(text.lower().replace("?", " ? ")))
    joined = " ".join(words)
    return "?" if not joined and "?" in text else joined


#: Words people put in front of a question ("ok, why?", "but why not the door?", "hmm... what if
#: I wait?", "quick question: why did that work?"): dropped when a question word follows, so the
#: question is read as one. Not otherwise: "ok" alone, or "ok go north", keeps its meaning.
_FILLERS = frozenset({"ok", "okay", "so", "but", "and", "hmm", "hm", "hmmm", "um", "umm", "uh", "er", "well",
                      "oh", "alright", "right", "then", "wait", "quick", "question", "another", "one", "hey",
                      "coach", "sorry", "also", "actually", "btw"})
_QUESTION_WORDS = frozenset({"why", "what", "whats", "how", "when", "where", "which", "who", "whyy", "wat",
                             "is", "are", "do", "does", "did", "can", "could", "would", "should", "will"})


def drop_fillers(words: list[str]) -> list[str]:
    """``words`` without the fillers in front of a question word.

    Example:
        >>> drop_fillers("ok so why not the door".split()), drop_fillers(["ok"]), drop_fillers("ok go".split())
        (['why', 'not', 'the', 'door'], ['ok'], ['ok', 'go'])
    """
    i = 0
    while i < len(words) and words[i] in _FILLERS:
        i += 1
    return words[i:] if 0 < i < len(words) and words[i] in _QUESTION_WORDS else words


def canonical(text: str) -> str:
    """The form the rules match: lower case, no apostrophes or punctuation, chat words expanded,
    question-word typos corrected.

    Example:
        >>> canonical("Wat happends if u go thru the kitchen??")
        'what happens if you go through the kitchen'
    """
    raw = text.lower().replace("\u2019", "'").replace("'", "")
    out: list[str] = []
    for w in re.findall(r"[a-z0-9]+", raw):
        w = SLANG.get(w, w)
        if " " not in w and w not in KEYWORDS and w not in KEEP and len(w) >= 3 and not w.isdigit():
            w = _correct(w)
        out.extend(w.split())
    return " ".join(drop_fillers(out))


def _correct(word: str) -> str:
    # A swapped pair keeps the letters and the first letter ("waht", "wehre"); otherwise difflib.
    # Three-letter words ("wyh", "hwy") only by one swap of neighbours, anywhere: difflib would
    # turn too many short words into "why".
    if len(word) == 3:
        return next((k for k in KEYWORDS if len(k) == 3 and _one_swap(word, k)), word)
    for k in KEYWORDS:
        if len(k) == len(word) and k[0] == word[0] and sorted(k) == sorted(word) and k != word:
            return k
    close = difflib.get_close_matches(word, KEYWORDS, n=1, cutoff=0.84)
    return close[0] if close else word


def _one_swap(word: str, keyword: str) -> bool:
    """Whether ``word`` is ``keyword`` with two neighbouring letters swapped ("wyh" / "why")."""
    diff = [i for i, (a, b) in enumerate(zip(word, keyword)) if a != b]
    return len(diff) == 2 and diff[1] == diff[0] + 1 and word[diff[0]] == keyword[diff[1]] \
        and word[diff[1]] == keyword[diff[0]]


def parse(text: str, vocabulary: "Vocabulary | None" = None) -> Intent:
    """Return the intent of a user turn; anything unrecognised is ``unknown``, never an error.

    Without ``vocabulary`` only the shared :data:`INTENTS` are recognised (the long-standing
    contract of sessions that handle no more); with one, every intent of :data:`ALL_INTENTS`.

    Example:
        >>> parse("Why did you say that?").name
        'why'
        >>> from coachbot.dialogue.vocabulary import Entity, Vocabulary
        >>> v = Vocabulary("evacuation", (Entity("exit", "front", ("front door",)),), wordnet=False)
        >>> parse("why not the front door?", v).to_data()
        {'intent': 'why_not', 'slots': {'alternative': 'front', 'kind': 'exit'}}
    """
    if vocabulary is None:
        norm = normalise(text)
        for name, pattern in _PATTERNS:
            if pattern.search(norm):
                return Intent(name, {}, text)
        return Intent("unknown", {}, text)
    return Parser(vocabulary).parse(text)


class Parser:
    """The full intent parser for one scenario's vocabulary. See the module docstring.

    Example:
        >>> from coachbot.dialogue.vocabulary import vocabulary_for
        >>> p = Parser(vocabulary_for("treasure"))
        >>> p.parse("go east").to_data(), p.parse("when do you go north?").to_data()
        ({'intent': 'move', 'slots': {'move': 'east'}}, {'intent': 'when_do_you', 'slots': {'action': 'north'}})
    """

    def __init__(self, vocabulary: "Vocabulary"):
        self.vocabulary = vocabulary

    def parse(self, text: str) -> Intent:
        if not isinstance(text, str):
            return Intent("unknown", {}, str(text))
        if len(text) > MAX_CHARS:  # nobody types this much in one line; bounded before any regex runs
            return Intent("unknown", {}, text)
        canon = canonical(text)
        if not canon:
            return Intent("help" if "?" in text else "unknown", {}, text)
        move = self._move(text)
        if move is not None:
            return Intent("move", move, text)
        symbol = _symbol(text)
        if symbol is not None and re.match(r"^what (is|are|does|do)\b", canon):  # "what is the ! on the map?"
            return Intent("meaning", {"symbol": symbol}, text)
        for name, pattern in RULES:
            if pattern.search(canon):
                return Intent(name, self._slots(name, text, canon), text)
        if self.vocabulary.free_text == "explain" and re.search(r"[a-z]{2}", canon):
            slots = {"text": text.strip()}
            obj = self.vocabulary.ground(canon, ("object",))
            if obj is not None:
                slots["object"] = obj.id
            return Intent("explain", slots, text)
        return Intent("unknown", {}, text)

    # ------------------------------------------------------------------ moves
    def _move(self, text: str) -> dict[str, str] | None:
        kind = self.vocabulary.moves
        if kind == "grid":
            from coachbot.dialogue.moves import parse_grid_move  # noqa: PLC0415  (moves imports this module)

            action = parse_grid_move(text)
            return {"move": action} if action else None
        if kind == "search":
            from coachbot.dialogue.search_moves import parse_move  # noqa: PLC0415

            m = parse_move(text)
            if m is None:
                return None
            return {"move": m.direction} if m.kind == "move" else {"move": m.kind}
        if kind == "sudoku":
            from coachbot.dialogue.moves import MoveError, parse_sudoku_move  # noqa: PLC0415

            m = parse_sudoku_move(text, self.vocabulary.colours, self.vocabulary.letters)
            if m is None:
                return None
            if isinstance(m, MoveError):
                return {"move": "invalid", "reason": m.reason, "word": m.word}
            slots = {"move": m.kind}
            if m.colour is not None:
                slots["colour"] = self.vocabulary.colours[m.colour].lower()
            if m.cell is not None:
                slots["cell"] = f"{m.cell[0] + 1},{m.cell[1] + 1}"
            return slots
        return None

    # ------------------------------------------------------------------ slots
    def _slots(self, name: str, text: str, canon: str) -> dict[str, str]:
        v = self.vocabulary
        canon = _without_cells(canon)  # "row 2, column 3": its numbers name a cell, not a digit or a reward
        if name == "meaning":
            return self._meaning(canon)
        if name == "why_not":
            span = alternative_span(canon)
            kinds = tuple({e.kind for e in v.entities} - {"action"})  # a domain's verbs go in their own slot
            ent = v.ground(span, kinds, wordnet=False) or v.ground(canon, kinds, wordnet=False) or v.ground(span, kinds)
            slots = {"alternative": ent.id, "kind": ent.kind} if ent else {}
            # A colour is placed on a cell: "why not red at row 1 column 1?" names both.
            wanted = "alternative" not in slots or slots.get("kind") == "colour"
            return slots | self._cell(text, wanted) | self._action(canon)
        if name in ("what_if", "what_do_you_do_when", "when_do_you", "why_didnt_you"):
            span = condition_span(canon) if name == "what_do_you_do_when" else canon
            slots: dict[str, str] = {}
            places = ("region", "exit", "colour", "object", "reward")
            if name in ("when_do_you", "why_didnt_you"):
                d = v.ground(span, ("direction",), wordnet=False)
                place = v.ground(span, places, wordnet=False)
                padded = f" {span} "
                named_place = place is not None and any(
                    len(p.split()) > 1 and f" {p} " in padded for p in place.phrases)  # "the west exit"
                if d is not None and not named_place:
                    slots["action"] = d.id
            if "action" not in slots:
                slots |= self._action(canon)
            # Exact and fuzzy matches of any kind first; WordNet (slow to load, loose) only when
            # nothing at all was named, and not for "why didn't you warn them" (about the coach).
            ent = v.ground(span, places, wordnet=False)
            if ent is not None and ent.id == slots.get("action"):
                ent = None  # "go west" named the action, not also the west exit
            direction = None if ent or "action" in slots else v.ground(span, ("direction",), wordnet=False)
            if ent is None and direction is None and "action" not in slots and name != "why_didnt_you":
                ent = v.ground(span, places)
            if ent is not None:
                slots[ent.kind] = ent.id
            elif direction is not None:
                slots["direction"] = direction.id
            return slots | self._cell(text, True)
        return {}

    def _meaning(self, canon: str) -> dict[str, str]:
        # "what do the arrows mean" -> "arrows"; "what does the red colour mean" -> "red colour".
        m = re.match(r"^what (?:does|do|is|are|did) (?:the |this |that |a |an |those |these )?(.*?) ?"
                     r"(?:mean|means|stand for|stands for|represent|represents|signify|signifies|indicate)\b", canon)
        words = m.group(1).strip() if m else ""
        return {"symbol": words} if words else {}

    def _action(self, canon: str) -> dict[str, str]:
        # A domain's own verbs (cleaning: "throw away", "leave"), named alongside the thing they act on.
        ent = self.vocabulary.ground(canon, ("action",), wordnet=False)
        return {"action": ent.id} if ent is not None else {}

    @staticmethod
    def _cell(text: str, wanted: bool) -> dict[str, str]:
        if not wanted:
            return {}
        for pattern in CELL_PATTERNS:
            m = pattern.search(text.lower())
            if m:
                return {"cell": f"{_number(m.group(1))},{_number(m.group(2))}"}
        return {}


#: The longest chat line parsed (characters); a longer one is "unknown" (the CLI and transcripts refuse it).
MAX_CHARS = 2000

#: Digits converted with int(): longer numbers stay strings (Python refuses int() of more than 4,300
#: digits, and no board, count or colour is that big), so a huge number costs nothing and never crashes.
MAX_DIGITS = 9


def _number(digits: str) -> str:
    """``"007"`` -> ``"7"``; a number of more than :data:`MAX_DIGITS` digits is kept as its digits."""
    if len(digits) <= MAX_DIGITS:
        return str(int(digits))
    return digits.lstrip("0") or "0"


#: A map mark typed on its own: one character that is neither a letter nor a digit ("!", "○", "#"),
#: or a single letter in quotes ("'X'"). Sentence punctuation at the end is not one.
_MARK = re.compile(r"(?:^|\s)[\"'`“‘]?([^\w\s\"'`“”‘’?.,]|\w(?=[\"'`”’]))[\"'`”’]?(?=\s|[?.!]*$)")


def _symbol(text: str) -> str | None:
    """The map mark a question names, if any: "what does ! mean?" -> "!"; "thanks!" -> None."""
    body = text.strip()
    m = _MARK.search(body)
    return m.group(1) if m else None


def _without_cells(canon: str) -> str:
    for pattern in CELL_PATTERNS:
        canon = pattern.sub(" ", canon)
    return " ".join(canon.split())
