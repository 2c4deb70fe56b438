"""Models of the teammate's mind: RARE (thesis 3.1.3).

- :mod:`~coachbot.mind.factors`: reward factors and the 2^n comprehension hypotheses.
- :mod:`~coachbot.mind.observation`: the thesis's softmax observation function and the
  normalised Bayesian posterior (the default; see ``docs/rare.md``).
- :mod:`~coachbot.mind.comprehension`: the comprehension HMM's transitions (static, sticky, learning
  after an explanation) and the exact filter in numpy.
- :mod:`~coachbot.mind.hmm`: the RARE-HMM family with pomegranate ``DenseHMM`` and a brute-force check.
- :mod:`~coachbot.mind.pruned`: the top-k beam belief for many factors.
- :mod:`~coachbot.mind.grid_policies`: Boltzmann policies of every hypothesis on a gridworld.
- :mod:`~coachbot.mind.intervention`: the intervention decision (a one-step rule standing in for the thesis's
  RARE-POMDP; no POMDP is solved) and Algorithm 1's correction (line 24 corrected).

Pure: numpy and :mod:`coachbot.planning` only; pomegranate (torch) is imported inside the
functions that use it.
"""
