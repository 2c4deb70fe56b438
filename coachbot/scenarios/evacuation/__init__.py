"""The evacuation scenarios (see :mod:`coachbot.scenarios`)."""
