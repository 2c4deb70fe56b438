"""Set-up machinery: WordNet provisioning (coachbot.wordnet_setup) and `coachbot doctor`."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from coachbot import doctor, wordnet_setup
from coachbot.wordnet_setup import (
    DEBIAN_DIR,
    LEXNAMES,
    REQUIRED_FILES,
    WordNetSetupError,
    WordNetStatus,
    build_from_debian,
    corpus_problem,
    ensure_wordnet,
    find_wordnet,
    lexnames_from_manpage,
    lexnames_text,
    truthy,
)

REPO = Path(__file__).resolve().parent.parent
IN_CI = truthy(os.environ.get("CI"))
HAVE_DEBIAN = wordnet_setup.debian_problem(DEBIAN_DIR) is None

needs_debian = pytest.mark.skipif(
    not HAVE_DEBIAN and not IN_CI,
    reason=f"Debian WordNet files are not in {DEBIAN_DIR} (apt-get install wordnet-base wordnet-sense-index)",
)


@pytest.fixture
def restore_nltk_path():
    """load_wordnet puts the corpus root on nltk.data.path; undo that after each test."""
    nltk = pytest.importorskip("nltk")
    saved = list(nltk.data.path)
    yield
    nltk.data.path[:] = saved


@pytest.fixture(scope="module")
def built_corpus(tmp_path_factory) -> Path:
    """One corpus built from Debian's files into <tmp>/nltk_data/corpora/wordnet."""
    if not HAVE_DEBIAN:
        if IN_CI:
            pytest.fail(f"CI needs Debian's WordNet in {DEBIAN_DIR}: {wordnet_setup.debian_problem(DEBIAN_DIR)}")
        pytest.skip("Debian WordNet files are not installed")
    target = tmp_path_factory.mktemp("wn") / "nltk_data" / "corpora" / "wordnet"
    assert build_from_debian(DEBIAN_DIR, target) == target
    return target


# ---------------------------------------------------------------------------- lexnames


LEXNAME_LINE = re.compile(r"^(\d\d)\t(adj|adv|noun|verb)\.[A-Za-z]+\t([1-4])$")


def test_lexnames_has_45_well_formed_lines():
    lines = lexnames_text().splitlines()
    assert len(lines) == 45
    category = {"noun": "1", "verb": "2", "adj": "3", "adv": "4"}
    for i, line in enumerate(lines):
        m = LEXNAME_LINE.match(line)
        assert m, f"line {i}: {line!r}"
        assert int(m.group(1)) == i
        assert m.group(3) == category[m.group(2)], line
    assert lines[0] == "00\tadj.all\t3"
    assert lines[44] == "44\tadj.ppl\t3"
    assert lexnames_text().endswith("\n")


def test_lexnames_match_the_man_page():
    from_man = lexnames_from_manpage()
    if from_man is None:
        pytest.skip("lexnames(5WN) man page is not installed")
    assert from_man == list(LEXNAMES)


# ---------------------------------------------------------------------------- building


@needs_debian
def test_build_from_debian_copies_every_file(built_corpus):
    for name in REQUIRED_FILES:
        f = built_corpus / name
        assert f.is_file() and not f.is_symlink(), name
        assert f.stat().st_size > 0, name
    assert (built_corpus / "lexnames").read_text(encoding="utf-8") == lexnames_text()
    assert (built_corpus / "data.noun").stat().st_size == (DEBIAN_DIR / "data.noun").stat().st_size
    assert corpus_problem(built_corpus) is None
    assert not list(built_corpus.parent.glob(".wordnet.building-*")), "staging dir left behind"


@needs_debian
def test_built_corpus_is_found(built_corpus):
    status = find_wordnet([built_corpus.parent.parent])
    assert status.ok
    assert status.source == "nltk_data"
    assert status.path == str(built_corpus)


@needs_debian
def test_built_corpus_loads_in_nltk(built_corpus, restore_nltk_path):
    wn = wordnet_setup.load_wordnet(built_corpus)
    cups = wn.synsets("cup")
    assert cups
    assert wn.synsets("mug")
    sim = wn.wup_similarity(wn.synset("cup.n.01"), wn.synset("mug.n.04"))  # mug.n.04: the vessel
    assert sim is not None and sim > 0.5
    best = max(wn.wup_similarity(c, m) or 0.0 for c in cups for m in wn.synsets("mug"))
    assert best > 0.5
    assert wn.synset("cup.n.01").lexname() == "noun.artifact"
    assert wordnet_setup.verify_corpus(built_corpus) is None


@needs_debian
def test_rebuilding_replaces_the_corpus(built_corpus, tmp_path):
    target = tmp_path / "nltk_data" / "corpora" / "wordnet"
    target.mkdir(parents=True)
    (target / "stale").write_text("old", encoding="utf-8")
    build_from_debian(DEBIAN_DIR, target)
    assert not (target / "stale").exists()
    assert corpus_problem(target) is None


def test_build_from_incomplete_source_fails_cleanly(tmp_path):
    src = tmp_path / "debian"
    src.mkdir()
    (src / "data.noun").write_text("x\n", encoding="utf-8")
    target = tmp_path / "nltk_data" / "corpora" / "wordnet"
    with pytest.raises(WordNetSetupError, match="lacks"):
        build_from_debian(src, target)
    assert not target.exists()


# ---------------------------------------------------------------------------- finding


def _assert_one_line_missing(status: WordNetStatus) -> None:
    assert not status.ok
    assert status.source == "missing"
    assert status.path is None
    assert "\n" not in status.message
    assert "unavailable" in status.message
    assert "apt-get install wordnet-base wordnet-sense-index" in status.message


def test_find_wordnet_in_empty_dir_reports_missing(tmp_path):
    _assert_one_line_missing(find_wordnet([tmp_path]))


def test_find_wordnet_reports_an_incomplete_corpus(tmp_path):
    corpus = tmp_path / "corpora" / "wordnet"
    corpus.mkdir(parents=True)
    (corpus / "lexnames").write_text(lexnames_text(), encoding="utf-8")
    status = find_wordnet([tmp_path])
    _assert_one_line_missing(status)
    assert "incomplete" in status.message and "data.noun" in status.message


def test_find_wordnet_accepts_a_zip(tmp_path):
    corpora = tmp_path / "corpora"
    corpora.mkdir()
    with zipfile.ZipFile(corpora / "wordnet.zip", "w") as zf:
        for name in REQUIRED_FILES:
            zf.writestr(f"wordnet/{name}", "x\n")
    status = find_wordnet([tmp_path])
    assert status.ok and status.path == str(corpora / "wordnet.zip")


def test_find_wordnet_does_not_import_nltk():
    code = (
        "import sys, coachbot.wordnet_setup as w; w.find_wordnet(); "
        "assert 'nltk' not in sys.modules, 'nltk imported'; "
        "import coachbot.doctor; "
        "heavy = {'nltk', 'torch', 'rich', 'pulp'} & set(sys.modules); assert not heavy, heavy"
    )
    env = dict(os.environ, PYTHONPATH=str(REPO))
    subprocess.run([sys.executable, "-c", code], check=True, cwd=REPO, env=env)


# ---------------------------------------------------------------------------- ensuring


@needs_debian
def test_ensure_wordnet_builds_from_debian(tmp_path, restore_nltk_path):
    root = tmp_path / "nltk_data"
    status = ensure_wordnet(allow_apt=False, allow_download=False, search_paths=[tmp_path / "none"], target_root=root)
    assert status.ok, status.message
    assert status.source == "debian"
    assert status.path == str(root / "corpora" / "wordnet")
    assert "\n" not in status.message


def test_ensure_wordnet_with_nothing_available_is_one_clear_line(tmp_path):
    status = ensure_wordnet(
        allow_apt=False,
        allow_download=False,
        search_paths=[tmp_path],
        debian_dir=tmp_path / "no-debian",
        target_root=tmp_path / "nltk_data",
    )
    _assert_one_line_missing(status)


def test_download_fails_fast_and_cleanly_offline(tmp_path):
    pytest.importorskip("nltk")
    # Whatever the network, the result is a one-line reason or None (success), never a raise.
    result = wordnet_setup.nltk_download(tmp_path / "nltk_data", timeout_s=5)
    assert result is None or "\n" not in result


@pytest.mark.parametrize(
    ("ci", "code"),
    [(None, 0), ("", 0), ("false", 0), ("0", 0), ("true", 1), ("1", 1), ("yes", 1)],
)
def test_main_exit_code_for_missing_wordnet(monkeypatch, capsys, ci, code):
    missing = wordnet_setup._missing("test")
    monkeypatch.setattr(wordnet_setup, "ensure_wordnet", lambda **_: missing)
    if ci is None:
        monkeypatch.delenv("CI", raising=False)
    else:
        monkeypatch.setenv("CI", ci)
    assert wordnet_setup.main([]) == code
    out = capsys.readouterr().out
    assert out.count("\n") == 1 and out.strip() == missing.message


def test_main_exit_code_when_found(monkeypatch, capsys):
    found = WordNetStatus(True, "/x/corpora/wordnet", "nltk_data", "WordNet found at /x/corpora/wordnet")
    monkeypatch.setattr(wordnet_setup, "ensure_wordnet", lambda **_: found)
    monkeypatch.setenv("CI", "true")
    assert wordnet_setup.main([]) == 0
    assert capsys.readouterr().out == found.message + "\n"


@pytest.mark.skipif(not IN_CI, reason="only CI insists on WordNet (elsewhere PARSEC degrades to exact matches)")
def test_wordnet_is_present_in_ci():
    status = find_wordnet()
    assert status.ok, status.message


# ---------------------------------------------------------------------------- doctor


def test_doctor_json_is_one_object(capsys):
    code = doctor.command(json_output=True)
    out = capsys.readouterr().out
    report = json.loads(out)  # exactly one JSON document, nothing else on stdout
    assert set(report) == {"ok", "checks"}
    assert isinstance(report["ok"], bool)
    assert code == (0 if report["ok"] else 1)
    names = [c["name"] for c in report["checks"]]
    for expected in ("python", *doctor.PACKAGES, "wordnet", "milp solvers", "terminal size", "colours"):
        assert expected in names
    for check in report["checks"]:
        assert set(check) == {"name", "ok", "detail", "fix"}
        assert isinstance(check["ok"], bool)
        assert isinstance(check["detail"], str) and check["detail"]
        if not check["ok"]:
            assert check["fix"] and "\n" not in check["fix"], check
    assert report["ok"] == all(c["ok"] for c in report["checks"])


def test_doctor_table_runs(capsys):
    code = doctor.command()
    out = capsys.readouterr().out
    assert code in (0, 1)
    assert "wordnet" in out and "torch" in out


def test_doctor_reports_missing_package_with_fix():
    check = doctor.check_package("coachbot-no-such-dist", {})
    assert not check.ok and check.fix


def test_doctor_torch_check_matches_the_pin():
    check = doctor.check_package("torch")
    from importlib import metadata

    try:
        version = metadata.version("torch")
    except metadata.PackageNotFoundError:
        assert not check.ok
        return
    assert check.ok == (version.split("+")[0] == doctor.TORCH_VERSION and doctor._torch_is_cpu(version))
