"""A figure as data: the result of a study, benchmark or evaluation turned into a figure spec.

A spec is a plain dict (it is what ``coachbot figures --json`` prints)::

    {"id": "fig-3.11", "number": "Fig. 3.11", "title": "...", "caption": "...",
     "thesis": {"where": "3.2.5", "says": "...", "values": [...]},
     "inputs": "which results are inputs of the participant model",
     "panels": [{"kind": "bars" | "lines", "title", "xlabel", "ylabel", "xscale", "yscale",
                 "groups": [...],                         # bars only: one bar group per entry
                 "series": [{"label", "values" | ("x", "y"), "errors"}],
                 "references": [{"label", "x", "series", "y", "low", "high"} | {"label", "vline"}]}],
     "data": [rows of the result the panels were drawn from]}

``errors`` holds one entry per value: a number (a symmetric bar, e.g. one standard deviation), a
``[below, above]`` pair, or None. A reference is the thesis's own value, drawn as a mark: at bar
group ``x`` over the bar of ``series`` (bars), or at ``x`` (lines); ``low``/``high`` make it a range;
``vline`` is a vertical line at that x. Every plotted number comes from the result: the only numbers
written here are the thesis's, in :data:`THESIS`, each with the place in the thesis it comes from.
"""

from __future__ import annotations

from typing import Any

#: The thesis's own values (seed thesis text; its figures are pictures, so only what its text states).
THESIS: dict[str, dict[str, Any]] = {
    "fig-3.11": {"where": "3.2.5.2, Fig. 3.11", "values": [],
                 "says": "a substantial increase in episodic reward after the SPEAR update, deterministic and 85% "
                         "stochastic 25x25 evacuation maps, 100 episodes a map (+100 exit, -100 fire, -1 a step); "
                         "the text gives no reward values, so there is no reference mark"},
    "fig-3.12": {"where": "3.2.5.2, Fig. 3.12",
                 "says": "case 1 set covers 'within 50 seconds with nearly 10,000 communicable predicates'; "
                         "Quine-McCluskey 'approximately 60-120 seconds for solving set covers with 10 predicates'",
                 "values": [{"what": "SPEAR-IP seconds at ~10,000 predicates (at most)", "x": 10_000, "y": 50.0},
                            {"what": "Quine-McCluskey seconds at 10 predicates", "x": 10, "low": 60.0, "high": 120.0}]},
    "rare-3.1.5": {"where": "3.1.5", "says": "more terminations in control than justification (8/10 vs 2/10)",
                   "values": [{"what": "terminations, control", "condition": "control", "percent": 80.0},
                              {"what": "terminations, justification", "condition": "justification", "percent": 20.0}]},
    "fig-4.5": {"where": "4.4.2, Fig. 4.5", "values": [],
                "says": "Tree-NLP asks the fewest questions in each task (average by skill; F(2, 297) = 3362.48 "
                        "handoff, 2135.47 cleaning, 454.24 pouring, p < 0.0001); the figure's bar heights are not "
                        "in the text, so there is no reference mark"},
    "fig-5.6": {"where": "5.7.3, Fig. 5.6",
                "says": "H-MARS finds the most targets at every size, up to 30,000 traversable states; flat MARS "
                        "'cannot solve for the agent's policy within 300 seconds for states greater than 3,000'; "
                        "the curves' values are not in the text",
                "values": [{"what": "flat MARS no longer solves within 300 s above this many states", "vline": 3_000}]},
    "table-6.1": {"where": "6.4.3, Table 6.1",
                  "says": "21-turn playthroughs justified always (21 justifications), every four turns (5) and by VOI "
                          "(5); Table 6.1 itself gives the experts' usefulness ratings (2.34, 2.74, 4.16 of 5), "
                          "which no simulation here measures",
                  "values": [{"what": "justifications, always", "strategy": "always", "count": 21},
                             {"what": "justifications, every 4 turns", "strategy": "every", "count": 5},
                             {"what": "justifications, VOI", "strategy": "voi", "count": 5}]},
}

#: Figure id -> what in it is an input of a participant model (or says there is none). The captions say it.
INPUTS: dict[str, str] = {
    "fig-3.11": "Inputs of the participant model: the simulated evacuee (thesis 3.2.5.1) knows only the exits it "
                "found exploring, believes every update exactly and re-plans optimally, and the coach reads which "
                "exits it found from the simulator (an oracle). These assumptions decide the rewards after an update.",
    "fig-3.12": "No participant model: these are solver timings on this machine (2 cores), not the thesis's hardware.",
    "rare-3.1.5": "Inputs of the participant model: how often a warning is heeded and the missing rule learned, "
                  "with and without a reason (domains/rare/compliance.toml). The direction of the result (fewer "
                  "terminations with justification) is produced by this compliance model, not discovered by the "
                  "simulation.",
    "fig-4.5": "Inputs of the participant model: the oracle answers every question truthfully for the task's target; "
               "the explanations are the shipped TSV. The tabletop vocabularies do not count \"it\" as a word "
               "for the cup (the cup is an argument of all three targets, so counting it would help every "
               "method: docs/parsec.md gives the numbers both ways).",
    "fig-5.6": "Inputs of the participant model: a fully compliant simulated human who follows every recommendation; "
               "sensor noise, target density and the step budget are the settings in the notes, not the thesis's "
               "(which it does not give).",
    "table-6.1": "Inputs of the participant model: the participant follows every suggestion, so the playthroughs are "
                 "the treasure hunt's own; the counts follow from the VOI threshold and cost in domains/treasure. "
                 "No simulated usefulness rating is made (Table 6.1's own numbers are the experts').",
}


#: Figure id -> its caption (before the inputs): what is drawn, from what; ``{fields}`` are the run's.
CAPTIONS: dict[str, str] = {
    "fig-3.11": "Mean episodic reward with the coach silent and after its SPEAR updates in each style, on {where}; "
                "error bars one standard deviation where the run gives it. The thesis's Fig. 3.11 states no values.",
    "fig-3.12": "SPEAR-IP's wall time per set cover against the number of predicates on generated buildings "
                "(left; case as SPEAR-IP reports it), and against Quine-McCluskey on the same S-bar at n base "
                "predicates (right; SPEAR-IP's time includes building the 2^n - 1 composites).",
    "rare-3.1.5": "Share of simulated colour-Sudoku games ending in a termination, a completion or a timeout, per "
                  "condition; the marks are the thesis's 8/10 and 2/10 terminations (3.1.5).",
    "fig-4.5": "Mean questions PARSEC asked until the missing constraint was found, per task, method and explanation "
               "quality, over {trials} shuffled trials an explanation ({file}, ties: {ties}); error bars one standard "
               "deviation over trials x explanations. bayes (ours) first rules out, with the planner, what cannot "
               "change the failing motion; the thesis's three methods do not. The thesis's Fig. 4.5 states no bar "
               "heights.",
    "fig-5.6": "Share of the hidden targets found within the step budget on generated maps of increasing size, "
               "mean over runs with one standard deviation; every method plays the same maps, targets and sensor noise.",
    "table-6.1": "Justifications given in 21-turn treasure-hunt playthroughs per timing strategy (mean, min-max over "
                 "playthroughs on the same seeds); the marks are the counts the thesis's playthroughs had (6.4.3).",
}


def _number(fig_id: str) -> str:
    kind, _, num = fig_id.partition("-")
    return {"fig": f"Fig. {num}", "table": f"Table {num}", "rare": num}[kind]


def _spec(fig_id: str, title: str, panels: list[dict], data: list[dict], inputs: str | None = None,
          **caption_fields: Any) -> dict[str, Any]:
    """The spec of figure ``fig_id``; its caption is :data:`CAPTIONS`' with ``caption_fields``, then the inputs."""
    inputs = inputs or INPUTS[fig_id]
    caption = CAPTIONS[fig_id].format(**caption_fields)
    return {"id": fig_id, "number": _number(fig_id), "title": f"{_number(fig_id)}: {title}", "panels": panels,
            "thesis": THESIS[fig_id], "inputs": inputs, "caption": f"{caption} {inputs}", "data": data}


#: Fig. 3.11 drawn from ``study spear-scenarios`` (navigation, fire rescue, cleaning) instead of evacuation.
SCENARIO_INPUTS = ("Inputs of the participant model: the simulated agent believes every update exactly and re-plans "
                   "optimally, and the coach tracks its belief exactly (its prior is in the domain file). These "
                   "assumptions decide the rewards after an update.")


def _num(v: Any) -> float | None:
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None


# --------------------------------------------------------------------------- Fig. 3.11
def _short_variant(text: str) -> str:
    return (text.replace("deterministic", "det.").replace("% stochastic", "% stoch.")
            .replace("fires across the route", "fire on route").replace("fires uniform", "fires uniform"))


def fig_3_11(result: dict) -> dict[str, Any]:
    """Reward before and after SPEAR's updates per style: ``bench spear-reward`` (or ``bench spear``) rows, or
    ``study spear-scenarios`` rows (navigation, fire rescue, cleaning)."""
    rows = [r for r in result["rows"] if "reward_after" in r]
    if rows and "variant" in rows[0]:
        key = lambda r: _short_variant(r["variant"])  # noqa: E731
        where = "generated evacuation buildings (bench spear-reward)"
    else:
        key = lambda r: f"{r['scenario']}/{r['domain']} {_short_variant(r['dynamics'])}"  # noqa: E731
        where = "the study scenarios (study spear-scenarios)"
    evacuation = bool(rows) and "variant" in rows[0]
    groups = list(dict.fromkeys(key(r) for r in rows))
    styles = list(dict.fromkeys(r["style"] for r in rows))
    first = {g: next(r for r in rows if key(r) == g) for g in groups}
    series = [{"label": "before: coach silent", "values": [first[g]["reward_before"] for g in groups],
               "errors": [first[g].get("sd_before") for g in groups] if "sd_before" in rows[0] else None}]
    for style in styles:
        by = {key(r): r for r in rows if r["style"] == style}
        series.append({"label": f"after: {style}", "values": [by[g]["reward_after"] if g in by else None for g in groups],
                       "errors": [by[g].get("sd_after") if g in by else None for g in groups]
                       if "sd_after" in rows[0] else None})
    if "reward_informed" in rows[0]:
        series.append({"label": "evacuee that knows every exit and fire", "values":
                       [first[g]["reward_informed"] for g in groups], "errors": None})
    n = rows[0]["episodes"] if rows else 0
    unit = "points: +100 exit, -100 fire, -1 a step" if evacuation else "points, the domain file's rewards"
    panel = {"kind": "bars", "title": f"mean episodic reward, {n} episode(s) a group" + (", +-1 sd" if evacuation else ""),
             "groups": groups, "series": series, "xlabel": "map and dynamics" if evacuation else "task and dynamics",
             "ylabel": f"episodic reward ({unit})", "xscale": "linear", "yscale": "linear", "references": []}
    return _spec("fig-3.11", "reward before and after SPEAR updates, per update style", [panel], rows,
                 None if evacuation else SCENARIO_INPUTS, where=where)


# --------------------------------------------------------------------------- Fig. 3.12
def fig_3_12(result: dict) -> dict[str, Any]:
    """SPEAR-IP's runtime against predicate count, and against Quine-McCluskey: ``bench spear`` rows."""
    rows = result["rows"]
    runtime = [r for r in rows if r.get("method") in ("spear-ip-highs", "spear-ip-cbc") and r.get("instance")
               and not str(r["instance"]).startswith("random")]
    lines = []
    for key in dict.fromkeys((r["map"], r["instance"], r["method"]) for r in runtime):
        rs = sorted((r for r in runtime if (r["map"], r["instance"], r["method"]) == key), key=lambda r: r["predicates"])
        cases = "/".join(str(c) for c in dict.fromkeys(r.get("case") for r in rs))
        solver = "HiGHS" if key[2].endswith("highs") else "CBC"
        lines.append({"label": f"SPEAR-IP {solver}, {key[0]} {key[1]} (case {cases})",
                      "x": [r["predicates"] for r in rs], "y": [r["seconds"] for r in rs], "errors": None})
    ref = THESIS["fig-3.12"]["values"]
    left = {"kind": "lines", "title": "SPEAR-IP runtime against predicate count", "series": lines,
            "xlabel": "communicable predicates (count)", "ylabel": "seconds per set cover (wall time)",
            "xscale": "log", "yscale": "log",
            "references": [{"label": "thesis: case 1 within 50 s at ~10,000 predicates", "x": ref[0]["x"],
                            "y": ref[0]["y"]}]}
    qm = sorted((r for r in rows if r.get("method") == "quine-mccluskey"), key=lambda r: r["base_predicates"])
    ip = sorted((r for r in rows if r.get("method") == "spear-ip" and r.get("base_predicates")),
                key=lambda r: r["base_predicates"])
    unfinished = [r["base_predicates"] for r in qm if _num(r["seconds"]) is None]
    right = {"kind": "lines", "title": "SPEAR-IP next to Quine-McCluskey, same cover",
             "series": [{"label": "SPEAR-IP (HiGHS; with the 2^n - 1 composites)", "x": [r["base_predicates"] for r in ip],
                         "y": [r["seconds"] for r in ip], "errors": None},
                        {"label": "Quine-McCluskey (sympy SOPform)" + (f"; did not finish at n = "
                                                                        f"{', '.join(map(str, unfinished))}"
                                                                        if unfinished else ""),
                         "x": [r["base_predicates"] for r in qm if _num(r["seconds"]) is not None],
                         "y": [r["seconds"] for r in qm if _num(r["seconds"]) is not None], "errors": None}],
             "xlabel": "base predicates n (count)", "ylabel": "seconds per set cover (wall time)", "xscale": "linear",
             "yscale": "log",
             "references": [{"label": "thesis: QM 60-120 s at 10 predicates", "x": ref[1]["x"], "low": ref[1]["low"],
                             "high": ref[1]["high"], "y": (ref[1]["low"] + ref[1]["high"]) / 2}]}
    return _spec("fig-3.12", "SPEAR-IP runtime against predicates, next to Quine-McCluskey", [left, right],
                 runtime + ip + qm)


# --------------------------------------------------------------------------- 3.1.5 RARE
def rare_3_1_5(result: dict) -> dict[str, Any]:
    """Terminations and completions per condition: ``study rare`` rows."""
    rows = result["rows"]
    groups = [r["condition"] for r in rows]
    pct = lambda r, k: round(100 * r[k] / r["participants"], 2) if r["participants"] else None  # noqa: E731
    series = [{"label": label, "values": [pct(r, k) for r in rows], "errors": None}
              for k, label in (("terminations", "terminations (unsolvable board)"), ("completions", "completions"),
                               ("timeouts", "timeouts"))]
    refs = [{"label": f"thesis: {v['what']} {v['percent']:g}%", "x": v["condition"],
             "series": series[0]["label"], "y": v["percent"]} for v in THESIS["rare-3.1.5"]["values"]
            if v["condition"] in groups]
    n = rows[0]["participants"] if rows else 0
    panel = {"kind": "bars", "title": f"{n} simulated participants a condition, paired", "groups": groups,
             "series": series, "xlabel": "condition", "ylabel": "games (% of participants)", "xscale": "linear",
             "yscale": "linear", "references": refs}
    return _spec("rare-3.1.5", "RARE terminations and completions by condition", [panel], rows)


# --------------------------------------------------------------------------- Fig. 4.5
QUALITY_NAMES = {"high": "high-quality explanations", "low": "low-quality explanations", "all": "all explanations"}


def fig_4_5(result: dict) -> dict[str, Any]:
    """Questions per method and explanation quality, per task, +-1 sd: ``eval parsec`` rows, whatever methods it ran."""
    rows = result["rows"]
    methods = list(dict.fromkeys(r["method"] for r in rows))
    panels = []
    for task in dict.fromkeys(r["task"] for r in rows):
        rs = [r for r in rows if r["task"] == task]
        bins = [b for b in ("high", "low", "all") if any(r["quality"] == b for r in rs)]
        by = {(r["method"], r["quality"]): r for r in rs}
        series = [{"label": m, "values": [by[(m, b)]["mean_questions"] if (m, b) in by else None for b in bins],
                   "errors": [by[(m, b)]["sd"] if (m, b) in by else None for b in bins]} for m in methods]
        panels.append({"kind": "bars", "title": f"{task}", "groups": [QUALITY_NAMES[b] for b in bins],
                       "series": series, "xlabel": "explanation quality", "ylabel": "questions until repaired (count)",
                       "xscale": "linear", "yscale": "linear", "references": []})
    return _spec("fig-4.5", "PARSEC questions by method and explanation quality", panels, rows,
                 trials=result.get("trials"), file=result.get("file"), ties=result.get("ties"))


# --------------------------------------------------------------------------- Fig. 5.6
METHOD_NAMES = {"hmars": "H-MARS", "hmars-no-phase1": "H-MARS without phase 1", "mars": "flat MARS",
                "astar": "limited-horizon A*"}


def fig_5_6(result: dict) -> dict[str, Any]:
    """Targets found (% of the map's) against state count per method: ``study hmars`` or ``bench mars`` rows."""
    rows = result["rows"]
    series = []
    for m in dict.fromkeys(r["method"] for r in rows):
        rs = sorted((r for r in rows if r["method"] == m), key=lambda r: r["states"])
        pct = [r["percent_found"] if "percent_found" in r else round(100 * r["found"] / r["targets"], 2) for r in rs]
        series.append({"label": METHOD_NAMES.get(m, m), "x": [r["states"] for r in rs], "y": pct,
                       "errors": [round(100 * r.get("found_sd", 0.0) / r["targets"], 2) if r["targets"] else None
                                  for r in rs]})
    ref = THESIS["fig-5.6"]["values"][0]
    panel = {"kind": "lines", "title": "targets found in a fixed step budget, +-1 sd over runs", "series": series,
             "xlabel": "traversable states (count)", "ylabel": "targets found (% of the map's targets)",
             "xscale": "log", "yscale": "linear",
             "references": [{"label": "thesis: flat MARS past 300 s above 3,000 states", "vline": ref["vline"]}]}
    return _spec("fig-5.6", "H-MARS, flat MARS and A*: targets found against state count", [panel], rows)


# --------------------------------------------------------------------------- Table 6.1
STRATEGY_NAMES = {"always": "always", "every": "interval (every 4 turns)", "voi": "VOI"}


def table_6_1(result: dict) -> dict[str, Any]:
    """Justifications per timing strategy over 21-turn playthroughs: ``study voi-timing`` rows."""
    rows = result["rows"]
    groups = [STRATEGY_NAMES.get(r["strategy"], r["strategy"]) for r in rows]
    series = [{"label": "justifications (mean; bars: min-max)", "values": [r["justifications"] for r in rows],
               "errors": [[round(r["justifications"] - r["min"], 2), round(r["max"] - r["justifications"], 2)]
                          for r in rows]}]
    refs = [{"label": f"thesis: {v['count']}", "x": STRATEGY_NAMES[v["strategy"]], "series": series[0]["label"],
             "y": float(v["count"])} for v in THESIS["table-6.1"]["values"] if STRATEGY_NAMES[v["strategy"]] in groups]
    n = rows[0]["playthroughs"] if rows else 0
    panel = {"kind": "bars", "title": f"{n} playthroughs of {rows[0]['turns'] if rows else 21} turns a strategy",
             "groups": groups, "series": series, "xlabel": "timing strategy",
             "ylabel": "justifications per playthrough (count)", "xscale": "linear", "yscale": "linear",
             "references": refs}
    return _spec("table-6.1", "justifications per strategy: always, interval, VOI", [panel], rows)


#: Figure id -> builder, in the thesis's order.
BUILDERS = {"fig-3.11": fig_3_11, "fig-3.12": fig_3_12, "rare-3.1.5": rare_3_1_5, "fig-4.5": fig_4_5,
            "fig-5.6": fig_5_6, "table-6.1": table_6_1}

#: ``--plot``: which figure a study or benchmark draws from its own result.
PLOTS = {("study", "rare"): ["rare-3.1.5"], ("study", "voi-timing"): ["table-6.1"], ("study", "hmars"): ["fig-5.6"],
         ("study", "spear-scenarios"): ["fig-3.11"], ("bench", "spear"): ["fig-3.12", "fig-3.11"],
         ("bench", "spear-reward"): ["fig-3.11"], ("bench", "mars"): ["fig-5.6"], ("eval", "parsec"): ["fig-4.5"]}


def figures_for(command: str, name: str, result: dict) -> list[dict[str, Any]]:
    """The figure specs ``coachbot COMMAND NAME --plot`` draws from ``result`` (empty: nothing to draw)."""
    return [BUILDERS[f](result) for f in PLOTS.get((command, name), [])]
