"""What a picture of the cell shows: the world reduced to labelled shapes, at one instant.

The physics (`plant2d.world`) describes itself as a `Scene`; the renderers (the terminal
canvas, PNG, GIF) draw a `Scene` and know nothing of pymunk. Coordinates are the world's
(metres, y up); `bounds` is the rectangle a picture should show.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Circle:
    center: tuple[float, float]
    radius: float


@dataclass(frozen=True)
class Polygon:
    points: tuple[tuple[float, float], ...]
    """Corners in order (a box has four)."""


@dataclass(frozen=True)
class Segment:
    a: tuple[float, float]
    b: tuple[float, float]
    radius: float = 0.0
    """Half its thickness."""


Shape = Circle | Polygon | Segment

KINDS = (
    "belt",
    "product",
    "sensor",
    "bin",
    "arm",
    "tool",
    "stand",
    "camera",
    "agv",
    "engine",
    "bolt",
    "filter",
    "frame",
    "rack",
    "operator",
    "zone",
)
"""What an item is; a renderer picks its colour and symbol from this."""


@dataclass(frozen=True)
class Item:
    kind: str
    """One of `KINDS`."""
    name: str
    """Which body or sensor it is (`belt`, `eye_start`, `bolt_b3`, ...), for labels and tests."""
    shape: Shape
    active: bool = False
    """Kind-specific: a sensor that sees something, a belt whose motor runs, a tightened bolt,
    a tool that is attached, an occupied safety zone."""
    fault: bool = False
    """Something is wrong here (a jammed belt, a stuck sensor, a frozen robot)."""
    label: str = ""
    """A short text to print beside it, if any."""


@dataclass(frozen=True)
class Scene:
    time: float
    """Simulated seconds since the plant started."""
    bounds: tuple[float, float, float, float]
    """(x_min, y_min, x_max, y_max) of the area to draw."""
    items: tuple[Item, ...]
    """Back to front: later items are drawn over earlier ones."""

    def named(self, name: str) -> Item:
        """The item called `name` (for tests); KeyError when there is none."""
        for item in self.items:
            if item.name == name:
                return item
        raise KeyError(name)
