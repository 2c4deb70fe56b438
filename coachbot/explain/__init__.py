"""Explanations: SPEAR's predicates, set cover (SPEAR-IP), update styles and text (thesis 3.2).

Kept light: nothing is imported here, so ``import coachbot.explain`` costs nothing. Import the
modules you need (``coachbot.explain.predicates``, ``.spear_ip``, ``.describe``, ``.qm``); heavy
solvers (PuLP, sympy) load inside the functions that use them.
"""
