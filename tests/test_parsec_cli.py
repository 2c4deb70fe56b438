"""``coachbot parsec`` and ``coachbot eval parsec``: JSON shapes, the issue's example, bad input."""

import json

import pytest

from coachbot.cli import main
from coachbot.evaluate.parsec_commands import read_explanations
from coachbot.errors import DomainError


def run_json(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr().out
    assert code == 0, out
    return json.loads(out)


def test_the_issue_example_finds_upright_cup_in_few_questions(capsys):
    r = run_json(capsys, "parsec", "handoff", "--explanation", "you spilled it, keep the mug level",
                 "--method", "tree-nlp", "--json")
    assert {"task", "method", "mean_questions", "trials", "repaired", "sd", "min", "max"} <= set(r)
    assert r["task"] == "handoff" and r["method"] == "tree-nlp" and r["trials"] == 100
    assert r["target"] == "upright(cup)" and r["repaired"] is True and r["repaired_trials"] == 100
    assert r["mean_questions"] <= 3 and r["max"] <= 4 and r["min"] >= 1
    assert r["value_questions"] == 0 and not r["guessing"]


def test_method_bayes_is_the_default_and_reports_the_entropy_bound(capsys):
    r = run_json(capsys, "parsec", "cleaning", "--explanation", "you came too close to me", "--trials", "20", "--json")
    assert r["method"] == "bayes" and r["repaired"] and r["trials"] == 20
    assert r["entropy_bits"] >= 0 and r["yes_no_questions"] == pytest.approx(r["mean_questions"] - r["value_questions"])
    assert r["ratio"] is None if r["entropy_bits"] == 0 else r["ratio"] == pytest.approx(
        r["yes_no_questions"] / r["entropy_bits"], rel=1e-3)
    assert r["yes_no_questions"] >= 1
    named = run_json(capsys, "parsec", "cleaning", "--explanation", "you came too close to me", "--trials", "20",
                     "--method", "bayes", "--json")
    assert named == r
    assert main(["parsec", "handoff", "--explanation", "keep the mug level", "--trials", "5", "--method", "bayes"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "bayes" in out and "entropy bound" in out and "ratio" in out
    assert main(["parsec", "handoff", "--explanation", "x", "--method", "magic"]) == 2
    assert "invalid choice" in capsys.readouterr().err


@pytest.mark.parametrize("method", ["tree", "nlp"])
def test_baselines_and_seeds(capsys, method):
    a = run_json(capsys, "parsec", "cleaning", "--explanation", "too close", "--method", method, "--trials", "20",
                 "--seed", "3", "--json")
    b = run_json(capsys, "parsec", "cleaning", "--explanation", "too close", "--method", method, "--trials", "20",
                 "--seed", "3", "--json")
    assert a == b and a["trials"] == 20 and a["value_questions"] == 1.0 and a["repaired"]
    assert a["min"] <= a["mean_questions"] <= a["max"]


def test_human_readable_output(capsys):
    assert main(["parsec", "pouring", "--explanation", "", "--trials", "5"]) == 0
    out = capsys.readouterr().out
    assert "coachbot parsec" in out and "guessing" in out and "above(cup, receptacle)" in out


def test_eval_parsec_json_rows(tmp_path, capsys):
    f = tmp_path / "e.tsv"
    f.write_text("# a comment\nhandoff\tkeep the cup upright\thigh\nhandoff\toops\tlow\n\n"
                 "cleaning\tstay 40 cm away from me\n")
    r = run_json(capsys, "eval", "parsec", "--explanations", str(f), "--json")
    rows = r["rows"]
    assert {"task", "method", "mean_questions", "quality"} <= set(rows[0])
    got = {(x["task"], x["method"], x["quality"]) for x in rows}
    assert ("handoff", "tree-nlp", "high") in got and ("handoff", "nlp", "low") in got
    assert ("cleaning", "tree", "all") in got and ("cleaning", "tree", "high") not in got  # no quality column
    assert all(x["repaired"] for x in rows) and r["trials"] == 100
    assert len(r["explanations"]) == 3 * 4  # three explanations x four methods
    assert {g["goal"] for g in r["goals"]} >= {"tree-nlp fewer than tree and nlp",
                                               "bayes fewer than the best of tree-nlp, tree and nlp",
                                               "bayes <= 3 for high quality",
                                               "bayes at most 0.2 above tree-nlp in every bin"}
    bayes = [x for x in rows if x["method"] == "bayes"]
    # H can be 0 (one constraint could change the plan), and then the ratio is not defined
    assert bayes and all(x["entropy_bits"] >= 0 and (x["ratio"] is None) == (x["entropy_bits"] == 0) for x in bayes)
    assert any(x["entropy_bits"] > 0 and x["ratio"] > 0 for x in bayes)
    assert all("entropy_bits" not in x for x in rows if x["method"] != "bayes")
    by = {(x["task"], x["method"], x["quality"]): x["mean_questions"] for x in rows}
    assert by[("handoff", "tree-nlp", "high")] < by[("handoff", "tree", "high")]
    # the thesis's ANOVA + Tukey: by skill over the 100 trial means, by explanation per bin
    tests = {(t["task"], t["by"], t["quality"]): t for t in r["tests"]}
    skill = tests[("handoff", "skill", "all")]
    assert skill["df"] == [3, 396] and 0 <= skill["p"] <= 1 and skill["F"] > 0
    assert [(x["a"], x["b"]) for x in skill["tukey"]] == [("bayes", "tree-nlp"), ("bayes", "tree"), ("bayes", "nlp"),
                                                          ("tree-nlp", "tree"), ("tree-nlp", "nlp"), ("tree", "nlp")]
    tree_vs_ours = skill["tukey"][3]
    assert tree_vs_ours["diff"] == pytest.approx(by[("handoff", "tree-nlp", "all")] - by[("handoff", "tree", "all")],
                                                 abs=2e-3)
    assert tests[("handoff", "explanation", "high")]["skipped"] == "too few values"  # one explanation
    assert tests[("handoff", "explanation", "all")]["df"] == [3, 4]


@pytest.mark.parametrize("text,needle", [
    ("handoff only one column\n", "expected task<TAB>explanation"),
    ("handoff\tfine\tgreat\n", "quality must be high or low"),
    ("# nothing\n", "no explanations"),
])
def test_bad_explanation_files_name_the_line(tmp_path, text, needle):
    f = tmp_path / "bad.tsv"
    f.write_text(text)
    with pytest.raises(DomainError, match=needle) as err:
        read_explanations(f)
    assert str(f) in str(err.value)


def test_bad_input_exits_2(tmp_path, capsys):
    f = tmp_path / "bad.tsv"
    f.write_text("handoff\tok\n\nvolcano\twhat\n")
    assert main(["eval", "parsec", "--explanations", str(f)]) == 2
    assert f"{f}:3" in capsys.readouterr().err
    assert main(["eval", "parsec"]) == 2
    assert main(["parsec", "volcano", "--explanation", "x"]) == 2
    assert main(["parsec", "handoff", "--explanation", "x", "--trials", "0"]) == 2
    assert main(["parsec", "evacuation:tutorial", "--explanation", "x"]) == 2
    err = capsys.readouterr().err
    assert "unknown scenario" in err and "--trials" in err


def test_parsec_and_tabletop_layers_import_no_ui_log_or_nltk():
    import subprocess
    import sys

    code = ("import sys; import coachbot.parsec.loop, coachbot.parsec.evaluate, coachbot.parsec.oracle, "
            "coachbot.parsec.answers, coachbot.evaluate.parsec_commands, coachbot.sim.tabletop.repair, "
            "coachbot.sim.tabletop.skills; "
            "print([m for m in ('textual', 'rich', 'mcap', 'nltk', 'torch', 'pulp') if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_bench_parsec_quick_json(capsys):
    r = run_json(capsys, "bench", "parsec", "--quick", "--json")
    assert r["benchmark"] == "parsec" and r["settings"]["pairs"] == 1000
    if r["rows"]:  # WordNet present: both methods, and the cache reproduces NLTK
        assert [x["method"] for x in r["rows"]] == ["nltk wup_similarity", "per-synset ancestor cache"]
        assert all(x["seconds"] > 0 for x in r["rows"])
        diff = float(r["notes"][0].split("NLTK: ")[1].split(";")[0])
        assert diff < 1e-9 and "mismatches: 0" in r["notes"][0]


def test_ties_plan_or_shuffle(tmp_path, capsys):
    f = tmp_path / "e.tsv"
    f.write_text("cleaning\tYou came too close to me\thigh\n")
    got = {}
    for ties in ("plan", "shuffle"):
        r = run_json(capsys, "eval", "parsec", "--explanations", str(f), "--ties", ties, "--json")
        assert r["ties"] == ties
        got[ties] = {x["method"]: x["mean_questions"] for x in r["rows"] if x["quality"] == "high"}
    # "you and a distance" is confirmed, then four objects tie: the cup, the only one the arm moves, first
    assert got["plan"]["tree-nlp"] == 3.0 and got["shuffle"]["tree-nlp"] > 3.0
    assert got["plan"]["tree"] == got["shuffle"]["tree"]  # the tree method has no ranking to break ties in
    one = run_json(capsys, "parsec", "cleaning", "--explanation", "You came too close to me", "--trials", "5",
                   "--ties", "shuffle", "--json")
    assert one["ties"] == "shuffle" and one["repaired"]


def test_a_huge_trial_count_is_refused_up_front(capsys):
    from coachbot.limits import MAX_TRIALS

    for command in (["parsec", "handoff", "--explanation", "keep it level"], ["eval", "parsec", "--explanations", "x.tsv"]):
        assert main([*command, "--trials", str(MAX_TRIALS + 1)]) == 2
        err = capsys.readouterr().err
        assert f"at most {MAX_TRIALS}" in err and "--trials" in err and "Traceback" not in err
