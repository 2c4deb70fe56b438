"""Fire rescue's floors said from where the rescuer is, and what-if routes that stop on the way.

"Why not go upstairs?", "the floor below", "the stairs up", "the north stairs down" resolve against
the floor of the rescuer's cell (on a flight of stairs: the two floors it joins) to a floor or
flight predicate; where there is none that way the coach says so. A route heading straight for a
place that ends first (at the victims on the way) says where it ended and how far short it stopped.
"""

from dataclasses import replace

import pytest

from coachbot.paths import domains_dir
from coachbot.scenarios.reward_tasks.fire_rescue import FireRescueSession
from coachbot.session.turns import UserTurn
from coachbot.sim.fire_rescue import (
    flight_from,
    floors_around,
    load_fire_rescue,
    parse_fire_rescue,
    stairwell_flights,
    walking_distance,
)

# Three floors of 3x3 (columns 1-3, 5-7, 9-11). The north stairs join every floor (row 1); the
# south stairs only the first and second (row 3). The rescuer starts on the top floor, next to the
# victims' kitchen.
TOWER = '''
[scenario]
id = "fire-rescue"
name = "Tower"

[map]
terrain = """
#############
#...=...=...#
#...#...#...#
#...=...#..S#
#############
"""
rooms = """
.............
....n...n....
.........kkk.
....s........
.............
"""

[floors]
names = ["the first floor", "the second floor", "the third floor"]

[rooms.k]
id = "kitchen"
phrase = "the kitchen"

[rooms.n]
id = "north_stairs"
phrase = "the north stairs"
kind = "stairs"

[rooms.s]
id = "south_stairs"
phrase = "the south stairs"
kind = "stairs"

[people]
victims = ["kitchen@3"]

[rewards]

[coach]
threshold = -25.0
'''


@pytest.fixture(scope="module")
def tower():
    return parse_fire_rescue(TOWER, "<tower>")


@pytest.fixture(scope="module")
def three_floors():
    return load_fire_rescue(domains_dir() / "fire-rescue" / "three_floors.toml")


def _session(domain):
    s = FireRescueSession(domain, seed=0)
    s.start()
    return s


def _ask(s, text):
    """The question event (None if none) and the coach's one reply to ``text``."""
    events = s.step(UserTurn.say(text))
    q = next((e.data for e in events if e.kind == "question"), None)
    said = [e.data for e in events if e.kind == "coach_utterance"]
    assert len(said) == 1
    return q, said[0]


# ---------------------------------------------------------------------- the pure resolution
def test_floors_around_a_cell_on_a_floor_and_on_a_flight(tower, three_floors):
    assert floors_around(tower, (1, 1)) == (None, 2)  # the first floor: nothing below
    assert floors_around(tower, (2, 6)) == (1, 3)
    assert floors_around(tower, (3, 11)) == (2, None)  # the top floor: nothing above
    assert floors_around(tower, (1, 4)) == (1, 2)  # on the north flight between the first and second
    assert floors_around(tower, (1, 8)) == (2, 3)
    # three_floors: the south stairs up to the second floor are columns 10-13 of row 6.
    assert floors_around(three_floors, three_floors.start) == (None, 2)
    assert floors_around(three_floors, (6, 12)) == (1, 2)
    assert floors_around(three_floors, (0, 0)) == (None, None)  # a wall is on no floor


def test_stairs_no_room_marks_still_join_the_floors_they_touch():
    unmarked = TOWER.replace("....s........", ".............").replace(
        '[rooms.s]\nid = "south_stairs"\nphrase = "the south stairs"\nkind = "stairs"\n', "")
    d = parse_fire_rescue(unmarked, "<unmarked>")
    assert (3, 4) not in d.floor_of and floors_around(d, (3, 4)) == (1, 2)


def test_flights_up_and_down_are_keyed_by_the_upper_floor(tower):
    # From the second floor, up is the flight to the third, down the flight from the first (keyed 2).
    assert flight_from(tower, (2, 6), "up") == 3 and flight_from(tower, (2, 6), "down") == 2
    assert flight_from(tower, (1, 1), "down") is None and flight_from(tower, (3, 11), "up") is None
    assert flight_from(tower, (1, 8), "up") == flight_from(tower, (1, 8), "down") == 3  # on it: this flight
    assert sorted(stairwell_flights(tower)["north_stairs"]) == [2, 3]
    assert sorted(stairwell_flights(tower, "south_stairs")) == ["south_stairs"]
    assert sorted(stairwell_flights(tower)["south_stairs"]) == [2]  # the south stairs stop at the second floor
    with pytest.raises(ValueError, match="'up' or 'down'"):
        flight_from(tower, (2, 6), "sideways")


def test_walking_distance_counts_steps_through_stairs(tower):
    assert walking_distance(tower, (3, 11), [(3, 11)]) == 0
    assert walking_distance(tower, (1, 1), [(2, 9)]) == 9  # 3 east, the north stairs, 3 east, ... 1 south
    assert walking_distance(tower, (1, 1), [(0, 0)]) is None  # a wall


# ---------------------------------------------------------------------- the session's targets
def test_relative_places_resolve_to_floor_and_flight_predicates(three_floors):
    s = _session(three_floors)  # on the first floor
    up = s.target({"region": "floor@up"})
    assert (up.id, up.place) == ("floor:2", "the second floor")
    assert s.target({"region": "floor@down"}) is None
    stairs = s.target({"region": "stairs@up"})
    assert stairs.id == "flight:north_stairs@2+flight:south_stairs@2"
    assert stairs.place == "the stairs up to the second floor"
    flights = s.predicates
    both = {int(x) for p in ("flight:north_stairs@2", "flight:south_stairs@2")
            for x in flights.states_of(flights.index(p))}
    assert set(stairs.states) == both
    every = s.target({"region": "stairs"})
    assert every.place == "the stairs" and set(every.states) == {
        int(x) for p in ("rooms:north_stairs", "rooms:south_stairs") for x in flights.states_of(flights.index(p))}
    north = s.target({"region": "flight:north_stairs@up"})
    assert (north.id, north.place) == ("flight:north_stairs@2", "the north stairs up to the second floor")


def test_from_the_top_floor_down_is_the_flight_below_and_a_missing_flight_is_none(tower):
    s = _session(tower)  # the top floor
    assert s.target({"region": "floor@up"}) is None
    assert s.target({"region": "floor@down"}).id == "floor:2"
    down = s.target({"region": "stairs@down"})  # only the north stairs reach the third floor
    assert (down.id, down.place) == ("flight:north_stairs@3", "the stairs down to the second floor")
    assert s.target({"region": "flight:north_stairs@down"}).place == "the north stairs down to the second floor"
    assert s.target({"region": "flight:south_stairs@down"}) is None


# ---------------------------------------------------------------------- the answers
@pytest.mark.parametrize("text, slot", [
    ("why not go upstairs?", "alternative"),
    ("what about the floor above?", "alternative"),
    ("what if you went up a floor?", "region"),
])
def test_upstairs_from_the_first_floor_is_the_second_floor(three_floors, text, slot):
    q, said = _ask(_session(three_floors), text)
    assert q["slots"][slot] == "floor@up" and q["numbers"]["target"] == ["region", "floor:2"]
    assert "Heading straight for the second floor takes 21 steps and scores 79" in said["text"]


def test_why_didnt_you_take_the_stairs_up_rolls_out_the_flights_up(three_floors):
    q, said = _ask(_session(three_floors), "why didn't you take the stairs up?")
    assert q["intent"] == "why_didnt_you" and q["slots"] == {"region": "stairs@up"}
    assert q["numbers"]["target"][1] == "flight:north_stairs@2+flight:south_stairs@2"
    assert "the stairs up to the second floor" in said["text"]


def test_downstairs_from_the_first_floor_says_there_is_none(three_floors):
    q, said = _ask(_session(three_floors), "what if I went downstairs?")
    assert said["template"].startswith("no_floor_down") and said["intent"] == "what_if"
    assert "first floor" in said["text"] and "Which do you mean" not in said["text"]
    assert q["numbers"] == {"relative": "down", "floor": 1, "below": None, "above": 2, "floors": 3}


def test_upstairs_from_the_top_floor_and_a_stairwell_that_stops_short(tower):
    s = _session(tower)
    q, said = _ask(s, "why not go upstairs?")
    assert said["template"].startswith("no_floor_up") and "third floor" in said["text"]
    assert q["numbers"]["above"] is None and q["numbers"]["floor"] == 3
    q, said = _ask(s, "why didn't you take the south stairs down?")
    assert said["template"].startswith("no_flight_down")
    assert said["text"].startswith("The south stairs ") and "down to the second floor from here" in said["text"]
    q, said = _ask(s, "what if I went downstairs?")
    assert q["numbers"]["target"] == ["region", "floor:2"] and "Heading straight for the second floor" in said["text"]


def test_on_the_stairs_up_and_down_are_the_floors_the_flight_joins(three_floors):
    s = _session(three_floors)
    for _ in range(12):
        s.step(UserTurn.tick())
    assert s.world.cell(s.agent.state) == (6, 12)  # on the south stairs up to the second floor
    assert s.target({"region": "floor@up"}).id == "floor:2"
    assert s.target({"region": "stairs@down"}).place == "the stairs down to the first floor"
    q, said = _ask(s, "what if I went downstairs?")
    assert q["numbers"]["target"] == ["region", "floor:1"]
    assert "Heading straight for the first floor takes 15 steps and scores 85" in said["text"]


def test_a_route_that_stops_at_the_victims_on_the_way_says_it_never_got_there(three_floors):
    q, said = _ask(_session(three_floors), "what if I go to the kitchen on the third floor?")
    n = q["numbers"]
    assert n["target"] == ["region", "room:kitchen@3"] and n["alternative"]["reached"] == 0.0
    # Along row 2 the straight route enters the victims' kitchen at (2, 17), 13 steps from (2, 30).
    assert n["fell_short"] == {"reached": 0.0, "end": [2, 17], "end_place": "the kitchen on the second floor",
                               "steps_short": 13}
    assert ("It never gets to the kitchen on the third floor: the route ends in the kitchen on the second floor, "
            "13 steps short of it.") in said["text"]


def test_sampled_routes_say_how_many_tries_never_got_there(three_floors):
    slippery = replace(three_floors, dynamics=replace(three_floors.dynamics, slip=0.15))
    q, said = _ask(_session(slippery), "what if I go to the kitchen on the third floor?")
    short = q["numbers"]["fell_short"]
    assert q["numbers"]["alternative"]["samples"] == 20 and short["reached"] == 0.9 and short["missed"] == 2
    assert "In 2 of the 20 tries it never gets to the kitchen on the third floor" in said["text"]


def test_a_route_that_gets_there_says_nothing_of_falling_short(three_floors):
    q, said = _ask(_session(three_floors), "why not take the north stairs?")  # the fire is in the stairs
    assert "fell_short" not in q["numbers"] and q["numbers"]["alternative"]["reached"] == 1.0
    assert "never gets" not in said["text"]


# ---------------------------------------------------------------------- the words
@pytest.mark.parametrize("text, intent, slots", [
    ("why not go upstairs?", "why_not", {"alternative": "floor@up", "kind": "region"}),
    ("what if I went downstairs?", "what_if", {"region": "floor@down"}),
    ("why didn't you take the stairs up?", "why_didnt_you", {"region": "stairs@up"}),
    ("why didn't you go up the stairs?", "why_didnt_you", {"region": "stairs@up"}),  # a place, not north
    ("what about the floor above?", "why_not", {"alternative": "floor@up", "kind": "region"}),
    ("what if I take the north stairs down?", "what_if", {"region": "flight:north_stairs@down"}),
    ("when do you go downstairs?", "when_do_you", {"region": "floor@down"}),
    ("why not take the north stairs up to the third floor?", "why_not",
     {"alternative": "flight:north_stairs@3", "kind": "region"}),  # absolute floors as before
    ("why not go up?", "why_not", {"alternative": "north", "kind": "direction"}),  # a step north on the map
    ("why not take the stairs?", "why_not", {"alternative": "stairs", "kind": "region"}),  # not "upstairs"
])
def test_relative_floors_parse_to_their_ids(three_floors, text, intent, slots):
    from coachbot.scenarios.conversation import intent_parser as parser_for

    parsed = parser_for("fire-rescue", three_floors).parse(text)
    assert (parsed.name, parsed.slots) == (intent, slots)



BUNGALOW = '''
[scenario]
id = "fire-rescue"
name = "Bungalow"

[map]
terrain = """
#######
#....S#
#######
"""
rooms = """
.......
.kk....
.......
"""

[floors]
names = ["the ground floor"]

[rooms.k]
id = "kitchen"
phrase = "the kitchen"

[people]
victims = ["kitchen@1"]

[rewards]

[coach]
threshold = -25.0
'''


def test_a_floor_a_one_floor_building_has_not_got_is_said_in_the_singular():
    s = _session(parse_fire_rescue(BUNGALOW, "<bungalow>"))
    for text in ("what if I go to the second floor?", "why not go to the third floor?"):
        _, said = _ask(s, text)
        assert said["template"].startswith("no_such_floor_one") and "ground floor" in said["text"]
        assert "floors" not in said["text"]
