"""Domain files: values out of range or of the wrong type are DomainErrors naming file:line [key]."""

from pathlib import Path

import pytest

from coachbot.errors import DomainError
from coachbot.registry import domains_dir
from coachbot.sim.gridworld.domain import parse_two_rewards
from coachbot.sim.sudoku.board import parse_sudoku
from coachbot.sim.tabletop.domain import parse_tabletop
from coachbot.sim.treasure import parse_treasure


def _text(*parts: str) -> str:
    return (domains_dir() / Path(*parts)).read_text(encoding="utf-8")


def _line_of(text: str, needle: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), start=1) if line.startswith(needle))


MAZE = _text("treasure", "maze_random.toml")


@pytest.mark.parametrize("key,bad", [
    ("human_beta", "-99999"), ("human_beta", "1e308"), ("human_beta", "nan"), ("human_alpha", "-0.5"),
    ("robot_alpha", "inf"), ("robot_beta", "2e6"),
])
def test_treasure_reward_weights_are_range_checked(key: str, bad: str) -> None:
    text = "\n".join(f"{key} = {bad}" if line.startswith(f"{key} =") else line for line in MAZE.splitlines())
    with pytest.raises(DomainError) as err:
        parse_treasure(text, "maze_random.toml")
    assert err.value.key == f"mars.{key}" and err.value.line == _line_of(MAZE, f"{key} =")
    assert str(err.value).startswith(f"maze_random.toml:{err.value.line} [mars.{key}]: ")
    assert "finite number" in str(err.value) or "weight in [0, 1000000]" in str(err.value)


def test_treasure_voi_weights_point_at_their_own_line() -> None:
    # `beta` also ends robot_beta and human_beta: the error must point at [voi] beta, not at them.
    text = MAZE.replace("\nbeta = 1.0", "\nbeta = -1.0")
    with pytest.raises(DomainError) as err:
        parse_treasure(text, "maze_random.toml")
    assert err.value.key == "voi.beta" and err.value.line == _line_of(MAZE, "beta = 1.0")
    assert "must be a weight in [0, 1000000], got -1.0" in str(err.value)


def test_treasure_scores_and_name_are_checked() -> None:
    with pytest.raises(DomainError, match=r"\[game.lost_points\]: must be a score in \[-1000000, 1000000\]"):
        parse_treasure(MAZE.replace("lost_points = ", "lost_points = -1e300 #"), "m.toml")
    name_line = next(line for line in MAZE.splitlines() if line.startswith("name ="))
    with pytest.raises(DomainError, match=r"m.toml:6 \[scenario.name\]: expected a non-empty string, got 5"):
        parse_treasure(MAZE.replace(name_line, "name = 5"), "m.toml")


@pytest.mark.parametrize("parse,parts,key_line", [
    (parse_sudoku, ("sudoku", "thesis.toml"), "description ="),
    (parse_two_rewards, ("two-rewards", "fig32.toml"), "description ="),
])
def test_rare_description_must_be_a_string(parse, parts, key_line) -> None:
    text = _text(*parts)
    old = next(line for line in text.splitlines() if line.startswith(key_line))
    with pytest.raises(DomainError) as err:
        parse(text.replace(old, "description = 5"), parts[-1])
    assert err.value.key == "scenario.description" and err.value.line == _line_of(text, key_line)
    assert str(err.value).endswith("expected a string, got 5")


def test_tabletop_range_errors_say_at_least() -> None:
    text = _text("tabletop", "handoff.toml")
    with pytest.raises(DomainError) as err:
        parse_tabletop(text.replace("comfort = 10", "comfort = -3"), "handoff.toml")
    message = str(err.value)
    assert "must be at least 0, got -3" in message and "None" not in message
    assert err.value.line == _line_of(text, "comfort = 10")


def test_tabletop_bounded_range_errors_keep_both_ends() -> None:
    text = _text("tabletop", "handoff.toml")
    width = next(line for line in text.splitlines() if line.startswith("width ="))
    with pytest.raises(DomainError, match=r"world.width must be in \[10, 1000\], got 5"):
        parse_tabletop(text.replace(width, "width = 5"), "handoff.toml")
