"""The LM-cut lower bound (seqplan.lower_bound) against breadth-first search.

No plan may be shorter than the bound, and "the relaxation cannot reach the goal" must mean
that no plan exists; on the bolt cells, where the shortest plan is known (3m + 2), the bound
is exactly it, which is what lets optimal mode skip every refutation there.
"""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from oracle import shortest_plan
from planning_models import planning_cases

from seqplan import Model, load_model_text
from seqplan.domains import Value
from seqplan.lower_bound import lower_bound
from seqplan.planning import PlanningProblem
from seqplan.query import resolve_predicate
from seqplan.system import System

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
from bolt_cell import bolt_cell, expected_shortest, goal_expr

UNBOUNDED = 200
CASES = settings(
    max_examples=300, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)


def initial_of(model: Model) -> dict[str, Value]:
    return {name: v.initial for name, v in model.variables.items()}


@CASES
@given(planning_cases())
def test_no_plan_is_shorter_than_the_bound(case: tuple[Model, PlanningProblem]) -> None:
    model, problem = case
    system = System(model)
    bound = lower_bound(system, problem.initial, problem.goal)
    best = shortest_plan(system, replace(problem, max_steps=UNBOUNDED))
    if bound is None:
        assert best is None, "the relaxation found no way, but a plan exists"
    elif best is not None:
        assert bound <= len(best), (bound, len(best))


@pytest.mark.parametrize(("robots", "bolts"), [(1, 2), (2, 3), (3, 4), (3, 6), (2, 8), (4, 8)])
def test_the_bound_is_the_shortest_plan_on_the_bolt_cells(robots: int, bolts: int) -> None:
    model, text = bolt_cell(robots, bolts)
    bound = lower_bound(System(model), initial_of(model), goal_expr(model, text))
    assert bound == expected_shortest(robots, bolts)


COUNTER = """
model: counter
resources:
  c:
    estimated: {x: "0..5 = 0", y: bool = false}
    controlled:
      up:   "x < 5 / x := x + 1"
      flip: "x == 3 || x == 5 / y := !y"
"""


def test_a_value_computed_from_others_costs_a_step_per_value() -> None:
    model = load_model_text(COUNTER, "counter.yaml")
    system = System(model)
    start = initial_of(model)

    def bound(goal: str) -> int | None:
        return lower_bound(system, start, resolve_predicate(model, goal, "goal"))

    assert bound("c.x == 4") == 4  # up, up, up, up: each value of x a copy of `up`
    assert bound("c.x == 3 && c.y") == 4  # a disjunctive guard: its projection x in {3, 5}
    assert bound("c.x == 0") == 0
