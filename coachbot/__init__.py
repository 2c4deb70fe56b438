"""coachbot: a terminal robot coach that explains itself.

The algorithms follow Tabrez (2024), "Mediating Trust and Influence in Human-Robot Teams via
Multimodal Communication and Explanation for Mental Model Alignment".
"""

__version__ = "0.1.0"
