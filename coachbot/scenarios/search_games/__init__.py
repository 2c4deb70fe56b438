"""The search_games scenarios (see :mod:`coachbot.scenarios`)."""
