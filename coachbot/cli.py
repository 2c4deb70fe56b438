"""``coachbot``: the command line. Every command imports what it needs only when it runs.

``coachbot --help`` therefore loads no torch, pulp or nltk, and starts fast.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any, NoReturn

from coachbot import __version__
from coachbot.errors import CoachbotError, LogError, read_text
from coachbot.limits import MAX_GENERATED, MAX_MAP_SIDE, MAX_TRIALS


def _print_json(obj: Any) -> None:
    sys.stdout.write(json.dumps(obj, sort_keys=True, default=str) + "\n")


def _counted(n: int, noun: str) -> str:
    """``1 user turn``, ``2 user turns``."""
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


# --------------------------------------------------------------------------- argument checks
class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (rc 2) in the same shape as every other coachbot error."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _int_at_least(low: int, expected: str, high: int | None = None) -> Callable[[str], int]:
    """An argparse ``type`` for a whole number >= ``low`` (and <= ``high``); ``expected`` words the rule.

    The digits are counted before int() (coachbot.limits.MAX_DIGITS), so a huge number is an error, not
    an OverflowError or a ValueError from Python's int-string limit.
    """
    from coachbot.limits import MAX_DIGITS

    def parse(text: str) -> int:
        shown = text if len(text) <= 30 else f"{text[:30]}... ({len(text)} characters)"
        if len(text.strip().lstrip("+-")) > MAX_DIGITS:
            raise argparse.ArgumentTypeError(f"expected {expected}, got {shown!r} (more than {MAX_DIGITS} digits)")
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {expected}, got {shown!r}") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"expected {expected}, got {value}")
        if high is not None and value > high:
            raise argparse.ArgumentTypeError(f"expected {expected} and at most {high}, got {value}")
        return value

    return parse


_count = _int_at_least(0, "a whole number, 0 or more")
_generated = _int_at_least(0, "a whole number, 0 or more", MAX_GENERATED)
_seed = _count
_positive = _int_at_least(1, "a whole number, 1 or more")


def _log_arg(args: argparse.Namespace) -> Path | None:
    """``--log`` as a path (None if not given); ``--log ""`` is an error, never a silent fallback to logs/."""
    if args.log is None:
        return None
    if not args.log.strip():
        raise LogError("--log: empty path; expected a file path for the session log, e.g. logs/session.mcap")
    return Path(args.log)


def _log_target(path: Path, overwrite: bool) -> Path:
    """Check a session log can go to ``path`` before anything runs; with ``overwrite``, clear the old one."""
    from coachbot.session.recorder import check_log_path

    try:
        check_log_path(path, overwrite=overwrite)
    except LogError as exc:
        raise LogError(f"--log {exc}") from None
    if overwrite:
        path.unlink(missing_ok=True)
    return path


def _logs_folder(folder: str | None, overwrite: bool) -> None:
    """``study --logs DIR``: refuse a folder that already holds session logs, unless ``overwrite``."""
    if folder is None:
        return
    path = Path(folder)
    if path.exists() and not path.is_dir():
        raise CoachbotError(f"--logs {folder}: is a file; expected a folder for the session logs")
    old = sorted(path.glob("*.mcap")) if path.is_dir() else []
    if old and not overwrite:
        raise CoachbotError(f"--logs {folder}: already holds {len(old)} session log(s) (e.g. {old[0].name}); "
                            "refusing to overwrite them (give an empty folder, or --overwrite to replace them)")
    for log in old:
        log.unlink()


# --------------------------------------------------------------------------- play / demo
def _play(args: argparse.Namespace) -> int:
    from coachbot.paths import default_log_path
    from coachbot.registry import DEFAULT_SCENARIO, open_scenario

    target = args.scenario or DEFAULT_SCENARIO
    if getattr(args, "pick", False):
        from coachbot.tui.lines import line
        from coachbot.tui.picker import pick_scenario

        if not sys.stdout.isatty():
            print(f"coachbot: error: {line('picker_needs_terminal')}", file=sys.stderr)
            return 2
        target = pick_scenario()
        if target is None:
            return 0
    if args.headless or not sys.stdout.isatty():
        session = open_scenario(target, seed=args.seed, condition=args.condition)
        log = _log_target(_log_arg(args) or default_log_path(session.scenario, args.seed), args.overwrite)
        return _headless(session, log, json_output=getattr(args, "json", False))
    from coachbot.tui.app import run_app

    # The scenario, the domain file's name and the condition are checked here (their errors before the
    # TUI opens); the domain is parsed and the session made by the TUI once its first frame is on
    # screen, behind "getting ready…" (a domain loader imports numpy and scipy, a session its models;
    # a bad domain file then ends the TUI with the same one-line error).
    make_session, scenario_id = tui_session_maker(target, args.seed, args.condition)
    log = _log_target(_log_arg(args) or default_log_path(scenario_id, args.seed), args.overwrite)
    path, code = run_app(make_session, log)
    if path is not None:
        print(f"session log: {path}")
    from coachbot.tui.turn_queue import leave_background_work

    leave_background_work(code)  # a warm-up still loading models must not delay the exit
    return code


def tui_session_maker(target: str, seed: int, condition: str | None):
    """A function making the session of ``target``, and its scenario id.

    The scenario, the file (found, readable, UTF-8) and the condition are checked now; the domain is
    parsed by the function, on the TUI's worker thread (its loader imports numpy, often scipy).
    """
    from coachbot.errors import CoachbotError as _Error
    from coachbot.errors import read_text
    from coachbot.registry import resolve

    scenario, path = resolve(target)
    text = read_text(path)
    if condition is not None and condition not in scenario.conditions:
        raise _Error(f"unknown condition {condition!r} for {scenario.id}; expected one of "
                     f"{', '.join(scenario.conditions)}")

    def make():
        from coachbot.registry import create_session, load_domain

        domain = load_domain(scenario, text, str(path))
        return create_session(scenario, domain, seed=seed, condition=condition)

    return make, scenario.id


def _headless(session, log: Path, *, json_output: bool = False) -> int:
    """Play the session without a terminal UI: autoplay, and ask the coach why when it speaks."""
    from rich.console import Console
    from rich.markup import escape

    from coachbot.session.runner import SessionRunner
    from coachbot.session.printer import print_events
    from coachbot.session.turns import UserTurn

    console = Console(stderr=json_output)
    console.rule(f"coachbot {__version__} · {session.scenario} · seed {session.seed} · headless demo")
    def warned(events) -> bool:
        return any(e.kind == "decision" and e.data["speak"] for e in events)

    with SessionRunner(session, log) as runner:
        events = runner.start()
        print_events(console, events)
        while True:
            if warned(events):
                print_events(console, runner.step(UserTurn.say("why?")))
            if runner.finished:
                break
            events = runner.step(UserTurn.tick())
            print_events(console, events, steps=True)
        print_events(console, runner.step(UserTurn.say("where are you?")))
        end = next((e.data for e in reversed(runner.events) if e.kind in ("episode_end", "repair_end")), {})
    console.print(f"[dim]session log: {escape(str(log))}[/dim]")
    if json_output:
        _print_json({"scenario": session.scenario, "seed": session.seed, "log": str(log),
                     "outcome": end.get("outcome"), "steps": end.get("steps"), "return": end.get("return"),
                     "events": len(runner.events)})
    return 0


# --------------------------------------------------------------------------- replay
def _replay(args: argparse.Namespace) -> int:
    from coachbot.paths import shipped

    path = shipped(args.file, "transcripts")
    if path.suffix == ".mcap":
        return _replay_log(path, args)
    return _replay_transcript(path, args)


def _replay_log(path: Path, args: argparse.Namespace) -> int:
    from coachbot.session.replay import replay_log

    report = replay_log(path)
    if args.json:
        _print_json(report.to_json())
    else:
        from rich.console import Console

        from coachbot.errors import markup_safe

        console = Console()
        if report.truncated:
            console.print(f"[yellow]{markup_safe(report.truncated)}; compared what was read[/yellow]")
        if report.wordnet_note:
            console.print(f"[yellow]{report.wordnet_note}: answers that ground names may differ[/yellow]")
        if report.identical:
            console.print(f"[green]identical[/green]: {_counted(report.compared, 'event')} reproduced exactly "
                          f"from {_counted(report.user_turns, 'user turn')}")
        else:
            diff = report.first_difference or {}
            console.print(f"[red]diverged[/red] at event {diff.get('index')}")
            console.print(f"  expected: {markup_safe(json.dumps(diff.get('expected'), sort_keys=True))}")
            console.print(f"  got:      {markup_safe(json.dumps(diff.get('got'), sort_keys=True))}")
    return 0 if report.identical else 1


def _replay_transcript(path: Path, args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.markup import escape

    from coachbot.paths import default_log_path
    from coachbot.session.printer import print_events
    from coachbot.session.replay import run_transcript
    from coachbot.session.transcript import dump_transcript, load_transcript

    transcript = load_transcript(path)
    scenario = transcript.scenario.partition(":")[0]
    log = _log_target(_log_arg(args) or default_log_path(Path(scenario).stem, transcript.seed),
                      args.overwrite)
    console = Console(stderr=args.json)
    console.rule(f"{escape(str(path))} · {escape(transcript.scenario)} · seed {transcript.seed}")
    results, failed = [], None
    for result in run_transcript(transcript, log):
        results.append(result)
        print_events(console, result.events)
        if not result.ok and failed is None:
            failed = result
            console.print(f"[red]divergence at turn {result.number} ({escape(result.label)})[/red]")
            console.print(f"  expected: {escape(str(list(result.expected or [])))}")
            console.print(f"  got:      {escape(str(result.got))}")
            if args.check and not args.update:  # --update plays every turn, so it can rewrite every turn
                break
    if args.update:
        played, total = len(results) - 1, len(transcript.turns)
        if played != total:  # never write a transcript with fewer turns than it had
            raise CoachbotError(f"{path}: --update played {played} of its {total} turns; refusing to rewrite it "
                                "with fewer turns (the file is unchanged)")
        changed = sum(1 for r in results if not r.ok)
        per_turn = [r.got for r in results[1:]]
        path.write_text(dump_transcript(transcript, results[0].got, per_turn), encoding="utf-8")
        console.print(f"[yellow]updated expected lines in {escape(str(path))}: all {_counted(total, 'turn')} "
                      f"kept, {changed} changed[/yellow]")
        failed = None
    if args.check and not args.update:  # the result in one line, last, whatever scrolled above it
        played = len(results) - 1
        if failed is None:
            console.print(f"[green]check passed: all {_counted(played, 'turn')} matched the transcript[/green]")
        else:
            console.print(f"[red]check failed: turn {failed.number} of {len(transcript.turns)} differs "
                          f"({escape(failed.label)})[/red]")
    console.print(f"[dim]session log: {escape(str(log))}[/dim]")
    if args.json:
        _print_json({"transcript": str(path), "ok": failed is None, "turns": len(results) - 1, "log": str(log),
                     "divergence": None if failed is None else
                     {"turn": failed.number, "label": failed.label, "expected": list(failed.expected or []),
                      "got": failed.got}})
    return 1 if (failed is not None and args.check) else 0


# --------------------------------------------------------------------------- other commands
def _doctor(args: argparse.Namespace) -> int:
    from coachbot.doctor import command

    return command(json_output=args.json)


def _bench(args: argparse.Namespace) -> int:
    from coachbot import progress
    from coachbot.bench import run_benchmark

    after = None
    if args.plot:
        from coachbot.figures.command import check_plot, plot

        check_plot("bench", args.name)
        after = lambda result: plot("bench", args.name, result, to_stderr=args.json)  # noqa: E731
    with progress.task(f"bench {args.name}"):  # a spinner and the elapsed time (terminal only)
        return run_benchmark(args.name, json_output=args.json, quick=args.quick, after=after)


def _study(args: argparse.Namespace) -> int:
    import importlib

    from coachbot.bench import print_rows
    from coachbot.studies import STUDIES, WRITES_LOGS

    if args.logs is not None and args.name not in WRITES_LOGS:
        raise CoachbotError(f"--logs: the {args.name} study writes no session logs (only "
                            f"{' and '.join(sorted(WRITES_LOGS))} do)")
    if args.plot:
        from coachbot.figures.command import check_plot

        check_plot("study", args.name)
    _logs_folder(args.logs, args.overwrite)
    module, _, func = STUDIES[args.name][0].partition(":")
    try:
        from coachbot.scenarios.study_args import StudyArgs

        result = getattr(importlib.import_module(module), func)(StudyArgs.of(args))
    except KeyboardInterrupt:
        from coachbot.pool import remove_parts

        # The workers are gone (coachbot.pool); the logs written so far are whole, the half-written go.
        removed = remove_parts(args.logs, "*.mcap")
        kept = len(list(Path(args.logs).glob("*.mcap"))) if args.logs else 0
        if args.logs:
            print(f"coachbot: {args.logs}: kept {_counted(kept, 'whole session log')}, removed "
                  f"{_counted(len(removed), 'half-written one')}", file=sys.stderr)
        raise
    if args.json:
        _print_json(result)
    else:
        print_rows(f"coachbot study {args.name}", result)
    if args.plot:
        from coachbot.figures.command import plot

        plot("study", args.name, result, to_stderr=args.json)
    return 1 if result.get("ok") is False else 0


def _parsec(args: argparse.Namespace) -> int:
    from coachbot import progress
    from coachbot.evaluate.parsec_commands import parsec_command

    with progress.task(f"parsec {args.task}: {args.trials} trials"):  # a spinner (terminal only)
        return parsec_command(args)


def _eval(args: argparse.Namespace) -> int:
    import os

    from coachbot.evaluate.commands import eval_command as eval_logs

    if not args.targets:
        args.targets = [os.environ.get("COACHBOT_LOG_DIR", "logs")]
    return eval_logs(args)


def _eval_parsec(args: argparse.Namespace) -> int:
    from coachbot.evaluate.parsec_commands import eval_command
    from coachbot.paths import shipped

    args.explanations = str(shipped(args.explanations))
    after = None
    if getattr(args, "plot", False):
        from coachbot.figures.command import plot

        after = lambda result: plot("eval", "parsec", result, to_stderr=args.json)  # noqa: E731
    return eval_command(args, after=after)


def _figures(args: argparse.Namespace) -> int:
    from coachbot.figures.command import figures_command

    return figures_command(args)


def _scenarios(args: argparse.Namespace) -> int:
    from coachbot.paths import MissingData, domains_dir, where
    from coachbot.registry import SCENARIOS

    if not domains_dir().is_dir():
        raise MissingData(f"{domains_dir()}: no domains folder{where(domains_dir())}")
    rows = [{"id": s.id, "title": s.title, "default": s.default_domain, "conditions": list(s.conditions),
             "domains": sorted(s.domain_files())} for s in SCENARIOS.values()]
    if args.json:
        _print_json({"scenarios": rows})
    else:
        for r in rows:
            print(f"{r['id']}: {r['title']}\n  domains: {', '.join(r['domains'])} (default {r['default']})"
                  f"\n  conditions: {', '.join(r['conditions'])}")
    return 0


def _generate(args: argparse.Namespace) -> int:
    import numpy as np

    from coachbot.sim.evacuation.building import parse_building

    if args.output is not None:  # refuse before any work: nothing is replaced silently
        out = Path(args.output)
        if not args.output or out.is_dir():
            raise CoachbotError(f"-o {args.output!r}: expected a file path for the building")
        if out.exists() and not args.overwrite:
            raise CoachbotError(f"-o {args.output}: a file is already there; refusing to overwrite it "
                                "(give a new path, or --overwrite to replace it)")
    from coachbot.sim.evacuation.generate import generate_building

    text = generate_building(np.random.default_rng(args.seed), height=args.size, width=args.size, rooms=args.rooms,
                             hallways=args.hallways, exits=args.exits, fires=args.fires, fire_placement=args.fire_placement,
                             name=args.name or f"Generated building (seed {args.seed})")
    b = parse_building(text, args.output or "<generated>")
    if len(b.fires) < args.fires:  # never fewer silently
        print(f"coachbot: note: placed {_counted(len(b.fires), 'fire')} of the {args.fires} asked for "
              f"(no more fit while some exit stays reachable from the start)", file=sys.stderr)
    if args.output:
        try:
            Path(args.output).write_text(text, encoding="utf-8")
        except OSError as exc:
            raise CoachbotError(f"-o {args.output}: cannot write the building: {exc.strerror or exc}") from exc
    elif not args.json:
        sys.stdout.write(text)
    if args.json:
        # Without -o the building itself is in the JSON (stdout stays one JSON object).
        _print_json({"path": args.output, "height": b.height, "width": b.width, "exits": len(b.exits),
                     "fires": len(b.fires), "regions": len(b.regions), "seed": args.seed,
                     **({} if args.output else {"toml": text})})
    elif args.output:
        print(f"wrote {args.output}: {b.height}x{b.width}, {len(b.exits)} exits, {len(b.regions)} regions")
    return 0


def _inspect(args: argparse.Namespace) -> int:
    from collections import Counter

    from coachbot.session.reader import read_log

    contents = read_log(args.log)
    if args.turn is not None:
        return _inspect_turn(contents, args.turn, args.json)
    kinds = Counter(e.kind for _, e in contents.events)
    summary = {"path": contents.path, "complete": contents.complete, "error": contents.error,
               "metadata": contents.metadata, "attachments": sorted(contents.attachments),
               "events": len(contents.events), "by_kind": dict(sorted(kinds.items()))}
    if args.json:
        _print_json(summary)
    else:
        from rich.console import Console

        from coachbot.errors import markup_safe
        from coachbot.session.printer import print_events

        console = Console()
        # a log and its name are data: control characters shown as \xNN, Rich markup escaped
        # soft_wrap: a long path is never broken over two lines (it stays whole to copy)
        console.print(f"{markup_safe(contents.path)}: {_counted(len(contents.events), 'event')}, "
                      + ("complete" if contents.complete else f"[yellow]{markup_safe(contents.error)}[/yellow]"),
                      soft_wrap=True)
        console.print(f"metadata: {markup_safe(contents.metadata.get('coachbot', {}))}")
        print_events(console, [e for _, e in contents.events])
    return 0


def _inspect_turn(contents, turn: int, as_json: bool) -> int:
    """One turn of a log: its events, and the turn manager's account of why the coach spoke or not."""
    from coachbot.dialogue.turn_manager import explain_plan

    events = [e for _, e in contents.events if e.turn == turn]
    if not events:
        turns = sorted({e.turn for _, e in contents.events})
        held = f"turns {turns[0]}-{turns[-1]}" if turns else "it holds no events"
        if not contents.complete:
            held += f"; {contents.error}"
        raise LogError(f"{contents.path}: no turn {turn} in this log ({held})")
    plan = next((e.data for e in events if e.kind == "turn_plan"), None)
    if as_json:
        _print_json({"path": contents.path, "turn": turn, "events": [{"kind": e.kind, "data": e.data} for e in events],
                     "turn_plan": plan})
        return 0
    from rich.console import Console
    from rich.text import Text

    from coachbot.errors import markup_safe, printable
    from coachbot.explain.guard import describe as guard_lines
    from coachbot.session.printer import print_events

    console = Console()
    console.print(f"{markup_safe(contents.path)}: turn {turn}", soft_wrap=True)
    print_events(console, events, steps=True)
    for e in events:
        if e.kind == "decision":
            console.print(Text(printable(f"  decision: speak={e.data.get('speak')} {e.data.get('reason', '')}"),
                               style="dim"))
            try:
                checked = guard_lines(e.data.get("numbers") or {})
            except (KeyError, TypeError, ValueError, AttributeError):  # a damaged record: show the rest
                checked = ["(the guard's numbers in this decision are damaged)"]
            for line in checked:
                console.print(Text(printable(f"  {line}"), style="dim"))
    try:
        lines = explain_plan(plan) if plan is not None else [
            "(this log has no turn_plan record: written before the turn manager)"]
    except Exception as exc:  # a damaged turn_plan record: say so, show the rest
        lines = [f"(the turn_plan record is damaged: {type(exc).__name__}: {exc})"]
    for line in lines:
        console.print(Text(printable(f"  {line}"), style="yellow"))
    return 0


def _recover(args: argparse.Namespace) -> int:
    """``recover BROKEN -o FIXED``: rewrite a killed or damaged log, chunked and indexed, with a summary."""
    from coachbot.session.recover import recover_log

    report = recover_log(Path(args.log), Path(args.output), overwrite=args.overwrite)
    if args.json:
        _print_json(report.to_json())
    else:
        print(f"{report.output}: {_counted(report.messages, 'message')} ({_counted(report.events, 'session event')}) "
              f"on {_counted(report.channels, 'channel')}, {_counted(report.attachments, 'attachment')}, indexed")
        print(f"{report.source}: {'complete, nothing was lost' if report.complete else report.error}")
    return 0


def _parse(args: argparse.Namespace) -> int:
    from coachbot.dialogue.intents import Parser
    from coachbot.dialogue.vocabulary import load_vocabulary

    parser = Parser(load_vocabulary(args.scenario))
    if args.file:
        try:
            lines = read_text(args.file).splitlines()
        except OSError as exc:
            raise CoachbotError(f"cannot read {args.file}: {exc.strerror or exc}") from exc
        _print_json([parser.parse(line).to_data() for line in lines])
        return 0
    if args.text is None:
        raise CoachbotError("give the TEXT to parse, or --file FILE with one phrase per line")
    result = parser.parse(args.text).to_data()
    if args.json:
        _print_json(result)
    else:
        slots = " ".join(f"{k}={v}" for k, v in result["slots"].items())
        print(f"{result['intent']} {slots}".rstrip())
    return 0


class _Help(argparse.RawDescriptionHelpFormatter):
    """Examples keep their lines; every option that takes a value shows its default."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if ("%(default)" in text or "default" in text or action.default in (None, argparse.SUPPRESS)
                or action.nargs == 0 or not action.option_strings):
            return text
        return f"{text} (default: %(default)s)"


def _examples(*lines: str) -> str:
    """An epilog of two or three example command lines."""
    return "examples:\n" + "\n".join(f"  {line}" for line in lines)


JSON_HELP = "print one JSON object on stdout instead of tables (messages go to stderr)"
CSV_HELP = "print CSV on stdout instead of tables: the rows of --json's object, nested values as JSON text"
QUIET_HELP = "no progress bar (there is none anyway with --json, or when stderr is not a terminal)"
CLUSTER_HELP = ("run the tasks on the Dask scheduler at tcp://HOST:PORT, see docs/scale.md (default: "
                "$COACHBOT_CLUSTER, else local processes)")
PLOT_HELP = "also draw the thesis's figure from this run in the terminal (plotext; on stderr with --json)"
SHARED_FS_HELP = "with --cluster: the workers see this machine's files at the same absolute paths (--logs, LOG...)"


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="coachbot", description="A robot coach that explains itself, in your terminal.",
                formatter_class=_Help,
                epilog=_examples("coachbot                      # the TUI on the default scenario (evacuation)",
                                 "coachbot play sudoku --condition control",
                                 "coachbot scenarios            # every scenario, its domain files and conditions"))
    p.add_argument("--version", action="version", version=f"coachbot {__version__}",
                   help="print coachbot's version and exit")
    sub = p.add_subparsers(dest="command", title="commands", metavar="COMMAND")

    def command(name: str, func: Callable[[argparse.Namespace], int] | None, text: str,
                *examples: str) -> argparse.ArgumentParser:
        """The subcommand ``name``, run by ``func`` (None: by its own subcommands)."""
        parser = sub.add_parser(name, help=text, description=text[0].upper() + text[1:] + ".", formatter_class=_Help,
                                epilog=_examples(*examples))
        if func is not None:
            parser.set_defaults(func=func)
        return parser

    play = command("play", _play, "play a scenario in the TUI (headless demo when stdout is not a terminal)",
                   "coachbot play", "coachbot play evacuation:office --seed 3 --log run.mcap",
                   "coachbot play sudoku --condition control --headless --json")
    play.add_argument("scenario", nargs="?", metavar="SCENARIO",
                      help="scenario id, id:name (evacuation:office) or a domain .toml file (default: evacuation)")
    play.add_argument("--seed", type=_seed, default=0, help="random seed of the session (the same seed replays the same)")
    play.add_argument("--log", help="where to write the MCAP session log (default logs/<scenario>-<time>.mcap)")
    play.add_argument("--overwrite", action="store_true", help="replace the file at --log if there is one")
    play.add_argument("--condition", help="study condition, e.g. coach or silent (default: the scenario's first; "
                      "`coachbot scenarios` lists them)")
    play.add_argument("--headless", action="store_true", help="print a demo session instead of opening the TUI")
    play.add_argument("--pick", action="store_true", help="choose the scenario from a list (needs a terminal)")
    play.add_argument("--json", action="store_true", help="headless only: print a JSON summary on stdout")

    rep = command("replay", _replay, "replay a session log (.mcap) or a transcript (.toml)",
                  "coachbot replay run.mcap", "coachbot replay transcripts/evacuation_questions.toml --check",
                  "coachbot replay evacuation_tutorial_warning --check --json   # a shipped transcript, by name")
    rep.add_argument("file", metavar="FILE", help="a .mcap session log, or a transcript .toml (a relative path or bare name not "
                     "found here is looked up in coachbot's shipped transcripts/)")
    rep.add_argument("--check", action="store_true", help="transcripts: exit non-zero at the first divergence")
    rep.add_argument("--update", action="store_true", help="transcripts: rewrite the expected coach lines")
    rep.add_argument("--log", help="transcripts: where to write the session log (default logs/<scenario>-<time>.mcap)")
    rep.add_argument("--overwrite", action="store_true", help="transcripts: replace the file at --log if there is one")
    rep.add_argument("--json", action="store_true", help=JSON_HELP)

    doc = command("doctor", _doctor, "check dependencies, coachbot's data, WordNet, MILP solvers and the terminal",
                  "coachbot doctor", "coachbot doctor --json")
    doc.add_argument("--json", action="store_true", help=JSON_HELP)

    from coachbot.bench import BENCHMARKS

    bench = command("bench", _bench, "side-by-side benchmarks against baselines",
                    "coachbot bench mdp --quick", "coachbot bench rare --json > rare.json",
                    "coachbot bench eval --quick --quiet")
    bench.add_argument("name", choices=sorted(BENCHMARKS), metavar="NAME",
                       help="the benchmark: " + ", ".join(sorted(BENCHMARKS)))
    bench.add_argument("--json", action="store_true", help=JSON_HELP)
    bench.add_argument("--quick", action="store_true", help="smaller sizes and fewer repeats, for smoke tests")
    bench.add_argument("--quiet", action="store_true", help=QUIET_HELP)
    bench.add_argument("--plot", action="store_true", help=PLOT_HELP + " (spear, spear-reward, mars)")

    from coachbot.studies import STUDIES

    st = command("study", _study, "simulated studies with the thesis's conditions",
                 "coachbot study rare --participants 30 --workers 2",
                 "coachbot study soak --sessions 100 --cluster tcp://127.0.0.1:8786 --json",
                 "coachbot study justification --logs runs/ --overwrite")
    st.add_argument("name", choices=sorted(STUDIES) or ["(none yet)"], metavar="NAME",
                    help="the study: " + ", ".join(sorted(STUDIES)))
    st.add_argument("--participants", type=_positive, default=None,
                    help="simulated participants (default: the study's own number)")
    st.add_argument("--sessions", type=_positive, default=None, help="sessions, for the soak run (default: 1000)")
    _parallel_options(st)
    st.add_argument("--seed", type=_seed, default=0, help="random seed of the whole study")
    st.add_argument("--logs", default=None, help="write each session's MCAP log into this folder (studies that play "
                    "sessions; default: no logs)")
    st.add_argument("--overwrite", action="store_true", help="with --logs: replace the .mcap logs already in the folder")
    _output_options(st, plot="rare, voi-timing, hmars, spear-scenarios")

    fig = command("figures", _figures, "the thesis's figures as SVGs, computed by the benchmarks and studies in this run",
                  "coachbot figures --quick --out figures/",
                  "coachbot figures --quick --json > figures.json",
                  "coachbot figures --only fig-4.5,table-6.1 --workers 2")
    fig.add_argument("--quick", action="store_true", help="small sizes and few participants (well under a minute)")
    fig.add_argument("--out", default="figures", help="folder for the SVGs, one <id>.svg per figure")
    fig.add_argument("--only", default=None, help="comma-separated figure ids (default: all six: fig-3.11, fig-3.12, "
                     "rare-3.1.5, fig-4.5, fig-5.6, table-6.1)")
    fig.add_argument("--workers", type=_positive, default=None, help="local worker processes (default: all cores)")
    fig.add_argument("--seed", type=_seed, default=0, help="random seed of the studies behind the figures")
    fig.add_argument("--json", action="store_true", help="print one JSON object: each figure's id, title, path, "
                     "thesis reference, caption and the data behind it")
    fig.add_argument("--quiet", action="store_true", help=QUIET_HELP)

    ps = command("parsec", _parsec, "PARSEC: repair a tabletop skill from an explanation, over shuffled trials",
                 'coachbot parsec handoff --explanation "you spilled it, keep the mug level"',
                 'coachbot parsec pouring --explanation "pour slower" --method tree --trials 20 --json',
                 'coachbot parsec cleaning --explanation "too close to me" --method tree-nlp --ties shuffle')
    ps.add_argument("task", metavar="TASK", help="handoff, pouring or cleaning (or a tabletop domain .toml file)")
    ps.add_argument("--explanation", required=True, help="what the user says went wrong (required)")
    ps.add_argument("--method", default="bayes", choices=["bayes", "tree-nlp", "tree", "nlp"],
                    help="how questions are chosen: the most informative question under a prior from the words "
                    "(bayes, ours), or the thesis's three: the tree and the words, the tree only, the words only")
    _trial_options(ps, "trials, each with the tree's children shuffled")

    ev = command("eval", None, "evaluate session logs (eval logs), or PARSEC over a file of explanations (eval parsec)",
                 "coachbot eval logs runs/ --html report.html",
                 "coachbot eval parsec --explanations domains/tabletop/explanations_heldout.tsv",
                 "coachbot eval logs --help")
    ev_sub = ev.add_subparsers(dest="eval_command", title="what to evaluate", metavar="WHAT", required=True)
    evl = ev_sub.add_parser("logs", help="the thesis's measures from session logs alone",
                            description="The thesis's measures from session logs alone: a table per session and\n"
                            "one pooled per scenario x condition. `coachbot eval LOG...` means the same.",
                            formatter_class=_Help,
                            epilog=_examples("coachbot eval logs              # every log in ./logs",
                                             "coachbot eval logs a.mcap b.mcap --json",
                                             "coachbot eval logs runs/ --svg report.svg --html report.html"))
    evl.add_argument("targets", nargs="*", metavar="LOG",
                     help="LOG.mcap files or folders of them (default: $COACHBOT_LOG_DIR, else ./logs)")
    _parallel_options(evl)
    evl.add_argument("--svg", help="write an SVG report here (default: none)")
    evl.add_argument("--html", help="write an HTML report here (default: none)")
    evl.add_argument("--overwrite", action="store_true", help="replace the files at --svg/--html if there are any")
    _output_options(evl)
    evl.set_defaults(func=_eval)
    evp = ev_sub.add_parser("parsec", help="PARSEC's 4.4 evaluation over a file of explanations, per method",
                            description="PARSEC's 4.4 evaluation: every explanation x method over shuffled trials,\n"
                            "with the thesis's ANOVA and Tukey's HSD.", formatter_class=_Help,
                            epilog=_examples("coachbot eval parsec --explanations domains/tabletop/explanations.tsv",
                                             "coachbot eval parsec --explanations mine.tsv --ties shuffle --json",
                                             "coachbot eval parsec --explanations domains/tabletop/explanations.tsv "
                                             "--calibrate"))
    evp.add_argument("--explanations", required=True, help="TSV of task<TAB>explanation[<TAB>quality] (required; a "
                     "relative path not found here is looked up in coachbot's data, e.g. domains/tabletop/...)")
    _trial_options(evp, "trials per explanation and method", plot="Fig. 4.5")
    evp.add_argument("--calibrate", action="store_true", help="instead of evaluating, fit the bayes prior's "
                     "temperature and base weight to these explanations by likelihood, and print them beside the "
                     "shipped ones (fit on a tuning file, never a held-out one)")
    evp.set_defaults(func=_eval_parsec)

    sc = command("scenarios", _scenarios, "list scenarios and their domain files", "coachbot scenarios",
                 "coachbot scenarios --json", "coachbot --domains my_domains/ scenarios")
    sc.add_argument("--json", action="store_true", help=JSON_HELP)

    gen = command("generate", _generate, "generate a random evacuation building in the domain format",
                  "coachbot generate evacuation --seed 1 -o my_building.toml",
                  "coachbot generate evacuation --size 25 --rooms 6 --fires 3 --json   # TOML inside the JSON",
                  "coachbot play my_building.toml")
    gen.add_argument("kind", choices=["evacuation"], metavar="KIND", help="what to generate: evacuation (the only kind so far)")
    gen.add_argument("--seed", type=_seed, default=0, help="random seed: the same seed gives the same building")
    gen.add_argument("--size", type=_int_at_least(7, "a side length of 7 or more", MAX_MAP_SIDE), default=40,
                     help="side length of the square map, in cells (7 or more)")
    gen.add_argument("--rooms", type=_generated, default=10, help="rooms to carve")
    gen.add_argument("--hallways", type=_generated, default=40, help="straight corridor segments to carve")
    gen.add_argument("--exits", type=_int_at_least(1, "a whole number, 1 or more", MAX_GENERATED), default=5,
                     help="exits on the outer wall")
    gen.add_argument("--fires", type=_generated, default=6, help="fires to place")
    gen.add_argument("--fire-placement", choices=["route", "uniform"], default="route",
                     help="route: the first fire across the shortest route from the start to its nearest exit; "
                     "uniform: every fire uniformly at random, as in the thesis")
    gen.add_argument("--name", help="the building's name (default: \"Generated building (seed N)\")")
    gen.add_argument("-o", "--output", help="write the building here (default: the TOML on stdout)")
    gen.add_argument("--overwrite", action="store_true", help="replace the file at -o if there is one")
    gen.add_argument("--json", action="store_true", help="print a JSON summary; without -o the TOML is in it, "
                     "under \"toml\"")

    pa = command("parse", _parse, "show the intent and slots of a chat line (or of each line of --file)",
                 'coachbot parse "why not the front door?"', 'coachbot parse "what if I put 5 in row 2, column 3?" '
                 '--scenario sudoku --json', "coachbot parse --scenario treasure --file phrases.txt")
    pa.add_argument("text", nargs="?", metavar="TEXT", help="what the user types (or give --file)")
    pa.add_argument("--scenario", default="evacuation", help="scenario id, id:name or a domain .toml file")
    pa.add_argument("--file", help="one phrase per line; prints a JSON list in the same order (default: parse TEXT)")
    pa.add_argument("--json", action="store_true", help=JSON_HELP)

    ins = command("inspect", _inspect, "summarise a session log, even a truncated one",
                  "coachbot inspect run.mcap", "coachbot inspect run.mcap --turn 12", "coachbot inspect run.mcap --json")
    ins.add_argument("log", metavar="LOG", help="the .mcap session log")
    ins.add_argument("--turn", type=_count, help="show one turn: its events and why the coach spoke or stayed silent "
                     "(default: a summary of the whole log)")
    ins.add_argument("--json", action="store_true", help=JSON_HELP)

    rec = command("recover", _recover, "rewrite a killed or damaged session log as a complete, indexed one",
                  "coachbot recover broken.mcap -o fixed.mcap", "coachbot recover run.mcap -o run.mcap --overwrite",
                  "coachbot recover broken.mcap -o fixed.mcap --json")
    rec.add_argument("log", metavar="LOG", help="the damaged .mcap log")
    rec.add_argument("-o", "--output", required=True, help="where to write the recovered log (required)")
    rec.add_argument("--overwrite", action="store_true", help="replace the file at -o if there is one")
    rec.add_argument("--json", action="store_true", help=JSON_HELP)

    _add_common(p, sub)
    return p


#: Short value names in usage lines (``--seed S``, not ``--seed SEED``), by option dest.
METAVARS = {"seed": "S", "participants": "N", "sessions": "N", "workers": "W", "trials": "N", "turn": "N",
            "size": "N", "rooms": "N", "hallways": "N", "exits": "N", "fires": "N", "log": "FILE", "logs": "DIR",
            "svg": "FILE", "html": "FILE", "output": "FILE", "file": "FILE", "explanations": "FILE",
            "explanation": "TEXT", "name": "TEXT", "condition": "C", "scenario": "S", "cluster": "URL"}


def _parallel_options(p: argparse.ArgumentParser) -> None:
    """Where a command that runs many sessions runs them: local workers, or a cluster."""
    p.add_argument("--workers", type=_positive, default=None, help="local worker processes (default: all cores)")
    p.add_argument("--cluster", default=None, help=CLUSTER_HELP)
    p.add_argument("--shared-fs", action="store_true", help=SHARED_FS_HELP)


def _output_options(p: argparse.ArgumentParser, plot: str | None = None) -> None:
    """A result's output: as JSON, without progress, and drawn as figures where ``plot`` names the ones it draws."""
    p.add_argument("--json", action="store_true", help=JSON_HELP)
    p.add_argument("--quiet", action="store_true", help=QUIET_HELP)
    if plot is not None:
        p.add_argument("--plot", action="store_true", help=f"{PLOT_HELP} ({plot})")


def _trial_options(p: argparse.ArgumentParser, trials_help: str, plot: str | None = None) -> None:
    """The options `parsec` and `eval parsec` share: PARSEC's shuffled trials and their output."""
    p.add_argument("--trials", type=_int_at_least(1, "a whole number, 1 or more", MAX_TRIALS), default=100,
                   help=trials_help)
    p.add_argument("--seed", type=_seed, default=0, help="random seed of the trials")
    p.add_argument("--ties", default="plan", choices=["plan", "shuffle"],
                   help="equal scores: first what could change the plan, or the thesis's shuffled order")
    _output_options(p, plot)


def _add_common(top: argparse.ArgumentParser, sub: argparse._SubParsersAction) -> None:
    """Options every command takes, before or after its name (``coachbot --domains D play`` or ``play --domains D``).

    Also gives the options their short value names (:data:`METAVARS`).
    """
    domains = ("a folder of your own domain files, laid out like the shipped domains/ (<scenario>/<name>.toml); "
               "the same as $COACHBOT_DOMAINS (default: the shipped domains)")
    top.add_argument("--domains", metavar="DIR", default=argparse.SUPPRESS, help=domains)
    parsers = list(sub.choices.values())
    while parsers:
        parser = parsers.pop()
        nested = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        if nested:
            parsers += list(nested[0].choices.values())
            continue
        parser.add_argument("--domains", metavar="DIR", default=argparse.SUPPRESS, help=domains)
        for action in parser._actions:
            if action.option_strings and action.metavar is None and action.nargs != 0 and not action.choices:
                action.metavar = METAVARS.get(action.dest)
        if any("--json" in a.option_strings for a in parser._actions):
            parser.add_argument("--csv", action="store_true", help=CSV_HELP)


def _run_csv(args: argparse.Namespace) -> int:
    """``--csv``: run the command as with ``--json`` and write its result as CSV (coachbot.tables)."""
    import contextlib
    import io

    from coachbot.tables import to_csv

    if args.json:
        raise CoachbotError("--csv and --json: give one of them")
    args.json = True
    buffer = io.StringIO()
    try:
        with contextlib.redirect_stdout(buffer):
            code = int(args.func(args) or 0)
    finally:
        text = buffer.getvalue()
        if text.strip():
            try:
                obj = json.loads(text)
            except json.JSONDecodeError:
                sys.stdout.write(text)
            else:
                sys.stdout.write(to_csv(obj))
    return code


def _with_eval_logs(argv: list[str]) -> list[str]:
    """``coachbot eval LOG...`` (the form before ``eval logs``) still works: it means ``eval logs LOG...``."""
    i = 0
    while i < len(argv) and argv[i].startswith("-"):
        i += 2 if argv[i] == "--domains" else 1
    if (i + 1 < len(argv) and argv[i] == "eval" and argv[i + 1] not in ("logs", "parsec", "-h", "--help")):
        return [*argv[:i + 1], "logs", *argv[i + 1:]]
    return argv


def _use_domains(args: argparse.Namespace) -> None:
    """``--domains DIR``: a user's own domains folder, for this run and its worker processes."""
    import os

    from coachbot.paths import DOMAINS_ENV

    folder = getattr(args, "domains", None)
    if folder is None:
        return
    path = Path(folder)
    if not path.is_dir():
        raise CoachbotError(f"--domains {folder}: no such folder; expected a folder laid out like coachbot's "
                            "domains/ (<scenario>/<name>.toml)")
    os.environ[DOMAINS_ENV] = str(path.resolve())


def _error_line(exc: CoachbotError) -> str:
    """The one-line message; a missing file under coachbot's data says where it was looked for."""
    text = str(exc)
    path = getattr(exc, "path", None)
    if path and not Path(path).exists():
        from coachbot.paths import where

        hint = where(path)
        if hint and hint not in text:
            text += hint
    return text


def _error(text: str) -> None:
    """The one-line error on stderr: control characters shown as \\xNN, a newline never splits it."""
    from coachbot.errors import printable

    print(f"coachbot: error: {printable(text).replace(chr(10), ' ')}", file=sys.stderr)


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP (closing the terminal) while a session runs: unwinds like Ctrl-C, so the
    session log is closed with its summary and footer (``SessionRunner``'s ``with`` and ``finally``)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


def _raise_terminated(signum: int, frame: Any) -> None:
    raise Terminated(signum)


def close_logs_on_signals() -> None:
    """Make SIGTERM and SIGHUP raise :class:`Terminated` (main thread only; commands that write a log)."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        return
    for name in ("SIGTERM", "SIGHUP"):
        if hasattr(signal, name):
            signal.signal(getattr(signal, name), _raise_terminated)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    argv = _with_eval_logs(list(sys.argv[1:] if argv is None else argv))
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            args = parser.parse_args(["play", *argv])
    except SystemExit as exc:  # --help, --version, or a bad argument (argparse has printed why)
        return exc.code if isinstance(exc.code, int) else 0
    try:
        _use_domains(args)
        if hasattr(args, "quiet"):
            from coachbot import progress

            progress.configure(quiet=args.quiet or getattr(args, "json", False) or getattr(args, "csv", False))
        if hasattr(args, "cluster"):  # study, eval logs: local pool or a Dask scheduler (coachbot.pool)
            from coachbot import pool

            pool.configure(cluster=args.cluster, shared_fs=args.shared_fs)
        if getattr(args, "csv", False):
            return _run_csv(args)
        if args.command in ("play", "replay"):  # they write a session log: a closed terminal closes it too
            close_logs_on_signals()
        return int(args.func(args) or 0)
    except CoachbotError as exc:
        _error(_error_line(exc))
        return 2
    except (FileNotFoundError, NotADirectoryError, IsADirectoryError) as exc:
        # A file a command needs is not there (bad input or incomplete data): one line, never a traceback.
        from coachbot.paths import where

        name = exc.filename or "a file"
        _error(f"{name}: {exc.strerror or exc}{where(name) if exc.filename else ''}")
        return 2
    except OSError as exc:  # no permission, no space left, a name too long ...: one line naming the file
        _error(f"{exc.filename or 'a file'}: {exc.strerror or exc}")
        return 2
    except (RecursionError, UnicodeDecodeError) as exc:  # last resort: a parser no loader words for this
        from coachbot import errors

        where = f"{errors.LAST_READ}: " if errors.LAST_READ else ""
        what = ("nested too deeply to read (RecursionError)" if isinstance(exc, RecursionError)
                else f"not UTF-8 text ({exc.reason})")
        _error(f"{where}{what}")
        return 2
    except Terminated as exc:
        import signal

        print(f"coachbot: {signal.Signals(exc.signum).name}: stopped; the session log was closed", file=sys.stderr)
        return 128 + exc.signum
    except KeyboardInterrupt:
        print("coachbot: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
