"""Reading a typed answer to PARSEC's yes/no questions: yes, no, "I don't know", or not an answer.

"I don't know" is checked first, so "no idea" and "not sure" are not read as a no. An answer
that says both ("yes no", "no... yes") is not an answer: it is asked again.

Example:
    >>> [yes_no(t) for t in ("Yes, the cup", "nope", "no idea", "I'm not sure", "banana", "yes no")]
    ['yes', 'no', 'unsure', 'unsure', None, None]
    >>> [yes_no(t) for t in ("yes, no problem", "yeah no worries", "no, y is wrong")]
    ['yes', 'yes', 'no']
"""

from __future__ import annotations

import re

from coachbot.parsec.search import NO, UNSURE, YES

_UNSURE = re.compile(
    r"\b(i\s*(do\s*n['o]?t|dont|don't)\s*know|don'?t know|not sure|unsure|no idea|dunno|no clue|maybe|perhaps|"
    r"can'?t (say|tell)|cannot (say|tell)|hard to (say|tell)|not certain|who knows|idk|no clue|beats me|"
    r"i'?m not certain|possibly)\b")
_WORD = re.compile(r"[a-z']+")
_YES = {"yes", "y", "yeah", "yea", "yep", "yup", "sure", "ok", "okay", "correct", "right", "exactly", "indeed",
        "affirmative", "definitely", "absolutely", "certainly", "true", "aye", "ja", "si", "oui"}
_NO = {"no", "n", "nope", "nah", "not", "wrong", "incorrect", "negative", "never", "false", "nein"}
#: Words that are a whole answer on their own: one of each in the same reply contradicts itself.
_BARE_YES = {"yes", "y", "yeah", "yea", "yep", "yup"}
_BARE_NO = {"no", "n", "nope", "nah"}
_YES_PHRASES = ("of course", "i think so", "that's it", "thats it", "it is", "it does", "you should", "please do")
_NO_PHRASES = ("i don't think so", "i dont think so", "it isn't", "it doesn't", "don't", "do not")


def yes_no(text: str) -> str | None:
    """``YES``, ``NO``, ``UNSURE``, or None when ``text`` does not answer a yes/no question."""
    t = " ".join(_WORD.findall(text.lower().replace("’", "'")))
    if not t:
        return None
    if _UNSURE.search(t):
        return UNSURE
    if _contradicts(t):
        return None
    if any(t.startswith(p) for p in _NO_PHRASES):
        return NO
    if any(t.startswith(p) for p in _YES_PHRASES):
        return YES
    first = t.split()[0]
    if first in _YES:
        return YES
    if first in _NO:
        return NO
    return None


def _contradicts(t: str) -> bool:
    """A reply made only of bare yes and no words, with both in it ("yes no", "no, yes", "yeah nope").

    "Yes, no problem" or "no, y is wrong" say one thing and then talk on: not a contradiction.
    """
    words = t.split()
    return (all(w in _BARE_YES or w in _BARE_NO for w in words)
            and any(w in _BARE_YES for w in words) and any(w in _BARE_NO for w in words))


def is_unsure(text: str) -> bool:
    """Whether ``text`` says "I don't know" (used for value questions, where anything else is a number)."""
    return bool(_UNSURE.search(" ".join(_WORD.findall(text.lower().replace("’", "'")))))
