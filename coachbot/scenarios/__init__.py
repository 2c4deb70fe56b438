"""The scenarios, by family: each family folder holds its sessions, their answers, the coach's
decision and its words.

- ``evacuation``: the SPEAR evacuation coach (Chapter 3);
- ``reward_tasks``: navigation, fire-rescue and cleaning, the SPEAR family of reward tasks;
- ``rare_games``: Sudoku and two-rewards, RARE's games (Chapter 3.1);
- ``search_games``: minesweeper and treasure, MARS/H-MARS guidance with VOI-timed justifications;
- ``tabletop``: PARSEC's skill repairs (Chapter 4).

What a scenario is made of is named in one place, its spec in :mod:`coachbot.registry`; the
engine every session runs on is :mod:`coachbot.session`.
"""
