"""The NuSMV planner against the SAT planner's optimal mode and breadth-first search.

On random problems (`long_planning_models.long_planning_cases()`, plans of mostly 5–12 steps
or none, and `planning_models.planning_cases()`, mostly short ones with every kind of guard
and action): `NusmvPlanner` finds a plan exactly when `SatPlanner` in optimal mode does, of
the same length, which is the length of the oracle's shortest plan (`oracle.shortest_plan`),
and every plan it returns replays. A few problems also go through the NuSMV executable
(`ExecutablePlanner`), which must give the same lengths. The last test prints the histogram of
plan lengths and checks that the problems are not mostly trivial.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterator
from dataclasses import replace

import pytest
from hypothesis import HealthCheck, Phase, given, settings
from long_planning_models import long_planning_cases
from oracle import shortest_plan
from planning_models import planning_cases

from seqplan import Model, load_model_text
from seqplan.backends.nusmv.executable import ExecutablePlanner, NusmvExecutable, find_executable
from seqplan.backends.nusmv.planner import NusmvPlanner
from seqplan.backends.nusmv.process import NusmvProcess, nusmv_available
from seqplan.backends.sat import SatPlanner
from seqplan.expr import Binary, Const, Var
from seqplan.planning import Mode, PlanningProblem, PlanResult, PlanStatus, replay
from seqplan.system import System

pytestmark = pytest.mark.skipif(not nusmv_available(), reason="pynusmv is not installed")

BUDGET = 30.0
RANDOM = settings(
    deadline=None, derandomize=True, database=None, suppress_health_check=list(HealthCheck)
)


@pytest.fixture(scope="module")
def process() -> Iterator[NusmvProcess]:
    """One NuSMV worker for every case of the module."""
    shared = NusmvProcess()
    yield shared
    shared.stop()


def _length(result: PlanResult) -> int | None:
    """The plan's length, None for "no plan"; anything else (unknown) fails the test."""
    assert result.status is not PlanStatus.UNKNOWN, result
    if result.status is PlanStatus.NO_PLAN:
        assert result.plan is None
        return None
    assert result.plan is not None
    return len(result.plan.steps)


def _agree(model: Model, problem: PlanningProblem, process: NusmvProcess) -> int | None:
    """NuSMV, SAT (optimal) and BFS agree on the shortest length; the length."""
    problem = replace(problem, mode=Mode.OPTIMAL, budget=BUDGET)
    system = System(model)
    best = shortest_plan(system, problem)
    expected = None if best is None else len(best)

    sat = SatPlanner(model).plan(problem)
    nusmv = NusmvPlanner(model, process).plan(problem)
    assert _length(nusmv) == _length(sat), (nusmv, sat)
    assert _length(sat) == expected, (sat, best)
    if nusmv.plan is not None:
        assert nusmv.stats.proven_shortest
        assert dict(nusmv.plan.initial) == dict(problem.initial)
        judged = replay(system, problem, nusmv.plan.steps)
        assert judged.ok, (judged, nusmv.plan)
    return expected


LONG_CASES = settings(RANDOM, max_examples=200)
SMALL_CASES = settings(RANDOM, max_examples=45)


@LONG_CASES
@given(long_planning_cases())
def test_nusmv_agrees_with_sat_on_long_plans(
    process: NusmvProcess, case: tuple[Model, PlanningProblem]
) -> None:
    _agree(*case, process)


@SMALL_CASES
@given(planning_cases())
def test_nusmv_agrees_with_sat_on_small_problems(
    process: NusmvProcess, case: tuple[Model, PlanningProblem]
) -> None:
    _agree(*case, process)


@pytest.mark.skipif(find_executable() is None, reason="no NuSMV executable")
@settings(RANDOM, max_examples=20)
@given(long_planning_cases())
def test_the_executable_plans_as_long(
    process: NusmvProcess, case: tuple[Model, PlanningProblem]
) -> None:
    model, problem = case
    problem = replace(problem, mode=Mode.OPTIMAL, budget=BUDGET)
    expected = _length(NusmvPlanner(model, process).plan(problem))
    found = ExecutablePlanner(model, NusmvExecutable()).plan(problem)
    assert _length(found) == expected, found
    if found.plan is not None:
        assert replay(System(model), problem, found.plan.steps).ok


# minimal reproductions of what the random cases found -------------------------------------

COUNTS = """
model: counts
resources:
  m:
    goal: {a: "0..2 = 0"}
    measured: {b: "0..2 = 0"}
    controlled:
      start: "m.a == 0 / m.a := 2"
    effects:
      settle: "m.a == 2 && m.b == 0 / m.b := 1"
"""


@pytest.mark.parametrize("written", ["1", "0", "?"])
def test_an_integer_written_as_zero_or_one_is_no_boolean(
    process: NusmvProcess, written: str
) -> None:
    """`Const(1) == Const(True)` (and 0 == False) in Python: the SMV translation took an
    effect's `m.b := 1` (or a free choice's 0 and 1) for a boolean write and wrote the goal's
    stability as `!m__b`, which NuSMV rejects as a type error."""
    model = load_model_text(COUNTS.replace("m.b := 1", f"m.b := {written}"))
    goal = Binary("&&", Binary("==", Var("m.a"), Const(2)), Binary("==", Var("m.b"), Const(1)))
    problem = PlanningProblem(model.initial_state(), goal, max_steps=5)
    assert _agree(model, problem, process) == (2 if written != "0" else None)


def test_the_generated_problems_mean_something() -> None:
    """Printed with -s: the oracle's plan lengths on as many cases as the agreement tests
    draw, from the same strategies with the same settings; measured here, by the oracle
    alone, so the test depends on no other test and no order."""
    lengths: Counter[str] = Counter()

    def measure(case: tuple[Model, PlanningProblem]) -> None:
        model, problem = case
        best = shortest_plan(System(model), replace(problem, mode=Mode.OPTIMAL))
        lengths["none" if best is None else str(len(best))] += 1

    for cases, strategy in ((LONG_CASES, long_planning_cases()), (SMALL_CASES, planning_cases())):
        settings(cases, phases=[Phase.generate])(given(strategy)(measure))()
    total = sum(lengths.values())
    ordered = sorted(lengths.items(), key=lambda item: int(item[0]) if item[0] != "none" else 99)
    print(f"\noracle plan lengths over {total} cases:", dict(ordered))
    long_plans = sum(n for length, n in lengths.items() if length != "none" and int(length) >= 5)
    assert total >= 200
    assert long_plans >= total * 0.30
    assert lengths["none"] >= total * 0.10
