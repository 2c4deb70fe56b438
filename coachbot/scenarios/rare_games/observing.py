"""What the RARE sessions (``sudoku``, ``two-rewards``) say differently in their control conditions,
and what both answer alike in every condition.

In ``control`` and ``none`` the coach keeps its reasoning to itself: every question about its
reasons gets "I'm only observing" (``<prefix>why_<condition>``), and intros, help and "it's over"
promise only what it does there. Both games answer the follow-ups and "guess" (the coach's best
guess of what the player doesn't know) the same way (:func:`answer_alike`). A session ``s`` here
has ``condition``, ``templates``, ``say`` and ``guess``.
"""

from __future__ import annotations


from coachbot.dialogue.intents import QUESTION_INTENTS, Intent
from coachbot.scenarios import follow_ups
from coachbot.scenarios.answers import Speaker

#: What the answers here read of a session besides :class:`~coachbot.scenarios.answers.Speaker`.
USES = ("guess",)

#: Questions about the coach's reasons, answered only in the justification condition: why, the
#: best guess, the figures behind an answer ("details"), and every question intent the
#: ``sudoku_questions`` / ``two_rewards_questions`` modules handle (not the other follow-ups:
#: thanks, the rules, a mark's meaning give nothing of the coach's reasoning away).
REASON_QUESTIONS = ("why", "guess", *QUESTION_INTENTS, "details")


def condition_key(s: Speaker, key: str) -> str:
    """The template for this condition: ``key_<condition>`` when the dialogue files have one, else
    ``key_observing`` (shared by both control conditions) in a control condition, else ``key``."""
    if s.templates.has(f"{key}_{s.condition}"):
        return f"{key}_{s.condition}"
    if s.condition != "justification" and s.templates.has(f"{key}_observing"):
        return f"{key}_observing"
    return key


def observing(s: Speaker, intent: str, prefix: str = "") -> bool:
    """In a control condition, say the coach keeps its reasons to itself (True if it did)."""
    if s.condition == "justification":
        return False
    s.say(f"{prefix}why_{s.condition}", intent=intent)
    return True


def answer_alike(s: Speaker, intent: Intent) -> bool:
    """Answer a follow-up (:mod:`coachbot.scenarios.follow_ups`) or "guess", which both games answer
    the same way (True if it did)."""
    if intent.name in follow_ups.FOLLOW_UP_INTENTS:
        follow_ups.answer(s, intent)
    elif intent.name == "guess":  # the phrasings parse_question does not know ("which rule do you think I don't know?")
        s.say("guess_reply", intent="guess", guess=s.guess())
    else:
        return False
    return True
