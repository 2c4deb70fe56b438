"""The tabletop world of PARSEC's evaluation (thesis 4.4): a cup held over a table, three skills.

- :mod:`~coachbot.sim.tabletop.domain`: the task file format and its validating loader.
- :mod:`~coachbot.sim.tabletop.constraints`: what each constraint function means to the planner.
- :mod:`~coachbot.sim.tabletop.planner`: Dijkstra over discretised poses of the held cup.
- :mod:`~coachbot.sim.tabletop.skills`: executing a plan and detecting the skill's failure.
"""
