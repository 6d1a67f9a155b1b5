"""Guard extraction time on the examples and the bolt-cell grid (median of a few runs).

    .venv/bin/python benchmarks/guards_bench.py [--runs N]

Prints a Markdown table for docs/performance.md: model size, extraction time (the forbidden
set: what `guarded()`, the planners and the runtime need), the time to make every guard
readable on top of it (what `seqplan guards` shows), how many controlled transitions got an
extra guard.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

from bolt_cell import bolt_cell

from seqplan import Model, load_model
from seqplan.backends.guards import extract_guards
from seqplan.expr import TRUE
from seqplan.model import TransitionKind

ROOT = Path(__file__).resolve().parent.parent
GRID = ((2, 3), (3, 4), (3, 6), (4, 6), (4, 8), (5, 8), (6, 10))


def measure(name: str, model: Model, runs: int) -> str:
    times, readable = [], []
    for _ in range(runs):  # the extractions first: the readable guards leave a lot behind
        started = time.perf_counter()
        supervisor = extract_guards(model)
        times.append(time.perf_counter() - started)
    for _ in range(runs):
        supervisor = extract_guards(model)
        started = time.perf_counter()
        guards = supervisor.guards
        readable.append(time.perf_counter() - started)
    guarded = sum(1 for g in guards if g.extra != TRUE)
    controlled = sum(1 for t in model.all_transitions if t.kind is TransitionKind.CONTROLLED)
    return (
        f"| {name} | {len(model.variables)} | {len(model.all_transitions)} |"
        f" {len(model.all_specs)} | {statistics.median(times) * 1000:.0f} |"
        f" {statistics.median(readable) * 1000:.0f} | {guarded} of {controlled} |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    print(
        "| model | variables | transitions | specifications | extraction ms"
        " | readable guards ms | guarded |"
    )
    print("|---|---:|---:|---:|---:|---:|---|")
    for example in ("conveyor.yaml", "conveyor_robot.yaml"):
        print(measure(f"examples/{example}", load_model(ROOT / "examples" / example), args.runs))
    for robots, bolts in GRID:
        model, _ = bolt_cell(robots, bolts)
        print(measure(f"bolt cell {robots}×{bolts}", model, args.runs), flush=True)


if __name__ == "__main__":
    sys.exit(main())
