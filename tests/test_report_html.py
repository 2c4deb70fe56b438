"""``eval --html``: distributions per condition, a map behind every grid heatmap, no empty timelines;
and, where Debian's ``chromium`` is installed, the page opened headless with every figure drawn."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from coachbot.cli import main
from coachbot.evaluate.report import svg_report, world_grid
from coachbot.registry import open_scenario
from coachbot.session.runner import SessionRunner
from coachbot.session.turns import UserTurn

NS = "{http://www.w3.org/2000/svg}"


def _play(path: Path, target: str, seed: int, condition: str | None = None, ticks: int = 40) -> None:
    session = open_scenario(target, seed=seed, condition=condition)
    with SessionRunner(session, path) as runner:
        runner.start()
        for _ in range(ticks):
            if runner.finished:
                break
            runner.step(UserTurn.tick())


@pytest.fixture(scope="module")
def logs(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("logs")
    _play(folder / "nav-coach.mcap", "navigation", 1, "coach")
    _play(folder / "nav-silent.mcap", "navigation", 1, "silent")
    _play(folder / "fire.mcap", "fire-rescue", 1, "coach")
    _play(folder / "two-none.mcap", "two-rewards", 1, "none")
    _play(folder / "two-just.mcap", "two-rewards", 2, "justification")
    _play(folder / "table.mcap", "tabletop", 1, None, ticks=12)
    return folder


@pytest.fixture(scope="module")
def report(logs, tmp_path_factory) -> tuple[Path, Path, dict]:
    out = tmp_path_factory.mktemp("report")
    html, svg = out / "report.html", out / "report.svg"
    import contextlib
    import io

    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        assert main(["eval", "logs", str(logs), "--html", str(html), "--svg", str(svg), "--json", "--workers", "1"]) == 0
    return html, svg, json.loads(buffer.getvalue())


@pytest.mark.parametrize("scenario, domain", [("navigation", "red_cells"), ("fire-rescue", "three_floors")])
def test_grid_scenarios_without_passable_get_their_map(scenario, domain):
    from coachbot.registry import SCENARIOS

    text = SCENARIOS[scenario].domain_files()[domain].read_text(encoding="utf-8")
    grid = world_grid(scenario, text)
    assert grid and "wall" in grid.values() and len(set(grid.values())) >= 3


def test_heatmaps_are_per_condition_with_a_legend_and_axes(report):
    _, svg, _ = report
    root = ET.parse(svg).getroot()
    texts = [t.text or "" for t in root.iter(f"{NS}text")]
    titles = [t for t in texts if "where the coach spoke" in t]
    assert any("navigation" in t and "condition coach" in t for t in titles)
    assert any("fire-rescue" in t for t in titles)
    assert texts.count("legend") == len(titles)
    assert any("utterance" in t and "there" in t for t in texts)
    assert "wall" in texts and "fire" in texts  # fire rescue's map behind the squares
    walls = [r for r in root.iter(f"{NS}rect") if r.get("fill") == "#444"]
    assert len(walls) > 50


def test_no_timeline_for_a_session_without_utterances():
    silent = {"scenario": "tabletop", "condition": "none", "seed": 3, "coach_times": [], "coach_cells": []}
    spoke = {"scenario": "tabletop", "condition": "tree-nlp", "seed": 1, "coach_times": [0.5, 1.0], "coach_cells": []}
    svg = svg_report([silent, spoke])
    assert "seed 1 (tree-nlp)" in svg and "0.0 s" not in svg
    assert "tabletop seed 3 (none):" not in svg and "no timeline for 1 session(s)" in svg


def test_html_has_per_condition_distributions(report):
    html, _, result = report
    page = html.read_text(encoding="utf-8")
    assert "Per condition: distributions over sessions" in page
    assert "two-rewards: return" in page and "none (n=1)" in page and "justification (n=1)" in page
    assert page.count("<circle") >= len(result["sessions"])  # every session is a dot somewhere
    assert "Pooled per scenario and condition" in page  # the means are still there


CHECK = """
<script>
window.addEventListener('load', () => {
  const out = [];
  for (const svg of document.querySelectorAll('svg.figure')) {
    const box = svg.getBoundingClientRect();
    let drawn = 0;
    for (const el of svg.querySelectorAll('rect,circle,path,line,polyline,polygon')) {
      const b = el.getBoundingClientRect();
      if (b.width > 0 || b.height > 0) drawn += 1;
    }
    out.push({label: svg.getAttribute('aria-label') || (svg.querySelector('text') || {}).textContent || '',
              width: box.width, height: box.height, drawn: drawn});
  }
  const pre = document.createElement('pre');
  pre.id = 'figure-check';
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});
</script>
"""


def _chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser")


def _drawn(page: Path) -> list[dict]:
    """Open ``page`` in headless Chromium (with :data:`CHECK` added) and return what each figure drew."""
    checked = page.with_name(page.stem + "-checked.html")
    checked.write_text(page.read_text(encoding="utf-8").replace("</body>", CHECK + "</body>"), encoding="utf-8")
    done = subprocess.run([_chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                           "--virtual-time-budget=5000", "--dump-dom", checked.as_uri()],
                          capture_output=True, text=True, timeout=180)
    assert done.returncode == 0, done.stderr[-2000:]
    found = re.search(r'<pre id="figure-check">(.*?)</pre>', done.stdout, re.S)
    assert found, "the check script did not run: " + done.stdout[-500:]
    import html as html_lib

    return json.loads(html_lib.unescape(found.group(1)))


@pytest.mark.skipif(_chromium() is None, reason="Debian's chromium is not installed (apt-get install chromium)")
def test_the_html_report_draws_every_figure_in_chromium(report):
    html, _, _ = report
    figures = _drawn(html)
    assert len(figures) >= 2
    for f in figures:
        assert f["width"] > 0 and f["height"] > 0, f
        assert f["drawn"] > 3, f"a figure drew nothing: {f}"


@pytest.mark.skipif(_chromium() is None, reason="Debian's chromium is not installed (apt-get install chromium)")
def test_the_figures_svgs_draw_in_chromium(tmp_path):
    """``coachbot figures`` SVGs inlined in a page: each one lays out and draws its marks."""
    out = tmp_path / "figs"
    assert main(["figures", "--quick", "--only", "table-6.1,rare-3.1.5", "--out", str(out), "--workers", "1"]) == 0
    svgs = sorted(out.glob("*.svg"))
    body = "".join(re.sub(r"^<\?xml[^>]*>\s*(<!DOCTYPE[^>]*>)?", "", p.read_text(encoding="utf-8"))
                   .replace("<svg ", '<svg class="figure" ', 1) for p in svgs)
    page = tmp_path / "figures.html"
    page.write_text(f"<!DOCTYPE html><html><body>{body}</body></html>", encoding="utf-8")
    figures = _drawn(page)
    assert len(figures) == len(svgs) == 2
    for f in figures:
        assert f["width"] > 100 and f["height"] > 100 and f["drawn"] > 20, f
