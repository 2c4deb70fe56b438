"""Answering goes through a narrow protocol: each answering module declares, as a ``Protocol``, the
members of a session it uses, and every session that answers through it has each of them.

The modules' functions take ``s`` typed with that protocol and use only public members (no ``s._x``),
so what a session must offer its answers is written down in one place and checked here, for every
registered scenario and each of its conditions.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import re
from pathlib import Path

import pytest

import coachbot
from coachbot.registry import SCENARIOS, open_scenario

ROOT = Path(coachbot.__file__).parent / "scenarios"

#: answering module -> its protocol and the scenarios whose sessions answer through it.
USERS = {
    "coachbot.scenarios.answers": ("Speaker", tuple(SCENARIOS)),
    "coachbot.scenarios.rare_games.observing": ("Observer", ("sudoku", "two-rewards")),
    "coachbot.scenarios.evacuation.questions": ("Asked", ("evacuation",)),
    "coachbot.scenarios.reward_tasks.questions": ("Asked", ("navigation", "fire-rescue", "cleaning")),
    "coachbot.scenarios.rare_games.sudoku_questions": ("Asked", ("sudoku",)),
    "coachbot.scenarios.rare_games.two_rewards_questions": ("Asked", ("two-rewards",)),
    "coachbot.scenarios.search_games.questions": ("Asked", ("minesweeper", "treasure")),
    "coachbot.scenarios.search_games.map_questions": ("Asked", ("minesweeper", "treasure")),
    "coachbot.scenarios.tabletop.questions": ("Asked", ("tabletop",)),
}


def _members(module: str, protocol: str) -> set[str]:
    cls = getattr(importlib.import_module(module), protocol)
    return set(cls.__annotations__)


@pytest.mark.parametrize("module", sorted(USERS))
def test_the_protocol_lists_every_member_the_module_uses(module):
    """Every ``s.x`` in the module is a member of its protocol, and none is private."""
    protocol, _ = USERS[module]
    tree = ast.parse(inspect.getsource(importlib.import_module(module)))
    used = {n.attr for n in ast.walk(tree)
            if isinstance(n, ast.Attribute) and isinstance(n.value, ast.Name) and n.value.id == "s"}
    assert used - _members(module, protocol) == set()
    assert [m for m in used if m.startswith("_")] == []


@pytest.mark.parametrize("module", sorted(USERS))
def test_every_s_parameter_is_typed_with_the_protocol(module):
    protocol, _ = USERS[module]
    source = inspect.getsource(importlib.import_module(module))
    untyped = re.findall(r"^def (\w+)\(s[,)]", source, flags=re.M)
    other = [name for name, hint in re.findall(r"^def (\w+)\(s: ([\w.]+)", source, flags=re.M) if hint != protocol]
    assert untyped == [] and other == []


@pytest.mark.parametrize("scenario_id", sorted(SCENARIOS))
def test_each_session_has_what_its_answers_use(scenario_id):
    scenario = SCENARIOS[scenario_id]
    for condition in scenario.conditions:
        session = open_scenario(scenario_id, seed=0, condition=condition)
        session.start()
        for module, (protocol, users) in USERS.items():
            if scenario_id in users:
                missing = sorted(m for m in _members(module, protocol) if not hasattr(session, m))
                assert missing == [], f"{scenario_id} ({condition}) lacks {missing} that {module} uses"


def test_no_answering_module_reaches_into_a_session():
    """No ``s._x`` anywhere in the scenarios' modules (the sessions' own ``self._x`` is theirs)."""
    hits = [f"{p.relative_to(ROOT)}:{i}" for p in sorted(ROOT.rglob("*.py"))
            for i, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1)
            if re.search(r"\bs\._[a-z]", line)]
    assert hits == []
