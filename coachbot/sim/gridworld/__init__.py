"""Gridworlds with factored rewards for RARE: the ``two-rewards`` domain of thesis Fig. 3.2/3.3."""
