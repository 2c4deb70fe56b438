"""Feedback processing (thesis 4.3.3): score every dictionary entry against the user's explanation.

The explanation is tokenised with NLTK's Treebank tokenizer and each token is lemmatised
(WordNet's morphy for every part of speech, plus the Porter stem, so "spilled", "spills" and
"spill" meet). Each entry d_i gets

    v_i = max over tokens w_j of ( 1                if w_j is one of d_i's exact words E_i
                                   sim(w_j, N_i)     otherwise )

where sim is the best Wu-Palmer similarity between w_j and a word of N_i, set to 0 below the
domain's ``similarity_floor``: WordNet rates almost any two nouns 0.3-0.6 alike, and without a
floor every node would look relevant. The thesis leaves how a word's values combine across the
explanation implicit; the maximum keeps v_i in [0, 1] as 4.3.4 assumes. Without WordNet only exact
matches count.

Two refinements, both on by default and both in the domain file: a similarity word may name one
WordNet sense (``table.n.02``, the furniture, not the data table), and with ``exact_claims`` a
token that is an exact word of some entry is not also compared by similarity with the others
("cup" names the cup; WordNet would also find it 0.93 like a "container").

Beyond D, a constraint function may have words of its own (``level`` for ``upright``); their
values are in :attr:`Evidence.functions` and only refine the score of that function's leaves. A
token that is an exact word of an entry of D names that parameter, not a relation ("close" is a
distance), so it never counts as a function word.

Example:
    >>> from coachbot.parsec.vocabulary import Entry, ParamType, Value, Vocabulary
    >>> vocab = Vocabulary((), (ParamType("objects", "an object", Entry(("object",))),),
    ...                    (Value("cup", "objects", "the cup", Entry(("cup", "mug"))),))
    >>> ev = FeedbackProcessor(vocab, LanguageSettings()).process("You spilled the mugs")
    >>> ev.value("value:cup"), ev.value("type:objects"), ev.values["value:cup"].word
    (1.0, 0.0, 'mugs')
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

from coachbot.parsec.similarity import WordSimilarity
from coachbot.parsec.vocabulary import Entry, Vocabulary


@dataclass(frozen=True)
class LanguageSettings:
    """The domain's language knobs.

    Attributes:
        similarity_floor: Wu-Palmer similarities below this count as 0.
        ignore: Tokens never compared by similarity (articles, and words WordNet mistakes for
            nouns: "i" is iodine, "me" is Maine). They still count as exact matches.
        exact_claims: A token that exactly matches one entry is not compared by similarity.
    """

    similarity_floor: float = 0.8
    ignore: frozenset[str] = field(default_factory=frozenset)
    exact_claims: bool = True


@dataclass(frozen=True)
class Match:
    """The value v_i of one entry, and the token that earned it (``how``: exact, similar or none)."""

    value: float
    word: str | None = None
    how: str = "none"


@dataclass(frozen=True)
class Evidence:
    """What one explanation says about each dictionary entry."""

    text: str
    tokens: tuple[str, ...]
    values: dict[str, Match]
    wordnet: bool
    functions: dict[str, Match] = field(default_factory=dict)

    def value(self, key: str) -> float:
        m = self.values.get(key)
        return m.value if m is not None else 0.0

    def function_value(self, name: str) -> float:
        """How well the explanation names the constraint function ``name`` itself (0 if it has no words)."""
        m = self.functions.get(f"function:{name}")
        return m.value if m is not None else 0.0

    @property
    def informative(self) -> bool:
        """True when some entry of D scored above zero (else PARSEC is guessing).

        Function words alone do not count: they only refine the score of constraints on named things.
        """
        return any(m.value > 0 for m in self.values.values())

    @property
    def names_a_relation(self) -> bool:
        """True when a relation's own word matched ("level", "over"): evidence for the ``bayes`` prior."""
        return any(m.value > 0 for m in self.functions.values())


def tokenize(text: str) -> list[str]:
    """Lower-case word tokens (NLTK Treebank tokenizer), without pure punctuation or numbers."""
    from nltk.tokenize import TreebankWordTokenizer  # noqa: PLC0415  (nltk is heavy: lazy)

    return [t for t in (tok.lower().strip("'") for tok in TreebankWordTokenizer().tokenize(text))
            if any(ch.isalpha() for ch in t)]


@lru_cache(maxsize=1)
def _stemmer() -> Any:
    from nltk.stem.porter import PorterStemmer  # noqa: PLC0415

    return PorterStemmer()


@lru_cache(maxsize=8192)
def _stem(word: str) -> str:
    return _stemmer().stem(word)


class FeedbackProcessor:
    """Scores explanations against a vocabulary's dictionary D.

    Args:
        vocab: The vocabulary whose entries are scored.
        settings: Similarity floor and ignored words.
        similarity: A :class:`WordSimilarity` over WordNet, or None for exact matches only.
    """

    def __init__(self, vocab: Vocabulary, settings: LanguageSettings, similarity: WordSimilarity | None = None):
        self.vocab = vocab
        self.settings = settings
        self.similarity = similarity
        self.entries = vocab.entries()
        self.function_entries = vocab.function_entries()
        self._exact = {k: {f for w in e.exact for f in (w, _stem(w))}
                       for k, e in (*self.entries.items(), *self.function_entries.items())}
        self._cache: dict[str, Evidence] = {}

    def forms(self, token: str) -> set[str]:
        """The token, its WordNet lemmas (when WordNet is there) and its Porter stem."""
        out = {token, _stem(token)}
        if self.similarity is not None:
            morphy = self.similarity.wordnet.morphy
            for pos in ("n", "v", "a", "r"):
                lemma = morphy(token, pos)
                if lemma:
                    out.add(lemma)
        return out

    def process(self, text: str) -> Evidence:
        """Score every entry of D against ``text`` (cached per text)."""
        cached = self._cache.get(text)
        if cached is not None:
            return cached
        tokens = tuple(tokenize(text))
        forms = {tok: self.forms(tok) for tok in tokens}
        claimed = {tok for tok in tokens if any(forms[tok] & ex for ex in self._exact.values())}
        compare = [tok for tok in tokens if tok not in self.settings.ignore
                   and not (self.settings.exact_claims and tok in claimed)]
        values = {key: self._match(key, entry, tokens, forms, compare) for key, entry in self.entries.items()}
        # a token that names a parameter ("close" names a distance) does not also name a relation
        free = tuple(tok for tok in tokens if not any(forms[tok] & self._exact[k] for k in self.entries))
        functions = {key: self._match(key, entry, free, forms, compare)
                     for key, entry in self.function_entries.items()}
        ev = Evidence(text, tokens, values, self.similarity is not None, functions)
        self._cache[text] = ev
        return ev

    def _match(self, key: str, entry: Entry, tokens: tuple[str, ...], forms: dict[str, set[str]],
               compare: list[str]) -> Match:
        """v_i of one entry: 1 for an exact word, else the best similarity at or above the floor."""
        for tok in tokens:
            if forms[tok] & self._exact[key]:
                return Match(1.0, tok, "exact")
        best = Match(0.0)
        if self.similarity is not None:
            for tok in compare:
                s = max((self.similarity.words(tok, n) for n in entry.similar), default=0.0)
                if s >= self.settings.similarity_floor and s > best.value:
                    best = Match(s, tok, "similar")
        return best


def open_similarity() -> tuple[WordSimilarity | None, str]:
    """WordNet similarity if the corpus can be found and loaded, else None; and a one-line status."""
    from coachbot.wordnet_setup import WordNetSetupError, find_wordnet  # noqa: PLC0415

    status = find_wordnet()
    if not status.ok or status.path is None:
        return None, status.message
    try:
        return WordSimilarity(_load(status.path)), status.message
    except (WordNetSetupError, ImportError) as exc:
        return None, str(exc)


#: The TUI warms WordNet up on one thread while turns run on another; nltk's loading is not
#: thread-safe, so the first load happens under this lock and both threads get the same reader.
_LOAD_LOCK = threading.Lock()


def shared_similarity() -> tuple[WordSimilarity | None, str]:
    """One WordNet similarity (and its caches) per process, for PARSEC and for name grounding."""
    with _LOAD_LOCK:
        return _shared_similarity()


@lru_cache(maxsize=1)
def _shared_similarity() -> tuple[WordSimilarity | None, str]:
    return open_similarity()


@lru_cache(maxsize=2)
def _load(path: str) -> Any:
    from coachbot.wordnet_setup import load_wordnet  # noqa: PLC0415

    return load_wordnet(path)
