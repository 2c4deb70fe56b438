"""The emergency-evacuation domain of thesis section 3.2.5.1: buildings, their file format, generation."""

from coachbot.sim.evacuation.building import (
    Building, Cell, Exit, Region, Rewards, default_building_path, list_buildings, load_building, parse_building,
)

__all__ = [
    "Building", "Cell", "Exit", "Region", "Rewards", "default_building_path", "generate_building",
    "list_buildings", "load_building", "parse_building", "write_building",
]


def __getattr__(name: str):
    # Lazy, so `python -m coachbot.sim.evacuation.generate` does not import the module twice.
    if name in ("generate_building", "write_building"):
        from coachbot.sim.evacuation import generate
        return getattr(generate, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
