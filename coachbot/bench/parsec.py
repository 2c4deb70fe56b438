"""``coachbot bench parsec``: Wu-Palmer similarity, NLTK's per-call walk vs PARSEC's per-synset cache.

Both compute the same 10k similarities between senses of words a user might type and senses
of a vocabulary's similarity words; the cached one is built fresh inside the timed run, so its
figure includes filling the cache. The largest difference between the two is reported.
"""

from __future__ import annotations

import numpy as np

from coachbot.bench.timing import median_seconds

WORDS = ("cup mug glass tumbler beaker bowl basin dish table desk counter laptop computer person user human guy "
         "tilt angle slant spill pour level upright distance gap space close far near keep move hand drink water "
         "coffee tea jar pot tub vessel container surface screen keyboard face body arm").split()


def run(quick: bool = False) -> dict:
    from coachbot.parsec.similarity import WordSimilarity  # noqa: PLC0415
    from coachbot.sim.tabletop.repair import shared_similarity  # noqa: PLC0415

    sim, message = shared_similarity()
    n = 1000 if quick else 10_000
    settings = {"pairs": n, "words": len(WORDS)}
    if sim is None:
        return {"benchmark": "parsec", "settings": settings, "rows": [], "notes": [message]}
    wn = sim.wordnet
    synsets = [s for w in WORDS for s in wn.synsets(w)]
    rng = np.random.default_rng(0)
    pairs = [(synsets[i], synsets[j]) for i, j in rng.integers(len(synsets), size=(n, 2))]
    repeats = 1 if quick else 3

    def nltk_walk():
        return [a.wup_similarity(b) for a, b in pairs]

    def cached():
        fresh = WordSimilarity(wn)
        return [fresh.synsets(a, b) for a, b in pairs]

    nltk_walk()  # NLTK caches min/max depths on the synsets: warm both sides alike
    t_nltk, ref = median_seconds(nltk_walk, repeats)
    t_ours, got = median_seconds(cached, repeats)
    diff = max((abs(r - g) for r, g in zip(ref, got) if r is not None and g is not None), default=0.0)
    mismatched = sum((r is None) != (g is None) for r, g in zip(ref, got))
    rows = [{"method": "nltk wup_similarity", "pairs": n, "seconds": round(t_nltk, 4)},
            {"method": "per-synset ancestor cache", "pairs": n, "seconds": round(t_ours, 4),
             "speedup": round(t_nltk / t_ours, 1) if t_ours > 0 else None}]
    return {"benchmark": "parsec", "settings": settings, "rows": rows,
            "notes": [f"largest difference from NLTK: {diff:.2e}; None/number mismatches: {mismatched}",
                      f"{len(synsets)} senses of {len(WORDS)} words; {message}"]}
