"""Help that teaches: every option of every command has help and shows its default; examples at the end."""

from __future__ import annotations

import argparse
import json

import pytest

from coachbot.cli import _Help, build_parser, main


def _commands(parser: argparse.ArgumentParser, prefix: str = "coachbot"):
    """``(name, parser)`` for the top level and every subcommand, nested ones included."""
    yield prefix, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, child in action.choices.items():
                yield from _commands(child, f"{prefix} {name}")


COMMANDS = dict(_commands(build_parser()))


def _rendered_help(parser: argparse.ArgumentParser, action: argparse.Action) -> str:
    formatter = parser._get_formatter()
    assert isinstance(formatter, _Help)
    return formatter._expand_help(action)


def test_the_tree_holds_every_command():
    assert {"coachbot play", "coachbot eval logs", "coachbot eval parsec", "coachbot generate"} <= set(COMMANDS)


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_every_option_has_help_and_a_default(name):
    parser = COMMANDS[name]
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for choice in action._choices_actions:
                assert choice.help and choice.help.strip(), f"{name} {choice.dest}: no help"
            continue
        what = f"{name} {'/'.join(action.option_strings) or action.dest}"
        assert action.help and action.help is not argparse.SUPPRESS and action.help.strip(), f"{what}: no help"
        if action.option_strings and action.nargs != 0 and not action.required:
            assert "default" in _rendered_help(parser, action), f"{what}: its help does not show the default"


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_every_command_ends_with_examples(name):
    epilog = COMMANDS[name].epilog or ""
    lines = epilog.splitlines()
    assert lines and lines[0] == "examples:", f"{name}: no examples"
    examples = [line for line in lines[1:] if line.strip()]
    assert 2 <= len(examples) <= 3, f"{name}: {len(examples)} examples"
    assert all(line.startswith("  coachbot") for line in examples), examples
    assert COMMANDS[name].format_help().rstrip().endswith(examples[-1].rstrip())


def test_help_shows_defaults(capsys):
    assert main(["generate", "--help"]) == 0
    out = capsys.readouterr().out
    assert "(default: 40)" in out and "examples:" in out


def test_eval_parsec_is_a_subcommand_with_its_own_flags(capsys):
    # flags of the other mode are refused, not silently ignored
    assert main(["eval", "parsec", "--explanations", "x.tsv", "--html", "r.html"]) == 2
    assert "unrecognized arguments: --html" in capsys.readouterr().err
    assert main(["eval", "logs", "a.mcap", "--ties", "shuffle"]) == 2
    assert "unrecognized arguments: --ties" in capsys.readouterr().err


def test_eval_without_logs_still_means_eval_logs(tmp_path, capsys):
    assert main(["eval", str(tmp_path / "missing.mcap")]) == 2
    assert "missing.mcap: no such file or folder" in capsys.readouterr().err


def test_generate_json_without_output_prints_only_json(capsys):
    assert main(["generate", "evacuation", "--size", "12", "--rooms", "2", "--hallways", "3", "--exits", "1",
                 "--fires", "1", "--json"]) == 0
    out = capsys.readouterr().out
    data = json.loads(out)  # the whole of stdout is one JSON object
    assert data["path"] is None and data["toml"].startswith("#")
    from coachbot.sim.evacuation.building import parse_building

    assert parse_building(data["toml"], "<json>").height == 12


def test_generate_json_with_output_writes_the_file(tmp_path, capsys):
    out = tmp_path / "b.toml"
    assert main(["generate", "evacuation", "--size", "12", "--rooms", "2", "--hallways", "3", "--exits", "1",
                 "--fires", "1", "--json", "-o", str(out)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["path"] == str(out) and "toml" not in data and out.is_file()
