"""The cell in a terminal: a `Scene` drawn in braille for the dashboard's plant panel.

Each character cell holds 2×4 braille dots (U+2800 block); a terminal cell is about twice as
tall as it is wide, so the dots are square and the world keeps its aspect ratio. Shapes are
filled by scanlines over the dot centres. A cell shows only the dots of the front-most item
among them, in that item's colour, so a product on the belt stays a shape of its own even
without colour. Marks and labels (`● eye_start`, `✖ belt`) and a legend line say every state
in text too.
"""

from __future__ import annotations

import math
from array import array
from collections.abc import Iterator

from rich.color import Color
from rich.console import Console, ConsoleOptions
from rich.measure import Measurement
from rich.style import Style
from rich.text import Text

from seqplan.plant2d.scene import Circle, Item, Polygon, Scene, Segment
from seqplan.plant2d.style import STYLES, View, center, color_of, fit, mark_of

BRAILLE = 0x2800
THIN = 0.5
"""Half the thickness, in dots, of lines and outlines that would otherwise be thinner."""

Point = tuple[float, float]


class _Dots:
    """A raster of braille dots holding, per dot, 1 + the index of the item drawn there last."""

    def __init__(self, width: int, height: int) -> None:
        self.width = width
        self.height = height
        self.owner = array("H", bytes(2 * width * height))

    def span(self, row: int, left: float, right: float, value: int) -> int:
        """Paint the dots of `row` whose centres lie in [left, right]; how many were painted."""
        if not 0 <= row < self.height:
            return 0
        first = max(0, math.ceil(left - 0.5))
        last = min(self.width - 1, math.floor(right - 0.5))
        if last < first:
            return 0
        base = row * self.width
        self.owner[base + first : base + last + 1] = array("H", [value]) * (last - first + 1)
        return last - first + 1

    def polygon(self, points: list[Point], value: int) -> int:
        painted = 0
        ys = [y for _, y in points]
        edges = list(zip(points, points[1:] + points[:1], strict=True))
        for row in range(max(0, math.ceil(min(ys) - 0.5)), math.floor(max(ys) - 0.5) + 1):
            y = row + 0.5
            xs = sorted(
                xa + (y - ya) * (xb - xa) / (yb - ya)
                for (xa, ya), (xb, yb) in edges
                if (ya <= y < yb) or (yb <= y < ya)
            )
            for k in range(0, len(xs) - 1, 2):
                painted += self.span(row, xs[k], xs[k + 1], value)
        return painted

    def disc(self, c: Point, radius: float, value: int, inner: float = -1.0) -> int:
        """A filled circle, or with `inner` ≥ 0 the ring between `inner` and `radius`."""
        painted = 0
        cx, cy = c
        for row in range(max(0, math.ceil(cy - radius - 0.5)), math.floor(cy + radius - 0.5) + 1):
            dy = row + 0.5 - cy
            if abs(dy) > radius:
                continue
            outer = math.sqrt(radius * radius - dy * dy)
            if abs(dy) < inner:
                hole = math.sqrt(inner * inner - dy * dy)
                painted += self.span(row, cx - outer, cx - hole, value)
                painted += self.span(row, cx + hole, cx + outer, value)
            else:
                painted += self.span(row, cx - outer, cx + outer, value)
        return painted

    def capsule(self, a: Point, b: Point, radius: float, value: int) -> int:
        """A segment `radius` thick on each side, with round ends (a pymunk segment's shape)."""
        radius = max(radius, THIN)
        dx, dy = b[0] - a[0], b[1] - a[1]
        length = math.hypot(dx, dy)
        painted = self.disc(a, radius, value) + self.disc(b, radius, value)
        if length > 0:
            nx, ny = -dy / length * radius, dx / length * radius
            corners = [(a[0] + nx, a[1] + ny), (b[0] + nx, b[1] + ny)]
            corners += [(b[0] - nx, b[1] - ny), (a[0] - nx, a[1] - ny)]
            painted += self.polygon(corners, value)
        return painted


def _draw(dots: _Dots, item: Item, view: View, value: int) -> None:
    shape = item.shape
    filled = STYLES[item.kind].filled
    if isinstance(shape, Circle):
        radius = view.length(shape.radius)
        inner = radius - 2 * THIN if not filled else -1.0
        painted = dots.disc(view.point(shape.center), radius, value, inner)
    elif isinstance(shape, Segment):
        painted = dots.capsule(
            view.point(shape.a), view.point(shape.b), view.length(shape.radius), value
        )
    else:
        painted = _draw_polygon(dots, shape, view, value, filled)
    if not painted:
        # Smaller than the dots' spacing: still one dot, so nothing on the plant is invisible.
        x, y = view.point(center(shape))
        dots.span(math.floor(y), math.floor(x) + 0.5, math.floor(x) + 0.5, value)


def _draw_polygon(dots: _Dots, shape: Polygon, view: View, value: int, filled: bool) -> int:
    points = [view.point(p) for p in shape.points]
    if filled:
        return dots.polygon(points, value)
    return sum(
        dots.capsule(a, b, THIN, value)
        for a, b in zip(points, points[1:] + points[:1], strict=True)
    )


def _cells(dots: _Dots, rows: int) -> tuple[list[list[str]], list[list[int]]]:
    """Per cell its braille character and owner (0 for none): the front-most item's dots."""
    chars: list[list[str]] = []
    owners: list[list[int]] = []
    width = dots.width
    owner = dots.owner
    for row in range(rows):
        base = 4 * row * width
        r0, r1, r2, r3 = (owner[base + k * width : base + (k + 1) * width] for k in range(4))
        line_chars: list[str] = []
        line_owners: list[int] = []
        for a, b, c, d, e, f, g, h in zip(
            r0[0::2],
            r0[1::2],
            r1[0::2],
            r1[1::2],
            r2[0::2],
            r2[1::2],
            r3[0::2],
            r3[1::2],
            strict=True,
        ):
            top = max(a, b, c, d, e, f, g, h)
            if not top:
                line_chars.append(" ")
            else:
                code = (
                    (a == top)
                    | (c == top) << 1
                    | (e == top) << 2
                    | (b == top) << 3
                    | (d == top) << 4
                    | (f == top) << 5
                    | (g == top) << 6
                    | (h == top) << 7
                )
                line_chars.append(chr(BRAILLE + code))
            line_owners.append(top)
        chars.append(line_chars)
        owners.append(line_owners)
    return chars, owners


def _place_labels(
    scene: Scene, view: View, chars: list[list[str]], owners: list[list[int]]
) -> set[tuple[int, int]]:
    """Write each item's mark and label at it where they fit; the cells now holding text.

    Faults go first, then front to back, so that what matters most wins a crowded spot. The
    mark sits on the item's cell and the label follows it; a label alone is centred.
    """
    taken: set[tuple[int, int]] = set()
    rows, columns = len(chars), (len(chars[0]) if chars else 0)
    order = sorted(range(len(scene.items)), key=lambda i: (not scene.items[i].fault, -i))
    for index in order:
        item = scene.items[index]
        mark = mark_of(item)
        text = f"{mark} {item.label}" if mark and item.label else mark or item.label
        if not text:
            continue
        x, y = view.point(center(item.shape))
        if not (0 <= x < 2 * columns and 0 <= y < 4 * rows):
            continue  # outside the bounds shown: no label at the edge for it
        column, row = math.floor(x / 2), math.floor(y / 4)
        start = column if mark else column - len(text) // 2
        start = max(0, min(start, columns - len(text)))
        text = text[: columns - start]
        for r in (row, row - 1, row + 1):
            cells = {(r, start + k) for k in range(len(text))}
            if 0 <= r < rows and not cells & taken:
                for k, char in enumerate(text):
                    chars[r][start + k] = char
                    owners[r][start + k] = index + 1
                taken |= cells
                break
    return taken


def _legend(scene: Scene, width: int) -> Text:
    """One line: every sensor's state (`eye_start ●`), every other faulty item, the time."""
    legend = Text(no_wrap=True, overflow="crop")
    for item in scene.items:
        if item.kind != "sensor" and not item.fault:
            continue
        if legend:
            legend.append("  ")
        mark = mark_of(item)
        style = Style(color=Color.from_rgb(*color_of(item)), bold=True)
        if item.kind == "sensor":
            legend.append(f"{item.name} ")
            legend.append(mark, style)
        else:
            legend.append(mark, style)
            legend.append(f" {item.name}")
    clock = f"t {scene.time:.1f} s"
    room = width - len(clock) - 1
    if room < 1:
        legend.truncate(width, overflow="ellipsis", pad=True)
        return legend
    legend.truncate(room, overflow="ellipsis", pad=True)
    legend.append(" ")
    legend.append(clock, Style(dim=True))
    return legend


def canvas_text(scene: Scene, width: int, height: int) -> Text:
    """The scene in exactly `width` × `height` cells: the picture, then one line of legend."""
    if width < 1 or height < 1:
        raise ValueError(f"a canvas needs at least 1×1 cells, not {width}×{height}")
    rows = height - 1
    dots = _Dots(2 * width, 4 * rows)
    view = fit(scene.bounds, dots.width, dots.height)
    for index, item in enumerate(scene.items):
        _draw(dots, item, view, index + 1)
    chars, owners = _cells(dots, rows)
    taken = _place_labels(scene, view, chars, owners)
    styles = [Style(color=Color.from_rgb(*color_of(item)), bold=item.fault) for item in scene.items]
    lines: list[Text] = []
    for r in range(rows):
        line = Text(no_wrap=True, overflow="crop")
        start = 0
        for c in range(1, width + 1):
            key = (owners[r][start], (r, start) in taken)
            if c < width and (owners[r][c], (r, c) in taken) == key:
                continue
            piece = "".join(chars[r][start:c])
            owner, is_text = key
            if not owner:
                line.append(piece)
            else:
                style = styles[owner - 1]
                line.append(piece, style + Style(bold=True) if is_text else style)
            start = c
        lines.append(line)
    lines.append(_legend(scene, width))
    return Text("\n", no_wrap=True, overflow="crop").join(lines)


def natural_height(scene: Scene, width: int) -> int:
    """How many lines show the whole scene at `width` cells without empty bands (+ legend)."""
    x_min, y_min, x_max, y_max = scene.bounds
    ratio = (y_max - y_min) / max(x_max - x_min, 1e-9)
    return max(1, math.ceil(2 * width * ratio / 4)) + 1


class SceneCanvas:
    """A Rich renderable of a scene, as large as where it is shown (the plant panel).

    Without a fixed size it takes the width it is offered and the height it is offered, or,
    when none is, the height that keeps the scene's proportions.
    """

    def __init__(
        self, scene: Scene, *, width: int | None = None, height: int | None = None
    ) -> None:
        self.scene = scene
        self.width = width
        self.height = height

    def __rich_console__(self, console: Console, options: ConsoleOptions) -> Iterator[Text]:
        width = self.width or options.max_width
        height = self.height or options.height or natural_height(self.scene, width)
        yield canvas_text(self.scene, width, height)

    def __rich_measure__(self, console: Console, options: ConsoleOptions) -> Measurement:
        width = self.width or options.max_width
        return Measurement(width, width)
