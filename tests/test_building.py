"""The evacuation building format: loading, validation errors, the generator and the hand-made maps."""

from __future__ import annotations

import re
from collections import deque
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from coachbot.errors import DomainError
from coachbot.sim.domain_text import find_key_line
from coachbot.sim.evacuation.building import (
    Building, Exit, Rewards, default_building_path, exit_side, list_buildings, load_building, parse_building,
)
from coachbot.sim.evacuation.generate import generate_building, write_building

DOMAINS = Path(__file__).resolve().parent.parent / "domains" / "evacuation"
TUTORIAL = (DOMAINS / "tutorial.toml").read_text()
HAND_MADE = ("tutorial", "office", "office_stochastic", "building40")


def line_of(text: str, snippet: str, nth: int = 1) -> int:
    """1-based line of the nth non-comment line of ``text`` containing ``snippet``."""
    hits = [i for i, line in enumerate(text.splitlines(), 1)
            if snippet in line and not (line == "#" or line.startswith("# "))]
    assert len(hits) >= nth, f"{snippet!r} not in text {nth} times"
    return hits[nth - 1]


def bfs(b: Building, source, avoid=frozenset()) -> dict:
    dist = {source: 0}
    queue = deque([source])
    while queue:
        r, c = queue.popleft()
        for nxt in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
            if not b.is_wall(nxt) and nxt not in dist and nxt not in avoid:
                dist[nxt] = dist[(r, c)] + 1
                queue.append(nxt)
    return dist


# ------------------------------------------------------------------------------------------
# The shipped buildings


def test_every_shipped_building_loads():
    found = list_buildings()
    assert set(HAND_MADE) <= set(found)
    for name, path in found.items():
        b = load_building(path)
        assert b.path == str(path)
        assert b.source == path.read_text()
        assert len(b.terrain) == b.height and all(len(row) == b.width for row in b.terrain)
        assert b.rewards == Rewards(100.0, -100.0, -1.0), name
        assert b.terrain[b.start[0]][b.start[1]] == "S"


def test_default_building_is_the_tutorial():
    path = default_building_path()
    assert path == DOMAINS / "tutorial.toml"
    assert path.is_file()
    b = load_building(path)
    assert b.name == "Tutorial house"


def test_domains_root_can_be_overridden(tmp_path, monkeypatch):
    (tmp_path / "evacuation").mkdir()
    (tmp_path / "evacuation" / "mine.toml").write_text(TUTORIAL)
    monkeypatch.setenv("COACHBOT_DOMAINS", str(tmp_path))
    assert default_building_path() == tmp_path / "evacuation" / "tutorial.toml"
    assert list_buildings() == {"mine": tmp_path / "evacuation" / "mine.toml"}


def test_sizes_and_counts():
    t = load_building(DOMAINS / "tutorial.toml")
    assert (t.height, t.width) == (10, 10)
    assert t.dynamics.slip == 0.0 and len(t.exits) == 2 and 1 <= len(t.fires) <= 3 and 3 <= len(t.regions) <= 5
    o = load_building(DOMAINS / "office.toml")
    assert (o.height, o.width) == (25, 25) and len(o.exits) == 3 and len(o.fires) >= 2
    b = load_building(DOMAINS / "building40.toml")
    assert (b.height, b.width) == (40, 40) and len(b.exits) == 5 and len(b.fires) >= 2
    assert sum(r.kind == "room" for r in b.regions) >= 10
    assert sum(r.kind == "hallway" for r in b.regions) >= 4


def test_stochastic_office_is_the_office_with_slip():
    o = load_building(DOMAINS / "office.toml")
    s = load_building(DOMAINS / "office_stochastic.toml")
    assert s.dynamics.slip == 0.15 and o.dynamics.slip == 0.0
    assert s.terrain == o.terrain and s.regions == o.regions and s.exits == o.exits
    assert (s.dynamics.gamma, s.dynamics.max_steps) == (o.dynamics.gamma, o.dynamics.max_steps)
    assert s.coach.threshold == o.coach.threshold


@pytest.mark.parametrize("name", HAND_MADE)
def test_hand_made_buildings_need_a_coach(name):
    """The nearest exit's every shortest path crosses fire, and some exit is reachable without fire."""
    b = load_building(DOMAINS / f"{name}.toml")
    plain = bfs(b, b.start)
    safe = bfs(b, b.start, avoid=frozenset(b.fires))
    nearest = min(b.exits, key=lambda e: plain[e.cell])
    assert safe.get(nearest.cell, 10**9) > plain[nearest.cell], f"{nearest.id} is not blocked by fire"
    assert any(e.cell in safe for e in b.exits), "no exit can be reached without crossing fire"


@pytest.mark.parametrize("name", HAND_MADE)
def test_hand_made_regions_are_named_naturally(name):
    b = load_building(DOMAINS / f"{name}.toml")
    assert len(b.regions) >= 3
    ids = [r.id for r in b.regions]
    phrases = [r.phrase for r in b.regions]
    assert len(set(ids)) == len(ids) and len(set(phrases)) == len(phrases)
    assert all(p.startswith("the ") for p in phrases)
    assert {r.kind for r in b.regions} <= {"room", "hallway", "area"}
    assert any(r.kind == "room" for r in b.regions) and any(r.kind == "hallway" for r in b.regions)
    for region in b.regions:
        assert region.cells == tuple(sorted(region.cells))
        assert all(not b.is_wall(c) for c in region.cells)
    assert len({e.id for e in b.exits}) == len(b.exits)


def test_tutorial_details():
    b = load_building(DOMAINS / "tutorial.toml")
    assert b.start == (3, 2)
    assert b.exits == (Exit("front", "the front door", (0, 3)), Exit("back", "the back door", (9, 8)))
    assert b.fires == ((1, 3), (2, 8))
    assert b.region_of((1, 3)).phrase == "the entryway"
    assert b.region_of((3, 2)) == b.region_by_id("living_room")
    assert b.region_of((5, 2)) is None  # a doorway
    assert b.exit_at((0, 3)).id == "front" and b.exit_at((3, 2)) is None
    assert b.is_wall((0, 0)) and not b.is_wall((3, 2)) and b.is_wall((-1, 3)) and b.is_wall((3, 10))
    cells = b.passable_cells()
    assert cells == sorted(cells) and len(cells) == sum(ch != "#" for row in b.terrain for ch in row)
    assert (0, 3) in cells and (0, 0) not in cells
    assert b.coach.threshold == -50.0 and b.dynamics.gamma == 0.95 and b.dynamics.max_steps == 100
    hash(b)  # frozen and hashable
    with pytest.raises(AttributeError):
        b.start = (1, 1)  # type: ignore[misc]


def test_unnamed_exits_are_named_by_side():
    o = load_building(DOMAINS / "office.toml")
    west = o.exit_at((11, 0))
    assert (west.id, west.phrase) == ("west", "the west exit")
    b = load_building(DOMAINS / "building40.toml")
    assert b.exit_at((20, 39)).id == "east"
    text = TUTORIAL.split("[exits.front]")[0]  # drop the names
    t = parse_building(text)
    # (0, 3) is on the north wall, in its west third.
    assert [(e.id, e.phrase) for e in t.exits] == [("north-west", "the north-west exit"),
                                                   ("south-east", "the south-east exit")]
    # Two exits on the same side are numbered.
    t2 = parse_building(text.replace("########E#", "#######EE#"))
    assert [(e.id, e.phrase) for e in t2.exits] == [
        ("north-west", "the north-west exit"), ("south-east-1", "the first south-east exit"),
        ("south-east-2", "the second south-east exit")]
    # An automatic id never takes a name already in use.
    t3 = parse_building(text.replace("########E#", "#######EE#") + '\n[exits.south-east]\nat = [9, 8]\n'
                        'phrase = "the back door"\n')
    assert [e.id for e in t3.exits] == ["north-west", "south-east-1", "south-east"]
    assert exit_side((0, 0), 10, 10) == "north-west"
    assert exit_side((5, 5), 10, 10) == "central"
    assert exit_side((9, 1), 10, 10) == "south-west"


def test_overlapping_area_regions_via_rects():
    o = load_building(DOMAINS / "office.toml")
    lobby_cell = o.region_by_id("lobby").cells[0]
    assert o.region_of(lobby_cell).id == "lobby"
    assert [r.id for r in o.regions_of(lobby_cell)] == ["lobby", "north_wing"]
    assert o.region_by_id("north_wing").kind == "area"


def test_find_key_line():
    assert find_key_line(TUTORIAL, "dynamics.gamma") == line_of(TUTORIAL, "gamma = 0.95")
    assert find_key_line(TUTORIAL, "regions.k.phrase") == line_of(TUTORIAL, 'phrase = "the kitchen"')
    assert find_key_line(TUTORIAL, "map.regions") == line_of(TUTORIAL, 'regions = """')
    assert find_key_line(TUTORIAL, "exits.back.at") == line_of(TUTORIAL, "at = [9, 8]")
    assert find_key_line(TUTORIAL, "rewards.nope") == line_of(TUTORIAL, "[rewards]")
    assert find_key_line(TUTORIAL, "nothing.here") is None


# ------------------------------------------------------------------------------------------
# Validation: each broken variant of the tutorial names the file, the line and the key


def _drop_section(text: str, header: str) -> str:
    start = text.index("\n" + header) + 1
    end = text.find("\n[", start + 1)
    return text[:start] + (text[end + 1:] if end >= 0 else "")


def _sub(old: str, new: str, nth: int = 1):
    """Replace the nth occurrence of ``old`` after the comment header."""
    def apply(text: str) -> str:
        pos = text.index("\n[scenario]")
        for _ in range(nth):
            pos = text.index(old, pos + 1)
        return text[:pos] + new + text[pos + len(old):]
    return apply


# (id, transform, key, line: snippet in the broken text (or int nth-occurrence pair) or None, message bits)
BROKEN = [
    ("toml-syntax", _sub("gamma = 0.95", "gamma = = 0.95"), None, "gamma = = 0.95", ["invalid TOML"]),
    ("toml-unterminated", _sub('name = "Tutorial house"', 'name = "Tutorial house'), None,
     'name = "Tutorial house', ["invalid TOML"]),
    ("missing-section", lambda t: _drop_section(t, "[coach]"), "coach", None, ["missing section [coach]"]),
    ("unknown-section", lambda t: t + "\n[extras]\nfoo = 1\n", "extras", "[extras]", ["unknown section 'extras'"]),
    ("unknown-key", _sub("gamma = 0.95", "gama = 0.95"), "dynamics.gama", "gama = 0.95",
     ["unknown key 'gama'", "did you mean 'gamma'"]),
    ("unknown-key-region", _sub('kind = "room"', 'knd = "room"'), "regions.l.knd", 'knd = "room"', ["'knd'"]),
    ("missing-key", _sub("step = -1.0\n", ""), "rewards.step", "[rewards]", ["missing key 'step'"]),
    ("missing-threshold", _sub("threshold = -50.0\n", ""), "coach.threshold", "[coach]", ["'threshold'"]),
    ("wrong-type-int", _sub("max_steps = 100", 'max_steps = "100"'), "dynamics.max_steps", 'max_steps = "100"',
     ["must be an integer", "'100'"]),
    ("float-for-int", _sub("max_steps = 100", "max_steps = 100.5"), "dynamics.max_steps", "max_steps = 100.5",
     ["must be an integer", "100.5"]),
    ("wrong-type-number", _sub("exit = 100.0", 'exit = "lots"'), "rewards.exit", 'exit = "lots"',
     ["must be a number", "'lots'"]),
    ("bool-number", _sub("slip = 0.0", "slip = true"), "dynamics.slip", "slip = true", ["must be a number"]),
    ("nan-number", _sub("fire = -100.0", "fire = nan"), "rewards.fire", "fire = nan", ["finite"]),
    ("slip-one", _sub("slip = 0.0", "slip = 1.0"), "dynamics.slip", "slip = 1.0", ["[0, 1)", "1.0"]),
    ("slip-negative", _sub("slip = 0.0", "slip = -0.1"), "dynamics.slip", "slip = -0.1", ["-0.1"]),
    ("gamma-zero", _sub("gamma = 0.95", "gamma = 0"), "dynamics.gamma", "gamma = 0", ["(0, 1]", "0"]),
    ("gamma-big", _sub("gamma = 0.95", "gamma = 1.5"), "dynamics.gamma", "gamma = 1.5", ["1.5"]),
    ("max-steps-zero", _sub("max_steps = 100", "max_steps = 0"), "dynamics.max_steps", "max_steps = 0",
     ["at least 1"]),
    ("episodes-negative", _sub("exploration_episodes = 3", "exploration_episodes = -3"),
     "coach.exploration_episodes", "exploration_episodes = -3", ["at least 0"]),
    ("scenario-id", _sub('id = "evacuation"', 'id = "maze"'), "scenario.id", 'id = "maze"', ["'maze'", "'evacuation'"]),
    ("empty-name", _sub('name = "Tutorial house"', 'name = ""'), "scenario.name", 'name = ""', ["empty"]),
    ("section-not-table", lambda t: "rewards = 5\n" + _drop_section(t, "[rewards]"), "rewards", "rewards = 5",
     ["must be a table"]),
    ("terrain-not-string", lambda t: re.sub(r'terrain = """.*?"""', "terrain = 5", t, flags=re.S), "map.terrain",
     "terrain = 5",
     ["must be a string"]),
    ("ragged-row", _sub("#....#...#\n##.####", "#....#....#\n##.####"), "map.terrain", "#....#....#",
     ["row 4", "11 characters", "same length"]),
    ("unknown-char", _sub("#........#", "#...x....#"), "map.terrain", "#...x....#",
     ["'x'", "row 6, column 4", "file column 5"]),
    ("two-starts", _sub("#.S......#", "#.S....S.#"), "map.terrain", "#.S....S.#", ["exactly one start", "2"]),
    ("no-start", _sub("#.S......#", "#........#"), "map.terrain", 'terrain = """', ["exactly one start", "found 0"]),
    ("no-exit", lambda t: _drop_section(_drop_section(
        t.replace("###E######", "##########").replace("########E#", "##########"), "[exits.front]"),
        "[exits.back]"), "map.terrain", 'terrain = """', ["no exit"]),
    ("open-border", _sub("#.S......#", "..S......#"), "map.terrain", "..S......#", ["border", "[3, 0]", "'.'"]),
    ("fire-on-border", _sub("#..F.#...#", "F..F.#...#"), "map.terrain", "F..F.#...#", ["border", "'F'"]),
    ("overlay-rows", _sub(".hhhhhhhh.\n", "", 2), "map.regions", None, ["9 rows", "10"]),
    ("overlay-width", _sub(".llll.kkk.", ".llll.kkk..", 1), "map.regions", ".llll.kkk..", ["row 2", "same shape"]),
    ("overlay-letter-no-region", _sub(".hhhhhhhh.", ".hhhhqhhh."), "map.regions", ".hhhhqhhh.",
     ["'q'", "[regions.q]"]),
    ("overlay-bad-char", _sub(".hhhhhhhh.", ".hhhh*hhh."), "map.regions", ".hhhh*hhh.", ["'*'"]),
    ("overlay-on-wall", _sub("......bbb.", "b.....bbb."), "map.regions", "b.....bbb.", ["marks a wall"]),
    ("region-no-cells", lambda t: t + '\n[regions.z]\nid = "attic"\nphrase = "the attic"\nkind = "room"\n',
     "regions.z", "[regions.z]", ["'attic'", "no cells"]),
    ("region-key-long", lambda t: t + '\n[regions.zz]\nid = "attic"\nphrase = "the attic"\nkind = "room"\n',
     "regions.zz", "[regions.zz]", ["single letter"]),
    ("region-duplicate-id", _sub('id = "back_porch"', 'id = "kitchen"'), "regions.b.id", ('id = "kitchen"', 2),
     ["'kitchen'", "unique"]),
    ("region-bad-kind", _sub('kind = "hallway"', 'kind = "closet"'), "regions.h.kind", 'kind = "closet"',
     ["'closet'", "room, hallway, area"]),
    ("region-missing-phrase", _sub('phrase = "the kitchen"\n', ""), "regions.k.phrase", "[regions.k]",
     ["missing key 'phrase'"]),
    ("region-bad-rects", _sub('kind = "area"', 'kind = "area"\nrects = [[0, 0, 20, 1]]'), "regions.e.rects",
     "rects = [[0, 0, 20, 1]]", ["[0, 0, 20, 1]"]),
    ("region-id-is-exit-id", _sub('id = "back_porch"', 'id = "front"'), "regions.b.id", 'id = "front"',
     ["exit id"]),
    ("exit-not-on-E", _sub("at = [0, 3]", "at = [1, 1]"), "exits.front.at", "at = [1, 1]", ["[1, 1]", "'E'", "'.'"]),
    ("exit-off-map", _sub("at = [0, 3]", "at = [0, 30]"), "exits.front.at", "at = [0, 30]", ["off the map"]),
    ("exit-at-shape", _sub("at = [0, 3]", "at = [0]"), "exits.front.at", "at = [0]", ["[row, col]"]),
    ("exit-twice", _sub("at = [9, 8]", "at = [0, 3]"), "exits.back.at", ("at = [0, 3]", 2), ["already exit 'front'"]),
    ("exit-missing-phrase", _sub('phrase = "the back door"\n', ""), "exits.back.phrase", "[exits.back]",
     ["missing key 'phrase'"]),
    ("exit-unreachable", lambda t: _sub("......bbb.", "......bb..")(_sub("######...#", "######..##")(t)),
     "exits.back.at", "at = [9, 8]",
     ["'back'", "cannot be reached", "[3, 2]"]),
    ("unnamed-exit-unreachable", lambda t: _drop_section(
        _sub("......bbb.", "......bb..")(_sub("######...#", "######..##")(t)), "[exits.back]"),
     "map.terrain", "########E#", ["'south-east'", "cannot be reached"]),
]


@pytest.mark.parametrize("case", BROKEN, ids=[c[0] for c in BROKEN])
def test_broken_variants_are_reported_precisely(case):
    _, transform, key, line_snippet, bits = case
    text = transform(TUTORIAL)
    assert text != TUTORIAL
    with pytest.raises(DomainError) as info:
        parse_building(text, "domains/evacuation/broken.toml")
    err = info.value
    message = str(err)
    assert err.path == "domains/evacuation/broken.toml"
    assert message.startswith("domains/evacuation/broken.toml")
    assert err.key == key
    if key:
        assert f"[{key}]" in message
    if line_snippet is not None:
        snippet, nth = line_snippet if isinstance(line_snippet, tuple) else (line_snippet, 1)
        expected = line_of(text, snippet, nth)
        assert err.line == expected, message
        assert f"broken.toml:{expected}" in message
    for bit in bits:
        assert bit in message, f"{bit!r} not in {message!r}"


def test_syntax_error_line_is_exact():
    text = TUTORIAL.replace("gamma = 0.95", "gamma = = 0.95")
    with pytest.raises(DomainError) as info:
        parse_building(text, "x.toml")
    assert info.value.line == text.splitlines().index("gamma = = 0.95") + 1


def test_row_lines_follow_the_string_start():
    # Rows that start on the same line as the opening quotes are still located.
    text = TUTORIAL.replace('terrain = """\n###E######', 'terrain = """###E######').replace(
        "#.S......#", "#.S..?...#")
    with pytest.raises(DomainError) as info:
        parse_building(text, "x.toml")
    assert info.value.line == line_of(text, "#.S..?...#")
    assert "'?'" in str(info.value)


def test_load_errors_name_the_file(tmp_path):
    missing = tmp_path / "nope.toml"
    with pytest.raises(DomainError, match="nope.toml"):
        load_building(missing)
    bad = tmp_path / "bad.toml"
    bad.write_bytes(b"\xff\xfe not utf8")
    with pytest.raises(DomainError, match="bad.toml.*UTF-8"):
        load_building(bad)
    with pytest.raises(DomainError, match="directory"):
        load_building(tmp_path)
    broken = tmp_path / "broken.toml"
    broken.write_text(TUTORIAL.replace("slip = 0.0", "slip = 2.0"))
    with pytest.raises(DomainError) as info:
        load_building(broken)
    assert str(broken) in str(info.value) and info.value.key == "dynamics.slip"


def test_description_is_optional():
    text = re.sub(r'^description = .*\n', "", TUTORIAL, count=1, flags=re.M)
    assert "\ndescription" not in text
    assert parse_building(text).description == ""


# ------------------------------------------------------------------------------------------
# Generator


SEEDS = range(20)


@pytest.mark.parametrize("seed", SEEDS)
def test_generated_buildings_parse_and_are_sound(seed):
    text = generate_building(np.random.default_rng(seed))
    assert text == generate_building(np.random.default_rng(seed)), "not deterministic"
    b = parse_building(text, "<generated>")
    assert (b.height, b.width) == (40, 40)
    assert len(b.exits) == 5
    assert len(b.fires) == 6
    assert sum(r.kind == "room" for r in b.regions) == 10
    assert sum(r.kind == "hallway" for r in b.regions) >= 3
    reach = bfs(b, b.start)
    assert all(e.cell in reach for e in b.exits)
    assert all(e.cell[0] in (0, 39) or e.cell[1] in (0, 39) for e in b.exits)
    safe = bfs(b, b.start, avoid=frozenset(b.fires))
    assert any(e.cell in safe for e in b.exits)
    for f in b.fires:
        assert max(abs(f[0] - b.start[0]), abs(f[1] - b.start[1])) > 1
    phrases = [r.phrase for r in b.regions]
    assert len(set(phrases)) == len(phrases)
    assert len({r.id for r in b.regions}) == len(b.regions)
    for r in b.regions:
        if r.kind == "room":
            assert re.fullmatch(r"room \d+", r.phrase)
        else:
            assert r.phrase.startswith("the ") and r.phrase.count("hallway") == 1


def test_generated_first_fire_blocks_the_nearest_exit():
    blocked = 0
    for seed in SEEDS:
        b = parse_building(generate_building(np.random.default_rng(seed)))
        plain = bfs(b, b.start)
        safe = bfs(b, b.start, avoid=frozenset(b.fires))
        nearest = min(b.exits, key=lambda e: plain[e.cell])
        blocked += safe.get(nearest.cell, 10**9) > plain[nearest.cell]
    assert blocked >= 18


def test_generator_seeds_differ_and_params_are_honoured():
    texts = {generate_building(np.random.default_rng(s)) for s in range(5)}
    assert len(texts) == 5
    b = parse_building(generate_building(np.random.default_rng(3), height=25, width=30, rooms=4, hallways=15,
                                         exits=3, fires=2, name="Small", slip=0.15))
    assert (b.height, b.width, len(b.exits), len(b.fires), b.name, b.dynamics.slip) == (25, 30, 3, 2, "Small", 0.15)
    assert sum(r.kind == "room" for r in b.regions) == 4
    for seed in range(10):
        small = parse_building(generate_building(np.random.default_rng(seed), height=10, width=10, rooms=1,
                                                 hallways=5, exits=2, fires=1))
        assert len(small.exits) == 2
    with pytest.raises(ValueError):
        generate_building(np.random.default_rng(0), height=5, width=40)
    with pytest.raises(ValueError):
        generate_building(np.random.default_rng(0), exits=0)


def test_generator_scales():
    text = generate_building(np.random.default_rng(5), height=80, width=80, rooms=30, hallways=160, exits=8,
                             fires=12)
    b = parse_building(text)
    assert (b.height, b.width, len(b.exits)) == (80, 80, 8)
    assert len(b.regions) <= 62
    reach = bfs(b, b.start)
    assert all(e.cell in reach for e in b.exits)


def test_write_building_round_trips(tmp_path):
    text = generate_building(np.random.default_rng(2), name="Saved")
    path = write_building(text, tmp_path / "sub" / "saved.toml")
    assert path.read_text() == text
    b = load_building(path)
    assert b.name == "Saved" and b.source == text and b.path == str(path)
    with pytest.raises(DomainError):
        write_building(text.replace('id = "evacuation"', 'id = "x"'), tmp_path / "bad.toml")
    assert not (tmp_path / "bad.toml").exists()


# ------------------------------------------------------------------------------------------
# Property: parse_building only ever raises DomainError


def _check_only_domain_errors(text: str) -> None:
    try:
        b = parse_building(text, "fuzz.toml")
    except DomainError as exc:
        assert str(exc).startswith("fuzz.toml")
    else:
        assert isinstance(b, Building)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.text())
def test_arbitrary_text_raises_only_domain_errors(text):
    _check_only_domain_errors(text)


_LINES = TUTORIAL.splitlines(keepends=True)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(st.integers(0, len(TUTORIAL)), st.integers(0, 6),
                          st.text(alphabet='#.EFS"[]=,\n 0123456789abkqz-', max_size=8)), max_size=4),
       st.sets(st.integers(0, len(_LINES) - 1), max_size=3))
def test_mutated_tutorial_raises_only_domain_errors(edits, dropped):
    text = "".join(line for i, line in enumerate(_LINES) if i not in dropped)
    for pos, cut, insert in edits:
        pos = min(pos, len(text))
        text = text[:pos] + insert + text[pos + cut:]
    _check_only_domain_errors(text)
