"""The SAT planner against the brute-force oracle on random small problems (hypothesis).

Optimal mode must find plans exactly as long as the oracle's shortest, and both modes must
agree with the oracle on "no plan"; every plan either mode returns must replay.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import replace

from hypothesis import HealthCheck, Phase, given, settings
from oracle import shortest_plan
from planning_models import MAX_STEPS, planning_cases

from seqplan import Model
from seqplan.backends.sat import SatPlanner
from seqplan.planning import Mode, PlanningProblem, PlanStatus, replay
from seqplan.system import System

UNBOUNDED = 200
CASES = settings(
    max_examples=250, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)


@CASES
@given(planning_cases())
def test_sat_planner_agrees_with_breadth_first_search(case: tuple[Model, PlanningProblem]) -> None:
    assert_agrees_with_breadth_first_search(*case)


def assert_agrees_with_breadth_first_search(model: Model, problem: PlanningProblem) -> None:
    """Both modes against the oracle on `System(model)` (a guarded model's too)."""
    planner = SatPlanner(model)
    system = planner.system
    bounded = replace(problem, max_steps=MAX_STEPS, budget=30.0)
    # the oracle's shortest plan with no practical bound: None means no plan at all
    best = shortest_plan(system, replace(problem, max_steps=UNBOUNDED))

    optimal = planner.plan(replace(bounded, mode=Mode.OPTIMAL))
    if best is None or len(best) > MAX_STEPS:
        assert optimal.status is PlanStatus.NO_PLAN, optimal
    else:
        assert optimal.status is PlanStatus.FOUND, optimal
        assert optimal.plan is not None and len(optimal.plan.steps) == len(best)
        assert optimal.stats.proven_shortest
        assert replay(system, problem, optimal.plan.steps).ok

    fast = planner.plan(replace(bounded, mode=Mode.FAST))
    if best is None:
        assert fast.status is PlanStatus.NO_PLAN, fast
    elif len(best) <= MAX_STEPS:  # a plan of that many transitions has at most that many rounds
        assert fast.status is PlanStatus.FOUND, fast
    if fast.status is PlanStatus.FOUND:
        assert fast.plan is not None and best is not None
        assert replay(system, problem, fast.plan.steps).ok
        assert len(fast.plan.steps) >= len(best)
        assert fast.stats.horizon <= MAX_STEPS


def test_the_generated_problems_mean_something() -> None:
    """Printed with -s: the oracle's plan lengths on as many cases as the agreement test
    draws, from the same strategy with the same settings; measured here, by the oracle
    alone, so the test depends on no other test and no order."""
    lengths: Counter[str] = Counter()

    @settings(CASES, phases=[Phase.generate])
    @given(planning_cases())
    def measure(case: tuple[Model, PlanningProblem]) -> None:
        model, problem = case
        best = shortest_plan(System(model), replace(problem, max_steps=UNBOUNDED))
        lengths["none" if best is None else str(len(best))] += 1

    measure()
    total = sum(lengths.values())
    print("oracle plan lengths:", dict(sorted(lengths.items())))
    long_plans = sum(n for length, n in lengths.items() if length != "none" and int(length) >= 3)
    assert total >= 200
    assert lengths["none"] >= total * 0.05
    assert long_plans >= total * 0.15
