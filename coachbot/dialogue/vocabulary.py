"""Per-scenario vocabularies: the named things a user can mention, and how to ground a mention.

A :class:`Vocabulary` lists a domain's entities (evacuation regions and exits, Sudoku colours,
tabletop objects, directions) with the phrases people use for them, plus which move grammar the
scenario's chat accepts. :meth:`Vocabulary.ground` turns a piece of user text into an entity:
exact phrase match first (longest phrase wins), then a fuzzy string match (typos: "kitchn"), then
WordNet similarity of single words ("lounge" for "the living room") when WordNet is available.
Without WordNet only the exact and fuzzy matches run, so the parser works everywhere.

Builders (:func:`vocabulary_for`) read a loaded domain object; nothing here does I/O except the
lazy WordNet load in :func:`wordnet_similarity`.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

from coachbot.errors import read_text

#: Compass directions and the words for them (grids, and "when do you go north?").
DIRECTIONS: dict[str, tuple[str, ...]] = {
    "north": ("north", "up", "upwards", "northwards"),
    "south": ("south", "down", "downwards", "southwards"),
    "east": ("east", "right", "eastwards"),
    "west": ("west", "left", "westwards"),
}
#: Words that never name an entity on their own (kept out of fuzzy and WordNet matching).
STOPWORDS = frozenset(
    "a an the to of in on at by via through thru into out go going went head heading walk walking take took "
    "taking use using i you we they he she it me my your their is are was be if what why not when do does did "
    "happen happens would will could should instead and or but there here that this way route".split())
#: Fuzzy string match threshold (difflib ratio) for a mention against an entity phrase.
FUZZY_CUTOFF = 0.82
#: WordNet Wu-Palmer similarity a single word needs to ground to an entity's head word.
WORDNET_CUTOFF = 0.9
#: How much better the best WordNet match must be than the runner-up (else it is ambiguous).
WORDNET_MARGIN = 0.03
_GENERIC = frozenset(("room", "door", "exit", "area", "hallway", "office", "wing"))


@dataclass(frozen=True)
class Entity:
    """A nameable thing: ``kind`` is ``region``, ``exit``, ``colour``, ``object``, ``reward`` or ``direction``."""

    kind: str
    id: str
    phrases: tuple[str, ...]


@dataclass(frozen=True)
class Vocabulary:
    """What can be named in a scenario, and which chat grammar it takes.

    Attributes:
        scenario: Scenario id.
        entities: Nameable things with their phrases (lower case, no articles needed).
        moves: Move grammar: ``grid`` (two-rewards), ``search`` (minesweeper, treasure),
            ``sudoku`` or ``""`` (no user moves: the evacuee moves by itself).
        colours: Sudoku colour names, for the Sudoku move grammar.
        letters: Sudoku colour letters.
        free_text: Intent for text that is nothing else: ``explain`` (tabletop, for PARSEC) or ``unknown``.
        wordnet: Use WordNet similarity as the last grounding fallback.

    Example:
        >>> v = Vocabulary("x", (Entity("region", "kitchen", ("the kitchen", "kitchen")),), wordnet=False)
        >>> v.ground("through the kitchn").id
        'kitchen'
    """

    scenario: str
    entities: tuple[Entity, ...] = ()
    moves: str = ""
    colours: tuple[str, ...] = ()
    letters: str = ""
    free_text: str = "unknown"
    wordnet: bool = True
    _index: dict[str, list[Entity]] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        # A phrase can name several things ("west": an exit and a direction); the kinds asked for decide.
        for e in self.entities:
            for p in e.phrases:
                owners = self._index.setdefault(_norm(p), [])
                if e not in owners:
                    owners.append(e)

    @property
    def words(self) -> frozenset[str]:
        """Every word of every phrase (the typo corrector's lexicon)."""
        return frozenset(w for p in self._index for w in p.split())

    def ground(self, text: str, kinds: tuple[str, ...] | None = None, *, wordnet: bool | None = None) -> Entity | None:
        """The entity ``text`` mentions, or None. ``kinds`` restricts the kinds considered; ``wordnet=False``
        skips the WordNet fallback for this call (default: the vocabulary's setting)."""
        norm = _norm(text)
        if not norm:
            return None
        index = {}
        for p, owners in self._index.items():
            match = next((e for e in owners if kinds is None or e.kind in kinds), None)
            if match is not None:
                index[p] = match
        padded = f" {norm} "
        for phrase in sorted(index, key=len, reverse=True):  # longest first: "north hallway" before "north"
            if f" {phrase} " in padded:
                return index[phrase]
        words = [w for w in norm.split() if w not in STOPWORDS]
        if not words:
            return None
        best: tuple[float, Entity] | None = None
        for n in (3, 2, 1):  # fuzzy: n-grams of the content words against whole phrases
            for i in range(len(words) - n + 1):
                gram = " ".join(words[i:i + n])
                for phrase, e in index.items():
                    r = difflib.SequenceMatcher(None, gram, phrase).ratio()
                    if r >= FUZZY_CUTOFF and (best is None or r > best[0]) and len(gram) >= 3:
                        best = (r, e)
        if best is not None:
            return best[1]
        if not (self.wordnet if wordnet is None else wordnet):
            return None
        return self._wordnet_ground(words, index)

    def _wordnet_ground(self, words: list[str], index: dict[str, Entity]) -> Entity | None:
        sim = wordnet_similarity()
        if sim is None:
            return None
        scores: dict[str, tuple[float, Entity]] = {}
        for w in words:
            if len(w) < 3 or w.isdigit():
                continue
            for phrase, e in index.items():
                if e.kind == "direction":
                    continue
                s = max(sim.words(w, h) for h in _heads(phrase))
                if s >= WORDNET_CUTOFF and s > scores.get(e.id, (0.0, e))[0]:
                    scores[e.id] = (s, e)
        ranked = sorted(scores.values(), key=lambda t: -t[0])
        if not ranked or (len(ranked) > 1 and ranked[0][0] - ranked[1][0] < WORDNET_MARGIN):
            return None  # nothing close, or two things equally close: ask rather than guess
        return ranked[0][1]

    def warm_wordnet(self) -> None:
        """Walk WordNet above every head word this vocabulary grounds to (the TUI's warm-up thread).

        The first WordNet grounding otherwise walks them all inside a turn (0.1-0.3 s). Only
        caches are filled: grounding gives the same answers whether or not this ran.
        """
        sim = wordnet_similarity()
        if sim is None:
            return
        for phrase, owners in self._index.items():
            if all(e.kind == "direction" for e in owners):
                continue
            for head in _heads(phrase):
                sim.prepare(head)

    def named(self, kind: str) -> list[Entity]:
        return [e for e in self.entities if e.kind == kind]


def _heads(phrase: str) -> list[str]:
    # WordNet knows compounds ("living_room", "back_porch"); a generic head word alone
    # ("room", "door") would make every room similar to every other.
    parts = phrase.split()
    return ["_".join(parts)] + [h for h in parts[-1:] if h not in _GENERIC and h not in STOPWORDS]


def _norm(text: str) -> str:
    words = re.findall(r"[a-z0-9]+", text.lower().replace("'s", "s").replace("-", " "))
    return " ".join(w for w in words if w not in ("the", "a", "an"))


@lru_cache(maxsize=1)
def wordnet_similarity():
    """PARSEC's WordNet similarity, loaded once and lazily; None without WordNet."""
    try:
        from coachbot.parsec.language import shared_similarity  # noqa: PLC0415  (nltk is heavy)

        return shared_similarity()[0]
    except Exception:  # noqa: BLE001  (no nltk, a broken corpus: fall back to string matching)
        return None


def direction_entities() -> tuple[Entity, ...]:
    return tuple(Entity("direction", d, words) for d, words in DIRECTIONS.items())


def _phrases(ident: str, phrase: str, *extra: str) -> tuple[str, ...]:
    out = [phrase, ident.replace("_", " ").replace("-", " "), *extra]
    bare = re.sub(r"^(the|a|an) ", "", phrase.lower())
    out.append(bare)
    return tuple(dict.fromkeys(p.lower() for p in out if p))


def evacuation_vocabulary(building: Any) -> Vocabulary:
    """Regions and exits of a building (ids and phrases), plus directions."""
    ents = [Entity("exit", e.id, _phrases(e.id, e.phrase, f"{e.id.replace('-', ' ')} exit",
                                          f"{e.id.replace('-', ' ')} door")) for e in building.exits]
    ents += [Entity("region", r.id, _phrases(r.id, r.phrase)) for r in building.regions]
    return Vocabulary("evacuation", tuple(ents) + direction_entities())


def sudoku_vocabulary(domain: Any) -> Vocabulary:
    """Colours by name and by number: "5" is the fifth colour (its key in the TUI)."""
    colours = tuple(domain.colours)
    ents = tuple(Entity("colour", c.lower(), (c.lower(), str(i + 1))) for i, c in enumerate(colours))
    return Vocabulary("sudoku", ents, moves="sudoku", colours=colours, letters=domain.letters)


def two_rewards_vocabulary(domain: Any) -> Vocabulary:
    """The reward factors ("the +10", "the top-left corner", "r1"), plus directions."""
    ents = []
    for f in domain.factors:
        value = f"{f.reward:g}".lstrip("+-")
        ents.append(Entity("reward", f.factor.id, _phrases(f.factor.id, f.factor.name, f.place, value,
                                                           f"{value} points", f"{value} reward")))
    return Vocabulary("two-rewards", tuple(ents) + direction_entities(), moves="grid")


def tabletop_vocabulary(domain: Any) -> Vocabulary:
    """The things on and at the table, by name, by the coach's phrase and by PARSEC's exact words
    ("mug" for the cup, "bowl" for the receptacle), pronouns and stop words left out."""
    ents = []
    for name in sorted(domain.world.things):
        try:
            value = domain.vocabulary.value(name)
            extra = (value.phrase, *(w for w in value.entry.exact if w not in STOPWORDS and len(w) > 2))
        except (StopIteration, AttributeError):  # a thing the PARSEC vocabulary does not name
            extra = ()
        ents.append(Entity("object", name, _phrases(name, name, *extra)))
    return Vocabulary("tabletop", tuple(ents), free_text="explain")


#: The search games' named areas (ids as :data:`coachbot.search.alternatives.AREAS`) and their phrases.
SEARCH_AREAS: dict[str, tuple[str, ...]] = {
    "north_half": ("north half", "northern half", "top half", "upper half"),
    "south_half": ("south half", "southern half", "bottom half", "lower half"),
    "east_half": ("east half", "eastern half", "right half", "right hand side", "right side"),
    "west_half": ("west half", "western half", "left half", "left hand side", "left side"),
    "north_east": ("north east", "northeast", "top right", "upper right", "north east corner", "top right corner",
                   "north east quarter"),
    "north_west": ("north west", "northwest", "top left", "upper left", "north west corner", "top left corner",
                   "north west quarter"),
    "south_east": ("south east", "southeast", "bottom right", "lower right", "south east corner",
                   "bottom right corner", "south east quarter"),
    "south_west": ("south west", "southwest", "bottom left", "lower left", "south west corner", "bottom left corner",
                   "south west quarter"),
    "centre": ("centre", "center", "middle", "the middle of the map"),
}
#: The search games' goal action and target words, by scenario.
_SEARCH_WORDS = {"minesweeper": ("defuse", ("defuse", "defusing", "disarm", "disarming"),
                                 "mine", ("mine", "mines", "bomb", "bombs")),
                 "treasure": ("dig", ("dig", "digging", "dig up"), "treasure", ("treasure", "treasures", "gold"))}


def search_vocabulary(scenario: str) -> Vocabulary:
    """Minesweeper / treasure: directions, the goal action (kind ``action``), the
    map's named areas (halves, quarters, centre) and the target ("the mine", "the treasure").

    No WordNet fallback: the names are compass words and squares, which string matching covers,
    and loading WordNet would stall the first question by seconds."""
    goal, goal_words, target, target_words = _SEARCH_WORDS[scenario]
    ents = [*direction_entities(), Entity("action", goal, goal_words), Entity("object", target, target_words)]
    ents += [Entity("region", area, phrases) for area, phrases in SEARCH_AREAS.items()]
    return Vocabulary(scenario, tuple(ents), moves="search", wordnet=False)


def minesweeper_vocabulary(domain: Any = None) -> Vocabulary:
    """The minesweeper vocabulary (the domain adds no names)."""
    return search_vocabulary("minesweeper")


def treasure_vocabulary(domain: Any = None) -> Vocabulary:
    """The treasure hunt's vocabulary (the domain adds no names)."""
    return search_vocabulary("treasure")


def vocabulary_for(scenario: str, domain: Any = None) -> Vocabulary:
    """The vocabulary of a scenario id and its loaded domain object (None: no named entities).

    The registry entry (:class:`coachbot.registry.Scenario`) names the builder, its move parser
    and its free-text intent.

    Example:
        >>> vocabulary_for("treasure").moves
        'search'
    """
    from coachbot.registry import load_entry, spec  # noqa: PLC0415  (the registry names the builders)

    entry = spec(scenario)
    if entry is None:
        return Vocabulary(scenario, direction_entities(), moves="", free_text="unknown")
    if entry.vocabulary and (domain is not None or not entry.vocabulary_needs_domain):
        return load_entry(entry.vocabulary)(domain)
    return Vocabulary(scenario, direction_entities(), moves=entry.moves, free_text=entry.free_text)


def load_vocabulary(target: str) -> Vocabulary:
    """The vocabulary of a scenario target (``evacuation``, ``evacuation:office`` or a domain file).

    Raises:
        UnknownScenario, DomainError: As :func:`coachbot.registry.resolve` and the domain loader.
    """
    from coachbot.registry import load_domain, resolve  # noqa: PLC0415  (keeps this module light)

    scenario, path = resolve(target)
    domain = load_domain(scenario, read_text(path), str(path))
    return vocabulary_for(scenario.id, domain)
