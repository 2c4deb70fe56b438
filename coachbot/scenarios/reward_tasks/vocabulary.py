"""The named things of SPEAR's study scenarios, for the intent parser: colours, rooms, floors, objects, actions.

Entity ids are the ones the sessions resolve (:mod:`coachbot.scenarios.reward_tasks.questions`):

* navigation: colours (``colour`` ``red``), the cells next to a colour (``region`` ``next_to_red``),
  the goal (``region`` ``goal``), the halves of the grid (``region`` ``half:north``), directions;
* fire rescue: floors (``region`` ``floor:2``), a room on a floor (``room:kitchen@2``), a kind of
  room on every floor (``rooms:kitchen``), a flight of stairs (``flight:north_stairs@2``), the
  fires and the victims (``region`` ``fire`` / ``victims``), directions, and places relative to the
  rescuer's floor: the floor above / below (``floor@up``, ``floor@down``), the stairs up / down
  (``stairs@up``) and one stairwell's (``flight:north_stairs@down``); every stairwell (``stairs``);
  floors the building has not got (``nofloor:4``), a floor not said (``floor:any``) and the rescuer's
  own (``floor@here``);
* cleaning: objects (``object`` ``red_cereal``), types and colours of objects (``object``
  ``type:cereal``, ``colour:red``), and the robot's two actions (``action`` ``throw away`` /
  ``leave``).

Phrases are lower case; articles are dropped when matching, so "a red cell" matches "red cell".
Pure: reads the loaded domain object only.

Example:
    >>> from coachbot.paths import domains_dir
    >>> from coachbot.sim.navigation import load_navigation
    >>> v = spear_vocabulary("navigation", load_navigation(domains_dir() / "navigation" / "red_cells.toml"))
    >>> v.ground("you are next to a red cell").id, v.ground("the red ones").id
    ('next_to_red', 'red')
"""

from __future__ import annotations

import re
from typing import Any

from coachbot.dialogue.vocabulary import (
    STOPWORDS,
    Entity,
    Vocabulary,
    direction_entities,
)

#: The scenarios this module builds vocabularies for.
SCENARIOS = ("navigation", "fire-rescue", "cleaning")
ORDINALS = ("first", "second", "third", "fourth", "fifth", "sixth", "seventh", "eighth", "ninth", "tenth")
_SIDES = {"north": ("north", "top", "upper"), "south": ("south", "bottom", "lower"),
          "east": ("east", "right"), "west": ("west", "left")}
_NEAR = ("next to", "near", "beside", "adjacent to", "close to", "by", "alongside", "touching")
#: The cleaning robot's actions (its MDP's action names) and how people say them.
CLEANING_ACTIONS = {
    "throw away": ("throw away", "throw", "throws", "throwing", "pick up", "picks up", "picking up", "bin", "trash",
                   "discard", "toss", "dispose of", "get rid of", "put in trash", "clear"),
    "leave": ("leave", "leaves", "leaving", "keep", "keeps", "keeping", "leave on table", "not throw", "skip",
              "spare", "save", "put back"),
}


def spear_vocabulary(scenario: str, domain: Any) -> Vocabulary:
    """The vocabulary of one SPEAR study scenario (one of :data:`SCENARIOS`) and its loaded domain."""
    build = {"navigation": navigation_vocabulary, "fire-rescue": fire_rescue_vocabulary,
             "cleaning": cleaning_vocabulary}[scenario]
    return build(domain)


def navigation_vocabulary(domain: Any) -> Vocabulary:
    """The navigation scenario's vocabulary (its domain's coloured cells)."""
    return Vocabulary("navigation", tuple(_navigation(domain)))


def fire_rescue_vocabulary(domain: Any) -> Vocabulary:
    """The fire-rescue scenario's vocabulary (its building's floors, rooms and stairwells)."""
    return Vocabulary("fire-rescue", tuple(_fire_rescue(domain)))


def cleaning_vocabulary(domain: Any) -> Vocabulary:
    """The cleaning scenario's vocabulary (its table's objects and the robot's actions)."""
    return Vocabulary("cleaning", tuple(_cleaning(domain)))


#: A thing named with a determiner: "the laptop", "a wrapper", "those two cups".
_NAMED = re.compile(r"\b(?:the|a|an|that|this|those|these|my|your|its)\s+([a-z]+(?:\s+[a-z]+)?)")


def unnamed(text: str, vocabulary: Vocabulary, fillers: frozenset[str] = frozenset()) -> str | None:
    """The first thing ``text`` names with a determiner that no name in ``vocabulary`` has a word of
    ("laptop" in "what if you throw away the laptop?"), or None when every such thing is known.

    ``fillers`` are the other words a question may put after "the" ("rest", "robot", "table").

    Example:
        >>> from coachbot.dialogue.vocabulary import Entity, Vocabulary
        >>> v = Vocabulary("cleaning", (Entity("object", "mug", ("mug",)),))
        >>> unnamed("what if you leave the laptop?", v), unnamed("what if you leave the mug?", v)
        ('laptop', None)
    """
    known = {w for e in vocabulary.entities for p in e.phrases for w in p.split()} | STOPWORDS | fillers
    for m in _NAMED.finditer(text.lower().replace("-", " ")):
        words = m.group(1).split()
        if _known(words[0], known):
            continue  # "the red one", "the energy drinks": known words first, whatever follows
        words = words[:1] if len(words) > 1 and _known(words[1], known) else words
        return " ".join(words)
    return None


def _known(word: str, known: set[str]) -> bool:
    return word in known or (word.endswith("s") and word[:-1] in known)  # "the chips", "the cups"


def _bare(phrase: str) -> str:
    words = phrase.lower().split()
    return " ".join(words[1:]) if words and words[0] in ("the", "a", "an") else phrase.lower()


def _navigation(domain) -> list[Entity]:
    ents: list[Entity] = []
    for c in domain.colours:
        n = c.name.lower()
        ents.append(Entity("colour", n, (n, f"{n} cell", f"{n} cells", f"{n} square", f"{n} squares", f"{n} area",
                                         f"{n} region", f"{n} ones", f"{n} one", f"{n} band", f"{n} tiles")))
        near = [f"{w} {n} {x}" for w in _NEAR for x in ("cell", "cells", "square", "squares", "ones", "one")]
        ents.append(Entity("region", f"next_to_{n}", tuple(near) + tuple(f"{w} {n}" for w in _NEAR)))
    ents.append(Entity("region", "goal", ("goal", "goal cell", "finish", "target", "end cell")))
    for side, words in _SIDES.items():
        ents.append(Entity("region", f"half:{side}", tuple(f"{w} half" for w in words)
                           + tuple(f"{w} half of grid" for w in words)))
    return ents + list(direction_entities())


def _fire_rescue(domain) -> list[Entity]:
    ents: list[Entity] = []
    floors = []
    for number, name in enumerate(domain.floors, start=1):
        bare = _bare(name)
        said = [bare, f"floor {number}", f"level {number}"]
        if number <= len(ORDINALS):
            said.append(f"{ORDINALS[number - 1]} floor")
        floors.append(said)
        ents.append(Entity("region", f"floor:{number}", tuple(dict.fromkeys(said))))
    # Floors the building has not got, said exactly, so "the fourth floor" is not a typo of "the first
    # floor" (the session says there is no such floor), and a bare "floor" asks which.
    ents += [Entity("region", f"nofloor:{n}", (f"{ORDINALS[n - 1]} floor", f"floor {n}", f"level {n}",
                                                f"{ORDINALS[n - 1]} level", f"{ORDINALS[n - 1]} storey"))
             for n in range(len(domain.floors) + 1, len(ORDINALS) + 1)]
    ents.append(Entity("region", "floor:any", ("floor", "floors", "level", "levels", "storey", "other floor",
                                               "another floor", "different floor")))
    ents.append(Entity("region", "floor@here", ("this floor", "current floor", "same floor", "this level")))
    for room in domain.rooms:
        bare, plural = _bare(room.phrase), _bare(room.plural)
        on = sorted({domain.floor_of[c] for c in room.cells if c in domain.floor_of})
        if room.kind == "stairs":
            # The phrases of each flight: "the north stairs up to the second floor".
            ents += [Entity("region", f"flight:{room.id}@{n}",
                            tuple(f"{bare} up to {f}" for f in floors[n - 1]) + tuple(f"{bare} to {f}" for f in floors[n - 1]))
                     for n in range(2, len(domain.floors) + 1)]
            ents.append(Entity("region", f"rooms:{room.id}", tuple(dict.fromkeys(
                (bare, plural, bare.replace("stairs", "stairwell"), bare.replace("stairs", "staircase"))))))
            continue
        for n in on:
            ents.append(Entity("region", f"room:{room.id}@{n}", tuple(dict.fromkeys(
                [f"{bare} on {f}" for f in floors[n - 1]] + [f"{f} {bare}" for f in floors[n - 1]]))))
        ents.append(Entity("region", f"rooms:{room.id}", tuple(dict.fromkeys((bare, plural, room.id.replace("_", " "))))))
    ents += _fire_relative(domain)
    ents.append(Entity("region", "fire", ("fire", "fires", "flames", "the fire", "burning cells", "blaze")))
    ents.append(Entity("region", "victims", ("victims", "victim", "people", "survivors", "casualties")))
    return ents + list(direction_entities())


def _fire_relative(domain) -> list[Entity]:
    """The floor above / below and the stairs up / down, said from wherever the rescuer is (the
    session resolves ``floor@up``, ``stairs@down``, ``flight:north_stairs@up`` against its floor).
    "the" is kept in a few phrases so "why didn't you go up the stairs?" names a place, not north."""
    ents = [Entity("region", f"floor@{way}", tuple(p.format(way=way, pos=pos) for p in _FLOOR_WAYS)
                   + tuple(p.format(way=way) for p in _FLOOR_ONLY[way]))
            for way, pos in (("up", "above"), ("down", "below"))]
    for room in (r for r in domain.rooms if r.kind == "stairs"):
        bare = _bare(room.phrase)
        names = tuple(dict.fromkeys((bare, bare.replace("stairs", "stairwell"), bare.replace("stairs", "staircase"))))
        ents += [Entity("region", f"flight:{room.id}@{way}", tuple(p.format(s=n, way=way, pos=pos)
                                                                  for n in names for p in _STAIRS_WAYS))
                 for way, pos in (("up", "above"), ("down", "below"))]
    ents += [Entity("region", f"stairs@{way}", tuple(p.format(s=n, way=way, pos=pos) for n in _STAIRS
                                                     for p in _STAIRS_WAYS))
             for way, pos in (("up", "above"), ("down", "below"))]
    # Every stairwell, neither way: said exactly, so "the stairs" is not a typo of "upstairs".
    return ents + [Entity("region", "stairs", _STAIRS)]


def _part_names(domain) -> dict[str, tuple[str, ...]]:
    """Words of an object's name that name it alone ("the banana" for the banana peel): each word of
    its phrase that no other object's phrase has, and that is not a colour or a type of object (those
    name groups, resolved on their own)."""
    taken = {o.colour for o in domain.objects} | {w for k, p in domain.types.items()
                                                  for w in (*k.split("_"), *p.lower().split())}
    said = {o.id: _bare(o.phrase).split() for o in domain.objects}
    counts: dict[str, int] = {}
    for ws in said.values():
        for w in set(ws):
            counts[w] = counts.get(w, 0) + 1
    return {oid: tuple(w for w in ws if counts[w] == 1 and w not in taken and len(w) > 2 and len(ws) > 1)
            for oid, ws in said.items()}


def _type_words(domain, kind: str) -> tuple[str, ...]:
    """Each word of a two-word type ("the drink" for the energy drinks) that no other type, colour or
    object's own name uses, and its plural."""
    if "_" not in kind:
        return ()
    others = {w for k, p in domain.types.items() if k != kind for w in (*k.split("_"), *p.lower().split())}
    others |= {o.colour for o in domain.objects} | {w for o in domain.objects if o.type != kind
                                                     for w in _bare(o.phrase).split()}
    return tuple(x for w in kind.split("_") if w not in others for x in (w, f"{w}s"))


#: "the floor above", "up a floor" ({way}: up / down, {pos}: above / below).
_FLOOR_WAYS = ("floor {pos}", "floor {pos} this one", "floor {pos} me", "next floor {way}", "floor {way}",
               "{way} floor", "{way} a floor", "one floor {way}", "{way} one floor", "level {pos}", "next level {way}",
               "{way} a level", "{way} one level", "storey {pos}", "{way} a storey")
_FLOOR_ONLY = {"up": ("upstairs", "upper floor", "floor upstairs"),
               "down": ("downstairs", "lower floor", "floor downstairs")}
#: "the stairs up", "up the north stairs" ({s}: the stairwell's words).
_STAIRS_WAYS = ("{s} {way}", "{way} {s}", "{way} the {s}", "{s} going {way}", "{s} {way}stairs", "{s} to floor {pos}",
                "{s} to next floor {way}")
_STAIRS = ("stairs", "staircase", "stairway", "stairwell", "stair")


def _cleaning(domain) -> list[Entity]:
    ents: list[Entity] = []
    words = _part_names(domain)
    for o in domain.objects:
        ents.append(Entity("object", o.id, tuple(dict.fromkeys(
            (_bare(o.phrase), o.id.replace("_", " "), f"{o.colour} {o.type.replace('_', ' ')}", *words.get(o.id, ()))))))
    for kind, plural in domain.types.items():
        word = kind.replace("_", " ")
        ents.append(Entity("object", f"type:{kind}", tuple(dict.fromkeys((word, f"{word}s", plural.lower(),
                                                                          f"{word} box", f"{word} boxes",
                                                                          *_type_words(domain, kind))))))
    for colour in dict.fromkeys(o.colour for o in domain.objects):
        ents.append(Entity("object", f"colour:{colour}", (f"{colour} things", f"{colour} ones", f"{colour} objects",
                                                           f"{colour} stuff", f"{colour} items", colour)))
    for action, said in CLEANING_ACTIONS.items():
        ents.append(Entity("action", action, said))
    return ents
