"""The dashboard's pictures in the docs: `docs/dashboard.svg` and `docs/dashboard.png`.

    .venv/bin/python scripts/dashboard_screenshot.py [--out DIR] [--size 140x44]

Runs the dashboard headless (Textual's Pilot) on the assembly cell on plant2d in
commissioning mode, knocks the gripper off its stand 0.5 s in (plant2d's `drop_tool`), waits
until the recovery planner suggests what to do, and saves the screen: Textual's SVG export,
and a PNG of it drawn by CairoSVG (the terminal's font falls back to DejaVu Sans Mono).
"""

from __future__ import annotations

import argparse
import asyncio
import sys
from pathlib import Path

import cairosvg

from seqplan.plant2d.drivers import Plant2D
from seqplan.python_models import load_any_model
from seqplan.runtime.faults import Fault
from seqplan.tui.dashboard.app import Dashboard
from seqplan.tui.dashboard.launch import DashboardOptions, build_cell

ROOT = Path(__file__).resolve().parent.parent
MODEL = ROOT / "examples" / "assembly_cell.yaml"
KNOCK_AT = 0.5
SETTLE = 2.0
"""Seconds of the run after the suggestion, so the picture shows the recovery going on."""


async def screenshot(size: tuple[int, int], limit: float) -> str:
    cell = build_cell(
        load_any_model(MODEL),
        DashboardOptions(plant="plant2d", commissioning=True, no_journal=True),
    )
    assert isinstance(cell.plant, Plant2D)
    app = Dashboard(
        cell.engine, plant_view=cell.plant.world, faults=cell.faults(), commissioning=True
    )
    async with app.run_test(size=size) as pilot:
        loop = asyncio.get_running_loop()
        start = loop.time()
        await pilot.pause(KNOCK_AT)
        cell.plant.inject(Fault(action="drop_tool", target="gripper"))
        while not cell.engine.suggestions:
            if loop.time() - start > limit:
                raise SystemExit(f"no suggestion within {limit:g} s")
            await pilot.pause(0.1)
        await pilot.pause(SETTLE)
        svg = app.export_screenshot()
        app.stop_cell()
        while app.engine_worker is not None and not app.engine_worker.is_finished:
            await pilot.pause(0.1)
    return svg


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs")
    parser.add_argument("--size", default="140x44", help="columns x rows")
    parser.add_argument("--limit", type=float, default=60.0, help="seconds to wait at most")
    args = parser.parse_args()
    columns, rows = (int(n) for n in args.size.split("x"))
    svg = asyncio.run(screenshot((columns, rows), args.limit))
    (args.out / "dashboard.svg").write_text(svg)
    cairosvg.svg2png(bytestring=svg.encode(), write_to=str(args.out / "dashboard.png"), scale=1.5)
    print(f"wrote {args.out / 'dashboard.svg'} and {args.out / 'dashboard.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
