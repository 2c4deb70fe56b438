"""``coachbot doctor``: check every dependency and coachbot's own data, and say how to fix what is wrong.

Imports live inside the functions so that importing this module costs nothing; torch is never
imported (its version and build come from package metadata).
"""

from __future__ import annotations

import sys
from dataclasses import asdict, dataclass

#: Distributions coachbot needs at run time, as pyproject.toml names them.
PACKAGES: tuple[str, ...] = (
    "torch",
    "pomegranate",
    "numpy",
    "scipy",
    "textual",
    "rich",
    "nltk",
    "pulp",
    "highspy",
    "mcap",
)
TORCH_VERSION = "2.13.0"
MIN_PYTHON = (3, 11)
MIN_TERMINAL = (80, 24)
SETUP_FIX = "run `make setup` (it creates .venv and installs everything)"


@dataclass(frozen=True)
class Check:
    """One line of the report; ``fix`` is empty when ``ok``."""

    name: str
    ok: bool
    detail: str
    fix: str = ""


def _requirements() -> dict[str, str]:
    """``{distribution name: version specifier}`` for coachbot's run-time dependencies.

    From the installed coachbot metadata when there is one, else from the source tree's
    pyproject.toml; empty when neither can be read.
    """
    import re
    from importlib import metadata

    reqs: list[str] = []
    try:
        reqs = [r for r in (metadata.requires("coachbot") or []) if "extra ==" not in r]
    except metadata.PackageNotFoundError:
        pass
    if not reqs:
        import tomllib
        from pathlib import Path

        pyproject = Path(__file__).resolve().parent.parent / "pyproject.toml"
        try:
            reqs = tomllib.loads(pyproject.read_text(encoding="utf-8"))["project"]["dependencies"]
        except (OSError, KeyError, tomllib.TOMLDecodeError):
            reqs = []
    out: dict[str, str] = {}
    for req in reqs:
        m = re.match(r"^\s*([A-Za-z0-9_.\-]+)\s*(?:\[[^\]]*\])?\s*([^;]*)", req)
        if m:
            out[_norm(m.group(1))] = m.group(2).strip().replace(" ", "")
    return out


def _norm(name: str) -> str:
    import re

    return re.sub(r"[-_.]+", "-", name).lower()


def _satisfies(version: str, spec: str) -> bool | None:
    """Whether ``version`` meets ``spec``; None when ``packaging`` is not there to tell."""
    if not spec:
        return True
    try:
        from packaging.specifiers import InvalidSpecifier, SpecifierSet
        from packaging.version import InvalidVersion, Version
    except ImportError:
        return None
    try:
        return SpecifierSet(spec).contains(Version(version), prereleases=True)
    except (InvalidSpecifier, InvalidVersion):
        return None


def check_python() -> Check:
    v = sys.version_info
    here = f"Python {v.major}.{v.minor}.{v.micro} ({sys.executable})"
    if (v.major, v.minor) >= MIN_PYTHON:
        return Check("python", True, here)
    need = ".".join(map(str, MIN_PYTHON))
    return Check("python", False, f"{here}; coachbot needs >= {need}", f"install Python {need}+ and rerun `make setup`")


def _torch_is_cpu(version: str) -> bool:
    """A CPU build: a ``+cpu`` local version, or no CUDA runtime among its requirements."""
    from importlib import metadata

    if "+cpu" in version:
        return True
    if "+cu" in version or "+rocm" in version:
        return False
    try:
        reqs = metadata.requires("torch") or []
    except metadata.PackageNotFoundError:
        return False
    return not any(_norm(r).startswith(("nvidia-", "triton")) for r in reqs if "extra ==" not in r)


def check_package(name: str, requirements: dict[str, str] | None = None) -> Check:
    """The distribution is installed, meets pyproject's specifier, and (torch) is the CPU 2.13.0."""
    from importlib import metadata

    requirements = _requirements() if requirements is None else requirements
    spec = requirements.get(_norm(name), "")
    try:
        version = metadata.version(name)
    except metadata.PackageNotFoundError:
        return Check(name, False, f"not installed (needs {name}{spec})", SETUP_FIX)
    if name == "torch":
        base = version.split("+", 1)[0]
        if base != TORCH_VERSION:
            return Check(
                name,
                False,
                f"torch {version} installed; coachbot is pinned to {TORCH_VERSION} (CPU)",
                f"`.venv/bin/pip install torch=={TORCH_VERSION}` (exactly this pin; it is the CPU wheel)",
            )
        if not _torch_is_cpu(version):
            return Check(
                name,
                False,
                f"torch {version} is a CUDA build; coachbot wants the CPU build",
                f"`.venv/bin/pip uninstall -y torch && make setup` (reinstalls the CPU wheel {TORCH_VERSION})",
            )
        return Check(name, True, f"{version} (CPU build)")
    fits = _satisfies(version, spec)
    if fits is False:
        return Check(name, False, f"{version} installed; needs {spec}", f"`.venv/bin/pip install '{name}{spec}'`")
    return Check(name, True, version if fits or not spec else f"{version} (needs {spec}; not verified)")


def check_data() -> Check:
    """coachbot's own data: every scenario's default domain, the dialogue files, transcripts, the stylesheet."""
    import os

    from coachbot import paths

    try:
        source, root = paths.data_source()
    except paths.MissingData as exc:
        return Check("data", False, str(exc), "reinstall coachbot (`pip install --force-reinstall --no-deps coachbot-*.whl`)")
    problems = paths.data_problems()
    domains = os.environ.get(paths.DOMAINS_ENV)
    where = f"{source}: {root}" + (f"; domains from ${paths.DOMAINS_ENV}={domains}" if domains else "")
    if not problems:
        return Check("data", True, f"{where} (domains, dialogues, transcripts, stylesheet)")
    more = f" and {len(problems) - 1} more" if len(problems) > 1 else ""
    if domains and problems[0].startswith(domains):
        fix = f"point ${paths.DOMAINS_ENV} (or --domains) at a folder laid out like the shipped domains/, or unset it"
    elif source == "checkout":
        fix = "restore the data folders: `git checkout -- domains dialogues transcripts coachbot/tui/app.tcss`"
    elif source == "installed":
        fix = "reinstall coachbot (`pip install --force-reinstall --no-deps coachbot-*.whl`); the wheel ships the data"
    else:
        fix = f"point ${paths.HOME_ENV} at a folder holding domains/, dialogues/ and transcripts/, or unset it"
    return Check("data", False, f"{where}: {problems[0]}{more}", fix)


def check_wordnet() -> Check:
    from coachbot.wordnet_setup import FIX, find_wordnet

    status = find_wordnet()
    if status.ok:
        return Check("wordnet", True, f"found at {status.path}")
    return Check("wordnet", False, status.message.split(" Fix: ")[0], FIX)


def check_solvers() -> Check:
    try:
        import pulp
    except ImportError:
        return Check("milp solvers", False, "pulp is not installed", SETUP_FIX)
    available = list(pulp.listSolvers(onlyAvailable=True))
    usable = [s for s in available if s in ("PULP_CBC_CMD", "HiGHS")]
    detail = ", ".join(available) if available else "none"
    if usable:
        return Check("milp solvers", True, f"PuLP can use: {detail}")
    return Check(
        "milp solvers",
        False,
        f"PuLP can use: {detail}; coachbot needs PULP_CBC_CMD or HiGHS",
        "`.venv/bin/pip install --force-reinstall pulp highspy` (pulp bundles CBC; highspy is HiGHS)",
    )


def _stdout_is_tty() -> bool:
    try:
        return sys.stdout.isatty()
    except (AttributeError, ValueError):
        return False


def check_terminal_size() -> Check:
    import shutil

    cols, rows = shutil.get_terminal_size()
    need_c, need_r = MIN_TERMINAL
    if not _stdout_is_tty():
        return Check("terminal size", True, f"stdout is not a terminal ({cols}x{rows} assumed); the headless demo runs")
    if cols >= need_c and rows >= need_r:
        return Check("terminal size", True, f"{cols}x{rows}")
    return Check(
        "terminal size",
        False,
        f"{cols}x{rows} is smaller than {need_c}x{need_r}",
        f"enlarge the terminal to at least {need_c}x{need_r}",
    )


def check_colours() -> Check:
    try:
        from rich.console import Console
    except ImportError:
        return Check("colours", False, "rich is not installed", SETUP_FIX)
    if not _stdout_is_tty():
        # rich turns colour off for a pipe, which says nothing about the user's terminal.
        return Check("colours", True, "stdout is not a terminal; colours apply only to the TUI")
    system = Console().color_system
    if system is None:
        return Check(
            "colours",
            False,
            "the terminal reports no colour support (TERM is dumb or unset)",
            "use a colour terminal, e.g. `export TERM=xterm-256color`",
        )
    return Check("colours", True, system)


def run_checks() -> list[Check]:
    """Every check, in report order; a check that crashes is reported as failed, not raised."""
    requirements = _requirements()
    steps = [("python", check_python)]
    steps += [(name, lambda n=name: check_package(n, requirements)) for name in PACKAGES]
    steps += [
        ("data", check_data),
        ("wordnet", check_wordnet),
        ("milp solvers", check_solvers),
        ("terminal size", check_terminal_size),
        ("colours", check_colours),
    ]
    checks: list[Check] = []
    for name, step in steps:
        try:
            checks.append(step())
        except Exception as exc:  # a doctor must not die of the disease
            checks.append(Check(name, False, f"check crashed: {type(exc).__name__}: {exc}", SETUP_FIX))
    return checks


def _print_table(checks: list[Check], ok: bool) -> None:
    try:
        from rich.console import Console
        from rich.table import Table
    except ImportError:
        for c in checks:
            line = f"{'ok  ' if c.ok else 'FAIL'} {c.name}: {c.detail}"
            print(line + (f"  -> fix: {c.fix}" if c.fix else ""))
        print("all checks passed" if ok else "some checks failed")
        return
    table = Table(title="coachbot doctor", show_lines=False)
    table.add_column("check", style="bold")
    table.add_column("", justify="center")
    table.add_column("detail", overflow="fold")
    table.add_column("fix", overflow="fold")
    for c in checks:
        mark = "[green]ok[/green]" if c.ok else "[red]FAIL[/red]"
        table.add_row(c.name, mark, c.detail, c.fix)
    console = Console()
    console.print(table)
    if ok:
        console.print("[green]All checks passed.[/green]")
    else:
        failed = sum(not c.ok for c in checks)
        console.print(f"[red]{failed} check(s) failed;[/red] see the fix column.")


def command(json_output: bool = False) -> int:
    """Run every check and report it: a rich table, or exactly one JSON object on stdout.

    Returns:
        0 when every check passed, else 1.
    """
    if json_output:
        import contextlib
        import json

        # Anything a library prints while being checked goes to stderr, so stdout stays one
        # JSON object.
        with contextlib.redirect_stdout(sys.stderr):
            checks = run_checks()
    else:
        checks = run_checks()
    ok = all(c.ok for c in checks)
    if json_output:

        print(json.dumps({"ok": ok, "checks": [asdict(c) for c in checks]}))
    else:
        _print_table(checks, ok)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(command("--json" in sys.argv[1:]))
