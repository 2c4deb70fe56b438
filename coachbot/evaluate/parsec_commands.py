"""``coachbot parsec TASK ...`` and ``coachbot eval parsec --explanations FILE``: the 4.4 evaluation.

Both answer PARSEC's questions with the truthful oracle of the task's target, over trials with
the tree's child order shuffled (4.4.2), and count the questions asked (yes/no questions plus
the value question of a lifted constraint). The ``bayes`` method's rows also give the entropy H
of its prior (bits) and the ratio of its mean yes/no questions to H.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Any

from coachbot.errors import CoachbotError, DomainError, read_text

QUALITIES = ("high", "low")
#: Every method, ours first (the same tuple as coachbot.parsec.search.METHODS, which is not imported here:
#: the CLI's help must not load the PARSEC package).
METHODS = ("bayes", "tree-nlp", "tree", "nlp")
THESIS = ("tree-nlp", "tree", "nlp")
#: The goals of the bayes method (ours, beyond the thesis).
BAYES_HIGH_MAX = 3.0
BAYES_ABOVE_TREE_NLP_MAX = 0.2
DEFAULT_TRIALS = 100


def _repair_for(task: str, cache: dict[str, Any] | None = None):
    """The PARSEC pieces for a task name (``handoff``) or a task file path; WordNet checked for CI."""
    from coachbot.registry import load_domain, resolve  # noqa: PLC0415
    from coachbot.sim.tabletop.repair import prepare  # noqa: PLC0415
    from coachbot.wordnet_setup import truthy  # noqa: PLC0415

    if cache is not None and task in cache:
        return cache[task]
    scenario, path = resolve(task if task.endswith(".toml") else f"tabletop:{task}")
    if scenario.family != "parsec":
        raise CoachbotError(f"{task!r} is a {scenario.id} domain, not a tabletop task")
    repair = prepare(load_domain(scenario, read_text(path), str(path)))
    if not repair.wordnet and truthy(os.environ.get("CI")):
        raise CoachbotError(f"WordNet is required in CI and is missing: {repair.wordnet_message}")
    if cache is not None:
        cache[task] = repair
    return repair


def _wordnet_note(repair) -> list[str]:
    """Say once, on stderr, that PARSEC runs on exact matches only (the line from dialogues/)."""
    if repair.wordnet:
        return []
    import numpy as np  # noqa: PLC0415

    from coachbot.dialogue.templates import load_templates  # noqa: PLC0415

    note = load_templates("tabletop").render("no_wordnet", np.random.default_rng(0)).text
    print(f"{note} ({repair.wordnet_message})", file=sys.stderr)
    return [note]


def _trials(repair, explanation: str, method: str, trials: int, rng, ties: str) -> dict:
    from coachbot.parsec.evaluate import run_trials, summarize  # noqa: PLC0415

    return summarize(run_trials(repair.setup(ties == "plan"), repair.oracle(explanation), method, trials, rng))


def parsec_command(args) -> int:
    """``coachbot parsec TASK --explanation TEXT --method M --trials N --seed S [--json]``."""
    from coachbot.parsec.evaluate import trial_rng  # noqa: PLC0415
    from coachbot.parsec.loop import read_round  # noqa: PLC0415

    if args.trials < 1:
        raise CoachbotError(f"--trials must be at least 1, got {args.trials}")
    repair = _repair_for(args.task)
    notes = _wordnet_note(repair)
    ties = getattr(args, "ties", "plan")
    stats = _trials(repair, args.explanation, args.method, args.trials, trial_rng(args.seed, 0), ties)
    setup = repair.setup()
    evidence, _, guessing, _ = read_round(setup.tree, setup.processor, args.explanation, args.method, setup.epsilon)
    result = {"task": repair.domain.task, "method": args.method, "explanation": args.explanation, "seed": args.seed,
              "ties": ties,
              "target": repair.domain.target_text, "wordnet": repair.wordnet, "guessing": guessing,
              **stats}
    if args.json:
        sys.stdout.write(json.dumps(result, sort_keys=True) + "\n")
        return 0
    from coachbot.tables import print_rows  # noqa: PLC0415

    row = {k: result[k] for k in ("task", "method", "trials", "mean_questions", "sd", "min", "max",
                                  "value_questions", "repaired_trials")}
    if "entropy_bits" in result:
        row.update(entropy_bits=result["entropy_bits"], ratio=result["ratio"])
    matched = ", ".join(f"{k.split(':')[1]}={m.value:.2f} ({m.word})"
                        for k, m in (*evidence.values.items(), *evidence.functions.items()) if m.value > 0)
    notes = notes + [f"explanation: {args.explanation!r}; matched: {matched or 'nothing (guessing)'}",
                     f"target {result['target']}; the repaired plan succeeds in {result['repaired_trials']} of "
                     f"{result['trials']} trials"]
    if "entropy_bits" in result:
        notes.append(f"entropy bound: the prior's H = {result['entropy_bits']:.2f} bits, so any strategy needs at least "
                     f"{result['entropy_bits']:.2f} yes/no questions on average over targets drawn from it; this run "
                     f"asked {result['yes_no_questions']:.2f} yes/no questions, ratio "
                     + (f"{result['ratio']:.2f}" if result["ratio"] is not None else "n/a (H = 0)"))
    print_rows("coachbot parsec", {"rows": [row], "settings": {"seed": args.seed, "ties": ties}, "notes": notes})
    return 0


def read_explanations(path: str | Path) -> list[tuple[str, str, str | None, int]]:
    """Rows ``(task, explanation, quality, line)`` of a ``task<TAB>explanation[<TAB>quality]`` file.

    Blank lines and lines starting with ``#`` are skipped.

    Raises:
        DomainError: A row without a tab, an empty field, or a quality other than high or low.
    """
    p = Path(path)
    try:
        text = read_text(p)
    except OSError as exc:
        raise DomainError(p, f"cannot read: {exc.strerror}") from exc
    rows = []
    for number, raw in enumerate(text.splitlines(), 1):
        if not raw.strip() or raw.lstrip().startswith("#"):
            continue
        cols = raw.split("\t")
        if len(cols) not in (2, 3) or not cols[0].strip() or not cols[1].strip():
            raise DomainError(p, f"expected task<TAB>explanation[<TAB>quality], got {raw!r}", line=number)
        quality = cols[2].strip().lower() if len(cols) == 3 and cols[2].strip() else None
        if quality is not None and quality not in QUALITIES:
            raise DomainError(p, f"quality must be high or low, got {cols[2]!r}", line=number)
        rows.append((cols[0].strip(), cols[1].strip(), quality, number))
    if not rows:
        raise DomainError(p, "no explanations in the file")
    return rows


def evaluate_file(path: str | Path, *, trials: int = DEFAULT_TRIALS, seed: int = 0,
                  methods: tuple[str, ...] = METHODS, ties: str = "plan") -> dict:
    """Every explanation x method over shuffled trials, binned by task x method x quality.

    ``ties``: ``plan`` (equal scores: first what could change the plan) or ``shuffle`` (the thesis's).
    """
    if ties not in ("plan", "shuffle"):
        raise CoachbotError(f"ties must be plan or shuffle, got {ties!r}")
    import numpy as np  # noqa: PLC0415

    from coachbot.parsec.evaluate import entropy_fields, run_trials, trial_rng  # noqa: PLC0415
    from coachbot.pool import iterate  # noqa: PLC0415

    rows = read_explanations(path)
    cache: dict[str, Any] = {}
    per: list[dict] = []
    questions: dict[tuple[str, str, str], list[int]] = {}
    repaired: dict[tuple[str, str, str], list[bool]] = {}
    entropy: dict[tuple[str, str, str], list[tuple[float, int]]] = {}  # (H, yes/no questions) per trial
    for index, (task, text, quality, line) in iterate(enumerate(rows), "eval parsec: explanations", len(rows)):
        try:
            repair = _repair_for(task, cache)
        except CoachbotError as exc:
            raise DomainError(path, f"task {task!r}: {exc}", line=line) from exc
        for method in methods:
            results = run_trials(repair.setup(ties == "plan"), repair.oracle(text), method, trials,
                                 trial_rng(seed, index))
            q = [r.questions for r in results]
            per.append({"task": repair.domain.task, "explanation": text, "quality": quality, "method": method,
                        "mean_questions": round(float(np.mean(q)), 4), "line": line, **entropy_fields(results)})
            for bin_ in ("all", quality) if quality else ("all",):
                questions.setdefault((repair.domain.task, method, bin_), []).extend(q)
                repaired.setdefault((repair.domain.task, method, bin_), []).extend(r.repaired for r in results)
                if results and results[0].entropy is not None:
                    entropy.setdefault((repair.domain.task, method, bin_), []).extend(
                        (float(r.entropy or 0.0), r.questions - r.value_questions) for r in results)
    table = []
    for (task, method, bin_), q in questions.items():
        arr = np.array(q, float)
        table.append({"task": task, "method": method, "quality": bin_, "explanations": len(q) // trials,
                      "mean_questions": round(float(arr.mean()), 3), "sd": round(float(arr.std(ddof=1)), 3)
                      if len(arr) > 1 else 0.0, "min": int(arr.min()), "max": int(arr.max()),
                      "repaired": all(repaired[(task, method, bin_)]), **_entropy_row(entropy.get((task, method, bin_)))})
    order = {m: i for i, m in enumerate(methods)}
    bins = {"high": 0, "low": 1, "all": 2}
    table.sort(key=lambda r: (r["task"], bins[r["quality"]], order[r["method"]]))
    wordnet = all(r.wordnet for r in cache.values())
    return {"file": str(path), "trials": trials, "seed": seed, "ties": ties, "wordnet": wordnet, "rows": table,
            "explanations": per, "goals": _goals(table), "tests": _tests(questions, trials, methods)}


def _entropy_row(pairs: list[tuple[float, int]] | None) -> dict:
    """The bin's mean prior entropy H (bits) and mean yes/no questions over H, for a method with a prior."""
    if not pairs:
        return {}
    h = float(sum(p[0] for p in pairs) / len(pairs))
    yes_no = float(sum(p[1] for p in pairs) / len(pairs))
    return {"entropy_bits": round(h, 3), "ratio": round(yes_no / h, 3) if h > 0 else None}


def _tests(questions: dict[tuple[str, str, str], list[int]], trials: int, methods: tuple[str, ...]) -> list[dict]:
    """The thesis's one-way ANOVA across methods with Tukey's HSD (4.4.2), two ways per task.

    ``by skill``: each trial's mean over the task's explanations (``trials`` values per method,
    Fig. 4.5); ``by explanation``: each explanation's mean over the trials, per quality bin (Fig. 4.4).
    A comparison is left out (with the reason) when a method has fewer than two values or no
    value varies at all.
    """
    import numpy as np  # noqa: PLC0415
    from scipy.stats import f_oneway, tukey_hsd  # noqa: PLC0415

    out: list[dict] = []
    if len(methods) < 2:  # nothing to compare
        return out
    for task, bin_ in sorted({(t, b) for t, _, b in questions}):
        if not all((task, m, bin_) in questions for m in methods):
            continue
        grid = {m: np.array(questions[(task, m, bin_)], float).reshape(-1, trials) for m in methods}
        ways = [("explanation", bin_, {m: g.mean(axis=1) for m, g in grid.items()})]
        if bin_ == "all":
            ways.insert(0, ("skill", bin_, {m: g.mean(axis=0) for m, g in grid.items()}))
        for by, quality, groups in ways:
            data = [groups[m] for m in methods]
            row: dict[str, Any] = {"task": task, "by": by, "quality": quality,
                                   "df": [len(data) - 1, sum(len(d) for d in data) - len(data)]}
            if min(len(d) for d in data) < 2 or all(np.ptp(d) == 0 for d in data):
                row["skipped"] = "too few values" if min(len(d) for d in data) < 2 else "no variation"
                out.append(row)
                continue
            anova, hsd = f_oneway(*data), tukey_hsd(*data)
            row.update(F=round(float(anova.statistic), 3), p=float(anova.pvalue), tukey=[
                {"a": methods[i], "b": methods[j], "diff": round(float(data[i].mean() - data[j].mean()), 3),
                 "p": float(hsd.pvalue[i, j])}
                for i in range(len(methods)) for j in range(i + 1, len(methods))])
            out.append(row)
    return out


def _p(p: float) -> str:
    return "p < 0.0001" if p < 1e-4 else f"p = {p:.4f}"


def _test_line(t: dict) -> str:
    name = f"{t['task']}, by {t['by']}" + (f" ({t['quality']})" if t["by"] == "explanation" else "")
    if "skipped" in t:
        return f"{name}: no test ({t['skipped']})"
    pairs = "; ".join(f"{x['a']} vs {x['b']} {x['diff']:+.2f}, {_p(x['p'])}" for x in t["tukey"])
    return f"{name}: F({t['df'][0]},{t['df'][1]}) = {t['F']:.2f}, {_p(t['p'])}; Tukey: {pairs}"


def _goals(table: list[dict]) -> list[dict]:
    """The goals, checked: Tree-NLP below both baselines per task and <= 4 for high quality (the
    thesis's); bayes below the best of the thesis's three per task, <= 3 for high quality, and
    never more than 0.2 above Tree-NLP in a task x quality bin."""
    got = {(r["task"], r["method"], r["quality"]): r["mean_questions"] for r in table}
    out = []
    for task in sorted({r["task"] for r in table}):
        ours = got.get((task, "bayes", "all"))
        best = [got.get((task, m, "all")) for m in THESIS]
        if ours is not None and all(b is not None for b in best):
            out.append({"task": task, "goal": "bayes fewer than the best of tree-nlp, tree and nlp",
                        "ok": ours < min(b for b in best if b is not None)})
        high = got.get((task, "bayes", "high"))
        if high is not None:
            out.append({"task": task, "goal": f"bayes <= {BAYES_HIGH_MAX:g} for high quality", "ok": high <= BAYES_HIGH_MAX})
        gaps = [got[(task, "bayes", b)] - got[(task, "tree-nlp", b)] for b in ("high", "low", "all")
                if (task, "bayes", b) in got and (task, "tree-nlp", b) in got]
        if gaps:
            out.append({"task": task, "goal": f"bayes at most {BAYES_ABOVE_TREE_NLP_MAX:g} above tree-nlp in every bin",
                        "ok": max(gaps) <= BAYES_ABOVE_TREE_NLP_MAX + 1e-9})
        ours = got.get((task, "tree-nlp", "all"))
        others = [got.get((task, m, "all")) for m in ("tree", "nlp")]
        if ours is not None and all(o is not None for o in others):
            out.append({"task": task, "goal": "tree-nlp fewer than tree and nlp", "ok": all(ours < o for o in others)})
        high = got.get((task, "tree-nlp", "high"))
        if high is not None:
            out.append({"task": task, "goal": "tree-nlp <= 4 for high quality", "ok": high <= 4.0})
    return out


def calibrate_file(path: str | Path) -> dict:
    """Fit the ``bayes`` prior's temperature and base weight to a file's explanations by likelihood
    (:func:`~coachbot.parsec.prior.fit_prior`), beside the shipped values' likelihood."""
    from coachbot.parsec.evaluate import prior_example  # noqa: PLC0415
    from coachbot.parsec.prior import BASE_WEIGHT, TEMPERATURE, fit_prior, log_likelihood  # noqa: PLC0415

    cache: dict[str, Any] = {}
    examples = []
    for task, text, _, line in read_explanations(path):
        try:
            repair = _repair_for(task, cache)
        except CoachbotError as exc:
            raise DomainError(path, f"task {task!r}: {exc}", line=line) from exc
        example = prior_example(repair.setup(True), text, repair.oracle(text).target)
        if example.base is not None and example.target not in example.base:
            raise DomainError(path, f"task {task!r}: its vocabulary cannot express its target {example.target}, "
                              "so no prior can be fitted to it (leave this task out of a tuning file)", line=line)
        if example.possible is not None and example.target not in example.possible:
            raise DomainError(path, f"task {task!r}: its target {example.target} cannot change the failing plan, "
                              "so no prior can be fitted to it (is the task's target right?)", line=line)
        examples.append(example)
    t, b = fit_prior(examples)
    return {"file": str(path), "explanations": len(examples), "temperature": t, "base_weight": b,
            "log_likelihood": round(log_likelihood(examples, t, b), 4),
            "shipped": {"temperature": TEMPERATURE, "base_weight": BASE_WEIGHT,
                        "log_likelihood": round(log_likelihood(examples, TEMPERATURE, BASE_WEIGHT), 4)}}


def eval_command(args, after=None) -> int:
    """``coachbot eval parsec --explanations FILE [--json]``; then ``after(result)`` if given (``--plot``).

    With ``--calibrate``, the fit of the ``bayes`` prior to the file instead (:func:`calibrate_file`).
    """
    if not getattr(args, "explanations", None):
        raise CoachbotError("eval parsec needs --explanations FILE (task<TAB>explanation[<TAB>quality])")
    if getattr(args, "calibrate", False):
        fit = calibrate_file(args.explanations)
        if args.json:
            sys.stdout.write(json.dumps(fit, sort_keys=True) + "\n")
        else:
            sh = fit["shipped"]
            print(f"{fit['file']}: {fit['explanations']} explanations; the most likely bayes prior has temperature "
                  f"T = {fit['temperature']:g} and base weight {fit['base_weight']:g} (log-likelihood "
                  f"{fit['log_likelihood']:.2f}); the shipped T = {sh['temperature']:g}, base weight "
                  f"{sh['base_weight']:g} give {sh['log_likelihood']:.2f}")
        return 0
    trials = int(getattr(args, "trials", None) or DEFAULT_TRIALS)
    seed = int(getattr(args, "seed", None) or 0)
    ties = getattr(args, "ties", "plan")
    result = evaluate_file(args.explanations, trials=trials, seed=seed, ties=ties)
    if args.json:
        sys.stdout.write(json.dumps(result, sort_keys=True) + "\n")
        if after is not None:
            after(result)
        return 0
    from coachbot.tables import print_rows  # noqa: PLC0415

    notes = [f"{g['task']}: {g['goal']}: {'yes' if g['ok'] else 'NO'}" for g in result["goals"]]
    notes += ["one-way ANOVA across the methods, then Tukey's HSD (thesis 4.4.2):"]
    notes += [_test_line(t) for t in result["tests"]]
    if not result["wordnet"]:
        notes.insert(0, "WordNet unavailable: exact matches only")
    print_rows(f"coachbot eval parsec · {args.explanations}",
               {"rows": result["rows"], "settings": {"trials": trials, "seed": seed, "ties": ties}, "notes": notes})
    if after is not None:
        after(result)
    return 0
