"""The cell as a picture: a PNG snapshot of one `Scene`, and an animated GIF of a run.

Both draw through `picture`, so a snapshot is exactly one frame of the animation. The
recorder keeps its frames small (palette images of a fixed palette) and bounded: when it is
full it drops every other frame and keeps one scene in twice as many from then on, so a run
of any length gives an animation of its whole length.
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

from PIL import Image, ImageDraw, ImageFont

from seqplan.errors import SeqplanError
from seqplan.plant2d.scene import Circle, Item, Scene, Segment
from seqplan.plant2d.style import (
    BACKGROUND,
    FAULT,
    RGB,
    STYLES,
    TEXT,
    View,
    center,
    color_of,
    fit,
)

Font = ImageFont.FreeTypeFont | ImageFont.ImageFont
Box = tuple[float, float, float, float]


class RenderError(SeqplanError):
    """A picture could not be written (a missing folder, no permission, a full disk)."""


@functools.cache
def _font(size: int) -> Font:
    return ImageFont.load_default(size=size)


def _darker(color: RGB) -> RGB:
    r, g, b = color
    return (r * 3 // 5, g * 3 // 5, b * 3 // 5)


def _draw_item(draw: ImageDraw.ImageDraw, item: Item, view: View) -> None:
    """One item, filled in its colour with a darker rim, or a thick rim only for areas."""
    color = color_of(item)
    if STYLES[item.kind].filled:
        fill, rim, rim_width = color, _darker(color), 1
    else:
        fill, rim, rim_width = None, color, max(2, round(view.scale * 0.02))
    shape = item.shape
    if isinstance(shape, Circle):
        x, y = view.point(shape.center)
        r = max(2.0, view.length(shape.radius))
        draw.ellipse((x - r, y - r, x + r, y + r), fill=fill, outline=rim, width=rim_width)
    elif isinstance(shape, Segment):
        a, b = view.point(shape.a), view.point(shape.b)
        r = max(1.0, view.length(shape.radius))
        draw.line([a, b], fill=color, width=round(2 * r))
        for x, y in (a, b):
            draw.ellipse((x - r, y - r, x + r, y + r), fill=color)
    else:
        points = [view.point(p) for p in shape.points]
        draw.polygon(points, fill=fill, outline=rim, width=rim_width)


def _plate(
    draw: ImageDraw.ImageDraw, xy: tuple[float, float], text: str, font: Font, anchor: str
) -> Box:
    """Where a text goes, with a margin: the dark plate drawn under it."""
    left, top, right, bottom = draw.textbbox(xy, text, font=font, anchor=anchor)
    return (left - 2, top - 1, right + 2, bottom + 1)


def _overlaps(box: Box, boxes: list[Box]) -> bool:
    return any(
        box[0] < other[2] and other[0] < box[2] and box[1] < other[3] and other[1] < box[3]
        for other in boxes
    )


def _labels(draw: ImageDraw.ImageDraw, scene: Scene, view: View, font: Font) -> None:
    """Each label above its item (below when that spot is taken), on a dark plate; a faulty
    item's label is red and says so. Faults first, then front to back, as in the canvas."""
    taken: list[Box] = []
    order = sorted(range(len(scene.items)), key=lambda i: (not scene.items[i].fault, -i))
    for index in order:
        item = scene.items[index]
        text = " ".join(filter(None, (item.label, "FAULT" if item.fault else "")))
        if not text:
            continue
        x, _ = view.point(center(item.shape))
        top, bottom = _extent(item, view)
        for anchor, y in (("mb", top - 3), ("mt", bottom + 3)):
            box = _plate(draw, (x, y), text, font, anchor)
            if not _overlaps(box, taken):
                draw.rectangle(box, fill=BACKGROUND)
                color = FAULT if item.fault else TEXT
                draw.text((x, y), text, fill=color, font=font, anchor=anchor)
                taken.append(box)
                break


def _extent(item: Item, view: View) -> tuple[float, float]:
    """The top and bottom pixel rows of an item."""
    shape = item.shape
    if isinstance(shape, Circle):
        _, y = view.point(shape.center)
        r = max(2.0, view.length(shape.radius))
        return (y - r, y + r)
    if isinstance(shape, Segment):
        r = view.length(shape.radius)
        ys = [view.point(shape.a)[1], view.point(shape.b)[1]]
    else:
        r = 0.0
        ys = [view.point(p)[1] for p in shape.points]
    return (min(ys) - r, max(ys) + r)


def _legend(draw: ImageDraw.ImageDraw, scene: Scene, top: int, width: int, size: int) -> None:
    """The strip below the picture: each sensor on/off/FAULT, then a swatch per kind shown."""
    font = _font(size)
    entries = [
        (color_of(item), f"{item.name} {'on' if item.active else 'off'}{' FAULT' * item.fault}")
        for item in scene.items
        if item.kind == "sensor"
    ]
    kinds = dict.fromkeys(item.kind for item in scene.items if item.kind != "sensor")
    entries += [(STYLES[kind].color, kind) for kind in kinds]
    x, y = 6.0, top + 4 + size / 2
    for color, text in entries:
        right = x + size + draw.textlength(text, font=font)
        if right > width - 4:
            break
        draw.rectangle((x, y - size / 3, x + size * 2 / 3, y + size / 3), fill=color)
        draw.text((x + size, y), text, fill=TEXT, font=font, anchor="lm")
        x = right + size


def picture(scene: Scene, width_px: int) -> Image.Image:
    """The scene `width_px` wide at the world's aspect ratio, with the time in the top left
    corner and a legend strip below (the one drawing behind the PNG and every GIF frame)."""
    x_min, y_min, x_max, y_max = scene.bounds
    height = max(1, round(width_px * (y_max - y_min) / max(x_max - x_min, 1e-9)))
    size = max(9, width_px // 70)
    font = _font(size)
    image = Image.new("RGB", (width_px, height + 2 * size + 8), BACKGROUND)
    draw = ImageDraw.Draw(image)
    view = fit(scene.bounds, width_px, height)
    for item in scene.items:
        _draw_item(draw, item, view)
    _labels(draw, scene, view, font)
    draw.line([(0, height), (width_px, height)], fill=_darker(TEXT))
    clock = f"t = {scene.time:.2f} s"
    draw.rectangle(_plate(draw, (6, 4), clock, font, "la"), fill=BACKGROUND)
    draw.text((6, 4), clock, fill=TEXT, font=font, anchor="la")
    _legend(draw, scene, height, width_px, size)
    return image


def _save(image: Image.Image, path: Path, kind: str, **params: Any) -> None:
    try:
        image.save(path, kind, **params)
    except OSError as error:
        raise RenderError(f"cannot write {path}: {error.strerror or error}") from error


def draw_png(scene: Scene, path: str | Path, *, width_px: int = 960) -> None:
    """A snapshot of the scene as a PNG file; RenderError when it cannot be written."""
    _save(picture(scene, width_px), Path(path), "PNG")


def _palette() -> Image.Image:
    """One palette for every frame: the table's colours, their rims, and a grey ramp for the
    text's anti-aliasing; quantizing to it is fast and keeps colours exact across frames."""
    colors = [BACKGROUND, TEXT, FAULT, _darker(TEXT)]
    for style in STYLES.values():
        colors += [
            style.color,
            style.active_color,
            _darker(style.color),
            _darker(style.active_color),
        ]
    colors += [(v, v, v) for v in range(0, 256, 16)]
    unique = list(dict.fromkeys(colors))[:256]
    flat = [channel for color in unique for channel in color]
    palette = Image.new("P", (1, 1))
    palette.putpalette(flat + flat[:3] * (256 - len(unique)))
    return palette


class GifRecorder:
    """Collects frames of a run and writes them as an animated GIF.

    `add` may be called every step: it keeps one scene in `every` (more once the recorder
    has been full), so memory stays below `max_frames` small palette frames. The GIF plays
    in real time, but at most 50 frames a second, which is what viewers show.
    """

    def __init__(self, *, every: int = 1, width_px: int = 480, max_frames: int = 240) -> None:
        if every < 1 or max_frames < 2:
            raise ValueError("a recorder keeps one scene in `every` ≥ 1, up to `max_frames` ≥ 2")
        self.width_px = width_px
        self.max_frames = max_frames
        self._stride = every
        self._seen = 0
        self._frames: list[Image.Image] = []
        self._times: list[float] = []
        self._palette = _palette()

    def __len__(self) -> int:
        return len(self._frames)

    def add(self, scene: Scene) -> None:
        seen = self._seen
        self._seen += 1
        if seen % self._stride:
            return
        if len(self._frames) == self.max_frames:
            self._frames = self._frames[::2]
            self._times = self._times[::2]
            self._stride *= 2
            if seen % self._stride:
                return
        frame = picture(scene, self.width_px)
        self._frames.append(frame.quantize(palette=self._palette, dither=Image.Dither.NONE))
        self._times.append(scene.time)

    def frame_ms(self) -> int:
        """How long each frame shows: the simulated time between frames, in 10 ms steps."""
        if len(self._times) < 2:
            return 100
        step = (self._times[-1] - self._times[0]) / (len(self._times) - 1)
        return max(20, min(5000, round(step * 100) * 10))

    def save(self, path: str | Path) -> None:
        """The animation; RenderError when nothing was recorded or it cannot be written."""
        if not self._frames:
            raise RenderError(f"cannot write {path}: no frame was recorded")
        first, *rest = self._frames
        _save(
            first,
            Path(path),
            "GIF",
            save_all=True,
            append_images=rest,
            duration=self.frame_ms(),
            loop=0,
        )
