"""Ctrl-C during a pool run: exit 130, the workers end, whole logs stay and half-written ones go.

SIGINT goes to the study's whole process group, as a terminal's Ctrl-C does. No timing is
asserted: HANG_GUARD only turns a hang into a failure. ``pytest -s`` prints how long the exit took.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from coachbot.pool import finish_part, part_path, pool_map, remove_parts
from coachbot.session.reader import read_log

REPO = Path(__file__).resolve().parent.parent
HANG_GUARD = 120  # seconds


def _group_members(pgid: int) -> list[int]:
    """Live (not zombie) processes of a process group, from /proc."""
    out = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()
        if int(fields[2]) == pgid and fields[0] != "Z":
            out.append(int(entry.name))
    return out


def _wait_for(condition, proc: subprocess.Popen) -> None:
    deadline = time.monotonic() + HANG_GUARD
    while not condition():
        if proc.poll() is not None:
            pytest.fail(f"the study ended before it was interrupted: {proc.communicate()}")
        if time.monotonic() > deadline:
            pytest.fail("the study did not start")
        time.sleep(0.05)


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc")
def test_sigint_during_a_study_exits_130_and_leaves_whole_logs(tmp_path):
    logs = tmp_path / "logs"
    env = {**os.environ, "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    cmd = [sys.executable, "-m", "coachbot", "study", "rare", "--participants", "60", "--workers", "2",
           "--logs", str(logs), "--json"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path, env=env,
                            start_new_session=True)
    try:
        # Running on the pool: the parent has workers and some games have written their logs.
        _wait_for(lambda: len(_group_members(proc.pid)) >= 3 and list(logs.glob("*.mcap")), proc)
        workers = [pid for pid in _group_members(proc.pid) if pid != proc.pid]
        start = time.monotonic()
        os.killpg(proc.pid, signal.SIGINT)
        out, err = proc.communicate(timeout=HANG_GUARD)
        took = time.monotonic() - start
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    print(f"\ninterrupted study rare (2 workers) exited in {took:.2f} s")
    assert proc.returncode == 130, err
    assert out == ""  # no half a JSON object
    assert "Traceback" not in err, err
    assert err.strip().endswith("coachbot: interrupted"), err
    assert "whole session log" in err
    deadline = time.monotonic() + HANG_GUARD
    while any(pid in _group_members(proc.pid) for pid in workers) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not [pid for pid in workers if pid in _group_members(proc.pid)], "a worker outlived the study"
    assert not list(logs.glob("*.part")), "a half-written log was left"
    kept = sorted(logs.glob("*.mcap"))
    assert kept
    for log in kept:
        assert read_log(log).complete, log


def _square(x: int) -> int:
    return x * x


def test_pool_map_keeps_task_order_on_a_pool_and_in_process():
    assert pool_map(_square, range(20), 2) == [x * x for x in range(20)]
    assert pool_map(_square, range(5), 1) == [0, 1, 4, 9, 16]
    assert pool_map(_square, [], 2) == []


def _fails(x: int) -> int:
    if x == 3:
        raise ValueError("task 3")
    return x


def test_pool_map_raises_a_task_error_and_ends_the_pool():
    with pytest.raises(ValueError, match="task 3"):
        pool_map(_fails, range(8), 2)


def test_part_files(tmp_path):
    target = tmp_path / "a.mcap"
    part_path(target).write_text("x", encoding="utf-8")
    assert part_path(target).name == "a.mcap.part"
    assert finish_part(target) == target and target.is_file() and not part_path(target).exists()
    part_path(tmp_path / "b.mcap").write_text("half", encoding="utf-8")
    assert remove_parts(tmp_path, "*.mcap") == [tmp_path / "b.mcap.part"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.mcap"]
    assert remove_parts(None) == [] and remove_parts(tmp_path / "none") == []
