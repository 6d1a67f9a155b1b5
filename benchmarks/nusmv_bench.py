"""NuSMV's BMC against the SAT planner, side by side, on the bolt-cell family.

    .venv/bin/python benchmarks/nusmv_bench.py                     # the whole grid
    .venv/bin/python benchmarks/nusmv_bench.py --quick             # a few small points, fast
    .venv/bin/python benchmarks/nusmv_bench.py --points 2x4,3x4    # some points of the grid
    .venv/bin/python benchmarks/nusmv_bench.py --breakdown 3x4,2x6 # also: where NuSMV's time goes

One run, the same generated models (benchmarks/bolt_cell.py, with their extracted guards, as
benchmarks/plan_bench.py plans on them) and the same bound for every planner (twice the
expected shortest plan: rounds in fast mode, transitions otherwise). Per point of the fixed
grid: model size; the SAT planner's fast mode (the first call on a new planner, then the
median of later calls on it) and optimal mode (median over fresh planners: a repeated proof on
one solver would only replay what it learnt); NuSMV's BMC through
`seqplan.backends.nusmv.planner.NusmvPlanner` (the first call, which starts the worker process and
loads the model, then the median of later calls on the same worker); the ratios NuSMV / SAT
optimal (like for like: both prove the plan shortest) and NuSMV / SAT fast. Every plan is
replayed with `seqplan.planning.replay`; the NuSMV plan must be exactly as long as the SAT
optimal one (a mismatch is a bug: it is printed loudly with both plans, and the exit code is 1).
A call that runs out of its budget is recorded as a timeout, its ratio as a bound.

`--breakdown POINTS` also takes NuSMV's time apart at those points (with `--breakdown-only`,
nothing else is run and the points already in the JSON file are kept): worker start, `load`
(parse, flatten, encode), the BMC set-up, the time per bound (the worker's progress reports),
a profile of the worker's BMC loop (problem generation, inlining, CNF conversion, solving), and
the NuSMV 2.5.4 executable on the same SMV text with its incremental BMC engines.

Prints a Markdown table (for docs/performance.md) and writes benchmarks/results/nusmv_bench.json.
"""

from __future__ import annotations

import argparse
import gc
import itertools
import json
import re
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from bolt_cell import bolt_cell, expected_shortest, goal_expr, size_of
from reporting import environment, fixed, ms, version

from seqplan.backends.guards import guarded
from seqplan.expr import Expr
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
    Point(1, 4),
    Point(2, 2),
    Point(2, 4),
    Point(2, 6),
    Point(2, 8),
    Point(3, 4),
    Point(3, 6),
    Point(1, 2, home=True),
    Point(2, 2, home=True),
    Point(2, 4, home=True),
    Point(3, 4, home=True),
)
"""Fixed before any measurement; every point is reported, timeouts too. 2x8 has 66
transitions, the size of the symmetric cell on which the issue reports NuSMV 2.5.4's BMC at
43 s; 3x6 (81 transitions, 60 specifications) is the planning benchmark's target point."""

QUICK_POINTS = ("1x2", "2x2", "2x4", "1x2+home")
"""`--quick` without `--points`: small points, for developing the benchmark."""

RESULTS = Path(__file__).resolve().parent / "results" / "nusmv_bench.json"


@dataclass(frozen=True)
class Settings:
    fast_runs: int
    """SAT fast mode: calls after the first, on the same planner."""
    optimal_runs: int
    """SAT optimal mode: calls, each on a fresh planner."""
    nusmv_runs: int
    """NuSMV: calls after the first, on the same worker."""
    budget: float
    """Seconds per call; a call that runs out is a timeout."""


FULL = Settings(fast_runs=11, optimal_runs=3, nusmv_runs=3, budget=120.0)
QUICK = Settings(fast_runs=1, optimal_runs=1, nusmv_runs=1, budget=20.0)


@dataclass
class Runs:
    """Repeated calls of one planning problem by one planner."""

    status: str = ""
    length: int | None = None
    horizon: int | None = None
    proven: bool | None = None
    replays: bool | None = None
    """Every plan found replays (None: no plan)."""
    first_ms: float | None = None
    times_ms: list[float] = field(default_factory=list)
    """The calls the median is taken over."""
    timeouts: int = 0
    refuted: int | None = None
    """On a timeout of an optimal search: every plan up to this many transitions ruled out."""
    lengths: list[int] = field(default_factory=list)
    """The plan length of every call that found one."""
    plan: list[str] = field(default_factory=list)
    """The first plan's transitions."""
    error: str = ""

    @property
    def found(self) -> bool:
        return self.status == PlanStatus.FOUND.value

    @property
    def timed_out(self) -> bool:
        """The first call ran out of its budget (so there is no time, only a bound)."""
        return self.status == PlanStatus.UNKNOWN.value

    @property
    def median_ms(self) -> float | None:
        return statistics.median(self.times_ms) if self.times_ms else None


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
    expected: int
    bound: int
    sat_construct_ms: float | None = None
    fast: Runs = field(default_factory=Runs)
    optimal: Runs = field(default_factory=Runs)
    nusmv: Runs = field(default_factory=Runs)
    nusmv_starts: int | None = None
    """Worker processes the NuSMV planner started (1 unless a call timed out)."""
    error: str = ""


# ---- measuring -----------------------------------------------------------------------------


def _build(point: Point) -> tuple[Model, Expr, Result]:
    """The point's model with its extracted guards (SEMANTICS §6), as plan_bench plans."""
    model, text = bolt_cell(point.robots, point.bolts, point.home)
    model = guarded(model)
    size = size_of(model)
    expected = expected_shortest(point.robots, point.bolts, point.home)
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
        expected=expected,
        bound=2 * expected,
    )
    return model, goal_expr(model, text), result


def _repeat(
    plan: Callable[[PlanningProblem], PlanResult],
    system: System,
    problem: PlanningProblem,
    calls: int,
    first_in_median: bool,
    refuted: Callable[[PlanResult], int | None] = lambda answer: None,
) -> Runs:
    """`calls` timed calls; the median is over all of them with `first_in_median`, else over
    all but the first. Stops at the first call without a plan: a budget that ran out once
    runs out again (and for NuSMV a timeout kills the worker, so the next call would time a
    restart)."""
    record = Runs()
    for index in range(calls):
        gc.collect()
        started = time.perf_counter()
        try:
            answer = plan(problem)
        except Exception as error:  # report it, do not abort the grid
            record.error = f"{type(error).__name__}: {error}"
            if index == 0:
                record.status = "error"
            break
        milliseconds = ms(time.perf_counter() - started)
        if index == 0:
            record.first_ms = milliseconds
            record.status = answer.status.value
            record.horizon = answer.stats.horizon
            record.proven = answer.stats.proven_shortest
        if answer.status is not PlanStatus.FOUND or answer.plan is None:
            if answer.status is PlanStatus.UNKNOWN:
                record.timeouts += 1
                if index == 0:
                    record.refuted = refuted(answer)
            record.error = record.error or answer.reason
            break
        steps = answer.plan.steps
        good = replay(system, problem, steps).ok
        record.replays = good if record.replays is None else record.replays and good
        record.lengths.append(len(steps))
        if index == 0:
            record.length = len(steps)
            record.plan = [step.transition for step in steps]
        if index > 0 or first_in_median:
            record.times_ms.append(milliseconds)
    return record


def run_point(point: Point, settings: Settings) -> Result:
    from seqplan.backends.nusmv.planner import NusmvPlanner
    from seqplan.backends.sat import SatPlanner

    model, goal, result = _build(point)
    system = System(model)
    initial = model.initial_state()

    def problem(mode: Mode) -> PlanningProblem:
        return PlanningProblem(
            initial=initial, goal=goal, mode=mode, max_steps=result.bound, budget=settings.budget
        )

    try:
        gc.collect()
        started = time.perf_counter()
        planner = SatPlanner(model)
        result.sat_construct_ms = ms(time.perf_counter() - started)
    except Exception as error:
        result.error = f"SatPlanner: {type(error).__name__}: {error}"
        return result
    print("  SAT fast …", file=sys.stderr, flush=True)
    result.fast = _repeat(planner.plan, system, problem(Mode.FAST), 1 + settings.fast_runs, False)
    print("  SAT optimal …", file=sys.stderr, flush=True)
    result.optimal = _repeat(
        lambda p: SatPlanner(model).plan(p),
        system,
        problem(Mode.OPTIMAL),
        settings.optimal_runs,
        True,
        # deepening was at this horizon when the budget ran out
        refuted=lambda answer: answer.stats.horizon - 1,
    )
    print("  NuSMV …", file=sys.stderr, flush=True)
    nusmv = NusmvPlanner(model)
    try:
        # NuSMV's BMC is always shortest; the mode is only for the record
        result.nusmv = _repeat(
            nusmv.plan,
            system,
            problem(Mode.OPTIMAL),
            1 + settings.nusmv_runs,
            False,
            # the last bound the worker reported free of a plan
            refuted=lambda answer: answer.stats.horizon,
        )
    finally:
        result.nusmv_starts = nusmv.process.starts
        nusmv.process.stop()
    return result


# ---- comparing -----------------------------------------------------------------------------


@dataclass(frozen=True)
class Ratio:
    value: float | None
    relation: str
    """"=" a measured ratio, ">" a lower bound (the numerator timed out), "<" an upper one."""

    def text(self) -> str:
        if self.value is None:
            return "?"
        return ("" if self.relation == "=" else f"{self.relation} ") + f"{self.value:.1f}"


def _seconds_or_bound(runs: Runs, budget: float) -> tuple[float | None, bool]:
    """A representative time in ms (the median, else the first call), and whether it is only
    a lower bound (a timeout)."""
    if runs.found:
        value = runs.median_ms if runs.median_ms is not None else runs.first_ms
        return value, False
    if runs.timed_out:
        return budget * 1000.0, True
    return None, False


def ratio(numerator: Runs, denominator: Runs, budget: float) -> Ratio:
    top, top_bound = _seconds_or_bound(numerator, budget)
    bottom, bottom_bound = _seconds_or_bound(denominator, budget)
    if top is None or bottom is None or not bottom or (top_bound and bottom_bound):
        return Ratio(None, "?")
    relation = ">" if top_bound else "<" if bottom_bound else "="
    return Ratio(round(top / bottom, 2), relation)


@dataclass(frozen=True)
class Agreement:
    ok: bool | None
    """True: NuSMV and SAT optimal found plans of one length (the expected one); False: a
    mismatch, which is a bug; None: one of them has no plan to compare."""
    text: str


def agreement(r: Result) -> Agreement:
    n, o = r.nusmv, r.optimal
    if n.found and o.found:
        if n.length != o.length:
            return Agreement(False, f"**MISMATCH: NuSMV {n.length}, SAT optimal {o.length}**")
        if len(set(n.lengths)) > 1 or len(set(o.lengths)) > 1:
            return Agreement(False, f"**MISMATCH between calls: {n.lengths} / {o.lengths}**")
        if n.length != r.expected:
            return Agreement(False, f"**both {n.length}, expected {r.expected}**")
        if not (n.replays and o.replays and r.fast.replays is not False):
            return Agreement(False, "**a plan does not replay**")
        return Agreement(True, "✓")
    if n.found:
        fine = n.length == r.expected and bool(n.replays)
        shorter = r.fast.length is None or (n.length is not None and n.length <= r.fast.length)
        fine = fine and shorter
        note = f"NuSMV {n.length} (expected {r.expected}), SAT optimal {o.status or 'error'}"
        return Agreement(None if fine else False, note if fine else f"**{note}**")
    if o.found:
        return Agreement(None, f"SAT optimal {o.length}, NuSMV {n.status or 'error'}")
    return Agreement(None, "no plans to compare")


# ---- reporting -----------------------------------------------------------------------------


def _time(runs: Runs, budget: float, unit: str, first: bool = False) -> str:
    """The median (with the first call in brackets when `first`), or the timeout."""
    scale = 1.0 if unit == "ms" else 1000.0
    digits = 1 if unit == "ms" else 2
    if runs.timed_out:
        ruled_out = "" if runs.refuted is None else f" (none ≤ {runs.refuted})"
        return f"timeout > {budget:g} s{ruled_out}"
    if not runs.found:
        return runs.status or "error"
    median = runs.median_ms if runs.median_ms is not None else runs.first_ms
    assert median is not None
    text = fixed(median / scale, digits)
    if first and runs.first_ms is not None:
        text += f" ({fixed(runs.first_ms / scale, digits)})"
    if runs.timeouts:
        text += f" (+{runs.timeouts} timeout)"
    return text


def _length(runs: Runs) -> str:
    if runs.length is None:
        return "–"
    text = str(runs.length)
    if runs.replays is False:
        text += " (does not replay!)"
    return text


def results_table(results: Sequence[Result], budget: float) -> str:
    lines = [
        "| point | transitions / variables / specs | shortest (expected) "
        "| SAT fast ms, median (first) | fast length | SAT optimal s, median | optimal length "
        "| NuSMV BMC s, median (first) | NuSMV length | NuSMV / SAT optimal | NuSMV / SAT fast "
        "| lengths agree |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    for r in results:
        if r.error:
            lines.append(
                f"| {r.point} | {r.transitions} / {r.variables} / {r.specs} "
                f"| {r.expected} | error: {r.error} |" + " |" * 8
            )
            continue
        lines.append(
            f"| {r.point} | {r.transitions} / {r.variables} / {r.specs} | {r.expected} "
            f"| {_time(r.fast, budget, 'ms', first=True)} | {_length(r.fast)} "
            f"| {_time(r.optimal, budget, 's')} | {_length(r.optimal)} "
            f"| {_time(r.nusmv, budget, 's', first=True)} | {_length(r.nusmv)} "
            f"| {ratio(r.nusmv, r.optimal, budget).text()} "
            f"| {ratio(r.nusmv, r.fast, budget).text()} | {agreement(r).text} |"
        )
    return "\n".join(lines)


def _notes(settings: Settings) -> str:
    return (
        f"SAT fast: median of {settings.fast_runs} call(s) on a planner that has planned once "
        f"(the first call in brackets). SAT optimal: median of {settings.optimal_runs} call(s), "
        f"each on a fresh planner. NuSMV: median of {settings.nusmv_runs} call(s) on a worker "
        "that has the model loaded (the first call, in brackets, starts the worker and loads "
        f"the model). Bound: twice the expected shortest plan; budget {settings.budget:g} s a "
        "call. Ratios of the medians; a timeout makes a ratio a bound."
    )


def _json(
    results: Sequence[Result], settings: Settings, breakdowns: Sequence[dict[str, Any]]
) -> dict[str, Any]:
    points = []
    for r in results:
        item = asdict(r)
        for name in ("fast", "optimal", "nusmv"):
            runs = getattr(r, name)
            item[name]["median_ms"] = runs.median_ms
            item[name]["timed_out"] = runs.timed_out
        for name, other in (("sat_optimal", r.optimal), ("sat_fast", r.fast)):
            found = ratio(r.nusmv, other, settings.budget)
            item[f"nusmv_over_{name}"] = {"value": found.value, "relation": found.relation}
        agreed = agreement(r)
        item["lengths_agree"] = {"ok": agreed.ok, "text": agreed.text}
        points.append(item)
    return {
        "benchmark": "nusmv_bench",
        "environment": environment(pynusmv=version("pynusmv"), nusmv="2.5.4 (pynusmv's, MiniSat)"),
        "settings": asdict(settings),
        "points": points,
        "breakdown": list(breakdowns),
    }


# ---- where NuSMV's time goes ---------------------------------------------------------------

TINY_SMV = "MODULE main\nVAR x : boolean;\n"

ENGINES: tuple[tuple[str, str], ...] = (
    ("check_ltlspec_bmc", "check_ltlspec_bmc -k {bound} -l X -P {ltl}"),
    ("check_ltlspec_bmc_inc", "check_ltlspec_bmc_inc -k {bound} -l X -P {ltl}"),
    (
        "check_invar_bmc_inc -a falsification",
        "set bmc_length {bound}\ncheck_invar_bmc_inc -a falsification -P {invar}",
    ),
)
"""The NuSMV executable's engines on the same text: the first is what the worker's loop does
(every length a new problem and a new solver), the others keep one solver for all lengths."""


def breakdown(point: Point, budget: float) -> dict[str, Any]:
    """NuSMV's time on one point, taken apart (see the module's docstring)."""
    from seqplan.backends.nusmv.planner import NusmvPlanner
    from seqplan.backends.nusmv.process import Cancelled, NusmvProcess
    from seqplan.backends.smv.generate import plan_model

    model, goal, result = _build(point)
    problem = PlanningProblem(
        initial=model.initial_state(),
        goal=goal,
        mode=Mode.OPTIMAL,
        max_steps=result.bound,
        budget=budget,
    )
    out: dict[str, Any] = {"point": point.name, "bound": result.bound, "expected": result.expected}
    started = time.perf_counter()
    smv = plan_model(model, problem)
    out["generate_smv_ms"] = ms(time.perf_counter() - started)
    out["smv_chars"] = len(smv.text)
    name = smv.specs[0][1]

    process = NusmvProcess()
    try:

        def timed(*args: Any, **options: Any) -> Any:
            gc.collect()
            begun = time.perf_counter()
            answer = process.request(*args, deadline=time.monotonic() + budget, **options)
            return answer, ms(time.perf_counter() - begun)

        _, out["worker_start_ms"] = timed("load", TINY_SMV)
        _, out["load_ms"] = timed("load", smv.text)
        _, out["bmc_setup_and_bound_0_ms"] = timed("ltl_bmc", name, 0, False)
        stamps: list[float] = []
        begun = time.perf_counter()
        try:
            (length, steps, _), out["bmc_ms"] = timed(
                "ltl_bmc",
                name,
                result.bound,
                False,
                progress=lambda k: stamps.append(time.perf_counter()),
            )
            out["length"] = length if steps is not None else None
            marks = [begun, *stamps, time.perf_counter()]
        except Cancelled:
            out["bmc_ms"] = f"timeout > {budget:g} s"
            out["length"] = None
            marks = [begun, *stamps]
        # refuting bounds 0, 1, ..., length - 1, then finding the plan (and its trace)
        out["per_bound_ms"] = [ms(b - a) for a, b in itertools.pairwise(marks)]
        if out["length"] is None:
            # the profile would run out of time too
            return {**out, **_after(smv.text, name, result.bound, budget, profile=False)}
        gc.collect()
        begun = time.perf_counter()
        answer = NusmvPlanner(model, process).plan(problem)
        out["planner_call_ms"] = ms(time.perf_counter() - begun)
        out["planner_status"] = answer.status.value
    except Exception as error:
        out["error"] = f"{type(error).__name__}: {error}"
    finally:
        process.stop()
    return {**out, **_after(smv.text, name, result.bound, budget)}


def _after(text: str, name: str, bound: int, budget: float, profile: bool = True) -> dict[str, Any]:
    """The profile of the worker's loop and the executable's engines."""
    return {
        "profile": _profile(text, name, bound, budget) if profile else {},
        "executable": _engines(text, name, bound, budget),
    }


def _profile(text: str, name: str, bound: int, budget: float) -> dict[str, Any]:
    """The worker's BMC loop under cProfile, in a process of its own (`--profile-worker`)."""
    with tempfile.TemporaryDirectory() as folder:
        model = Path(folder) / "plan.smv"
        answer = Path(folder) / "profile.json"
        model.write_text(text)
        command = [sys.executable, __file__, "--profile-worker", str(model), name, str(bound)]
        try:
            subprocess.run(
                [*command, str(answer)],
                timeout=budget,
                check=True,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.PIPE,
            )
        except subprocess.TimeoutExpired:
            return {"error": f"timeout > {budget:g} s"}
        except subprocess.CalledProcessError as error:
            return {"error": error.stderr.decode(errors="replace")[-2000:]}
        found: dict[str, Any] = json.loads(answer.read_text())
        return found


PROFILE_GROUPS: tuple[tuple[str, str], ...] = (
    ("solve", "SatSolver_solve"),
    ("add clauses", "SatSolver_add"),
    ("CNF conversion", "Be_ConvertToCnf"),
    ("inlining", "Be_apply_inlining"),
    ("problem generation", "Bmc_Gen_LtlProblem"),
    ("solver destroy", "destroy"),
    ("counterexample", "generate_cntexample"),
)


def profile_worker(model: str, name: str, bound: int, output: str) -> int:
    """In a process of its own: load the model into the worker's session, set BMC up, and
    profile one `ltl_bmc` request (the loop the planner runs)."""
    import cProfile
    import pstats

    from pynusmv.init import init_nusmv  # only in this process, as in the worker

    from seqplan.backends.nusmv.worker import _Session

    class Quiet:
        def send(self, message: Any) -> None:
            pass

    init_nusmv()
    session = _Session()
    conn: Any = Quiet()
    started = time.perf_counter()
    session.load(conn, Path(model).read_text())
    loaded = time.perf_counter()
    session.ltl_bmc(conn, name, 0, False)  # the boolean model and BMC set-up
    ready = time.perf_counter()
    profiler = cProfile.Profile()
    profiler.enable()
    length, steps, _ = session.ltl_bmc(conn, name, bound, False)
    profiler.disable()
    done = time.perf_counter()
    stats = pstats.Stats(profiler).stats  # type: ignore[attr-defined]
    groups = {group: 0.0 for group, _ in PROFILE_GROUPS}
    for (_, _, function), (_, _, own, _, _) in stats.items():
        for group, pattern in PROFILE_GROUPS:
            if pattern in function:
                groups[group] += own
                break
    total = done - ready
    share = {group: round(seconds / total, 3) for group, seconds in groups.items()}
    share["other"] = round(1.0 - sum(share.values()), 3)
    answer = {
        "load_ms": ms(loaded - started),
        "bmc_setup_and_bound_0_ms": ms(ready - loaded),
        "bmc_ms": ms(total),
        "length": length if steps is not None else None,
        "share": share,
    }
    Path(output).write_text(json.dumps(answer))
    return 0


def _engines(text: str, ltl: str, bound: int, budget: float) -> list[dict[str, Any]]:
    """The NuSMV executable, one process per engine; NuSMV's own `time` (CPU seconds) around
    the check, and the wall time of the whole process."""
    from seqplan.backends.nusmv.executable import find_executable

    executable = find_executable()
    if executable is None:
        return [{"error": "no NuSMV executable"}]
    final = re.search(rf"LTLSPEC NAME {re.escape(ltl)} := G !(\w+);", text)
    if final is None:
        return [{"error": "no plan specification in the SMV text"}]
    invar = "_bench_invar"
    found: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory() as folder:
        model = Path(folder) / "plan.smv"
        model.write_text(text + f"\nINVARSPEC NAME {invar} := !{final.group(1)};\n")
        for engine, command in ENGINES:
            script = Path(folder) / "script"
            script.write_text(
                "set on_failure_script_quits\n"
                f"read_model -i {model}\ngo_bmc\ntime\n"
                + command.format(bound=bound, ltl=ltl, invar=invar)
                + "\ntime\nquit\n"
            )
            item: dict[str, Any] = {"engine": engine}
            begun = time.perf_counter()
            try:
                ran = subprocess.run(
                    [executable, "-source", str(script)],
                    timeout=budget,
                    capture_output=True,
                    text=True,
                )
            except subprocess.TimeoutExpired:
                item["error"] = f"timeout > {budget:g} s"
                found.append(item)
                continue
            item["wall_ms"] = ms(time.perf_counter() - begun)
            said = ran.stdout + ran.stderr
            elapsed = re.findall(r"elapse: ([0-9.]+) seconds", said)
            if elapsed:
                item["check_cpu_s"] = float(elapsed[-1])
            item["refuted_bounds"] = len(re.findall(r"-- no (?:proof or )?counterexample", said))
            item["false"] = bool(re.search(r"is false", said))
            found.append(item)
    return found


def breakdown_text(item: dict[str, Any]) -> str:
    length = item.get("length")
    plan = "no plan within the budget" if length is None else f"plan of {length}"
    lines = [f"### {item['point']} (bound {item['bound']}, {plan})"]
    if "error" in item:
        lines.append(f"error: {item['error']}")
    for key, label in (
        ("generate_smv_ms", "generate the SMV text (Python)"),
        ("worker_start_ms", "start the worker (and load a one-variable model)"),
        ("load_ms", "load: parse, flatten, encode, flat model"),
        ("bmc_setup_and_bound_0_ms", "boolean model, BMC set-up, bound 0"),
        ("bmc_ms", "ltl_bmc request: bounds 0 to the plan length"),
        ("planner_call_ms", "NusmvPlanner.plan on the warm worker"),
    ):
        value = item.get(key)
        if value is not None:
            lines.append(
                f"- {label}: " + (f"{value:.1f} ms" if isinstance(value, float) else value)
            )
    per = item.get("per_bound_ms")
    if per and item.get("length") is None:
        lines.append(
            "- per bound refuted, ms: "
            + ", ".join(f"{value:.0f}" for value in per)
            + ", then the budget ran out"
        )
    elif per:
        lines.append("- per bound, ms: " + ", ".join(f"{value:.0f}" for value in per))
        lines.append(
            f"  (the last 3 refutations: {sum(per[-4:-1]):.0f} ms of {sum(per):.0f}; "
            f"finding the plan: {per[-1]:.0f} ms)"
        )
    profile = item.get("profile", {})
    if "share" in profile:
        share = ", ".join(f"{k} {v * 100:.0f} %" for k, v in profile["share"].items())
        lines.append(f"- profile of the loop ({profile['bmc_ms']:.0f} ms): {share}")
    elif profile:
        lines.append(f"- profile: {profile.get('error')}")
    for engine in item.get("executable", []):
        if "error" in engine:
            lines.append(f"- NuSMV executable, {engine.get('engine', '')}: {engine['error']}")
            continue
        lines.append(
            f"- NuSMV executable, `{engine['engine']}`: {engine.get('check_cpu_s', '?')} s CPU "
            f"(process {engine['wall_ms'] / 1000:.2f} s), {engine['refuted_bounds']} bounds "
            f"refuted, {'plan found' if engine['false'] else 'NO PLAN FOUND'}"
        )
    return "\n".join(lines)


# ---- main ------------------------------------------------------------------------------


def _pick(names: str, default: Sequence[str] | None) -> list[Point]:
    by_name = {p.name: p for p in GRID}
    wanted = [n.strip() for n in names.split(",") if n.strip()] if names else default
    if wanted is None:
        return list(GRID)
    unknown = [n for n in wanted if n not in by_name]
    if unknown:
        raise SystemExit(f"not in the grid: {', '.join(unknown)} (grid: {', '.join(by_name)})")
    return [by_name[n] for n in wanted]


def main(argv: Sequence[str] | None = None) -> int:
    arguments = list(sys.argv[1:] if argv is None else argv)
    if arguments[:1] == ["--profile-worker"]:
        model, name, bound, output = arguments[1:5]
        return profile_worker(model, name, int(bound), output)

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument(
        "--quick", action="store_true", help="1 repetition, 20 s budget, small points"
    )
    parser.add_argument("--points", default="", help="comma-separated points, e.g. 2x4,3x4+home")
    parser.add_argument("--budget", type=float, help="seconds per call (default 120, quick 20)")
    parser.add_argument(
        "--breakdown", default="", help="also take NuSMV's time apart at these points (e.g. 3x4)"
    )
    parser.add_argument(
        "--breakdown-only", action="store_true", help="only the breakdown, no side-by-side runs"
    )
    parser.add_argument("--output", type=Path, default=RESULTS)
    args = parser.parse_args(arguments)

    settings = QUICK if args.quick else FULL
    if args.budget is not None:
        settings = replace(settings, budget=args.budget)
    points = _pick(args.points, QUICK_POINTS if args.quick else None)

    results: list[Result] = []
    if not (args.breakdown_only and args.breakdown):
        for point in points:
            print(f"{point.name} …", file=sys.stderr, flush=True)
            results.append(run_point(point, settings))
            done = results[-1]
            for what, error in (
                ("point", done.error),
                ("SAT fast", done.fast.error),
                ("SAT optimal", done.optimal.error),
                ("NuSMV", done.nusmv.error),
            ):
                if error:
                    print(f"  {what}: {error}", file=sys.stderr)

    breakdowns: list[dict[str, Any]] = []
    if args.breakdown:
        for point in _pick(args.breakdown, None):
            print(f"breakdown {point.name} …", file=sys.stderr, flush=True)
            breakdowns.append(breakdown(point, settings.budget))

    if results:
        print(results_table(results, settings.budget))
        print()
        print(_notes(settings))
    for item in breakdowns:
        print()
        print(breakdown_text(item))

    bad = [r for r in results if agreement(r).ok is False]
    for r in bad:
        print(
            f"\n!!! {r.point}: {agreement(r).text}\n"
            f"    NuSMV ({r.nusmv.length}): {', '.join(r.nusmv.plan)}\n"
            f"    SAT optimal ({r.optimal.length}): {', '.join(r.optimal.plan)}",
            file=sys.stderr,
        )
    written = _json(results, settings, breakdowns)
    if not results and args.output.exists():  # a breakdown only: keep the points measured
        written = {**json.loads(args.output.read_text()), "breakdown": breakdowns}
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps(written, indent=2) + "\n")
    print(f"\nJSON: {args.output}", file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
