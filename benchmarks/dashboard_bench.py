"""Does the dashboard keep answering keys while the engine floods it with events?

    .venv/bin/python benchmarks/dashboard_bench.py [--rate N] [--seconds S]

The dashboard runs headless (Textual's Pilot, 160×50) on the assembly cell while a task
publishes `--rate` events per second on the engine's bus (1,000 by default, well above what
a cell makes); every 100 ms a key switches the focused panel, and the time from the key to
the focus having moved is measured. Issue 12 asks for input handled within 50 ms at 1,000
events per second. Prints a Markdown table: keys, median, 95th percentile and slowest
latency, redraws per second, events seen and skipped.
"""

from __future__ import annotations

import argparse
import asyncio
import statistics
import sys
import time
from pathlib import Path

from seqplan.python_models import load_any_model
from seqplan.runtime import events as ev
from seqplan.tui.dashboard.app import Dashboard
from seqplan.tui.dashboard.launch import DashboardOptions, build_cell
from seqplan.tui.dashboard.panels import RowTable

ROOT = Path(__file__).resolve().parent.parent


async def flood(app: Dashboard, rate: float, stop: asyncio.Event) -> None:
    """`rate` events a second, in bursts every 10 ms."""
    burst = max(1, round(rate / 100))
    n = 0
    while not stop.is_set():
        for _ in range(burst):
            n += 1
            app.engine.bus.publish(
                ev.OperationBlocked(float(n), operation="lift_frame", reason="x")
            )
        await asyncio.sleep(0.01)


PAGES = {"intentions": 1, "operations": 2, "variables": 5, "log": 6}


async def measure(rate: float, seconds: float, *, focus: bool) -> dict[str, float]:
    model = load_any_model(ROOT / "examples" / "assembly_cell.yaml")
    cell = build_cell(model, DashboardOptions(no_journal=True))
    app = Dashboard(cell.engine)
    latencies: list[float] = []
    async with app.run_test(size=(160, 50)) as pilot:
        await pilot.pause(1.0)
        stop = asyncio.Event()
        flooding = asyncio.create_task(flood(app, rate, stop))
        redraws, started = app.redraws, time.perf_counter()
        panels = ["intentions", "operations", "variables", "log"]
        log = app.query_one("#log", RowTable)
        for i in range(int(seconds * 10)):
            pressed = time.perf_counter()
            if focus:  # a key that moves the focus to another panel
                target = panels[i % len(panels)]
                app.simulate_key(str(PAGES[target]))  # as the terminal driver posts a key
                while app.focused is None or app.focused.id != target:
                    await asyncio.sleep(0.001)
            else:  # a key that changes one thing (the log's follow mode)
                following = log.follow
                app.simulate_key("l")
                give_up = time.perf_counter() + 2.0
                while log.follow == following and time.perf_counter() < give_up:
                    await asyncio.sleep(0.001)
            latencies.append(time.perf_counter() - pressed)
            await asyncio.sleep(0.1)
        elapsed = time.perf_counter() - started
        stop.set()
        await flooding
        result = {
            "keys": len(latencies),
            "median_ms": statistics.median(latencies) * 1000,
            "p95_ms": sorted(latencies)[int(len(latencies) * 0.95) - 1] * 1000,
            "max_ms": max(latencies) * 1000,
            "redraws_per_s": (app.redraws - redraws) / elapsed,
            "events": app.digest.events,
            "skipped": app.digest.dropped,
        }
        app.stop_cell()
        while app.engine_worker is not None and not app.engine_worker.is_finished:
            await pilot.pause(0.1)
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rate", type=float, default=1000.0, help="events per second")
    parser.add_argument("--seconds", type=float, default=5.0)
    args = parser.parse_args()
    results = [asyncio.run(measure(args.rate, args.seconds, focus=f)) for f in (False, True)]
    out = sys.__stdout__  # Textual's headless app leaves `sys.stdout` captured behind it
    assert out is not None
    out.write("| key | events/s | keys | median | p95 | slowest | redraws/s | events | skipped |\n")
    out.write("|---|---:|---:|---:|---:|---:|---:|---:|---:|\n")
    for name, r in zip(("l (follow)", "1-6 (focus)"), results, strict=True):
        out.write(
            f"| {name} | {args.rate:g} | {r['keys']:.0f} | {r['median_ms']:.1f} ms"
            f" | {r['p95_ms']:.1f} ms | {r['max_ms']:.1f} ms | {r['redraws_per_s']:.1f}"
            f" | {r['events']:.0f} | {r['skipped']:.0f} |\n"
        )


if __name__ == "__main__":
    main()
