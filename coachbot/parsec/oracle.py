"""A simulated user who knows the one constraint that repairs the skill, and answers truthfully.

The oracle (4.4.1's evaluation user) gives a fixed explanation, says yes to a node exactly when
the target constraint contains everything the node is about, and states the lifted value as
text ("40 cm") when asked for it; asked for the number of a constraint that is not its target
(a yes someone else gave), it says no, which withdraws that constraint.

Example:
    >>> from coachbot.parsec.tree import Node
    >>> o = Oracle(Constraint("min_distance", ("cup", "user", "distance")), {"cup": "objects",
    ...            "user": "humans", "distance": "distance"}, "too close", values={2: "40 cm"})
    >>> o.confirms(Node("type:humans", "type", type="humans")), o.confirms(Node("cup+laptop", "params", 2,
    ...            values=("cup", "laptop")))
    (True, False)
"""

from __future__ import annotations

from collections.abc import Callable, Generator
from dataclasses import dataclass, field
from typing import Any

from coachbot.parsec.loop import AskValue, Explain, ParsecResult
from coachbot.parsec.search import NO, YES, Confirm
from coachbot.parsec.tree import Node
from coachbot.parsec.vocabulary import Constraint


@dataclass(frozen=True)
class Oracle:
    """Answers for ``target``.

    Attributes:
        target: The constraint that repairs the skill (lifted arguments as placeholders).
        type_of: Each value's type.
        explanation: What the oracle says when asked what went wrong.
        values: The text it gives for each lifted argument position, e.g. ``{2: "40 cm"}``.
    """

    target: Constraint
    type_of: dict[str, str]
    explanation: str
    values: dict[int, str] = field(default_factory=dict)

    def confirms(self, node: Node) -> bool:
        """Whether everything ``node`` is about is part of the target."""
        if node.kind == "type":
            return any(self.type_of.get(a) == node.type for a in self.target.args)
        if node.kind == "constraint":
            c = node.constraint
            return c is not None and (c.function, c.args) == (self.target.function, self.target.args)
        return set(node.values) <= set(self.target.args)

    def answer(self, item: Any) -> Any:
        """The reply to whatever the PARSEC generator yielded (None for what needs no reply)."""
        if isinstance(item, Explain):
            return self.explanation
        if isinstance(item, Confirm):
            return YES if self.confirms(item.node) else NO
        if isinstance(item, AskValue):
            # a number for its own target; a constraint it never wanted (someone else said yes) it withdraws
            mine = (item.constraint.function, item.constraint.args) == (self.target.function, self.target.args)
            return self.values.get(item.position, NO) if mine else NO
        return None


def drive(loop: Generator[Any, Any, ParsecResult], reply: Callable[[Any], Any]) -> ParsecResult:
    """Run a PARSEC generator to its end, answering every item with ``reply(item)``."""
    answer = None
    while True:
        try:
            item = loop.send(answer)
        except StopIteration as stop:
            return stop.value
        answer = reply(item)
