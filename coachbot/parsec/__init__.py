"""PARSEC (thesis chapter 4): repair a failing skill from the user's words, in few yes/no questions.

Pure algorithm, no I/O; NLTK is imported only inside the functions that use WordNet.

- :mod:`~coachbot.parsec.vocabulary`: constraint functions, parameter types, values and their
  dictionary words (the domain knowledge C, S, P and D of section 4.3).
- :mod:`~coachbot.parsec.tree`: Algorithm 6, the PARSEC tree.
- :mod:`~coachbot.parsec.language`: feedback processing (4.3.3): tokens, lemmas, exact words E_i
  and WordNet-similarity words N_i.
- :mod:`~coachbot.parsec.similarity`: Wu-Palmer similarity with per-synset ancestor caching.
- :mod:`~coachbot.parsec.scoring`: node relevance (4.3.4) with the epsilon rule.
- :mod:`~coachbot.parsec.loop`: Algorithms 4 and 5 as one generator of questions, for the three
  methods of 4.4.1 (``tree-nlp``, ``tree``, ``nlp``) and ours, ``bayes``.
- :mod:`~coachbot.parsec.prior`: ``bayes``'s prior over the constraints (a softmax of the scores on
  the tree's own prior) and its entropy.
- :mod:`~coachbot.parsec.bayes`: ``bayes``'s posterior and the most informative question.
- :mod:`~coachbot.parsec.oracle`: a simulated user who answers truthfully for a target.
- :mod:`~coachbot.parsec.units`: "30 cm", "a foot", "half a metre", "about 40 centimetres".
- :mod:`~coachbot.parsec.evaluate`: shuffled trials (4.4.2) and the explanation-file evaluation.
"""
