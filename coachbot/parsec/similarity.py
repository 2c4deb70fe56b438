"""Wu-Palmer word similarity over WordNet, with every synset's ancestors cached once.

NLTK's ``Synset.wup_similarity`` walks both synsets' hypernym graphs on every call (about
0.2 ms a pair). :class:`WordSimilarity` keeps, per synset, the distance to each ancestor and
computes the same number from two dictionaries (BASELINES.md: 10k similarities in 0.09 s
instead of 2.15 s). It reproduces NLTK 3.x's definition exactly: the lowest common hypernym by
minimum depth (``use_min_depth=True``), a simulated root when either synset is not a noun, ties
broken by synset name, and the subsumer's maximum depth plus one.

Example (needs WordNet, so not run as a doctest)::

    sim = WordSimilarity(load_wordnet(find_wordnet().path))
    sim.words("mug", "cup")        # 0.833..., the best pair of senses
    sim.words("desk", "table.n.02")  # 0.947..., against one named sense only
"""

from __future__ import annotations

import re
from collections import deque
from typing import Any

_ROOT = "*ROOT*"
#: A WordNet sense name such as ``cup.n.01``: a similarity word that names one sense only.
SENSE = re.compile(r"^[\w\-']+\.[nvasr]\.\d\d$")


class WordSimilarity:
    """Cached Wu-Palmer similarity between words (best sense pair) and between synsets.

    Args:
        wordnet: An NLTK ``WordNetCorpusReader``.
    """

    def __init__(self, wordnet: Any):
        self.wordnet = wordnet
        self._ancestors: dict[str, dict[str, int]] = {}
        self._min_depth: dict[str, int] = {_ROOT: 0}
        self._max_depth: dict[str, int] = {_ROOT: 0}
        self._synsets: dict[str, tuple[Any, ...]] = {}
        self._words: dict[tuple[str, str], float] = {}

    # ------------------------------------------------------------------ synsets
    def _walk(self, synset: Any) -> dict[str, int]:
        name = synset.name()
        cached = self._ancestors.get(name)
        if cached is not None:
            return cached
        dist: dict[str, int] = {}
        queue = deque([(synset, 0)])
        while queue:  # breadth first, as NLTK's _shortest_hypernym_paths
            s, d = queue.popleft()
            n = s.name()
            if n in dist:
                continue
            dist[n] = d
            if n not in self._min_depth:
                self._min_depth[n] = s.min_depth()
                self._max_depth[n] = s.max_depth()
            for h in s.hypernyms() + s.instance_hypernyms():
                queue.append((h, d + 1))
        self._ancestors[name] = dist
        return dist

    def _path(self, a: str, da: dict[str, int], b: str, db: dict[str, int], rooted: bool) -> int | None:
        """NLTK's ``shortest_path_distance`` from the ancestor tables."""
        if a == b:
            return 0
        best = None
        for s, d in da.items():
            other = db.get(s)
            if other is not None and (best is None or d + other < best):
                best = d + other
        if rooted:
            via_root = (max(da.values()) + 1) + (max(db.values()) + 1 if b != _ROOT else 0)
            best = via_root if best is None else min(best, via_root)
        return best

    def synsets(self, a: Any, b: Any) -> float | None:
        """Wu-Palmer similarity of two synsets, equal to ``a.wup_similarity(b)``."""
        rooted = a.pos() != "n" or b.pos() != "n"
        da, db = self._walk(a), self._walk(b)
        common = [s for s in da if s in db]
        if rooted:
            common.append(_ROOT)
        if not common:
            return None
        deepest = max(self._min_depth[s] for s in common)
        lowest = sorted(s for s in common if self._min_depth[s] == deepest)
        an, bn = a.name(), b.name()
        subsumer = an if an in lowest else lowest[0]
        depth = self._max_depth[subsumer] + 1
        ds = {_ROOT: 0} if subsumer == _ROOT else self._ancestors[subsumer] if subsumer in self._ancestors \
            else self._walk(self.wordnet.synset(subsumer))
        len1 = self._path(an, da, subsumer, ds, rooted)
        len2 = self._path(bn, db, subsumer, ds, rooted)
        if len1 is None or len2 is None:
            return None
        return 2.0 * depth / (len1 + len2 + 2 * depth)

    # ------------------------------------------------------------------ words
    def senses(self, word: str) -> tuple[Any, ...]:
        """Every sense of ``word``, or just the one named (``"table.n.02"``)."""
        got = self._synsets.get(word)
        if got is None:
            if SENSE.match(word):
                got = (self.wordnet.synset(word),)
            else:
                got = tuple(self.wordnet.synsets(word))
            self._synsets[word] = got
        return got

    def prepare(self, word: str) -> None:
        """Look up ``word``'s senses and walk their hypernyms now, so a later :meth:`words` is quick."""
        for s in self.senses(word):
            self._walk(s)

    def unknown_senses(self, words) -> list[str]:
        """The sense names among ``words`` that WordNet does not have."""
        bad = []
        for w in words:
            if SENSE.match(w):
                try:
                    self.wordnet.synset(w)
                except Exception:  # nltk raises WordNetError or ValueError
                    bad.append(w)
        return bad

    def words(self, w1: str, w2: str) -> float:
        """The highest similarity between any sense of ``w1`` and any sense of ``w2`` (0 if none)."""
        key = (w1, w2)
        got = self._words.get(key)
        if got is None:
            got = 0.0
            for s in self.senses(w1):
                for t in self.senses(w2):
                    v = self.synsets(s, t)
                    if v is not None and v > got:
                        got = v
            self._words[key] = got
        return got
