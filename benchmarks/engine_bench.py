"""The engine's measurements (issue 9): start-up, reaction latency, loop lag, replan latency.

Run: .venv/bin/python benchmarks/engine_bench.py [--repeat N]

1. Start-up on the assembly cell: load, guard extraction, planners built and prepared, and
   the first plans (operation level and transition level), each timed (target ≤ 1 s).
2. Reaction latency on a 100-variable model: a measured change reported by a driver to the
   goal value the engine sends back, with no replanning (automatic transitions answer);
   median and 99th percentile over many changes (target ≤ 1 ms median).
3. The loop's worst lag while a plan is computed in a worker thread: a ticker on the loop
   asks for 1 ms sleeps while the engine plans on a bolt cell (target ≤ 20 ms).
4. From an effect timeout to the new plan on the assembly cell: wall-clock time between the
   `effect_failed` event and the next `plan_found`/`plan_failed` (target ≤ 100 ms when a plan
   exists).

Prints a Markdown table for docs/performance.md and writes benchmarks/results/engine_bench.json.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import statistics
import sys
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from bolt_cell import bolt_cell
from reporting import environment, ms

from seqplan import ModelBuilder, load_model
from seqplan.adhoc import with_goal_intention
from seqplan.backends.guards import guarded
from seqplan.backends.sat import SatPlanner
from seqplan.backends.sat.operations import SatOperationPlanner
from seqplan.domains import Value
from seqplan.model import Model
from seqplan.runtime import events as ev
from seqplan.runtime.clock import virtual_event_loop
from seqplan.runtime.discrete_plant import DiscretePlant
from seqplan.runtime.drivers import ControllerLink
from seqplan.runtime.engine import Engine
from seqplan.runtime.faults import load_faults_text
from seqplan.runtime.journal import Journal

ROOT = Path(__file__).resolve().parent.parent
RESULTS = Path(__file__).resolve().parent / "results" / "engine_bench.json"
ASSEMBLY = ROOT / "examples" / "assembly_cell.yaml"


def engine_for(model: Model, drivers: list[Any], *, inline: bool) -> Engine:
    return Engine(
        model,
        transition_planner=SatPlanner,
        operation_planner=SatOperationPlanner,
        drivers=drivers,
        inline_planning=inline,
    )


# 1. start-up ---------------------------------------------------------------------------


def start_up() -> dict[str, float]:
    """Each phase of starting the engine on the assembly cell, in seconds."""
    t0 = time.perf_counter()
    model = load_model(ASSEMBLY)
    t1 = time.perf_counter()
    model = guarded(model)
    t2 = time.perf_counter()
    plant = DiscretePlant(model)
    engine = engine_for(model, [plant], inline=True)
    engine.bus.listen(plant.follow(lambda: engine.runner.state))
    marks: dict[str, float] = {}

    def mark(event: ev.Event) -> None:
        if isinstance(event, ev.PlanFound | ev.PlanFailed):
            marks.setdefault(f"first {event.role} plan", time.perf_counter())

    engine.bus.listen(mark)

    async def main() -> None:
        await engine.run(until=0.001)

    t3 = time.perf_counter()
    loop = virtual_event_loop()
    with asyncio.Runner(loop_factory=lambda: loop) as runner:
        runner.run(main())
    result = {
        "load": t1 - t0,
        "guards": t2 - t1,
        "planners built and prepared": engine.start_up_seconds,
    }
    previous = t3 + engine.start_up_seconds
    for name, at in sorted(marks.items(), key=lambda item: item[1]):
        result[name] = at - previous
        previous = at
    result["total to the first transition plan"] = previous - t0
    return result


# 2. reaction latency --------------------------------------------------------------------


def reflex_model(pairs: int = 50) -> Model:
    """`pairs` resources, each a measured input and a goal output that follows it by an
    automatic transition: 2 × pairs variables, no planning needed to react."""
    cell = ModelBuilder(f"reflex_{pairs}")
    for i in range(pairs):
        r = cell.resource(f"r{i}")
        r.measured("seen", bool, False)
        r.goal("answer", bool, False)
        r.automatic("follow_on", "seen && !answer / answer := true")
        r.automatic("follow_off", "!seen && answer / answer := false")
    return cell.build()


class TimingDriver:
    """Reports a change, notes when the engine's answer (a goal value) comes back."""

    def __init__(self, model: Model) -> None:
        self.resources = tuple(r.name for r in model.resources)
        self.link: ControllerLink | None = None
        self.sent_at: float | None = None
        self.answer = asyncio.Event()

    async def start(self, link: ControllerLink) -> None:
        self.link = link
        for r in self.resources:
            link.alive(r)

    def send_goals(self, values: Mapping[str, Value]) -> None:
        if self.sent_at is None:
            self.sent_at = time.perf_counter()
            self.answer.set()

    def heartbeat(self) -> None:
        if self.link is not None:
            for r in self.resources:
                self.link.alive(r)

    async def stop(self, *, controller_leaving: bool) -> None:
        return None


def reaction_latency(changes: int, journal: Journal | None = None) -> dict[str, float]:
    """Median and p99 over `changes` reported changes (with `journal`: journaled)."""
    model = reflex_model()
    driver = TimingDriver(model)
    engine = engine_for(model, [driver], inline=False)
    if journal is not None:
        engine.journal = journal
        engine.bus.listen(journal.record)
    latencies: list[float] = []

    async def main() -> None:
        task = asyncio.create_task(engine.run(until=3600.0))
        await asyncio.sleep(0.2)
        assert driver.link is not None
        for k in range(changes):
            driver.sent_at = None
            driver.answer.clear()
            started = time.perf_counter()
            driver.link.report({f"r{k % 50}.seen": (k // 50) % 2 == 0})
            await driver.answer.wait()
            assert driver.sent_at is not None
            latencies.append(driver.sent_at - started)
        engine.request_stop("benchmark done")
        await task

    asyncio.run(main())
    latencies.sort()
    return {
        "variables": float(len(model.variables)),
        "changes": float(changes),
        "median": statistics.median(latencies),
        "p99": latencies[int(0.99 * (len(latencies) - 1))],
    }


# 3. loop lag while planning ---------------------------------------------------------------


def loop_lag(robots: int, bolts: int) -> dict[str, float]:
    """Plan a bolt cell's goal in a worker thread while a ticker measures the loop, from the
    request of the first transition plan to its answer (what the engine does on the loop
    before and after, such as stopping, is not counted)."""
    cell, goal = bolt_cell(robots, bolts)
    model, name = with_goal_intention(cell, goal)
    model = guarded(model)
    engine = engine_for(model, [DiscretePlant(model)], inline=False)
    engine.start_intention(name)
    lags: list[tuple[float, float]] = []
    window: list[float] = []
    plan_seconds: list[float] = []

    def on_plan(event: ev.Event) -> None:
        if isinstance(event, ev.PlanRequested) and event.role == "transitions" and not window:
            window.append(time.perf_counter())
        answer = isinstance(event, ev.PlanFound | ev.PlanFailed)
        if answer and getattr(event, "role", "") == "transitions" and len(window) == 1:
            window.append(time.perf_counter())
            plan_seconds.append(getattr(event, "seconds", 0.0))

    engine.bus.listen(on_plan)

    async def ticker() -> None:
        while True:
            before = time.perf_counter()
            await asyncio.sleep(0.001)
            lags.append((before, time.perf_counter() - before - 0.001))

    async def main() -> None:
        tick = asyncio.create_task(ticker())
        run = asyncio.create_task(engine.run(until=600.0))
        while not plan_seconds and not run.done():
            await asyncio.sleep(0.01)
        engine.request_stop("benchmark done")
        await run
        tick.cancel()

    asyncio.run(main())
    during = [lag for at, lag in lags if window[0] <= at <= window[1]]
    return {
        "cell": float(robots * 100 + bolts),
        "plan seconds": plan_seconds[0],
        "worst lag": max(during),
        "median lag": statistics.median(during),
        "ticks": float(len(during)),
    }


# 4. effect timeout to the new plan --------------------------------------------------------


def replan_latency(effect: str = "operator.hand_b2") -> dict[str, float]:
    """Drop one of the assembly cell's effects (the operator's bolt 2, which the robot can
    tighten instead): the wall-clock time from its failure to the next plan found (virtual
    time, plans inline, so the time is the engine's work and nothing else)."""
    model = guarded(load_model(ASSEMBLY))
    script = load_faults_text(f"faults:\n  - {{at: 0s, drop: {effect}}}\n", model)
    plant = DiscretePlant(model, script)
    engine = engine_for(model, [plant], inline=True)
    engine.bus.listen(plant.follow(lambda: engine.runner.state))
    failed_at: list[float] = []
    answers: list[tuple[float, str]] = []

    def watch(event: ev.Event) -> None:
        if isinstance(event, ev.EffectFailed) and not failed_at:
            failed_at.append(time.perf_counter())
        elif failed_at and isinstance(event, ev.PlanFound | ev.PlanFailed):
            answers.append((time.perf_counter(), event.kind))

    engine.bus.listen(watch)

    async def main() -> None:
        await engine.run(until=600.0)

    loop = virtual_event_loop()
    with asyncio.Runner(loop_factory=lambda: loop) as runner:
        runner.run(main())
    found = [a for a in answers if a[1] == "plan_found"]
    if not failed_at or not found:
        raise RuntimeError(f"no plan after {effect} failed: {answers}")
    return {
        "to the first answer": answers[0][0] - failed_at[0],
        "to the first plan found": found[0][0] - failed_at[0],
        "answers before it": float(answers.index(found[0])),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--changes", type=int, default=2000)
    args = parser.parse_args(argv)
    report: dict[str, Any] = {"environment": environment()}
    report["start_up"] = start_up()
    report["reaction"] = reaction_latency(args.changes)
    report["loop_lag"] = [loop_lag(3, 6), loop_lag(4, 8)]
    report["replan"] = replan_latency()
    RESULTS.write_text(json.dumps(report, indent=2) + "\n")
    print("| measurement | value |\n|---|---|")
    for phase, seconds in report["start_up"].items():
        print(f"| start-up: {phase} | {ms(seconds)} ms |")
    r = report["reaction"]
    print(
        f"| reaction, {int(r['variables'])} variables: median / p99 | "
        f"{ms(r['median'])} / {ms(r['p99'])} ms |"
    )
    for lag in report["loop_lag"]:
        cell = f"{int(lag['cell']) // 100}×{int(lag['cell']) % 100}"
        print(
            f"| loop lag while planning the {cell} bolt cell ({ms(lag['plan seconds'])} ms"
            f" plan): worst / median | {ms(lag['worst lag'])} / {ms(lag['median lag'])} ms |"
        )
    replan = report["replan"]
    print(
        "| effect timeout → first plan answer / first plan found (assembly cell) | "
        f"{ms(replan['to the first answer'])} / {ms(replan['to the first plan found'])} ms |"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
