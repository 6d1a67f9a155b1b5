"""The planning benchmark: the SAT planner on the bolt-cell family (benchmarks/bolt_cell.py).

    .venv/bin/python benchmarks/plan_bench.py               # every point, full repetitions
    .venv/bin/python benchmarks/plan_bench.py --quick       # fewer repetitions, small budgets
    .venv/bin/python benchmarks/plan_bench.py --sizes-only  # model sizes, no planning

Per point of the fixed grid: model size; encode time (`SatPlanner(model)`); fast mode (the
first call, which builds any encoding the constructor left for later, then the median of the
following runs) with plan length and rounds; the LM-cut lower bound; optimal mode with its
length; the fast/optimal length ratio; and a replan: from the state after the first third of
the fast plan's steps, planning again with the same planner object (incremental solving),
median of the runs.
Every plan is replayed with `seqplan.planning.replay` before it counts.

Prints a Markdown table (for docs/performance.md) and writes benchmarks/results/plan_bench.json.
"""

from __future__ import annotations

import argparse
import gc
import json
import statistics
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from bolt_cell import bolt_cell, expected_shortest, goal_expr, size_of
from reporting import environment, fixed, ms

from seqplan.backends.guards import guarded
from seqplan.domains import Value
from seqplan.expr import Expr
from seqplan.lower_bound import lower_bound
from seqplan.model import Model
from seqplan.planning import Mode, PlanningProblem, PlanResult, PlanStatus, replay
from seqplan.system import System


@dataclass(frozen=True)
class Point:
    robots: int
    bolts: int
    home: bool = False
    """The goal: every bolt tight; with `home`, also every robot home, its nutrunner stopped."""

    @property
    def name(self) -> str:
        return f"{self.robots}x{self.bolts}" + ("+home" if self.home else "")


GRID: tuple[Point, ...] = (
    Point(1, 2),
    Point(2, 3),
    Point(2, 4),
    Point(3, 4),
    Point(3, 6),
    Point(4, 6),
    Point(4, 8),
    Point(2, 8),
    Point(6, 10),
)
"""Fixed before any tuning; every point is reported. 3x6 is above thesis size (66
transitions, 57 specifications, a 17-transition plan); 4x6 and 4x8 are beyond it; 2x8 and
6x10 are the scale issue's points (the optimal-mode target, and 200 transitions)."""

TARGET_FAST_MS = 50.0
TARGET_REPLAN_MS = 20.0
TARGET_RATIO = 1.25
TARGET_MIN_TRANSITIONS = 80
TARGET_MIN_SPECS = 50
"""The issue's targets, for a model with at least 80 transitions and 50 specifications."""

RESULTS = Path(__file__).resolve().parent / "results" / "plan_bench.json"


@dataclass(frozen=True)
class Settings:
    runs: int
    """Timed fast-mode runs and replans per point (after the first, untimed-for-median call)."""
    optimal_runs: int
    fast_budget: float
    optimal_budget: float


FULL = Settings(runs=11, optimal_runs=1, fast_budget=10.0, optimal_budget=300.0)
QUICK = Settings(runs=3, optimal_runs=1, fast_budget=5.0, optimal_budget=30.0)


@dataclass
class Runs:
    """Repeated calls of one planning problem."""

    status: str = ""
    length: int | None = None
    horizon: int | None = None
    proven: bool | None = None
    replays: bool | None = None
    first_ms: float | None = None
    times_ms: list[float] = field(default_factory=list)
    """Wall time of each call after the first."""
    error: str = ""

    @property
    def median_ms(self) -> float | None:
        return statistics.median(self.times_ms) if self.times_ms else self.first_ms


@dataclass
class Result:
    point: str
    robots: int
    bolts: int
    home: bool
    variables: int
    transitions: int
    planning_transitions: int
    specs: int
    bits: int
    log2_states: float
    expected_optimal: int
    lower_bound: int | None = None
    """LM-cut on the relaxation (`seqplan.lower_bound`): no plan is shorter."""
    encode_ms: float | None = None
    fast: Runs = field(default_factory=Runs)
    optimal: Runs = field(default_factory=Runs)
    replan: Runs = field(default_factory=Runs)
    replan_from_step: int | None = None
    error: str = ""

    @property
    def ratio(self) -> float | None:
        """The fast plan's length over the proven optimum, or (an upper bound of that) over
        the lower bound when the optimum is not known."""
        if self.fast.length is None:
            return None
        if self.optimal.length and self.optimal.proven:
            return self.fast.length / self.optimal.length
        return self.fast.length / self.lower_bound if self.lower_bound else None

    @property
    def target_size(self) -> bool:
        return self.transitions >= TARGET_MIN_TRANSITIONS and self.specs >= TARGET_MIN_SPECS


def _build(point: Point, guards: bool = True) -> tuple[Model, Expr, Result]:
    """The point's model, with its extracted guards as the runtime plans with it (SEMANTICS
    §6), unless `guards` is off."""
    model, text = bolt_cell(point.robots, point.bolts, point.home)
    if guards:
        model = guarded(model)
    size = size_of(model)
    result = Result(
        point=point.name,
        robots=point.robots,
        bolts=point.bolts,
        home=point.home,
        variables=size.variables,
        transitions=size.transitions,
        planning_transitions=size.planning_transitions,
        specs=size.specs,
        bits=size.bits,
        log2_states=round(size.log2_states, 1),
        expected_optimal=expected_shortest(point.robots, point.bolts, point.home),
    )
    return model, goal_expr(model, text), result


def _timed(plan: Callable[[PlanningProblem], PlanResult], problem: PlanningProblem) -> Any:
    gc.collect()
    started = time.perf_counter()
    answer = plan(problem)
    return answer, time.perf_counter() - started


def _repeat(
    plan: Callable[[PlanningProblem], PlanResult],
    system: System,
    problem: PlanningProblem,
    runs: int,
) -> tuple[Runs, PlanResult | None]:
    """One first call, then `runs` more timed ones (stopping early if an answer is not found,
    since a budget that ran out once will run out again)."""
    record = Runs()
    first: PlanResult | None = None
    for index in range(runs + 1):
        try:
            answer, seconds = _timed(plan, problem)
        except Exception as error:  # the planner is young: report, do not abort the grid
            record.error = f"{type(error).__name__}: {error}"
            break
        if index == 0:
            first = answer
            record.first_ms = ms(seconds)
            record.status = answer.status.value
            record.horizon = answer.stats.horizon
            record.proven = answer.stats.proven_shortest
            if answer.status is PlanStatus.FOUND and answer.plan is not None:
                record.length = len(answer.plan.steps)
                record.replays = replay(system, problem, answer.plan.steps).ok
            else:
                record.error = answer.reason
                break
        else:
            record.times_ms.append(ms(seconds))
    return record, first


def _state_after(initial: Mapping[str, Value], answer: PlanResult | None) -> tuple[int, Any]:
    """The state after the first third of the plan's steps, and how many steps that is."""
    if answer is None or answer.plan is None:
        return 0, initial
    steps = answer.plan.steps
    third = len(steps) // 3
    return third, (steps[third - 1].state if third else initial)


def run_point(point: Point, settings: Settings, optimal: bool, guards: bool = True) -> Result:
    model, goal, result = _build(point, guards)
    try:
        from seqplan.backends.sat import SatPlanner
    except ImportError as error:
        result.error = f"no SAT planner: {error}"
        return result
    system = System(model)
    bound = 2 * result.expected_optimal
    initial = model.initial_state()
    result.lower_bound = lower_bound(system, initial, goal)
    try:
        gc.collect()
        started = time.perf_counter()
        planner = SatPlanner(model)
        result.encode_ms = ms(time.perf_counter() - started)
    except Exception as error:
        result.error = f"{type(error).__name__}: {error}"
        return result

    fast = PlanningProblem(
        initial=initial, goal=goal, mode=Mode.FAST, max_steps=bound, budget=settings.fast_budget
    )
    result.fast, answer = _repeat(planner.plan, system, fast, settings.runs)

    third, state = _state_after(initial, answer)
    result.replan_from_step = third
    if answer is not None and answer.status is PlanStatus.FOUND:
        again = PlanningProblem(
            initial=state, goal=goal, mode=Mode.FAST, max_steps=bound, budget=settings.fast_budget
        )
        result.replan, _ = _repeat(planner.plan, system, again, settings.runs)
        # the first replan is as incremental as the others: time every call
        if result.replan.first_ms is not None:
            result.replan.times_ms.insert(0, result.replan.first_ms)

    if optimal:
        best = PlanningProblem(
            initial=initial,
            goal=goal,
            mode=Mode.OPTIMAL,
            max_steps=bound,
            budget=settings.optimal_budget,
        )
        # a fresh planner for every run: on the same solver a repeated proof is only a
        # replay of the clauses it learnt the first time, which says nothing
        result.optimal, _ = _repeat(
            lambda problem: SatPlanner(model).plan(problem), system, best, settings.optimal_runs - 1
        )
        if result.optimal.first_ms is not None:
            result.optimal.times_ms.insert(0, result.optimal.first_ms)
    return result


# ---- reporting -----------------------------------------------------------------------------


def _length(runs: Runs) -> str:
    if runs.error and runs.length is None:
        return runs.status or "error"
    text = "–" if runs.length is None else str(runs.length)
    if runs.replays is False:
        text += " (does not replay!)"
    return text


def _mark(ok: bool) -> str:
    return "✓" if ok else "✗"


def sizes_table(results: Sequence[Result]) -> str:
    lines = [
        "| point (robots×bolts) | variables | transitions | specifications "
        "| state bits (log2 states) | shortest plan (expected) |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for r in results:
        lines.append(
            f"| {r.point} | {r.variables} | {r.transitions} | {r.specs} "
            f"| {r.bits} ({r.log2_states}) | {r.expected_optimal} |"
        )
    return "\n".join(lines)


def results_table(results: Sequence[Result]) -> str:
    lines = [
        "| point | transitions / specs | encode ms | fast ms (first) | fast length (rounds) "
        "| lower bound | optimal s | optimal length | fast / optimal | replan ms (from step) "
        "| replan length | targets |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    for r in results:
        targets = "–"
        if r.target_size:
            fast_ok = r.fast.median_ms is not None and r.fast.median_ms <= TARGET_FAST_MS
            replan_ok = r.replan.median_ms is not None and r.replan.median_ms <= TARGET_REPLAN_MS
            ratio_ok = r.ratio is not None and r.ratio <= TARGET_RATIO + 1e-9
            targets = (
                f"fast {_mark(fast_ok)} replan {_mark(replan_ok)} "
                f"length {_mark(ratio_ok) if r.ratio is not None else '?'}"
            )
        ratio = fixed(r.ratio, 2)
        if r.ratio is not None and not (r.optimal.length and r.optimal.proven):
            ratio = f"≤ {ratio}"  # against the lower bound
        optimal_s = None if r.optimal.median_ms is None else r.optimal.median_ms / 1000
        optimal_text = fixed(optimal_s, 2)
        if r.optimal.status == PlanStatus.UNKNOWN.value:
            optimal_text = f"> {optimal_text}"
        proven = "" if r.optimal.proven or r.optimal.length is None else " (not proven)"
        if r.optimal.length is not None and r.optimal.length != r.expected_optimal:
            proven += f" (expected {r.expected_optimal}!)"
        lines.append(
            f"| {r.point} | {r.transitions} / {r.specs} | {fixed(r.encode_ms)} "
            f"| {fixed(r.fast.median_ms)} ({fixed(r.fast.first_ms)}) "
            f"| {_length(r.fast)} ({r.fast.horizon if r.fast.horizon is not None else '–'}) "
            f"| {r.lower_bound if r.lower_bound is not None else '–'} "
            f"| {optimal_text} | {_length(r.optimal)}{proven} | {ratio} "
            f"| {fixed(r.replan.median_ms)} ({r.replan_from_step if r.replan_from_step else '–'}) "
            f"| {_length(r.replan)} | {targets} |"
        )
    return "\n".join(lines)


def _targets_text() -> str:
    return (
        f"Targets (for ≥ {TARGET_MIN_TRANSITIONS} transitions and ≥ {TARGET_MIN_SPECS} "
        f"specifications): fast mode ≤ {TARGET_FAST_MS:g} ms median, replan ≤ "
        f"{TARGET_REPLAN_MS:g} ms median, fast plan ≤ {round((TARGET_RATIO - 1) * 100)} % "
        "longer than the optimum."
    )


def _json(results: Sequence[Result], settings: Settings | None) -> dict[str, Any]:
    points = []
    for r in results:
        item = asdict(r)
        item["ratio"] = r.ratio
        item["optimal_as_expected"] = (
            None if r.optimal.length is None else r.optimal.length == r.expected_optimal
        )
        for name in ("fast", "optimal", "replan"):
            item[name]["median_ms"] = getattr(r, name).median_ms
        points.append(item)
    return {
        "benchmark": "plan_bench",
        "environment": environment(),
        "settings": None if settings is None else asdict(settings),
        "targets": {
            "fast_ms": TARGET_FAST_MS,
            "replan_ms": TARGET_REPLAN_MS,
            "fast_over_optimal": TARGET_RATIO,
            "min_transitions": TARGET_MIN_TRANSITIONS,
            "min_specs": TARGET_MIN_SPECS,
        },
        "points": points,
    }


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--quick", action="store_true", help="fewer runs, smaller budgets")
    parser.add_argument("--sizes-only", action="store_true", help="model sizes, no planning")
    parser.add_argument("--no-optimal", action="store_true", help="skip optimal mode")
    parser.add_argument(
        "--unguarded", action="store_true", help="plan on the models without extracted guards"
    )
    parser.add_argument(
        "--only", default="", help="comma-separated points of the grid (e.g. 3x6,4x6)"
    )
    parser.add_argument("--runs", type=int, help="override the number of timed runs")
    parser.add_argument("--optimal-budget", type=float, help="seconds per optimal-mode call")
    parser.add_argument("--output", type=Path, default=RESULTS, help="where to write JSON")
    args = parser.parse_args(argv)

    points = list(GRID)
    if args.only:
        wanted = {name.strip() for name in args.only.split(",")}
        unknown = wanted - {p.name for p in GRID}
        if unknown:
            parser.error(f"not in the grid: {', '.join(sorted(unknown))}")
        points = [p for p in GRID if p.name in wanted]

    if args.sizes_only:
        print(sizes_table([_build(p)[2] for p in points]))
        return 0

    settings = QUICK if args.quick else FULL
    if args.runs is not None:
        settings = replace(settings, runs=args.runs)
    if args.optimal_budget is not None:
        settings = replace(settings, optimal_budget=args.optimal_budget)

    results = []
    for point in points:
        print(f"{point.name} …", file=sys.stderr, flush=True)
        results.append(
            run_point(point, settings, optimal=not args.no_optimal, guards=not args.unguarded)
        )
        done = results[-1]
        for what, error in (
            ("point", done.error),
            ("fast", done.fast.error),
            ("optimal", done.optimal.error),
            ("replan", done.replan.error),
        ):
            if error:
                print(f"  {what}: {error}", file=sys.stderr)

    print(sizes_table(results))
    print()
    print(results_table(results))
    print()
    print(_targets_text())
    print(
        f"Fast and replan: median of {settings.runs} runs after a first call (fast; shown in "
        f"brackets); optimal: {settings.optimal_runs} run(s), budget {settings.optimal_budget:g}"
        " s. Replan: from the state after the first third of the fast plan, same planner."
    )
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps(_json(results, settings), indent=2) + "\n")
    print(f"\nJSON: {args.output}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
