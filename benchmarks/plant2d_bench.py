"""How much faster than real time plant2d simulates the assembly cell (issue 11, item 7:
at least 20x at dt = 1/120 s).

Run: .venv/bin/python benchmarks/plant2d_bench.py [--repeat N]

1. The plant alone: the goal values of a nominal run of examples/assembly_cell.yaml (one
   engine run on virtual time records them) are replayed on a fresh world at their times,
   stepping it at its layout's dt and reading every sensor after each frame of
   `FRAME_STEPS` steps, as the drivers do; simulated seconds per wall second (best and
   median of N replays).
2. The whole run: the engine and the plant on virtual time, from start to `done` (planning
   included, inline, as `seqplan run --virtual` does); simulated seconds per wall second.

Prints a Markdown table for docs/performance.md and writes
benchmarks/results/plant2d_bench.json.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import statistics
import sys
import time
from pathlib import Path
from typing import Any

from reporting import environment

from seqplan import load_model
from seqplan.backends.guards import guarded
from seqplan.plant2d.drivers import FRAME_STEPS
from seqplan.plant2d.layout import load_layout
from seqplan.plant2d.world import World
from seqplan.runtime import events as ev
from seqplan.runtime.clock import virtual_event_loop
from seqplan.tui.run import build_plant2d_engine

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "benchmarks" / "results" / "plant2d_bench.json"
ASSEMBLY = ROOT / "examples" / "assembly_cell.yaml"
LAYOUT = ROOT / "examples" / "assembly_cell.plant2d.yaml"


def whole_run() -> tuple[float, float, list[tuple[float, str, Any]]]:
    """One nominal run: its simulated seconds, its wall seconds and the goal values sent
    (time, variable, value)."""
    model = guarded(load_model(ASSEMBLY))
    layout = load_layout(LAYOUT, model)
    started = time.perf_counter()
    engine, _ = build_plant2d_engine(model, (), layout, None, seed=0, virtual=True)
    goals: list[tuple[float, str, Any]] = []

    def record(event: ev.Event) -> None:
        if isinstance(event, ev.GoalsSent):
            goals.extend((event.at, name, value) for name, value in event.values.items())

    engine.bus.listen(record)
    loop = virtual_event_loop()
    with asyncio.Runner(loop_factory=lambda: loop) as runner:
        summary = runner.run(engine.run(until=600.0))
    wall = time.perf_counter() - started
    if not summary.ok:
        sys.exit(f"the nominal run did not finish: {summary.end_reason}")
    return summary.ended_at, wall, goals


def replay(goals: list[tuple[float, str, Any]], until: float) -> float:
    """Wall seconds to step a fresh world through `until` simulated seconds, commanding
    `goals` at their times and reading the sensors every frame."""
    model = guarded(load_model(ASSEMBLY))
    layout = load_layout(LAYOUT, model)
    started = time.perf_counter()
    world = World(layout, seed=0)
    pending = sorted(goals, key=lambda g: g[0])
    index = 0
    while world.time < until:
        while index < len(pending) and pending[index][0] <= world.time:
            _, name, value = pending[index]
            binding = layout.by_variable.get(name)
            if binding is not None:
                world.command(binding.signal, value)
            index += 1
        world.step(FRAME_STEPS)
        world.read()
    return time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    simulated, wall, goals = whole_run()
    replays = [replay(goals, simulated) for _ in range(args.repeat)]
    best, median = simulated / min(replays), simulated / statistics.median(replays)
    end_to_end = simulated / wall
    report = {
        "environment": environment(pymunk=_version("pymunk")),
        "simulated_seconds": round(simulated, 3),
        "dt": 1 / 120,
        "plant_alone": {
            "wall_seconds": [round(r, 4) for r in replays],
            "times_real_time_best": round(best, 1),
            "times_real_time_median": round(median, 1),
        },
        "whole_run": {"wall_seconds": round(wall, 3), "times_real_time": round(end_to_end, 1)},
    }
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")
    print(f"Assembly cell, {simulated:.1f} simulated seconds at dt = 1/120 s (target ≥ 20×):\n")
    print("| what | wall seconds | × real time |")
    print("|---|---|---|")
    print(
        f"| plant alone (world + sensor reads), median of {args.repeat} | "
        f"{statistics.median(replays):.3f} | {median:.0f}× |"
    )
    print(f"| plant alone, best | {min(replays):.3f} | {best:.0f}× |")
    print(
        f"| whole run (engine, planning inline, plant), virtual time | {wall:.3f} | "
        f"{end_to_end:.0f}× |"
    )


def _version(package: str) -> str:
    from importlib import metadata

    return metadata.version(package)


if __name__ == "__main__":
    main()
