"""PARSEC wired to a tabletop task: its tree, feedback processing, planner check and oracle.

The session, the ``coachbot parsec`` command and the evaluation all build their PARSEC pieces
here, so they run the same code on the same domain.
"""

from __future__ import annotations

from dataclasses import dataclass

from coachbot.errors import DomainError
from coachbot.parsec.evaluate import Setup
from coachbot.parsec.language import FeedbackProcessor, shared_similarity
from coachbot.parsec.oracle import Oracle
from coachbot.parsec.similarity import WordSimilarity
from coachbot.parsec.tree import ParsecTree, build_tree
from coachbot.parsec.vocabulary import Constraint, parse_call
from coachbot.sim.tabletop.domain import TabletopDomain
from coachbot.sim.tabletop.skills import TabletopTask


@dataclass
class TabletopRepair:
    """A domain's task (planner and failure detection) and PARSEC's tree and feedback processing.

    Attributes:
        wordnet: WordNet similarity is in use (else exact matches only).
        wordnet_message: Where WordNet was found, or why it is unavailable.
    """

    domain: TabletopDomain
    task: TabletopTask
    tree: ParsecTree
    processor: FeedbackProcessor
    wordnet: bool
    wordnet_message: str

    def setup(self, plan_ties: bool = True) -> Setup:
        """The evaluation's pieces; ``plan_ties=False`` leaves ties to the shuffle, as the thesis does
        (the planner's test is still there for ``bayes``, which rules out what cannot change the plan)."""
        d = self.domain
        return Setup(self.tree, d.vocabulary, self.task.check, self.processor, d.epsilon, d.max_rounds,
                     self.task.useless, plan_ties)

    def oracle(self, explanation: str | None = None) -> Oracle:
        """The simulated person for this task. When the vocabulary cannot express the target, they
        still answer for it: yes to what it mentions, no to every constraint offered."""
        d = self.domain
        target = d.target
        if target is None:
            name, args = parse_call(d.target_text)
            target = Constraint(name, args)
        type_of = {v.name: v.type for v in d.vocabulary.values}
        return Oracle(target, type_of, d.explanation if explanation is None else explanation, dict(d.values))


def _check_senses(domain: TabletopDomain, similarity: WordSimilarity, key: str, words: tuple[str, ...]) -> None:
    bad = similarity.unknown_senses(words)
    if bad:
        from coachbot.sim.domain_text import find_key_line  # noqa: PLC0415

        raise DomainError(domain.path, f"WordNet has no sense {bad[0]!r}; write a word, or a sense such as "
                          f"'cup.n.01'", line=find_key_line(domain.source, key), key=key)


def prepare(domain: TabletopDomain, *, use_wordnet: bool = True) -> TabletopRepair:
    """Build the PARSEC pieces for ``domain``; WordNet if available and wanted.

    Raises:
        DomainError: A similarity word names a WordNet sense that does not exist (checked only
            when WordNet is there, since the loader does not need it).
    """
    similarity, message = shared_similarity() if use_wordnet else (None, "WordNet not used")
    if similarity is not None:
        for t in domain.vocabulary.types:
            _check_senses(domain, similarity, f"vocabulary.types.{t.name}.similar", t.entry.similar)
        for v in domain.vocabulary.values:
            if not v.lifted:
                _check_senses(domain, similarity, f"vocabulary.values.{v.name}.similar", v.entry.similar)
    processor = FeedbackProcessor(domain.vocabulary, domain.language, similarity)
    return TabletopRepair(domain, TabletopTask(domain), build_tree(domain.vocabulary), processor,
                          similarity is not None, message)
