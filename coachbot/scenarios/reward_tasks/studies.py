"""``coachbot study spear-scenarios``: episodic reward before and after SPEAR's updates, per study scenario.

For each domain file of the navigation, fire-rescue and cleaning scenarios, the same episodes are
played in the ``silent`` condition (no update: the reward *before*) and with the coach giving
relaxed (C3, ``coach``; the same cover in the thesis's words, ``baseline``), exact (C2) and raw (C1)
updates (the reward *after*), as the thesis's Fig. 3.11 does for evacuation. Each style gets a row
with how many episodes it improved on silence, made worse, and left trapped (a timeout). Gridworlds are
also played with the thesis's 85% stochastic moves (slip
0.15), where the coach samples k rollouts; deterministic episodes are the same for every seed, so
they are played once.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from coachbot.errors import read_text
from coachbot.registry import SCENARIOS
from coachbot.pool import pool_map
from coachbot.scenarios.study_args import StudyArgs

#: (scenario, domain file) pairs the study plays.
DOMAINS = (("navigation", "red_cells"), ("navigation", "blue_cells"), ("fire-rescue", "three_floors"),
           ("cleaning", "energy_drink"), ("cleaning", "cereals"))
CONDITIONS = ("silent", "coach", "baseline", "exact", "raw")
#: The thesis's name for each coach condition's update style.
STYLE_NAMES = {"coach": "C3", "baseline": "C3 baseline words", "exact": "C2", "raw": "C1"}
STOCHASTIC_SLIP = 0.15


def _domain(scenario_id: str, name: str, slip: float):
    from coachbot.registry import SCENARIOS, load_domain

    scenario = SCENARIOS[scenario_id]
    path = scenario.domain_files()[name]
    domain = load_domain(scenario, read_text(path), str(path))
    if slip:
        domain = replace(domain, dynamics=replace(domain.dynamics, slip=slip))
    return scenario, domain


def _episode(task: tuple[str, str, float, str, int]) -> dict:
    from coachbot.registry import create_session
    from coachbot.session.turns import UserTurn

    scenario_id, name, slip, condition, seed = task
    scenario, domain = _domain(scenario_id, name, slip)
    session = create_session(scenario, domain, seed=seed, condition=condition)
    events = session.start()
    while not session.finished:
        events += session.step(UserTurn.tick())
    end = next(e.data for e in events if e.kind == "episode_end")
    spoken = sum(1 for e in events if e.kind == "decision" and e.data["speak"])
    return {"scenario": scenario_id, "domain": name, "slip": slip, "condition": condition, "return": end["return"],
            "outcome": end["outcome"], "steps": end["steps"], "updates": spoken, "seed": seed}


def study(args: StudyArgs) -> dict:
    """Rows: one per domain and dynamics, with the mean episodic return per condition."""
    episodes = args.participants or 100
    tasks = []
    for scenario_id, name in DOMAINS:
        slips = (0.0, STOCHASTIC_SLIP) if SCENARIOS[scenario_id].stochastic else (0.0,)
        for slip in slips:
            n = 1 if slip == 0 else episodes
            tasks += [(scenario_id, name, slip, c, args.seed * 10_000 + i) for c in CONDITIONS for i in range(n)]
    results = pool_map(_episode, tasks, args.workers)
    rows = []
    for key in dict.fromkeys((r["scenario"], r["domain"], r["slip"]) for r in results):
        cell = [r for r in results if (r["scenario"], r["domain"], r["slip"]) == key]
        by = {c: sorted((r for r in cell if r["condition"] == c), key=lambda r: r["seed"]) for c in CONDITIONS}
        good = SCENARIOS[key[0]].success
        before = [r["return"] for r in by["silent"]]

        def mean(values) -> float:
            return round(float(np.mean(list(values))), 2)

        for condition, style in STYLE_NAMES.items():
            after = [r["return"] for r in by[condition]]
            rows.append({"scenario": key[0], "domain": key[1], "dynamics": "deterministic" if not key[2] else
                         f"{100 - 100 * key[2]:g}% stochastic", "style": f"{condition} ({style})",
                         "episodes": len(before), "reward_before": mean(before), "reward_after": mean(after),
                         "improved": sum(a > b for a, b in zip(after, before)),
                         "worse": sum(a < b for a, b in zip(after, before)),
                         "trapped": sum(r["outcome"] == "timeout" for r in by[condition]),
                         "updates_per_episode": mean(r["updates"] for r in by[condition]),
                         "success_before": mean(r["outcome"] == good for r in by["silent"]),
                         "success_after": mean(r["outcome"] == good for r in by[condition])})
    coach = [r for r in rows if r["style"].startswith("coach")]
    better = sum(r["reward_after"] > r["reward_before"] for r in coach)
    return {"study": "spear-scenarios", "rows": rows,
            "notes": [f"reward_before: the silent condition (no update); reward_after: the same seeds with the coach "
                      f"in each style; improved/worse: episodes above/below silence; trapped: timeouts. The coach's "
                      f"relaxed updates (C3) score higher than silence in {better} of {len(coach)} domains.",
                      "deterministic episodes are identical for every seed, so they are played once; stochastic "
                      f"ones {episodes} times (seeds {args.seed * 10_000} on), the same seeds in every condition.",
                      "success: navigation reaches a goal, fire rescue reaches the victims, cleaning clears the "
                      "table (always, so its reward says whether it kept what isn't trash).",
                      "Inputs of the participant model: the simulated agent believes every update exactly and re-plans "
                      "optimally, and the coach tracks its belief exactly (its prior is in the domain file): these "
                      "assumptions decide the numbers."]}
