"""The pictures of plant2d show what the scene holds, where it is, in which state.

Scenes are built by hand in a world 8 × 4 m, sized so that the arithmetic stays by hand too:
a canvas 40 cells wide has 80 × 40 dots for the 10 picture lines above its legend, so 10
dots a metre; a picture 400 px wide has 50 px a metre. The expected cells and pixels below
are worked out from the world coordinates, not from the renderers' own transform.
"""

from __future__ import annotations

import io
from dataclasses import replace
from pathlib import Path

import pytest
from PIL import Image, ImageChops, ImageSequence
from rich.cells import cell_len
from rich.console import Console
from rich.measure import Measurement
from rich.style import Style as RichStyle

from seqplan.errors import SeqplanError
from seqplan.plant2d.render_canvas import SceneCanvas, canvas_text
from seqplan.plant2d.render_image import GifRecorder, RenderError, draw_png, picture
from seqplan.plant2d.scene import KINDS, Circle, Item, Polygon, Scene, Segment
from seqplan.plant2d.style import BACKGROUND, FAULT, STYLES, color_of, mark_of

BOUNDS = (0.0, 0.0, 8.0, 4.0)
BLANK = " "
FULL = "⣿"


def box(x0: float, y0: float, x1: float, y1: float) -> Polygon:
    return Polygon(((x0, y0), (x1, y0), (x1, y1), (x0, y1)))


def cell() -> Scene:
    """A belt with two products, photo-eyes (start lit, end dark), an arm holding a tool, an
    operator and a faulty camera. What has a mark sits mid-cell in the 40-cell canvas (a
    dot's boundary would leave its cell to rounding)."""
    return Scene(
        12.5,
        BOUNDS,
        (
            Item("belt", "belt", box(0.5, 1.0, 5.5, 1.4), active=True),
            Item("product", "p1", box(1.0, 1.4, 1.6, 1.9)),
            Item("product", "p2", box(3.0, 1.4, 3.6, 1.9)),
            Item("sensor", "eye_start", Circle((0.9, 2.2), 0.1), active=True),
            Item("sensor", "eye_end", Circle((5.3, 2.2), 0.1)),
            Item("arm", "arm", Segment((7.0, 0.2), (6.5, 2.8), 0.08)),
            Item("tool", "gripper", box(6.3, 2.8, 6.7, 3.2), active=True, label="gripper"),
            Item("operator", "op", Circle((2.5, 3.0), 0.25), label="operator"),
            Item("camera", "camera", Circle((4.5, 3.3), 0.3), fault=True),
        ),
    )


def alone(*items: Item) -> Scene:
    return Scene(0.0, BOUNDS, items)


def picture_lines(scene: Scene, width: int = 40, height: int = 11) -> list[str]:
    return canvas_text(scene, width, height).plain.split("\n")[:-1]


def dots(char: str) -> int:
    return 0 if char == BLANK else bin(ord(char) - 0x2800).count("1")


def cell_colors(scene: Scene, width: int = 40, height: int = 11) -> list[list[RichStyle]]:
    """The style of every cell of the canvas, as a true-colour terminal gets it."""
    console = Console(width=width, color_system="truecolor", file=io.StringIO())
    lines = console.render_lines(canvas_text(scene, width, height), pad=False)
    return [
        [segment.style or RichStyle() for segment in line for _ in segment.text] for line in lines
    ]


def rgb(style: RichStyle) -> tuple[int, int, int] | None:
    return None if style.color is None else style.color.get_truecolor()


# --- the style table ---------------------------------------------------------------------


def test_every_kind_has_a_style_and_no_other() -> None:
    assert set(STYLES) == set(KINDS)


def test_kinds_states_and_faults_look_different() -> None:
    plain = [style.color for style in STYLES.values()]
    assert len(set(plain)) == len(plain)
    for kind, style in STYLES.items():
        assert style.active_color != style.color, kind
        assert FAULT not in (style.color, style.active_color) and style.color != BACKGROUND, kind
        assert cell_len(style.mark) <= 1 and cell_len(style.active_mark) <= 1, kind


def test_state_is_told_by_colour_and_by_mark() -> None:
    eye = Item("sensor", "eye", Circle((0, 0), 0.1))
    lit, stuck = replace(eye, active=True), replace(eye, fault=True, active=True)
    assert (color_of(eye), color_of(lit), color_of(stuck)) == (
        STYLES["sensor"].color,
        STYLES["sensor"].active_color,
        FAULT,
    )
    assert (mark_of(eye), mark_of(lit), mark_of(stuck)) == ("○", "●", "✖●")


# --- the terminal canvas -----------------------------------------------------------------


@pytest.mark.parametrize(("width", "height"), [(40, 11), (120, 40), (23, 7), (80, 24), (1, 1)])
def test_the_canvas_fills_exactly_the_cells_it_is_given(width: int, height: int) -> None:
    lines = canvas_text(cell(), width, height).plain.split("\n")
    assert len(lines) == height
    assert [cell_len(line) for line in lines] == [width] * height


def test_a_box_covers_its_cells_at_the_worlds_scale_with_y_up() -> None:
    """A 1 m square with its lower left corner at (1, 1): dots 10–19 across, and 20–29 down
    from the top (y up); the cells 5–9 across and 5–7 down, the last only its top half."""
    lines = picture_lines(alone(Item("product", "p", box(1.0, 1.0, 2.0, 2.0))))
    expected = [BLANK * 40] * 10
    expected[5] = expected[6] = BLANK * 5 + FULL * 5 + BLANK * 30
    expected[7] = BLANK * 5 + "⠛" * 5 + BLANK * 30
    assert lines == expected


@pytest.mark.parametrize(("width", "height", "left", "top"), [(40, 21, 5, 10), (80, 11, 25, 5)])
def test_a_canvas_of_another_shape_keeps_the_worlds_proportions_centred(
    width: int, height: int, left: int, top: int
) -> None:
    """20 lines are 80 dots for the 4 m: still 10 dots a metre, the world 5 lines down; 80
    cells are 160 dots for the 8 m: 10 a metre, the world 20 cells right."""
    lines = picture_lines(alone(Item("product", "p", box(1.0, 1.0, 2.0, 2.0))), width, height)
    painted = {(r, c) for r, line in enumerate(lines) for c, ch in enumerate(line) if ch != BLANK}
    assert painted == {(r, c) for r in range(top, top + 3) for c in range(left, left + 5)}
    assert lines[top + 2][left : left + 5] == "⠛" * 5


def test_a_disc_is_filled_round_inside_its_square() -> None:
    """Radius 0.5 m at (4, 2): 5 dots around dot (40, 20), so about 25π dots in cells 17–22
    across and 3–6 down, with the four cells at its centre full."""
    lines = picture_lines(alone(Item("product", "p", Circle((4.0, 2.0), 0.5))))
    painted = {(r, c) for r, line in enumerate(lines) for c, ch in enumerate(line) if ch != BLANK}
    assert painted <= {(r, c) for r in range(3, 7) for c in range(17, 23)}
    assert all(lines[r][c] == FULL for r in (4, 5) for c in (19, 20))
    assert 70 <= sum(dots(ch) for line in lines for ch in line) <= 88
    assert lines[3][17] != FULL and lines[6][22] != FULL


def test_a_segment_is_drawn_with_its_thickness() -> None:
    """A 0.1 m radius is 1 dot each side of dot row 10: the two middle dot rows of cell row 2."""
    lines = picture_lines(alone(Item("arm", "arm", Segment((1.0, 3.0), (7.0, 3.0), 0.1))))
    assert lines[2][5:35] == "⠶" * 30
    assert lines[2][:4].strip() == "" and lines[2][36:].strip() == ""
    assert all(line.strip() == "" for r, line in enumerate(lines) if r != 2)


def test_a_thin_slanted_segment_leaves_no_gap() -> None:
    lines = picture_lines(alone(Item("arm", "arm", Segment((1.0, 1.0), (7.0, 3.0)))))
    columns = {c for line in lines for c, ch in enumerate(line) if ch != BLANK}
    assert set(range(5, 35)) <= columns


def test_an_item_smaller_than_a_dot_still_shows() -> None:
    lines = picture_lines(alone(Item("product", "p", Circle((2.02, 2.02), 0.01))))
    painted = [(r, c) for r, line in enumerate(lines) for c, ch in enumerate(line) if ch != BLANK]
    assert painted == [(4, 10)]
    assert dots(lines[4][10]) == 1


def test_a_zone_is_an_outline_that_hides_nothing_inside() -> None:
    lines = picture_lines(alone(Item("zone", "zone", box(1.0, 0.4, 7.0, 3.6))))
    assert lines[6][6:34].strip() == ""
    assert lines[6][5] != BLANK and lines[6][34] != BLANK
    assert lines[5][20] == "△"
    # A round zone of 1.5 m (15 dots) at (4, 2): a ring round an empty middle.
    lines = picture_lines(alone(Item("zone", "zone", Circle((4.0, 2.0), 1.5))))
    assert lines[5][13:20].strip() == "" and lines[5][21:27].strip() == ""
    assert lines[5][12] != BLANK and lines[5][27] != BLANK


def test_a_cell_shows_only_the_front_items_dots_in_its_colour() -> None:
    """A product over the belt's top two cell rows: in those cells only the product's dots
    show, not the belt's around them, so the product keeps its shape."""
    scene = alone(
        Item("belt", "belt", box(0.0, 0.8, 8.0, 2.4)),
        Item("product", "p", box(2.0, 1.8, 2.4, 2.2)),
    )
    lines = picture_lines(scene)
    colors = cell_colors(scene)
    assert lines[4][10:12] == "⣤⣤" and lines[5][10:12] == "⠛⠛"
    assert lines[4][9] == lines[5][9] == lines[5][12] == FULL
    assert rgb(colors[5][10]) == STYLES["product"].color
    assert rgb(colors[5][9]) == STYLES["belt"].color


def test_items_are_coloured_by_kind_and_state() -> None:
    colors = cell_colors(cell())
    lines = picture_lines(cell())
    # p1 covers dots 10–15 × 21–25 (cells 5–7, rows 5–6); the belt starts at dot row 26.
    assert rgb(colors[5][6]) == STYLES["product"].color and lines[5][6] != BLANK
    assert rgb(colors[7][10]) == STYLES["belt"].active_color
    assert rgb(colors[4][4]) == STYLES["sensor"].active_color
    assert rgb(colors[4][26]) == STYLES["sensor"].color
    assert rgb(colors[1][21]) == rgb(colors[2][22]) == FAULT


def test_marks_say_the_state_without_colour() -> None:
    """The eyes at (0.9, 2.2) and (5.3, 2.2) are at cells (4, 4) and (4, 26), the camera at
    (4.5, 3.3) at (1, 22); what is printed there changes with the state."""
    scene = cell()
    lines = picture_lines(scene)
    assert (lines[4][4], lines[4][26], lines[1][22:24]) == ("●", "○", "✖◇")
    swapped = replace(
        scene,
        items=tuple(replace(item, active=not item.active) for item in scene.items),
    )
    lines = picture_lines(swapped)
    assert (lines[4][4], lines[4][26], lines[1][22:24]) == ("○", "●", "✖◆")


def test_labels_follow_their_mark_and_stay_inside() -> None:
    lines = picture_lines(cell())
    # The operator at (2.5, 3.0) is cell (2, 12); the gripper at (6.5, 3.0) would run past the
    # right edge from cell (2, 32), so it moves left; its row is the operator's, both fit.
    assert lines[2][12:22] == "☺ operator"
    assert lines[2][31:] == "▣ gripper"


def test_a_label_that_does_not_fit_moves_to_the_next_line() -> None:
    scene = alone(
        Item("tool", "a", Circle((2.1, 1.8), 0.1), label="first"),
        Item("tool", "b", Circle((2.3, 1.8), 0.1), label="second"),
    )
    lines = picture_lines(scene)
    # Front to back: "b" (drawn last) keeps the item's line, "a" goes one line up.
    assert lines[5][11:19] == "□ second"
    assert lines[4][10:17] == "□ first"


def test_an_item_outside_the_bounds_shown_leaves_no_mark_at_the_edge() -> None:
    lines = picture_lines(alone(Item("operator", "op", Circle((9.0, 2.0), 0.2), label="op")))
    assert all(line.strip() == "" for line in lines)


def test_the_legend_lists_the_sensors_and_the_faults_and_the_time() -> None:
    legend = canvas_text(cell(), 60, 11).plain.split("\n")[-1]
    assert legend == "eye_start ●  eye_end ○  ✖◇ camera".ljust(51) + " t 12.5 s"


def test_a_long_legend_is_cut_and_keeps_the_time() -> None:
    legend = canvas_text(cell(), 30, 11).plain.split("\n")[-1]
    assert legend == "eye_start ●  eye_end… t 12.5 s"
    assert cell_len(legend) == 30


def test_the_renderable_takes_the_size_it_is_offered() -> None:
    console = Console(width=30, file=io.StringIO())
    canvas = SceneCanvas(cell())
    # 30 cells are 60 dots across; the 8 × 4 m world is then 30 dots (8 lines) tall, + legend.
    console.print(canvas)
    output = console.file.getvalue()  # type: ignore[attr-defined]
    assert [cell_len(line) for line in output.splitlines()] == [30] * 9
    (text,) = canvas.__rich_console__(console, console.options.update(height=12))
    assert len(text.plain.split("\n")) == 12
    fixed = SceneCanvas(cell(), width=25, height=6)
    assert Measurement.get(console, console.options, fixed) == Measurement(25, 25)


# --- the PNG -----------------------------------------------------------------------------


def at(image: Image.Image, x: float, y: float) -> tuple[int, ...]:
    """The pixel at world (x, y) of a 400 px picture of BOUNDS: 50 px a metre, y up."""
    pixel = image.getpixel((round(x * 50), round(200 - y * 50)))
    assert isinstance(pixel, tuple)
    return pixel


def brightest(image: Image.Image) -> int:
    """The brightest pixel's channel sum: text (anti-aliased, so never exactly TEXT) is there."""
    return max(
        sum(color) if isinstance(color, tuple) else int(color)
        for _, color in image.getcolors(65536) or []
    )


def test_the_png_shows_each_item_in_its_colour_where_it_is(tmp_path: Path) -> None:
    path = tmp_path / "cell.png"
    draw_png(cell(), path, width_px=400)
    with Image.open(path) as image:
        assert image.format == "PNG" and image.width == 400 and image.height > 200
        shot = image.convert("RGB")
    assert at(shot, 1.3, 1.65) == STYLES["product"].color
    assert at(shot, 3.3, 1.65) == STYLES["product"].color
    assert at(shot, 4.5, 1.2) == STYLES["belt"].active_color
    assert at(shot, 0.9, 2.2) == STYLES["sensor"].active_color
    assert at(shot, 5.3, 2.2) == STYLES["sensor"].color
    assert at(shot, 6.75, 1.5) == STYLES["arm"].color
    assert at(shot, 6.5, 3.0) == STYLES["tool"].active_color
    assert at(shot, 2.5, 3.0) == STYLES["operator"].color
    assert at(shot, 4.5, 3.3) == FAULT
    for empty in ((3.0, 0.5), (7.5, 2.0), (2.3, 2.5), (5.8, 1.2)):
        assert at(shot, *empty) == BACKGROUND


def test_the_time_is_in_the_top_left_corner() -> None:
    early, late = picture(cell(), 400), picture(replace(cell(), time=99.0), 400)
    changed = ImageChops.difference(early, late).getbbox()
    assert changed is not None
    left, top, right, bottom = changed
    assert left < 20 and top < 20 and right < 120 and bottom < 30
    assert brightest(early.crop(changed)) > 3 * 180


def test_a_label_is_drawn_above_its_item() -> None:
    scene = cell()
    unlabelled = replace(
        scene, items=tuple(replace(item, label="") for item in scene.items if not item.fault)
    )
    labelled = replace(unlabelled, items=(*unlabelled.items[:-1], scene.named("op")))
    changed = ImageChops.difference(picture(unlabelled, 400), picture(labelled, 400)).getbbox()
    assert changed is not None
    left, top, right, bottom = changed
    # The operator's disc spans x 112–138 and y 37–63 px: the label sits just above it.
    assert left < 125 < right and bottom <= 37 and top > 15


def test_the_legend_strip_shows_the_sensor_states() -> None:
    image = picture(cell(), 400)
    strip = image.crop((0, 201, 400, image.height))
    colors = {color for _, color in strip.getcolors(65536) or []}
    assert {STYLES["sensor"].active_color, STYLES["sensor"].color} <= colors
    assert brightest(strip) > 3 * 180
    dark = picture(replace(cell(), items=cell().items[:3]), 400).crop((0, 201, 400, image.height))
    assert STYLES["sensor"].active_color not in {c for _, c in dark.getcolors(65536) or []}


@pytest.mark.parametrize("where", ["missing/cell.png", "file.txt/cell.png"])
def test_a_png_that_cannot_be_written_is_a_clear_error(tmp_path: Path, where: str) -> None:
    (tmp_path / "file.txt").write_text("")
    with pytest.raises(RenderError, match=r"cannot write .*cell\.png") as raised:
        draw_png(cell(), tmp_path / where)
    assert isinstance(raised.value, SeqplanError)


# --- the GIF -----------------------------------------------------------------------------


def moving(steps: int, dt: float = 0.1) -> list[Scene]:
    """p1 carried 0.5 m along the belt per step (p2 taken off, to leave it the way)."""
    scene = cell()
    p1 = scene.named("p1")
    return [
        replace(
            scene,
            time=k * dt,
            items=tuple(
                replace(item, shape=box(1.0 + k * 0.5, 1.4, 1.6 + k * 0.5, 1.9))
                if item is p1
                else item
                for item in scene.items
                if item.name != "p2"
            ),
        )
        for k in range(steps)
    ]


def frames(path: Path) -> list[Image.Image]:
    with Image.open(path) as gif:
        return [frame.convert("RGB") for frame in ImageSequence.Iterator(gif)]


def test_the_gif_has_a_frame_per_scene_and_shows_the_motion(tmp_path: Path) -> None:
    recorder = GifRecorder(width_px=400)
    for scene in moving(6):
        recorder.add(scene)
    recorder.save(tmp_path / "run.gif")
    shown = frames(tmp_path / "run.gif")
    assert len(shown) == 6
    # Under the belt's empty stretch at x 1.3 first, at x 3.8 (1.3 + 5 × 0.5) last.
    assert at(shown[0], 1.3, 1.65) == STYLES["product"].color
    assert at(shown[-1], 1.3, 1.65) == BACKGROUND
    assert at(shown[0], 3.8, 1.65) == BACKGROUND
    assert at(shown[-1], 3.8, 1.65) == STYLES["product"].color
    assert at(shown[0], 4.5, 3.3) == at(shown[-1], 4.5, 3.3) == FAULT
    with Image.open(tmp_path / "run.gif") as gif:
        assert gif.info["duration"] == 100 and gif.info["loop"] == 0


def test_the_gif_keeps_one_scene_in_every(tmp_path: Path) -> None:
    recorder = GifRecorder(every=3, width_px=200)
    for scene in moving(10):
        recorder.add(scene)
    assert len(recorder) == 4
    recorder.save(tmp_path / "run.gif")
    assert len(frames(tmp_path / "run.gif")) == 4
    with Image.open(tmp_path / "run.gif") as gif:
        assert gif.info["duration"] == 300


def test_a_full_recorder_drops_every_other_frame_and_keeps_the_whole_run(tmp_path: Path) -> None:
    """Four frames at most: of ten scenes, 0 1 2 3, then 0 2 4 6, then 0 4 8."""
    recorder = GifRecorder(width_px=400, max_frames=4)
    scenes = moving(10)
    for scene in scenes:
        recorder.add(scene)
        assert len(recorder) <= 4
    assert len(recorder) == 3
    recorder.save(tmp_path / "run.gif")
    shown = frames(tmp_path / "run.gif")
    assert len(shown) == 3
    kept = (0, 4, 8)
    for frame, k in zip(shown, kept, strict=True):
        for other in kept:
            is_product = at(frame, 1.3 + 0.5 * other, 1.65) == STYLES["product"].color
            assert is_product == (other == k), (k, other)
    with Image.open(tmp_path / "run.gif") as gif:
        assert gif.info["duration"] == 400


def test_frames_faster_than_a_viewer_shows_are_slowed_to_50_a_second() -> None:
    recorder = GifRecorder(width_px=100)
    for scene in moving(3, dt=1 / 120):
        recorder.add(scene)
    assert recorder.frame_ms() == 20


def test_a_gif_that_cannot_be_written_is_a_clear_error(tmp_path: Path) -> None:
    recorder = GifRecorder(width_px=100)
    with pytest.raises(RenderError, match="no frame"):
        recorder.save(tmp_path / "run.gif")
    recorder.add(cell())
    with pytest.raises(RenderError, match=r"cannot write .*run\.gif"):
        recorder.save(tmp_path / "missing" / "run.gif")
