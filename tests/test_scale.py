"""The same tasks on a Dask cluster (two worker processes on loopback) give the local pool's rows.

One ``LocalCluster(processes=True, n_workers=2, threads_per_worker=1, host="127.0.0.1")`` serves the
whole module. The studies are small (a few participants or sessions): what is compared is that the
rows are identical, not the results themselves. Marked ``cluster``; plain ``pytest`` runs them.
"""

from __future__ import annotations

import contextlib
import io
import json
import time

import pytest

from coachbot import pool
from coachbot.cli import main

distributed = pytest.importorskip("distributed")

pytestmark = pytest.mark.cluster


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(processes=True, n_workers=2, threads_per_worker=1, host="127.0.0.1",
                                  dashboard_address="127.0.0.1:0") as c:
        yield c.scheduler_address
        pool.configure()
        pool.close_clients()


@pytest.fixture(autouse=True)
def _local_after():
    yield
    pool.configure()  # main(--cluster ...) sets this process's cluster; the next test starts local


def _run(*argv: str) -> dict:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(list(argv)) == 0
    return json.loads(out.getvalue())


def test_study_rare_same_rows_and_logs_on_dask(cluster, tmp_path):
    from coachbot.session.reader import read_events

    local = _run("study", "rare", "--participants", "3", "--workers", "2", "--seed", "5", "--json",
                 "--logs", str(tmp_path / "local"))
    remote = _run("study", "rare", "--participants", "3", "--seed", "5", "--json", "--logs", str(tmp_path / "dask"),
                  "--cluster", cluster)
    assert remote["rows"] == local["rows"] and remote["notes"] == local["notes"]
    # The logs were made in the workers' own folders and came back as bytes, written here whole.
    assert pool.last_run()["where"].startswith("dask") and pool.last_run()["log_bytes"] > 0
    names = sorted(p.name for p in (tmp_path / "local").iterdir())
    assert len(names) == 9 and names == sorted(p.name for p in (tmp_path / "dask").iterdir())
    for name in names:
        assert read_events(tmp_path / "dask" / name) == read_events(tmp_path / "local" / name)


def test_study_voi_timing_same_rows_on_dask(cluster, monkeypatch):
    local = _run("study", "voi-timing", "--participants", "1", "--workers", "2", "--json")
    monkeypatch.setenv(pool.CLUSTER_ENV, cluster)  # the environment variable, this time
    remote = _run("study", "voi-timing", "--participants", "1", "--json")
    assert pool.last_run()["where"].startswith("dask")
    assert remote == local


def test_soak_same_sessions_on_dask(cluster, tmp_path):
    # The soak's own task, on the quick scenarios only (tabletop, sudoku and two-rewards spend many
    # seconds loading WordNet or torch in every fresh worker). The client's temporary folder does
    # not exist for a remote worker: it uses its own.
    from coachbot.evaluate.soak import run_one

    keep = ("index", "scenario", "condition", "seed", "turns", "events", "error")
    tasks = [(i, 2, str(tmp_path / "not-on-the-worker")) for i in (0, 2, 6, 7, 8)]
    # The local side in this process (the rows do not depend on the workers): a forked pool would
    # inherit HiGHS's thread pool if an earlier test solved a MILP here, and HiGHS spins forever in
    # a forked child (fire-rescue's SPEAR updates solve MILPs).
    local = pool.pool_map(run_one, tasks, 1, label="study soak: sessions")
    remote = pool.pool_map(run_one, tasks, 2, label="study soak: sessions", cluster=cluster)
    assert pool.last_run()["where"].startswith("dask")
    assert [{k: r[k] for k in keep} for r in remote] == [{k: r[k] for k in keep} for r in local]
    assert all(r["error"] is None and r["peak_kb"] > 0 for r in remote)


def test_eval_same_result_on_dask_shipped_and_shared(cluster, tmp_path):
    from coachbot.scenarios.rare_games.study import run_games

    run_games(2, seed=1, workers=1, logs=str(tmp_path))
    (tmp_path / "broken.mcap").write_bytes(b"not a log")
    local = _run("eval", "logs", str(tmp_path), "--workers", "2", "--json")
    shipped = _run("eval", "logs", str(tmp_path), "--json", "--cluster", cluster)
    assert pool.last_run()["where"].startswith("dask")
    shared = _run("eval", "logs", str(tmp_path), "--json", "--cluster", cluster, "--shared-fs")
    assert shipped == local and shared == local
    assert len(local["sessions"]) == 6 and local["errors"][0]["path"].endswith("broken.mcap")
    assert str(tmp_path / "broken.mcap") in local["errors"][0]["error"]


def test_a_worker_with_other_code_is_refused(cluster, monkeypatch):
    from coachbot.scenarios.search_games.studies import _timing_task

    real = pool._remote_context
    monkeypatch.setattr(pool, "_remote_context", lambda logs: {**real(logs), "code": "0.0.0+other"})
    with pytest.raises(pool.WorkerMismatch, match="runs coachbot .* the client 0.0.0\\+other"):
        pool.pool_map(_timing_task, [(0, "voi")], cluster=cluster)


def test_ctrl_c_cancels_the_futures(cluster):
    from coachbot.scenarios.search_games.studies import _timing_task

    sent = []

    def prepare(task):  # Ctrl-C arrives while the third chunk is being sent
        sent.append(task)
        if len(sent) == 3:
            raise KeyboardInterrupt
        return task

    c = pool.client(cluster)
    with pytest.raises(KeyboardInterrupt):
        pool.pool_map(_timing_task, [(i, "always") for i in range(20)], cluster=cluster, prepare=prepare)

    def left() -> tuple[dict, list]:
        return {w: t for w, t in c.processing().items() if t}, [k for k in c.futures if "run_chunk" in str(k)]

    def idle() -> bool:  # nothing running, and none of the chunks' futures left
        return left() == ({}, [])

    for _ in range(1200):  # the scheduler hears of the cancellation asynchronously (a hang guard, not a timing)
        if idle():
            break
        time.sleep(0.1)
    assert idle() and len(sent) == 3, f"still running / futures kept: {left()}"


def test_a_bad_cluster_address_is_one_line(capsys):
    assert main(["study", "voi-timing", "--participants", "1", "--cluster", "127.0.0.1:1"]) == 2
    assert "expected a scheduler address like tcp://HOST:PORT" in capsys.readouterr().err


def test_no_cluster_means_the_local_pool(monkeypatch):
    monkeypatch.delenv(pool.CLUSTER_ENV, raising=False)
    pool.configure()
    assert pool.cluster_address() is None and not pool.remote()
    assert pool.pool_map(abs, [-1, -2, 3], workers=1) == [1, 2, 3] and pool.last_run()["where"] == "serial"


def test_bench_scale_quick_json(capsys):
    # Shape only: the speeds are the benchmark's business, not a test's.
    assert main(["bench", "scale", "--quick", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["benchmark"] == "scale" and out["identical_rows"] is True
    assert [r["method"] for r in out["rows"]] == ["local, 1 worker (baseline)", "local pool, 2 workers",
                                                 "dask, 2 workers (loopback)"]
    assert all(r["sessions"] == 6 and r["sessions_per_second"] > 0 and r["peak_rss_mb"] > 0 for r in out["rows"])
    assert out["dominates"] in ("simulation", "pickling", "log transfer")
    assert set(out["per_session"]) == {"simulation", "pickling", "log transfer", "log_kb", "dispatch"}
