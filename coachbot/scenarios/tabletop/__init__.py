"""The tabletop scenarios (see :mod:`coachbot.scenarios`)."""
