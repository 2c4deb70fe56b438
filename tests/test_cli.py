"""The command line: start-up imports, errors for bad input, and JSON output shapes."""

import json
import os
import subprocess
import sys
from pathlib import Path


from coachbot.cli import main

ROOT = Path(__file__).resolve().parent.parent
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


def run(*args, **kw):
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, env=ENV, cwd=kw.get("cwd", ROOT),
                          timeout=120)


def test_help_imports_no_heavy_package():
    code = ("import sys; from coachbot.cli import build_parser; build_parser().format_help(); "
            "heavy = [m for m in ('torch', 'pulp', 'nltk', 'pomegranate', 'textual', 'mcap', 'distributed', 'dask', "
            "'matplotlib', 'plotext') "
            "if m in sys.modules]; "
            "print(heavy)")
    out = run("-c", code)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"
    help_out = run("-m", "coachbot", "--help")
    assert help_out.returncode == 0 and "replay" in help_out.stdout and "doctor" in help_out.stdout


PURE_PACKAGES = ("coachbot.planning", "coachbot.mind", "coachbot.explain", "coachbot.parsec", "coachbot.search",
                 "coachbot.sim", "coachbot.dialogue")


def test_pure_layers_import_no_ui_log_or_heavy_libraries():
    # Every module of the pure layers, imported in a fresh process: no UI or log library may load,
    # and the heavy ones (torch via pomegranate, pulp, nltk, sympy, pymetis) only load when used.
    code = ("import sys, importlib, pkgutil\n"
            f"for pkg in {PURE_PACKAGES!r}:\n"
            "    p = importlib.import_module(pkg)\n"
            "    for m in pkgutil.walk_packages(p.__path__, pkg + '.'):\n"
            "        importlib.import_module(m.name)\n"
            "print([m for m in ('textual', 'rich', 'mcap', 'torch', 'pomegranate', 'pulp', 'nltk', 'sympy', 'pymetis')"
            " if m in sys.modules])")
    out = run("-c", code)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_unknown_scenario_lists_the_available_ones(capsys):
    assert main(["play", "volcano", "--headless"]) == 2
    err = capsys.readouterr().err
    assert "unknown scenario 'volcano'" in err and "evacuation" in err


def test_unknown_domain_name_lists_the_files(capsys):
    assert main(["play", "evacuation:castle", "--headless"]) == 2
    err = capsys.readouterr().err
    assert "evacuation:tutorial" in err and "evacuation:office" in err


def test_broken_domain_file_names_file_and_line(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    text = (ROOT / "domains/evacuation/tutorial.toml").read_text().replace("slip = 0.0", "slip = 1.5")
    bad.write_text(text)
    assert main(["play", str(bad), "--headless"]) == 2
    err = capsys.readouterr().err
    line = next(i for i, l in enumerate(text.splitlines(), 1) if l.startswith("slip"))
    assert f"{bad}:{line}" in err and "slip" in err


def test_headless_demo_runs_and_writes_a_replayable_log(tmp_path):
    log = tmp_path / "demo.mcap"
    out = run("-m", "coachbot", "play", "--log", str(log), "--json")  # stdout is a pipe: headless
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout.strip().splitlines()[-1])
    assert summary["outcome"] == "exit" and summary["log"] == str(log)
    assert "coach ›" in out.stderr
    rep = run("-m", "coachbot", "replay", str(log), "--json")
    assert rep.returncode == 0, rep.stderr
    report = json.loads(rep.stdout)
    assert report["identical"] and report["compared"] == summary["events"]


def test_scenarios_and_inspect_json(tmp_path, capsys):
    assert main(["scenarios", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    ev = next(s for s in data["scenarios"] if s["id"] == "evacuation")
    assert {"tutorial", "office", "building40"} <= set(ev["domains"])
    log = tmp_path / "d.mcap"
    assert main(["play", "--headless", "--log", str(log)]) == 0
    capsys.readouterr()
    assert main(["inspect", str(log), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["complete"] and info["by_kind"]["user_turn"] >= 1


def test_corrupt_log_is_reported_not_fatal(tmp_path, capsys):
    log = tmp_path / "d.mcap"
    assert main(["play", "--headless", "--log", str(log)]) == 0
    data = log.read_bytes()
    (tmp_path / "cut.mcap").write_bytes(data[: len(data) // 2])
    capsys.readouterr()
    assert main(["inspect", str(tmp_path / "cut.mcap"), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert not info["complete"] and "truncated" in info["error"]
    (tmp_path / "junk.mcap").write_bytes(b"not an mcap file at all")
    assert main(["replay", str(tmp_path / "junk.mcap")]) == 2
    assert "not an MCAP file" in capsys.readouterr().err


def test_generate_writes_a_loadable_building(tmp_path, capsys):
    out = tmp_path / "g.toml"
    assert main(["generate", "evacuation", "--seed", "3", "-o", str(out), "--json"]) == 0
    info = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert info["height"] == 40 and info["exits"] == 5
    assert main(["play", str(out), "--headless", "--log", str(tmp_path / "g.mcap")]) == 0


def test_bench_mdp_quick_json(capsys):
    assert main(["bench", "mdp", "--quick", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    methods = {(r["method"], r["states"]) for r in result["rows"]}
    assert ("naive-loop", 1024) in methods and ("vectorised", 10000) in methods
    for r in result["rows"]:
        assert r["seconds"] > 0 and r["iterations"] > 0
    naive_sizes = {r["states"] for r in result["rows"] if r["method"] == "naive-loop"}
    for r in result["rows"]:
        if r["method"] == "vectorised":
            assert ("speedup" in r) == (r["states"] in naive_sizes)
