"""The operator features' measurements (issue 10, item 8): the journal's cost per event,
the engine's reaction latency with and without it, resuming from a journal of 100,000
events, and why-not answers on the assembly cell.

Run: .venv/bin/python benchmarks/operator_bench.py [--changes N] [--events N]

1. Cost per event: `Journal.record` of a state change, and `Journal.commit` of a memory in
   which one value changed, on the 100-variable reflex model (medians over many).
2. Reaction latency (a measured change reported by a driver to the goal value sent back, as
   in engine_bench.py) without a journal and with one; median and p99, and their ratio
   (target: the median stays ≤ 1 ms with the journal on).
3. Resume: a journal with `--events` events (default 100,000) and the memory of a
   100-variable model; the time to open it, read its memory and restore an engine from it
   (target ≤ 1 s), and, for comparison, the time to read every event back.
4. Why not? on the assembly cell, run in virtual time: at 0.5, 2, 4 and 6 s, every
   transition, operation and intention is asked about; median and slowest answer, per kind
   of subject (target ≤ 10 ms).

Prints a Markdown table for docs/performance.md and writes
benchmarks/results/operator_bench.json.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import statistics
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

from engine_bench import engine_for, reaction_latency, reflex_model
from reporting import environment, ms

from seqplan import load_model
from seqplan.backends.guards import guarded
from seqplan.runtime import events as ev
from seqplan.runtime.clock import virtual_event_loop
from seqplan.runtime.engine import Engine
from seqplan.runtime.journal import Journal, JournalReader
from seqplan.tui.run import build_engine

RESULTS = Path(__file__).resolve().parent / "results" / "operator_bench.json"
ASSEMBLY = Path(__file__).resolve().parent.parent / "examples" / "assembly_cell.yaml"


def cost_per_event(samples: int, folder: Path) -> dict[str, float]:
    model = reflex_model()
    engine = engine_for(model, [], inline=True)
    journal = Journal(folder / "cost.sqlite")
    memory = engine.memory()
    journal.commit(memory)
    records, commits = [], []
    for k in range(samples):
        name = f"r{k % 50}.answer"
        event = ev.StateChanged(float(k), changes={name: k % 2 == 0})
        started = time.perf_counter()
        journal.record(event)
        recorded = time.perf_counter()
        memory = replace(memory, values={**memory.values, name: k % 2 == 0})
        before_commit = time.perf_counter()
        journal.commit(memory)
        done = time.perf_counter()
        records.append(recorded - started)
        commits.append(done - before_commit)
    journal.close()
    return {"record": statistics.median(records), "commit": statistics.median(commits)}


def resume(events: int, folder: Path) -> dict[str, float]:
    model = reflex_model()
    engine = engine_for(model, [], inline=True)
    path = folder / "long.sqlite"
    journal = Journal(path, {"model": "reflex"})
    memory = engine.memory()
    for k in range(events):
        journal.record(ev.StateChanged(k * 0.01, changes={f"r{k % 50}.answer": k % 2 == 0}))
        if k % 10 == 9:
            journal.commit(memory)
    journal.close(memory)
    started = time.perf_counter()
    reader = JournalReader(path)
    restored = reader.memory()
    reader.close()
    fresh = engine_for(model, [], inline=True)
    fresh.restore(restored)
    reopened = Journal(path)  # the resumed run goes on writing it
    reopened.close(fresh.memory())
    resumed = time.perf_counter() - started
    started = time.perf_counter()
    reader = JournalReader(path)
    count = sum(1 for _ in reader.events())
    reader.close()
    read_all = time.perf_counter() - started
    assert count == events
    return {
        "events": float(events),
        "file MB": path.stat().st_size / 1e6,
        "resume": resumed,
        "read every event": read_all,
    }


def why_not_latency() -> dict[str, dict[str, float]]:
    model = guarded(load_model(ASSEMBLY))
    engine, _ = build_engine(model, [], None, seed=0, virtual=True)
    names = {
        "transition": [t.name for t in engine.system.transitions],
        "operation": list(engine.operation_states),
        "intention": [i.name for i in model.intentions],
    }
    times: dict[str, list[float]] = {kind: [] for kind in names}

    def ask(engine: Engine) -> None:
        for kind, subjects in names.items():
            for name in subjects:
                started = time.perf_counter()
                engine.why_not(name)
                times[kind].append(time.perf_counter() - started)

    async def main() -> None:
        loop = asyncio.get_running_loop()
        for at in (0.5, 2.0, 4.0, 6.0):
            loop.call_later(at, ask, engine)
        await engine.run(until=60.0)

    loop = virtual_event_loop()
    with asyncio.Runner(loop_factory=lambda: loop) as runner:
        runner.run(main())
    return {
        kind: {"asked": float(len(t)), "median": statistics.median(t), "slowest": max(t)}
        for kind, t in times.items()
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--changes", type=int, default=2000)
    parser.add_argument("--events", type=int, default=100_000)
    args = parser.parse_args(argv)
    report: dict[str, Any] = {"environment": environment()}
    with tempfile.TemporaryDirectory() as name:
        folder = Path(name)
        report["cost"] = cost_per_event(5000, folder)
        report["reaction without"] = reaction_latency(args.changes)
        journal = Journal(folder / "reaction.sqlite")
        report["reaction with"] = reaction_latency(args.changes, journal)
        report["resume"] = resume(args.events, folder)
    report["why not"] = why_not_latency()
    RESULTS.parent.mkdir(exist_ok=True)
    RESULTS.write_text(json.dumps(report, indent=2) + "\n")
    cost, off, on, back = (
        report["cost"],
        report["reaction without"],
        report["reaction with"],
        report["resume"],
    )
    print("| measurement | value |\n|---|---|")
    print(
        f"| journal: record one event / commit one changed value (median) | "
        f"{cost['record'] * 1e6:.1f} / {cost['commit'] * 1e6:.1f} µs |"
    )
    print(
        f"| reaction, 100 variables, no journal: median / p99 | "
        f"{ms(off['median'])} / {ms(off['p99'])} ms |"
    )
    print(
        f"| reaction, 100 variables, journal on: median / p99 (median ratio) | "
        f"{ms(on['median'])} / {ms(on['p99'])} ms ({on['median'] / off['median']:.2f}×) |"
    )
    print(
        f"| resume from a journal of {int(back['events']):,} events "
        f"({back['file MB']:.1f} MB): open, read the memory, restore | {ms(back['resume'])} ms |"
    )
    print(f"| for comparison: read those events back | {ms(back['read every event'])} ms |")
    for kind, t in report["why not"].items():
        print(
            f"| why not?, assembly cell, {int(t['asked'])} {kind} questions: median / slowest | "
            f"{ms(t['median'])} / {ms(t['slowest'])} ms |"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
