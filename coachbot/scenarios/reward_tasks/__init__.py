"""The reward_tasks scenarios (see :mod:`coachbot.scenarios`)."""
