"""Answering goes through a narrow protocol: every answer takes ``s`` typed as the shared
:class:`~coachbot.scenarios.answers.Speaker` (the conversation's public face), and each answering
module names what else it reads of a session in its ``USES``. Every session that answers through a
module has each of those members, and no answer touches a private one (no ``s._x``).

So what a session must offer its answers is written down in one place per module and checked here,
for every registered scenario and each of its conditions.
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
from coachbot.scenarios.answers import Speaker

ROOT = Path(coachbot.__file__).parent / "scenarios"

#: answering module -> the scenarios whose sessions answer through it.
USERS = {
    "coachbot.scenarios.answers": tuple(SCENARIOS),
    "coachbot.scenarios.follow_ups": tuple(SCENARIOS),
    "coachbot.scenarios.rare_games.observing": ("sudoku", "two-rewards"),
    "coachbot.scenarios.evacuation.questions": ("evacuation",),
    "coachbot.scenarios.reward_tasks.questions": ("navigation", "fire-rescue", "cleaning"),
    "coachbot.scenarios.rare_games.sudoku_questions": ("sudoku",),
    "coachbot.scenarios.rare_games.two_rewards_questions": ("two-rewards",),
    "coachbot.scenarios.search_games.questions": ("minesweeper", "treasure"),
    "coachbot.scenarios.search_games.map_questions": ("minesweeper", "treasure"),
    "coachbot.scenarios.tabletop.questions": ("tabletop",),
}
SPEAKER = {*Speaker.__annotations__, *(name for name in vars(Speaker) if not name.startswith("_"))}


def _members(module: str) -> set[str]:
    """What ``module`` may use of a session: the shared Speaker and its own ``USES``."""
    return SPEAKER | set(getattr(importlib.import_module(module), "USES", ()))


@pytest.mark.parametrize("module", sorted(USERS))
def test_the_module_names_every_member_it_uses(module):
    """Every ``s.x`` in the module is the Speaker's or in the module's ``USES``, and none is private."""
    tree = ast.parse(inspect.getsource(importlib.import_module(module)))
    used = {n.attr for n in ast.walk(tree)
            if isinstance(n, ast.Attribute) and isinstance(n.value, ast.Name) and n.value.id == "s"}
    assert used - _members(module) == set()
    assert set(getattr(importlib.import_module(module), "USES", ())) <= used  # and names nothing it does not use
    assert [m for m in used if m.startswith("_")] == []


@pytest.mark.parametrize("module", sorted(USERS))
def test_every_s_parameter_is_typed_with_the_protocol(module):
    source = inspect.getsource(importlib.import_module(module))
    untyped = re.findall(r"^def (\w+)\(s[,)]", source, flags=re.M)
    other = [name for name, hint in re.findall(r"^def (\w+)\(s: ([\w.]+)", source, flags=re.M) if hint != "Speaker"]
    assert untyped == [] and other == []


@pytest.mark.parametrize("scenario_id", sorted(SCENARIOS))
def test_each_session_has_what_its_answers_use(scenario_id):
    scenario = SCENARIOS[scenario_id]
    for condition in scenario.conditions:
        session = open_scenario(scenario_id, seed=0, condition=condition)
        session.start()
        for module, users in USERS.items():
            if scenario_id in users:
                missing = sorted(m for m in _members(module) if not hasattr(session, m))
                assert missing == [], f"{scenario_id} ({condition}) lacks {missing} that {module} uses"


def test_no_answering_module_reaches_into_a_session():
    """No ``s._x`` anywhere in the scenarios' modules (the sessions' own ``self._x`` is theirs)."""
    hits = [f"{p.relative_to(ROOT)}:{i}" for p in sorted(ROOT.rglob("*.py"))
            for i, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1)
            if re.search(r"\bs\._[a-z]", line)]
    assert hits == []
