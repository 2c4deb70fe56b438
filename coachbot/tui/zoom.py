"""How big a map's cells are drawn: larger when the screen has room, so big terminals are used.

A map cell is normally two characters wide (so it looks square) or one when the map is too wide.
When the whole map fits four characters wide and two rows tall, together with the rows around it
(title, legend), it is drawn that size: on a 160x48 terminal a 10x10 house fills 40x20 cells
instead of 20x10. The world views' ``get_content_width`` and their render functions use the same
rule, so the width a view asks for is the width it then draws in.
"""

from __future__ import annotations

from collections.abc import Callable

#: Columns and rows of a zoomed cell.
ZOOMED = (4, 2)


def zoomed(map_width: int, map_height: int, max_width: int, max_height: int,
           other_rows: Callable[[int], int]) -> bool:
    """Whether the whole map fits zoomed, with ``other_rows(width)`` lines of text around it.

    Example:
        >>> zoomed(10, 10, 40, 24, lambda width: 3), zoomed(10, 10, 40, 22, lambda width: 3)
        (True, False)
    """
    width, height = map_width * ZOOMED[0], map_height * ZOOMED[1]
    return width <= max_width and height + other_rows(width) <= max_height


def cell_size(map_width: int, map_height: int, max_width: int, max_height: int,
              other_rows: Callable[[int], int]) -> tuple[int, int]:
    """Columns and rows per cell: :data:`ZOOMED` if the map fits so, else 2x1 if its width fits, else 1x1."""
    if zoomed(map_width, map_height, max_width, max_height, other_rows):
        return ZOOMED
    return (2 if map_width * 2 <= max_width else 1), 1


def cell_rows(glyph: str, cell_width: int, cell_height: int, *, fill: bool = False) -> list[str]:
    """The ``cell_height`` strings of one cell: the glyph on the first (``fill``: on every character)."""
    if fill:
        return [glyph * cell_width] * cell_height
    first = (glyph if cell_width < ZOOMED[0] else " " + glyph).ljust(cell_width)
    return [first] + [" " * cell_width] * (cell_height - 1)


def natural_width(map_width: int, map_height: int, screen_width: int, height: int,
                  other_rows: Callable[[int], int]) -> int:
    """The content width a map view asks for on a ``screen_width`` wide screen, ``height`` rows tall.

    Zoomed if that takes at most 2/5 of the screen (the chat keeps the larger part), else two
    columns per cell if that fits in half the screen, else one (a viewport of the map, at most half).

    Example:
        >>> natural_width(10, 10, 80, 19, lambda width: 3), natural_width(10, 10, 160, 43, lambda width: 3)
        (20, 40)
    """
    if zoomed(map_width, map_height, screen_width * 2 // 5, height, other_rows):
        return map_width * ZOOMED[0]
    limit = max(16, screen_width // 2)
    return map_width * 2 if map_width * 2 <= limit else min(map_width, limit)
