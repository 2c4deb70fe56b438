"""Every study output and capability doc says which results are inputs of the participant model.

The pattern is RARE's (tests/test_rare_cli.py): the study's notes state its compliance model and
that the direction of the result comes from it. Here every study is run at its smallest size and
its notes must hold an "Inputs of the participant model" line; the docs must hold the section, and
the specific disclosures must be where a reader looks for them.
"""

from __future__ import annotations

import importlib
from pathlib import Path

import pytest

from coachbot.studies import STUDIES
from coachbot.scenarios.study_args import StudyArgs

ROOT = Path(__file__).resolve().parents[1]
PREFIX = "Inputs of the participant model"

#: The smallest run of each study (participants, sessions).
SMALL = {"voi-timing": (1, None), "justification": (1, None), "rare": (1, None), "soak": (None, 3),
         "map-reader": (1, None), "hmars": (1, 1), "spear-scenarios": (1, None)}


def _run(name: str) -> dict:
    participants, sessions = SMALL[name]
    module, _, func = STUDIES[name][0].partition(":")
    args = StudyArgs(participants=participants, sessions=sessions, workers=1, seed=0)
    return getattr(importlib.import_module(module), func)(args)


def test_every_study_has_a_small_run():
    assert set(SMALL) == set(STUDIES)


@pytest.mark.parametrize("name", sorted(STUDIES))
def test_every_study_output_names_the_participant_models_inputs(name):
    notes = _run(name)["notes"]
    assert any(n.startswith(PREFIX) for n in notes), f"study {name}: no '{PREFIX}' note in {notes}"


def test_justification_study_says_its_model_is_tuned_to_table_6_3():
    notes = " ".join(_run("justification")["notes"])
    assert "Table 6.3" in notes and "chosen so that the order of the conditions" in notes
    assert "input of this study, not a finding" in notes


DOCS = ("rare.md", "search.md", "spear.md", "spear_scenarios.md", "tabletop.md", "evaluate.md", "figures.md")


@pytest.mark.parametrize("doc", DOCS)
def test_every_capability_doc_has_the_section(doc):
    text = (ROOT / "docs" / doc).read_text(encoding="utf-8")
    head, _, body = text.partition(f"## {PREFIX}")
    assert body.strip(), f"docs/{doc}: no '## {PREFIX}' section"
    assert len(body.split("\n## ")[0].split()) > 20, f"docs/{doc}: the section says almost nothing"


def test_search_doc_says_the_participants_are_tuned_to_table_6_3():
    text = (ROOT / "docs" / "search.md").read_text(encoding="utf-8")
    assert "participants_search.toml" in text and "Table 6.3" in text and "not a finding" in text


def test_rare_doc_says_the_decision_is_a_one_step_rule_and_names_line_24():
    text = (ROOT / "docs" / "rare.md").read_text(encoding="utf-8")
    assert "one-step rule" in text and "No POMDP is" in text
    assert "RARE-POMDP's decision" not in text
    assert "line 24" in text and "inverted" in text


def test_intervention_code_documents_the_line_24_correction():
    import coachbot.mind.intervention as intervention

    source = Path(intervention.__file__).read_text(encoding="utf-8")
    assert "Algorithm 1, line 24" in source and "r_pi <- r_c" in source
    assert "one-step" in (intervention.__doc__ or "") and "No POMDP is solved" in (intervention.__doc__ or "")


def test_tabletop_doc_says_it_is_not_a_cup_word_and_the_domains_agree():
    import tomllib

    text = " ".join((ROOT / "docs" / "tabletop.md").read_text(encoding="utf-8").split())
    assert 'do not count "it" as a word for the cup' in text and "with and without it" in text
    for name in ("handoff", "pouring", "cleaning", "handoff_limited"):
        cup = tomllib.loads((ROOT / "domains" / "tabletop" / f"{name}.toml").read_text(encoding="utf-8"))
        assert "it" not in cup["vocabulary"]["values"]["cup"]["exact"], name
