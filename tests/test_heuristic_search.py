"""Fast mode's greedy search over states (seqplan.heuristic_search) against breadth-first
search, on random problems and on the bolt cells.

Every plan it returns must replay under the runner's rules; it must find a plan whenever one
exists (a finite state space, and it prunes only states the sound relaxation proves hopeless),
and it may say "every reachable state seen" only where the oracle finds no plan at all.
"""

from __future__ import annotations

import sys
import time
from dataclasses import replace
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from oracle import shortest_plan
from planning_models import guarded_planning_cases, planning_cases

from seqplan import Model, ModelBuilder
from seqplan.backends.guards import guarded
from seqplan.backends.sat import SatPlanner
from seqplan.backends.sat.planner import EXPANSIONS_PER_CONFLICT, FIRST_BUDGET
from seqplan.heuristic_search import CHECK_EVERY, GreedySearch
from seqplan.planning import Mode, PlanningProblem, PlanStatus, replay, rounds
from seqplan.query import resolve_predicate
from seqplan.system import System

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
from bolt_cell import bolt_cell, expected_shortest, goal_expr

UNBOUNDED = 200
CASES = settings(
    max_examples=300, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)


def never() -> bool:
    return False


def soon() -> float:
    return time.monotonic() + 60


@CASES
@given(planning_cases())
def test_the_search_agrees_with_breadth_first_search(case: tuple[Model, PlanningProblem]) -> None:
    assert_agrees_with_breadth_first_search(*case)


@settings(CASES, max_examples=150)
@given(guarded_planning_cases())
def test_on_guarded_models_too(case: tuple[Model, PlanningProblem]) -> None:
    """The forbidden set is checked late, and only its parts a step writes into: a state a
    controlled step may not enter but an uncontrollable one may must still be reached."""
    assert_agrees_with_breadth_first_search(*case)


def assert_agrees_with_breadth_first_search(model: Model, problem: PlanningProblem) -> None:
    system = System(model)
    found = GreedySearch(system).search(problem, soon(), never)
    best = shortest_plan(system, replace(problem, max_steps=UNBOUNDED))
    if best is None:
        assert found.steps is None and found.exhausted, found
        return
    assert found.steps is not None, "a plan exists, but the search gave up"
    assert replay(system, problem, found.steps).ok, replay(system, problem, found.steps)
    assert len(found.steps) >= len(best)


def test_a_state_refused_to_a_controlled_step_is_still_reached_by_an_effect() -> None:
    """From e == 0 (itself forbidden: a recovery start), `c` and the effect `f` both lead to
    e == 1, which is forbidden (`boom` may follow) and so closed to `c` but not to `f`.
    `c` comes first: the search must not take "seen by `c`" for "seen"."""
    b = ModelBuilder("refused")
    m = b.resource("m")
    m.estimated("e", "0..2", 2)
    m.measured("bad", bool, False)
    m.measured("seen", bool, True)
    m.controlled("c", "e == 0 / e := 1")
    m.controlled("d", "e == 1 / e := 2")
    m.effect("f", "e == 0 / e := 1, seen := true", timeout=1.0)  # seen is true already
    m.effect("boom", "e == 1 && !bad / bad := true", timeout=1.0)
    m.spec("safe", "!bad")
    safe = guarded(b.build())
    system = System(safe)
    start = {**safe.initial_state(), "m.e": 0}
    assert system.forbidden is not None and system.forbidden({**start, "m.e": 1})
    problem = PlanningProblem(start, resolve_predicate(safe, "m.e == 2", "goal"))
    found = GreedySearch(system).search(problem, soon(), never)
    assert found.steps is not None
    assert [s.transition for s in found.steps] == ["m.f", "m.d"]
    assert replay(system, problem, found.steps).ok


@pytest.mark.parametrize(("robots", "bolts"), [(3, 4), (3, 6), (4, 6), (2, 8), (4, 8)])
def test_on_the_bolt_cells_the_plan_is_the_shortest(robots: int, bolts: int) -> None:
    """The relaxation counts the steps left exactly here, so the search walks the optimum."""
    model, text = bolt_cell(robots, bolts)
    model = guarded(model)
    system = System(model)
    problem = PlanningProblem(model.initial_state(), goal_expr(model, text), max_steps=100)
    found = GreedySearch(system).search(problem, soon(), never)
    assert found.steps is not None
    assert replay(system, problem, found.steps).ok
    assert len(found.steps) == expected_shortest(robots, bolts)


def test_a_cancelled_search_stops_within_a_few_expansions() -> None:
    model, text = bolt_cell(4, 8)
    system = System(model)
    problem = PlanningProblem(model.initial_state(), goal_expr(model, text))
    found = GreedySearch(system).search(problem, soon(), lambda: True)
    assert found.steps is None and not found.exhausted
    assert found.expanded < CHECK_EVERY


def plateau() -> tuple[System, PlanningProblem]:
    """`go` would reach the goal, but a specification forbids it, which the relaxation does
    not see: every state of the counter `n` is one step from the goal by its count."""
    b = ModelBuilder("plateau")
    r = b.resource("r")
    r.goal("n", "0..30", 0)
    r.goal("go", bool, False)
    r.controlled("up", "n < 30 / n := n + 1")
    r.controlled("start", "!go / go := true")
    r.spec("never", "!go")
    system = System(guarded(b.build()))
    return system, PlanningProblem(
        system.model.initial_state(), resolve_predicate(system.model, "r.go", "goal")
    )


def test_a_search_on_a_plateau_stops_once_it_stalls() -> None:
    """With `stall`, the search stops after that many states none closer to the goal than
    the first; without, it sees every state and says that no plan exists."""
    system, problem = plateau()
    stalled = GreedySearch(system).start(problem).run(soon(), never, stall=5)
    assert stalled.steps is None and not stalled.exhausted
    assert stalled.stalled == 5 and stalled.expanded == 6
    whole = GreedySearch(system).search(problem, soon(), never)
    assert whole.steps is None and whole.exhausted and whole.expanded == 31


def test_fast_mode_takes_the_greedy_plan_where_its_rounds_fit_the_bound() -> None:
    """On the 6x10 bolt cell the SAT passes stall (robots must wait while one works) and
    the greedy search's slices between them answer, with the shortest plan."""
    model, text = bolt_cell(6, 10)
    planner = SatPlanner(model)
    problem = PlanningProblem(
        model.initial_state(), goal_expr(model, text), max_steps=64, budget=30
    )
    greedy = planner.plan(problem)
    assert greedy.status is PlanStatus.FOUND and greedy.plan is not None
    assert greedy.stats.detail.startswith("greedy search")
    assert len(greedy.plan.steps) == expected_shortest(6, 10)
    assert greedy.stats.horizon == rounds(greedy.plan.depends_on) <= problem.max_steps
    # a bound below the greedy plan's rounds: that plan is not an answer
    tight = planner.plan(replace(problem, max_steps=greedy.stats.horizon - 1, budget=2))
    assert tight.stats.detail == ""
    if tight.status is PlanStatus.FOUND:
        assert tight.plan is not None and tight.stats.horizon < greedy.stats.horizon
        assert replay(planner.system, problem, tight.plan.steps).ok


def test_a_greedy_search_on_its_way_to_the_goal_is_not_stopped_for_a_sat_pass() -> None:
    """At 6x10 the greedy search needs more states than its first slice, all of them coming
    closer to the goal: it goes on, and no SAT horizon is ever encoded."""
    model, text = bolt_cell(6, 10)
    planner = SatPlanner(model)
    problem = PlanningProblem(model.initial_state(), goal_expr(model, text), max_steps=64)
    result = planner.plan(problem)
    assert result.stats.detail.startswith("greedy search over")
    expanded = int(result.stats.detail.split()[3])
    assert expanded > FIRST_BUDGET * EXPANSIONS_PER_CONFLICT  # beyond the first slice
    assert planner.unrolling(Mode.FAST).states == 0


def test_optimal_mode_proves_a_greedy_plan_as_long_as_the_lower_bound_shortest() -> None:
    """At 6x10, SAT does not refute or satisfy the optimum's length in a minute; the
    greedy plan is as long as the LM-cut bound, so it is proven with no SAT call."""
    model, text = bolt_cell(6, 10)
    planner = SatPlanner(model)
    problem = PlanningProblem(
        model.initial_state(), goal_expr(model, text), max_steps=40, budget=60, mode=Mode.OPTIMAL
    )
    result = planner.plan(problem)
    assert result.status is PlanStatus.FOUND and result.plan is not None
    assert result.stats.proven_shortest
    assert len(result.plan.steps) == expected_shortest(6, 10)
    assert replay(planner.system, problem, result.plan.steps).ok


def test_rounds_is_the_longest_chain_of_waiting_steps() -> None:
    assert rounds(()) == 0
    assert rounds((frozenset(), frozenset(), frozenset())) == 1
    assert rounds((frozenset(), frozenset({0}), frozenset(), frozenset({1, 2}))) == 3
