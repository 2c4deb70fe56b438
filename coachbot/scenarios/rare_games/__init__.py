"""The rare_games scenarios (see :mod:`coachbot.scenarios`)."""
