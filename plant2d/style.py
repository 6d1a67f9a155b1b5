"""How each kind of item looks, and where the world lands in a picture.

One table for the terminal canvas and the Pillow pictures, so that a product is the same
orange in the dashboard, the PNG and the GIF. Colours are picked to read on a dark
background (the terminal's and the pictures'). Every state colour has a mark beside it
(`●` lit, `○` dark, `✖` fault), because nothing may be told by colour alone.
"""

from __future__ import annotations

from dataclasses import dataclass

from seqplan.plant2d.scene import Circle, Item, Segment, Shape

RGB = tuple[int, int, int]

BACKGROUND: RGB = (24, 27, 33)
TEXT: RGB = (225, 228, 232)
FAULT: RGB = (240, 60, 60)
FAULT_MARK = "✖"


@dataclass(frozen=True)
class Style:
    color: RGB
    active_color: RGB
    """The colour when `Item.active` (a lit sensor, a running belt, a tightened bolt)."""
    mark: str = ""
    """A one-cell symbol printed at the item in text, when it is not active; "" for none."""
    active_mark: str = ""
    filled: bool = True
    """False for areas drawn as an outline only (a safety zone must not hide what is in it)."""


STYLES: dict[str, Style] = {
    "belt": Style((120, 126, 138), (150, 170, 200), "■", "▶"),
    "product": Style((235, 150, 45), (255, 190, 90)),
    "sensor": Style((95, 98, 108), (70, 230, 110), "○", "●"),
    "bin": Style((135, 98, 62), (170, 125, 80)),
    "arm": Style((80, 140, 215), (120, 175, 240)),
    "tool": Style((175, 105, 200), (215, 145, 240), "□", "▣"),
    "stand": Style((105, 105, 88), (135, 135, 110)),
    "camera": Style((70, 195, 205), (170, 245, 250), "◇", "◆"),
    "agv": Style((215, 195, 55), (245, 225, 90)),
    "engine": Style((150, 85, 75), (185, 110, 95)),
    "bolt": Style((175, 175, 175), (70, 230, 110), "○", "●"),
    "filter": Style((55, 160, 140), (85, 200, 175)),
    "frame": Style((170, 150, 118), (200, 180, 145)),
    "rack": Style((118, 98, 78), (150, 128, 100)),
    "operator": Style((240, 170, 140), (255, 205, 180), "☺", "☻"),
    "zone": Style((200, 180, 40), (245, 125, 40), "△", "▲", filled=False),
}
"""Per kind in `scene.KINDS` (a test checks that every kind has one)."""


def color_of(item: Item) -> RGB:
    """The colour an item is drawn in: fault over active over plain."""
    if item.fault:
        return FAULT
    style = STYLES[item.kind]
    return style.active_color if item.active else style.color


def mark_of(item: Item) -> str:
    """The symbols that say the item's state in text (`○`, `●`, `✖●`, ...); "" for none."""
    style = STYLES[item.kind]
    state = style.active_mark if item.active else style.mark
    return (FAULT_MARK if item.fault else "") + state


def center(shape: Shape) -> tuple[float, float]:
    """Where an item's mark or label goes (the mean of a polygon's corners is near enough)."""
    if isinstance(shape, Circle):
        return shape.center
    if isinstance(shape, Segment):
        return ((shape.a[0] + shape.b[0]) / 2, (shape.a[1] + shape.b[1]) / 2)
    xs = [x for x, _ in shape.points]
    ys = [y for _, y in shape.points]
    return (sum(xs) / len(xs), sum(ys) / len(ys))


@dataclass(frozen=True)
class View:
    """World metres (y up) onto a raster of square pixels (y down), bounds centred in it."""

    scale: float
    """Pixels per metre."""
    x_min: float
    y_max: float
    offset_x: float
    offset_y: float

    def point(self, p: tuple[float, float]) -> tuple[float, float]:
        return (
            (p[0] - self.x_min) * self.scale + self.offset_x,
            (self.y_max - p[1]) * self.scale + self.offset_y,
        )

    def length(self, metres: float) -> float:
        return metres * self.scale


def fit(bounds: tuple[float, float, float, float], width: float, height: float) -> View:
    """The largest view of `bounds` that fits `width` × `height` pixels undistorted."""
    x_min, y_min, x_max, y_max = bounds
    span_x = max(x_max - x_min, 1e-9)
    span_y = max(y_max - y_min, 1e-9)
    scale = min(width / span_x, height / span_y)
    return View(
        scale,
        x_min,
        y_max,
        (width - span_x * scale) / 2,
        (height - span_y * scale) / 2,
    )
