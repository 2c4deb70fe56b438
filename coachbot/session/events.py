"""Session events: the append-only stream a session is made of.

A session's inputs are ``user_turn`` events; everything else is an output of the coach or the
world. Replay feeds the recorded inputs to a fresh session and compares the outputs. Each event
kind is one MCAP topic (``/coachbot/<kind>``) whose messages are JSON objects
``{"turn": int, "data": {...}}`` validated by the JSON Schema in :data:`EVENT_SCHEMAS`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

TOPIC_PREFIX = "/coachbot/"
INPUT_KIND = "user_turn"


@dataclass(frozen=True)
class Event:
    """One thing that happened in a session.

    Attributes:
        kind: The event kind, e.g. ``"coach_utterance"``; also the MCAP topic suffix.
        turn: The index of the user turn that produced this event (0 for the session start).
        data: JSON-serialisable payload.
    """

    kind: str
    turn: int
    data: dict[str, Any] = field(default_factory=dict)

    @property
    def topic(self) -> str:
        return TOPIC_PREFIX + self.kind

    def to_json(self) -> bytes:
        """Encode as the MCAP message body: canonical JSON, keys sorted, so replays compare by bytes."""
        return json.dumps({"turn": self.turn, "data": self.data}, sort_keys=True, separators=(",", ":")).encode()

    @classmethod
    def from_json(cls, topic: str, body: bytes) -> "Event":
        obj = json.loads(body)
        kind = topic[len(TOPIC_PREFIX):] if topic.startswith(TOPIC_PREFIX) else topic
        return cls(kind=kind, turn=int(obj["turn"]), data=dict(obj.get("data", {})))


def _obj(properties: dict[str, Any], required: list[str]) -> dict[str, Any]:
    return {
        "type": "object",
        "properties": {
            "turn": {"type": "integer", "minimum": 0},
            "data": {"type": "object", "properties": properties, "required": required},
        },
        "required": ["turn", "data"],
    }


_CELL = {"type": "array", "items": {"type": "integer"}, "minItems": 2, "maxItems": 2}
_CELLS = {"type": "array", "items": _CELL}

#: JSON Schema of each event kind's message. Kinds not listed use :data:`GENERIC_SCHEMA`.
EVENT_SCHEMAS: dict[str, dict[str, Any]] = {
    "session_started": _obj(
        {"scenario": {"type": "string"}, "domain": {"type": "string"}, "seed": {"type": "integer"},
         "condition": {"type": "string"}},
        ["scenario", "seed"],
    ),
    "user_turn": _obj(
        {"kind": {"enum": ["tick", "say"]}, "text": {"type": "string"}},
        ["kind"],
    ),
    "observation": _obj(
        {"what": {"type": "string"}, "cells": _CELLS},
        ["what"],
    ),
    "world_step": _obj(
        {"position": _CELL, "action": {"type": "string"}, "reward": {"type": "number"},
         "slipped": {"type": "boolean"}, "step": {"type": "integer"}},
        ["position", "action", "reward", "step"],
    ),
    "belief": _obj(
        {"known_exits": {"type": "array", "items": {"type": "string"}}, "known_fires": _CELLS,
         "plan": _CELLS, "plan_return": {"type": "number"}},
        ["plan"],
    ),
    "decision": _obj(
        {"speak": {"type": "boolean"}, "reason": {"type": "string"}, "numbers": {"type": "object"}},
        ["speak", "reason"],
    ),
    "coach_utterance": _obj(
        {"text": {"type": "string"}, "template": {"type": "string"}, "intent": {"type": "string"},
         "highlight": _CELLS},
        ["text", "template"],
    ),
    "system_message": _obj({"text": {"type": "string"}}, ["text"]),
    # the turn manager's record of each turn: what spoke, waited, was dropped, stayed silent
    "turn_plan": _obj(
        {"spoke": {"type": "array"}, "deferred": {"type": "array"}, "dropped": {"type": "array"},
         "silent": {"type": "array"}, "answers": {"type": "integer"}},
        ["spoke", "deferred", "dropped", "silent", "answers"],
    ),
    # questions (every scenario): the figures behind a why-not / what-if / policy-query answer
    "question": _obj({"intent": {"type": "string"}, "slots": {"type": "object"}, "numbers": {"type": "object"}},
                     ["intent", "numbers"]),
    # search games (minesweeper, treasure): the shared PMF, MARS recommendations, justifications
    "pmf": _obj({"values": {"type": "array", "items": {"type": "number"}}, "entropy": {"type": "number"}},
                ["values"]),
    "recommendation": _obj(
        {"path": _CELLS, "actions": {"type": "array", "items": {"type": "string"}},
         "goal": {"anyOf": [_CELL, {"type": "null"}]}, "goal_prob": {"type": "number"}, "value": {"type": "number"}},
        ["path", "actions", "goal"],
    ),
    "justification": _obj(
        {"kind": {"enum": ["global_policy", "local_policy", "global_environment", "local_environment"]},
         "numbers": {"type": "object"}, "old_path": _CELLS, "new_path": _CELLS},
        ["kind", "numbers"],
    ),
    # RARE (sudoku, two-rewards): the belief over comprehension hypotheses after each observed move
    "comprehension": _obj(
        {"moves": {"type": "integer"}, "observation": {"enum": ["bayes", "thesis"]},
         "hypotheses": {"type": "array", "items": {"type": "object", "properties": {
             "h": {"type": "integer"}, "label": {"type": "string"}, "p": {"type": "number"},
             "lacks": {"type": "array", "items": {"type": "string"}},
             "imagines": {"type": "array", "items": {"type": "string"}}}}},
         "marginals": {"type": "object"}, "map": {"type": "integer"}, "log_likelihood": {"type": "number"}},
        ["moves", "hypotheses", "marginals", "map"],
    ),
    # PARSEC (tabletop): runs of the skill, the explanation's scores, questions, answers, constraints
    "parsec_run": _obj(
        {"round": {"type": "integer"}, "constraints": {"type": "array", "items": {"type": "string"}},
         "planned": {"type": "boolean"}, "success": {"type": "boolean"}, "steps": {"type": "integer"},
         "path": {"type": "array", "items": {"type": "array", "items": {"type": "number"}}},
         "failure": {"anyOf": [{"type": "null"}, {"type": "object"}]}},
        ["round", "constraints", "planned", "success", "steps"],
    ),
    "parsec_ranking": _obj(
        {"round": {"type": "integer"}, "explanation": {"type": "string"}, "guessing": {"type": "boolean"},
         "wordnet": {"type": "boolean"}, "matches": {"type": "object"}, "top": {"type": "array"},
         "could_change_plan": {"anyOf": [{"type": "null"}, {"type": "array", "items": {"type": "string"}}]},
         "entropy_bits": {"type": "number", "minimum": 0}},
        ["round", "explanation", "guessing", "matches"],
    ),
    "parsec_question": _obj(
        {"kind": {"enum": ["explain", "confirm", "value"]}, "number": {"type": "integer"},
         "node": {"type": "string"}, "score": {"type": ["number", "null"]},
         "probability": {"type": "number", "minimum": 0, "maximum": 1}},
        ["kind", "number"],
    ),
    "parsec_answer": _obj(
        {"number": {"type": "integer"}, "answer": {"type": "string"}, "by": {"enum": ["user", "simulated"]}},
        ["number", "answer", "by"],
    ),
    "parsec_constraint": _obj(
        {"constraint": {"type": "string"}, "signature": {"type": "string"}, "numbers": {"type": "array"}},
        ["constraint", "signature"],
    ),
    "repair_end": _obj(
        {"outcome": {"enum": ["repaired", "already_fine", "exhausted", "gave_up", "quit"]},
         "questions": {"type": "integer"}, "value_questions": {"type": "integer"}, "rounds": {"type": "integer"},
         "constraints": {"type": "array", "items": {"type": "string"}}},
        ["outcome", "questions", "rounds"],
    ),
    "episode_end": _obj(
        {"outcome": {"enum": ["exit", "fire", "timeout", "quit", "cleared", "solved", "unsolvable", "terminal",
                                 "goal", "trap", "rescued"]},
         "steps": {"type": "integer"},
         "return": {"type": "number"}},
        ["outcome", "steps"],
    ),
}

GENERIC_SCHEMA: dict[str, Any] = {
    "type": "object",
    "properties": {"turn": {"type": "integer"}, "data": {"type": "object"}},
    "required": ["turn", "data"],
}


def schema_for(kind: str) -> dict[str, Any]:
    """Return the JSON Schema of an event kind's MCAP message."""
    return EVENT_SCHEMAS.get(kind, GENERIC_SCHEMA)
