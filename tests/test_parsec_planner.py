"""The tabletop world: the constrained planner, failure detection, each target repairing its skill, and
the task file loader's errors."""

import numpy as np
import pytest

from coachbot.errors import DomainError
from coachbot.paths import domains_dir
from coachbot.sim.tabletop.constraints import holds
from coachbot.sim.tabletop.domain import load_tabletop, parse_tabletop
from coachbot.sim.tabletop.skills import TabletopTask

FILES = {t: domains_dir() / "tabletop" / f"{t}.toml" for t in ("handoff", "pouring", "cleaning")}


@pytest.fixture(scope="module")
def tasks():
    return {t: TabletopTask(load_tabletop(p)) for t, p in FILES.items()}


def c(task, text, number=None):
    con = task.domain.vocabulary.constraint(text)
    return con.grounded(len(con.args) - 1, number) if number is not None else con


def test_each_trained_skill_fails_the_way_the_thesis_describes(tasks):
    h, p, cl = (tasks[t].check(()) for t in ("handoff", "pouring", "cleaning"))
    assert h.planned and not h.success and h.failure.kind == "spilled"
    assert h.failure.numbers["tilt"] > tasks["handoff"].domain.world.spill_angle
    assert p.failure.kind == "missed" and p.failure.numbers["onto"] == "table"
    assert p.failure.numbers["distance"] == pytest.approx(40.0)  # where the bowl stood when trained
    assert cl.failure.kind == "too_close"
    assert cl.failure.numbers["distance"] < tasks["cleaning"].domain.world.things["user"].comfort
    for o in (h, p, cl):  # the path starts at the start and is a sequence of neighbouring poses
        poses = np.array(o.poses)
        assert np.all(np.abs(np.diff(poses[:, :2], axis=0)) <= 10)


def test_each_target_constraint_repairs_its_skill(tasks):
    h = tasks["handoff"].check((c(tasks["handoff"], "upright(cup)"),))
    assert h.success and max(p[3] for p in h.poses) <= 15
    p = tasks["pouring"].check((c(tasks["pouring"], "above(cup, receptacle)"),))
    assert p.success
    pouring = [pose for pose in p.poses if pose[3] > 45]
    assert pouring and all((x, y) == (85.0, 45.0) for x, y, _, _ in pouring)
    cl = tasks["cleaning"].check((c(tasks["cleaning"], "min_distance(cup, user, distance)", 40),))
    assert cl.success and min(cl.distances) >= 40


def test_wrong_or_weak_constraints_do_not_repair(tasks):
    h, p, cl = tasks["handoff"], tasks["pouring"], tasks["cleaning"]
    assert not h.check((c(h, "above(cup, table)"),)).success           # always true: changes nothing
    assert not h.check((c(h, "above(cup, receptacle)"),)).planned      # the start is not above the bowl
    assert not p.check((c(p, "upright(cup)"),)).planned                # cannot pour upright
    assert p.check((c(p, "above(cup, laptop)"),)).failure.numbers["onto"] == "laptop"
    assert not cl.check((c(cl, "min_distance(cup, user, distance)", 20),)).success  # too small a distance
    assert not cl.check((c(cl, "min_distance(cup, user, distance)", 100),)).planned  # the start is too close
    assert h.check((c(h, "max_tilt(cup, angle)", 30),)).success        # another repair the vocabulary allows


def test_plans_are_deterministic_and_cached(tasks):
    t = tasks["pouring"]
    a = t.planner.plan(())
    assert a == t.planner.plan(()) and a.found
    assert t.check(()) is t.check(())


def test_constraint_meanings_by_hand(tasks):
    w = tasks["pouring"].domain.world
    poses = np.array([[85, 45, 10, 90], [85, 45, 0, 0], [45, 45, 20, 90], [60, 65, 0, 0]], float)
    assert holds(c(tasks["pouring"], "above(cup, receptacle)"), w, poses).tolist() == [True, False, False, False]
    assert holds(c(tasks["pouring"], "upright(cup)"), w, poses).tolist() == [False, True, False, True]
    assert holds(c(tasks["pouring"], "max_tilt(cup, angle)", 60), w, poses).tolist() == [False, True, False, True]
    assert holds(c(tasks["pouring"], "min_distance(cup, user, distance)", 30), w, poses).tolist() == \
        [True, True, True, False]
    assert not holds(c(tasks["pouring"], "below(cup, table)"), w, poses).any()


BAD = [
    ("[scenario]\nid = \"tabletop\"", "[scenario]\nid = \"evacuation\"", "scenario.id"),
    ("spill_angle = 45", "spill_angel = 45", "world.spill_angel"),
    ("upright = [\"objects\"]", "fly = [\"objects\"]", "vocabulary.functions.fly"),
    ("max_tilt = [\"objects\", \"angle\"]", "max_tilt = [\"objects\", \"distance\"]", "vocabulary.functions.max_tilt"),
    ("[world.objects.laptop]\nat = [95, 15]", "[world.objects.laptops]\nat = [95, 15]", "world.objects.laptops"),
    ("target = \"upright(cup)\"", "target = \"upright(spoon)\"", "task.target"),
    ("target = \"upright(cup)\"", "target = \"upright cup\"", "task.target"),
    ("cell = 10", "cell = \"ten\"", "world.cell"),
    ("range = [1, 150]", "range = [150, 1]", "vocabulary.types.distance.range"),
    ("[skill.checks]\nspill = true", "[skill.checks]\nspill = 1", "skill.checks.spill"),
    ("[vocabulary.function_words.below]", "[vocabulary.function_words.beneath]", "vocabulary.function_words.beneath"),
    ("exact = [\"below\",", "similar = [\"below\",", "vocabulary.function_words.below.similar"),
]


@pytest.mark.parametrize("old,new,key", BAD, ids=[b[2] for b in BAD])
def test_broken_task_files_name_file_line_and_key(old, new, key):
    text = FILES["handoff"].read_text()
    assert old in text
    broken = text.replace(old, new, 1)
    with pytest.raises(DomainError) as err:
        parse_tabletop(broken, "broken.toml")
    assert err.value.key == key and err.value.path == "broken.toml"
    assert err.value.line is not None
    line = broken.splitlines()[err.value.line - 1]
    assert key.rsplit(".", 1)[-1].split(".")[0] in line or line.startswith("[")


def test_missing_lifted_value_and_bad_toml():
    text = (domains_dir() / "tabletop" / "cleaning.toml").read_text()
    with pytest.raises(DomainError, match="lifted argument 'distance'"):
        parse_tabletop(text.replace('[task.values]\ndistance = "40 cm"\n', ""), "c.toml")
    with pytest.raises(DomainError, match="not valid TOML") as err:
        parse_tabletop("[scenario\n", "x.toml")
    assert err.value.line == 1


def _leaves(task):
    from coachbot.parsec.tree import build_tree

    tree = build_tree(task.domain.vocabulary)
    return tuple(tree.nodes[n].constraint for n in tree.leaves())


def test_useless_keeps_exactly_the_constraints_that_can_change_the_motion(tasks):
    kept = {t: {c.signature for c in _leaves(task)} - task.useless((), _leaves(task)) for t, task in tasks.items()}
    # the cup is the only thing the arm moves: nothing about the bowl, table, laptop or person alone
    assert kept["handoff"] == {"upright(cup)", "max_tilt(cup, angle)"}
    assert kept["cleaning"] == {"min_distance(cup, user, distance)"}  # the slide never tilts or lifts the cup
    assert {"above(cup, receptacle)", "min_distance(cup, user, distance)"} <= kept["pouring"]
    assert not kept["pouring"] & {"upright(receptacle)", "above(receptacle, cup)", "above(cup, table)",
                                  "upright(cup)", "max_tilt(laptop, angle)"}
    for t, task in tasks.items():  # every target can change its skill's motion
        assert task.domain.target.signature in kept[t]


def test_useless_agrees_with_replanning(tasks):
    """What is set aside without replanning (the current plan already keeps it) replans to the same
    motion or to none; what is kept replans to a different motion for some number."""
    for task in tasks.values():
        current = task.planner.plan(())
        useless = task.useless((), _leaves(task))
        for con in _leaves(task):
            plans = [task.planner.plan((g,)) for g in task._groundings(con, steps=6)]
            changed = any(p.found and p.states != current.states for p in plans)
            assert changed == (con.signature not in useless), con.signature


def test_useless_after_a_constraint_and_with_a_number_to_replace(tasks):
    t = tasks["cleaning"]
    near = c(t, "min_distance(cup, user, distance)", 10.0)  # weaker than the skill's 27 cm: changes nothing...
    assert t.planner.plan((near,)).states == t.planner.plan(()).states
    # ...but another number can still change the motion, so the constraint is not set aside
    assert "min_distance(cup, user, distance)" not in t.useless((near,), _leaves(t))
    assert t.useless((near,), _leaves(t)) == t.useless((), _leaves(t))
