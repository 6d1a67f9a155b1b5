"""How long the plant's pictures take to draw (median of a few runs).

    .venv/bin/python benchmarks/render_bench.py [--runs N]

The dashboard redraws its plant panel a few times a second, so the braille canvas has to
take well under 20 ms at 120×40 cells. The scene is made up by hand to look like the
assembly cell (60 items: belt, products, eyes, a two-link arm, tools on stands, an AGV with
an engine and its bolts, an operator in a zone), so the numbers do not need the physics.
Prints a Markdown table.
"""

from __future__ import annotations

import argparse
import io
import statistics
import time
from collections.abc import Callable

from rich.console import Console

from seqplan.plant2d.render_canvas import SceneCanvas, canvas_text
from seqplan.plant2d.render_image import GifRecorder, picture
from seqplan.plant2d.scene import Circle, Item, Polygon, Scene, Segment


def box(x0: float, y0: float, x1: float, y1: float) -> Polygon:
    return Polygon(((x0, y0), (x1, y0), (x1, y1), (x0, y1)))


def assembly_like() -> Scene:
    items = [
        Item("zone", "zone", box(5.0, 0.2, 7.8, 3.8), active=True, label="zone"),
        Item("belt", "belt", box(0.3, 1.0, 4.8, 1.3), active=True, label="conveyor"),
        Item("bin", "bin", box(0.2, 0.1, 0.9, 0.6), label="bin"),
        Item("sensor", "eye_start", Circle((0.5, 1.45), 0.05), active=True),
        Item("sensor", "eye_end", Circle((4.6, 1.45), 0.05)),
        Item("stand", "stand_grip", box(3.0, 3.0, 3.4, 3.2)),
        Item("stand", "stand_nut", box(3.8, 3.0, 4.2, 3.2)),
        Item("tool", "nutrunner", box(3.9, 3.2, 4.1, 3.5), label="nutrunner"),
        Item("agv", "agv", box(5.4, 0.3, 7.4, 0.7), label="AGV"),
        Item("engine", "engine", box(5.6, 0.7, 7.2, 1.9), label="engine"),
        Item("camera", "camera", Circle((6.4, 3.6), 0.12)),
        Item("operator", "operator", Circle((7.5, 2.6), 0.2), label="operator"),
    ]
    items += [
        Item("bolt", f"bolt_b{k}", Circle((5.8 + 0.4 * k, 1.7), 0.05), active=k % 2 == 0)
        for k in range(4)
    ]
    items += [
        Item("product", f"p{k}", box(0.4 + 0.1 * k, 1.3, 0.48 + 0.1 * k, 1.4)) for k in range(42)
    ]
    items += [
        Item("arm", "link1", Segment((4.8, 2.0), (5.6, 2.8), 0.06)),
        Item("arm", "link2", Segment((5.6, 2.8), (6.2, 2.1), 0.05)),
    ]
    return Scene(123.4, (0.0, 0.0, 8.0, 4.0), tuple(items))


def median_ms(work: Callable[[], object], runs: int) -> float:
    times = []
    for _ in range(runs):
        started = time.perf_counter()
        work()
        times.append(time.perf_counter() - started)
    return statistics.median(times) * 1000


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=30)
    runs = parser.parse_args().runs
    scene = assembly_like()

    def to_terminal(width: int, height: int) -> None:
        console = Console(file=io.StringIO(), width=width, color_system="truecolor")
        console.print(SceneCanvas(scene, width=width, height=height))

    recorder = GifRecorder()
    rows = [
        ("canvas 120×40 (Text)", lambda: canvas_text(scene, 120, 40)),
        ("canvas 120×40 to a true-colour terminal", lambda: to_terminal(120, 40)),
        ("canvas 80×24 (Text)", lambda: canvas_text(scene, 80, 24)),
        ("PNG picture 960 px", lambda: picture(scene, 960)),
        ("GIF frame 480 px (drawn and quantized)", lambda: recorder.add(scene)),
    ]
    print(f"{len(scene.items)} items, median of {runs} runs\n")
    print("| what | ms |\n|---|---:|")
    for name, work in rows:
        print(f"| {name} | {median_ms(work, runs):.1f} |")


if __name__ == "__main__":
    main()
