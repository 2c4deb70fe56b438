"""Run the bench, study and evaluation code behind each figure, in this process's run (never stored numbers).

``quick``: the sizes of the benchmarks' ``--quick`` and a few participants, so that all six figures
take well under a minute; without it, each source runs at its own default size (tens of minutes).
"""

from __future__ import annotations

from typing import Any, Callable

#: Participants (or runs) per study with ``quick``, and without it (None: the study's own default).
QUICK = {"rare": 12, "voi-timing": 4, "hmars": 2, "parsec_trials": 5}


def _study(name: str, quick: bool, workers: int | None, seed: int, **kw: Any) -> dict:
    import importlib

    from coachbot.scenarios.study_args import StudyArgs
    from coachbot.studies import STUDIES

    module, _, func = STUDIES[name][0].partition(":")
    args = StudyArgs(**{"participants": QUICK[name] if quick else None, "workers": workers, "seed": seed, **kw})
    return getattr(importlib.import_module(module), func)(args)


def spear_reward(quick: bool, workers: int | None, seed: int) -> dict:
    from coachbot.bench.spear_reward import NOTES, rows

    return {"benchmark": "spear-reward", "rows": rows(quick=quick, workers=workers), "notes": NOTES}


def spear_runtime(quick: bool, workers: int | None, seed: int) -> dict:
    from coachbot.bench.spear import run_parts

    return run_parts(quick=quick, reward=False)


def rare(quick: bool, workers: int | None, seed: int) -> dict:
    return _study("rare", quick, workers, seed)


def parsec(quick: bool, workers: int | None, seed: int) -> dict:
    from coachbot.evaluate.parsec_commands import DEFAULT_TRIALS, evaluate_file
    from coachbot.paths import shipped

    path = shipped("domains/tabletop/explanations.tsv")
    return evaluate_file(path, trials=QUICK["parsec_trials"] if quick else DEFAULT_TRIALS, seed=seed)


def hmars(quick: bool, workers: int | None, seed: int) -> dict:
    return _study("hmars", quick, workers, seed, sessions=2 if quick else None)


def voi_timing(quick: bool, workers: int | None, seed: int) -> dict:
    return _study("voi-timing", quick, workers, seed)


#: Figure id -> (what it runs, in words; the function that runs it).
SOURCES: dict[str, tuple[str, Callable[[bool, int | None, int], dict]]] = {
    "fig-3.11": ("coachbot bench spear-reward", spear_reward),
    "fig-3.12": ("coachbot bench spear, parts (a) and (b)", spear_runtime),
    "rare-3.1.5": ("coachbot study rare", rare),
    "fig-4.5": ("coachbot eval parsec --explanations domains/tabletop/explanations.tsv", parsec),
    "fig-5.6": ("coachbot study hmars", hmars),
    "table-6.1": ("coachbot study voi-timing", voi_timing),
}


def build(fig_id: str, *, quick: bool = False, workers: int | None = None, seed: int = 0) -> dict[str, Any]:
    """The figure spec of ``fig_id``, from a fresh run of its source."""
    from coachbot.figures.charts import BUILDERS

    source, fn = SOURCES[fig_id]
    spec = BUILDERS[fig_id](fn(quick, workers, seed))
    spec["source"] = source + (" (quick sizes)" if quick else "")
    return spec
