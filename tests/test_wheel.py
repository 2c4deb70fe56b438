"""The wheel works when installed, not only from the checkout.

Builds the wheel from a copy of the source (no build isolation, so no network), installs it with
``--no-deps`` into a fresh virtualenv whose dependencies come from this interpreter's
site-packages (a ``.pth`` line, so the checkout's editable install is not seen), and runs
``coachbot`` from a temporary folder that is not the checkout: no ``COACHBOT_HOME``,
``COACHBOT_DOMAINS`` or ``PYTHONPATH``.

Marked ``slow``: ``pytest -m "not slow"`` skips it; plain ``pytest`` (``make test``, CI) runs it.
"""

from __future__ import annotations

import json
import os
import shutil
import site
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from coachbot.registry import SCENARIOS
from coachbot.wordnet_setup import nltk_search_paths

pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parent.parent
SOURCE = ("pyproject.toml", "setup.py", "MANIFEST.in", "README.md", "coachbot", "domains", "dialogues", "transcripts")
HANG_GUARD = 600  # seconds: only so that a hang fails the test instead of stalling CI


def _run(cmd: list[str], **kw) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, capture_output=True, text=True, timeout=HANG_GUARD, **kw)


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> dict:
    """``{"bin": venv/bin, "python": ..., "run": a scratch folder, "env": ...}`` with the wheel installed."""
    base = tmp_path_factory.mktemp("wheel")
    src = base / "src"
    src.mkdir()
    for name in SOURCE:
        if (REPO / name).is_dir():
            shutil.copytree(REPO / name, src / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        else:
            shutil.copy2(REPO / name, src / name)
    built = _run([sys.executable, "-m", "pip", "--disable-pip-version-check", "wheel", "--no-deps",
                  "--no-build-isolation", "-q", "-w", str(base / "dist"), str(src)])
    assert built.returncode == 0, built.stdout + built.stderr
    wheels = list((base / "dist").glob("coachbot-*.whl"))
    assert len(wheels) == 1, wheels
    venv = base / "venv"
    made = _run([sys.executable, "-m", "venv", "--without-pip", str(venv)])
    assert made.returncode == 0, made.stderr
    python = venv / "bin" / "python"
    purelib = _run([str(python), "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"]).stdout.strip()
    # The dependencies (torch, textual...) from this environment, after the venv's own site-packages.
    deps = [p for p in site.getsitepackages() if Path(p).is_dir()]
    (Path(purelib) / "_coachbot_test_deps.pth").write_text("\n".join(deps) + "\n", encoding="utf-8")
    inst = _run([sys.executable, "-m", "pip", "--disable-pip-version-check", "--python", str(python), "install",
                 "-q", "--no-deps", "--no-index", str(wheels[0])])
    assert inst.returncode == 0, inst.stdout + inst.stderr
    run = base / "run"
    run.mkdir()
    env = {k: v for k, v in os.environ.items()
           if k not in ("COACHBOT_HOME", "COACHBOT_DOMAINS", "PYTHONPATH", "COACHBOT_KEYS")}
    env.update(COACHBOT_LOG_DIR=str(run / "logs"), COLUMNS="80", LINES="24",
               NLTK_DATA=os.pathsep.join(str(p) for p in nltk_search_paths()))
    return {"bin": venv / "bin", "python": python, "run": run, "env": env, "wheel": wheels[0], "purelib": purelib}


def coachbot(installed, *args: str) -> subprocess.CompletedProcess:
    return _run([str(installed["bin"] / "coachbot"), *args], cwd=installed["run"], env=installed["env"])


def python(installed, code: str) -> subprocess.CompletedProcess:
    return _run([str(installed["python"]), "-c", textwrap.dedent(code)], cwd=installed["run"], env=installed["env"])


def test_the_wheel_ships_the_data_and_the_stylesheet(installed):
    import zipfile

    names = set(zipfile.ZipFile(installed["wheel"]).namelist())
    assert "coachbot/tui/app.tcss" in names
    for folder in ("domains", "dialogues", "transcripts"):
        shipped = {n for n in names if n.startswith(f"coachbot/_data/{folder}/")}
        expected = {f"coachbot/_data/{p.relative_to(REPO).as_posix()}" for p in (REPO / folder).rglob("*")
                    if p.is_file() and "__pycache__" not in p.parts}
        assert shipped == expected, folder


def test_the_installed_copy_is_imported_and_finds_its_data(installed):
    r = python(installed, """
        import coachbot, coachbot.paths as p
        print(coachbot.__file__)
        print(p.data_source()[0])
        print(p.data_problems())
    """)
    assert r.returncode == 0, r.stderr
    where, source, problems = r.stdout.splitlines()
    assert where.startswith(installed["purelib"]), where
    assert source == "installed"
    assert problems == "[]"


def test_scenarios_lists_the_domains(installed):
    r = coachbot(installed, "scenarios", "--json")
    assert r.returncode == 0, r.stderr
    rows = {s["id"]: s for s in json.loads(r.stdout)["scenarios"]}
    assert set(rows) == set(SCENARIOS)
    for sid, row in rows.items():
        assert row["domains"], sid
        assert row["default"] in row["domains"], sid


def test_every_scenario_plays_headless(installed):
    # One process for all of them (each would otherwise pay the start-up imports again).
    r = python(installed, f"""
        import contextlib, io, json, sys
        from coachbot.cli import main
        for sid in {sorted(SCENARIOS)!r}:
            out = io.StringIO()
            with contextlib.redirect_stdout(out):
                rc = main(["play", sid, "--headless", "--json", "--log", sid + ".mcap"])
            summary = json.loads(out.getvalue().splitlines()[-1])
            print(sid, rc, summary["scenario"], summary["events"])
    """)
    assert r.returncode == 0, r.stderr[-3000:]
    played = {line.split()[0]: line.split() for line in r.stdout.splitlines()}
    assert set(played) == set(SCENARIOS)
    for sid, (_, rc, scenario, events) in played.items():
        assert rc == "0" and scenario == sid and int(events) > 0, (sid, rc, scenario, events)
        assert (installed["run"] / f"{sid}.mcap").is_file()


def test_a_shipped_transcript_replays_with_check(installed):
    r = coachbot(installed, "replay", "transcripts/evacuation_tutorial_warning.toml", "--check", "--json")
    assert r.returncode == 0, r.stderr[-3000:]
    assert json.loads(r.stdout)["ok"] is True
    by_name = coachbot(installed, "replay", "navigation_red_cells", "--check", "--json", "--log", "nav.mcap")
    assert by_name.returncode == 0, by_name.stderr[-3000:]
    assert json.loads(by_name.stdout)["ok"] is True


def test_doctor_checks_the_installed_data(installed):
    r = coachbot(installed, "doctor", "--json")
    data = next(c for c in json.loads(r.stdout)["checks"] if c["name"] == "data")
    assert data["ok"], data
    assert data["detail"].startswith("installed: ")


def test_the_tui_starts_at_80x24_and_quits(installed):
    r = python(installed, """
        import asyncio
        from pathlib import Path
        from coachbot.registry import open_scenario
        from coachbot.tui.app import CoachApp

        async def main():
            app = CoachApp(open_scenario("evacuation", seed=0), Path("tui.mcap"))
            async with app.run_test(size=(80, 24)) as pilot:
                await pilot.pause()
                assert all(Path(p).is_file() for p in app.css_path), app.css_path
                await pilot.press("ctrl+q")
                await pilot.pause()
            print("returned", app.return_value)

        asyncio.run(main())
    """)
    assert r.returncode == 0, r.stderr[-3000:]
    assert r.stdout.strip().endswith("returned tui.mcap"), r.stdout
    assert (installed["run"] / "tui.mcap").is_file()
