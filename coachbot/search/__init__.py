"""Search under uncertainty: the shared PMF, MARS (Algorithm 7), H-MARS (5.7) and baselines. Pure numpy/scipy.

Modules: :mod:`belief` (the PMF and its Bayes updates), :mod:`grid` (search maps as graphs, map and
maze generators), :mod:`rewards` (Eq. 5.1 and Eq. 5.2-5.5), :mod:`mars` (the flat planner),
:mod:`partition` and :mod:`hmars` (regions and the three phases), :mod:`astar` (limited-horizon
A*), :mod:`world` (the game state every session and study shares).
"""
