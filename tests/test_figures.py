"""``coachbot figures``: six real charts from live runs; ``--plot``; captions that name the participant model's inputs."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from coachbot.cli import main
from coachbot.figures.charts import BUILDERS, INPUTS, THESIS, fig_4_5

NS = "{http://www.w3.org/2000/svg}"
FIGURES = ("fig-3.11", "fig-3.12", "rare-3.1.5", "fig-4.5", "fig-5.6", "table-6.1")


@pytest.fixture(scope="module")
def quick(tmp_path_factory) -> tuple[dict, Path]:
    """One ``coachbot figures --quick --json`` run, shared by the tests of this module."""
    import contextlib
    import io

    out = tmp_path_factory.mktemp("figures")
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        assert main(["figures", "--quick", "--out", str(out), "--json", "--workers", "1"]) == 0
    return json.loads(buffer.getvalue()), out


def _texts(path: str) -> list[str]:
    return [t.text or "" for t in ET.parse(path).getroot().iter(f"{NS}text")]


def test_quick_json_writes_the_six_figures(quick):
    listed, out = quick
    figures = listed["figures"]
    assert [f["id"] for f in figures] == list(FIGURES)
    for f in figures:
        assert {"id", "title", "path", "thesis", "data", "caption", "panels", "inputs"} <= set(f)
        assert Path(f["path"]) == out / f"{f['id']}.svg" and Path(f["path"]).stat().st_size > 5_000
        assert f["data"], f"{f['id']}: no data behind the figure"
        assert f["thesis"]["where"] and f["thesis"]["says"]


@pytest.mark.parametrize("index", range(len(FIGURES)))
def test_each_figure_is_a_real_chart(quick, index):
    """Title with the thesis's number, labelled axes, a legend, and drawn data (bars or lines)."""
    figure = quick[0]["figures"][index]
    root = ET.parse(figure["path"]).getroot()
    texts = _texts(figure["path"])
    joined = " ".join(texts)
    assert figure["title"] in joined and figure["title"].split(":")[0] in ("Fig. 3.11", "Fig. 3.12", "3.1.5",
                                                                          "Fig. 4.5", "Fig. 5.6", "Table 6.1")
    for panel in figure["panels"]:
        assert panel["xlabel"] in joined, (figure["id"], panel["xlabel"])
        assert panel["ylabel"].split()[0] in joined
        assert "(" in panel["ylabel"] or "(" in panel["xlabel"], "an axis says its unit"
        for s in panel["series"]:  # the legend names every series
            assert s["label"][:20] in joined, (figure["id"], s["label"])
        values = [v for s in panel["series"] for v in (s.get("values") or s.get("y") or []) if v is not None]
        assert values, f"{figure['id']}: a panel without data"
    drawn = [p for p in root.iter(f"{NS}path") if len(p.get("d", "")) > 10]
    assert len(drawn) > 20, f"{figure['id']}: only {len(drawn)} paths drawn"


def test_reference_marks_are_the_thesis_values(quick):
    by = {f["id"]: f for f in quick[0]["figures"]}
    refs = {f: [r for p in by[f]["panels"] for r in p["references"]] for f in by}
    assert [r["y"] for r in refs["rare-3.1.5"]] == [80.0, 20.0]
    assert [r["y"] for r in refs["table-6.1"]] == [21.0, 5.0, 5.0]
    assert {(r.get("low"), r.get("high")) for r in refs["fig-3.12"]} >= {(60.0, 120.0)}
    assert [r["vline"] for r in refs["fig-5.6"]] == [3_000]
    assert refs["fig-3.11"] == [] and refs["fig-4.5"] == []  # the thesis's text gives no values for these
    for fig_id, ref in THESIS.items():
        assert ref["where"].split(",")[0][0].isdigit(), fig_id


def test_plotted_values_come_from_the_run(quick):
    """Nothing typed in: each bar is the run's row."""
    by = {f["id"]: f for f in quick[0]["figures"]}
    rare = by["rare-3.1.5"]
    terminations = rare["panels"][0]["series"][0]["values"]
    assert terminations == [round(100 * r["terminations"] / r["participants"], 2) for r in rare["data"]]
    voi = by["table-6.1"]
    assert voi["panels"][0]["series"][0]["values"] == [r["justifications"] for r in voi["data"]]
    parsec = by["fig-4.5"]
    assert {p["title"] for p in parsec["panels"]} == {r["task"] for r in parsec["data"]}


@pytest.mark.parametrize("fig_id", FIGURES)
def test_every_caption_names_the_participant_models_inputs(quick, fig_id):
    figure = next(f for f in quick[0]["figures"] if f["id"] == fig_id)
    assert INPUTS[fig_id] in figure["caption"]
    assert "participant model" in figure["caption"]
    assert "participant model" in " ".join(_texts(figure["path"])).replace("\n", " ")  # drawn under the chart


def test_fig_4_5_caption_says_how_it_is_counted(quick):
    figure = next(f for f in quick[0]["figures"] if f["id"] == "fig-4.5")
    assert 'do not count "it"' in figure["caption"] and "cup" in figure["caption"]


def test_fig_4_5_takes_whatever_methods_eval_parsec_returns():
    rows = [{"task": "handoff", "method": m, "quality": q, "mean_questions": 1.0 + i, "sd": 0.5}
            for i, m in enumerate(("tree-nlp", "tree", "nlp", "a-fourth-method")) for q in ("high", "low", "all")]
    spec = fig_4_5({"rows": rows, "trials": 3, "file": "x.tsv", "ties": "plan"})
    assert [s["label"] for s in spec["panels"][0]["series"]] == ["tree-nlp", "tree", "nlp", "a-fourth-method"]
    assert spec["panels"][0]["series"][3]["values"] == [4.0, 4.0, 4.0]


def test_builders_cover_the_six_figures():
    assert tuple(BUILDERS) == FIGURES and set(INPUTS) == set(FIGURES) == set(THESIS)


def test_study_plot_draws_in_the_terminal(capsys):
    assert main(["study", "voi-timing", "--participants", "1", "--workers", "1", "--plot"]) == 0
    out = capsys.readouterr().out
    assert "Table 6.1" in out and "justifications per playthrough" in out and "participant model" in out


def test_bench_plot_with_json_keeps_stdout_one_json_object(capsys):
    assert main(["bench", "mars", "--quick", "--json", "--plot"]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["benchmark"] == "mars"
    assert "Fig. 5.6" in captured.err


def test_plot_is_refused_up_front_where_there_is_no_figure(capsys):
    assert main(["study", "soak", "--sessions", "1", "--plot"]) == 2
    assert "draws no figure" in capsys.readouterr().err


def test_figures_refuses_unknown_ids(capsys, tmp_path):
    assert main(["figures", "--only", "fig-9.9", "--out", str(tmp_path)]) == 2
    assert "unknown figure" in capsys.readouterr().err


def test_fig_3_11_from_the_study_scenarios_names_their_own_model():
    from coachbot.figures.charts import SCENARIO_INPUTS, fig_3_11

    rows = [{"scenario": "navigation", "domain": "red_cells", "dynamics": "deterministic", "style": style,
             "episodes": 1, "reward_before": 37.0, "reward_after": 77.0} for style in ("coach (C3)", "raw (C1)")]
    spec = fig_3_11({"rows": rows})
    assert SCENARIO_INPUTS in spec["caption"] and "evacuee" not in spec["caption"]
    assert [s["values"] for s in spec["panels"][0]["series"]] == [[37.0], [77.0], [77.0]]
