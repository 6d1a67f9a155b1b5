"""Fast mode's search for several required completions in turn, beside the joint search.

The engine asks for one plan that completes every executing operation. On the two-station
cell a joint plan of two operations took 26 s where each in turn took a few, so fast mode
also plans the completions one after another and takes whichever plan comes first; the
joint search alone may say that there is none (`first_plan`'s rules).
"""

from __future__ import annotations

import time

from seqplan import Model, ModelBuilder
from seqplan.backends.sat import SatPlanner
from seqplan.backends.sat.planner import Search, finish, first_plan
from seqplan.planning import Mode, PlanningProblem, PlanResult, PlanStats, PlanStatus, replay
from seqplan.protocols import CancelToken
from seqplan.query import resolve_predicate


def answer(status: PlanStatus, reason: str) -> PlanResult:
    return PlanResult(status, PlanStats(Mode.FAST, 0, 0.0, False), None, reason)


def search(name: str, slices: int, result: PlanResult, log: list[str]) -> Search:
    for _ in range(slices):
        log.append(name)
        yield
    log.append(f"{name} answers")
    return result


def test_the_plan_in_turn_wins_when_it_comes_first() -> None:
    log: list[str] = []
    joint = search("joint", 3, answer(PlanStatus.FOUND, "joint plan"), log)
    in_turn = search("in turn", 1, answer(PlanStatus.FOUND, "plan in turn"), log)
    assert first_plan(joint, in_turn).reason == "plan in turn"
    assert log == ["joint", "in turn", "joint", "in turn answers"]


def test_no_plan_in_turn_leaves_the_joint_search_to_go_on_alone() -> None:
    log: list[str] = []
    joint = search("joint", 3, answer(PlanStatus.FOUND, "joint plan"), log)
    in_turn = search("in turn", 0, answer(PlanStatus.NO_PLAN, "a part has none"), log)
    assert first_plan(joint, in_turn).reason == "joint plan"
    assert log == ["joint", "in turn answers", "joint", "joint", "joint answers"]


def test_the_joint_search_finding_none_is_the_answer() -> None:
    log: list[str] = []
    joint = search("joint", 1, answer(PlanStatus.NO_PLAN, "no plan within 9 rounds"), log)
    in_turn = search("in turn", 5, answer(PlanStatus.FOUND, "plan in turn"), log)
    assert first_plan(joint, in_turn).reason == "no plan within 9 rounds"
    assert log == ["joint", "in turn", "joint answers"]


def test_an_easy_joint_plan_comes_before_the_search_in_turn_starts() -> None:
    log: list[str] = []
    joint = search("joint", 1, answer(PlanStatus.FOUND, "joint plan"), log)
    in_turn = search("in turn", 0, answer(PlanStatus.FOUND, "plan in turn"), log)
    assert first_plan(joint, in_turn, head_start=2).reason == "joint plan"
    assert log == ["joint", "joint answers"]


def two_jobs() -> Model:
    """Two jobs, each done by an automatic transition once its part is set. Setting `x`
    (job a) needs `y` unset, so a first leaves no way to b, while b first leaves a
    possible; `both` sets the two parts at once; `confirm` is only for a goal."""
    b = ModelBuilder("two_jobs")
    r = b.resource("r")
    for name in ("x", "y", "ok"):
        r.goal(name, bool, False)
    for name in ("done_a", "done_b"):
        r.estimated(name, bool, False)
    r.controlled("set_x", "!x / x := true")
    r.controlled("set_y", "!x && !y / y := true")
    r.controlled("both", "!x && !y / x := true, y := true")
    r.controlled("confirm", "!ok / ok := true")
    r.automatic("fin_a", "x && !done_a / done_a := true")
    r.automatic("fin_b", "y && !done_b / done_b := true")
    return b.build()


def in_turn(model: Model, problem: PlanningProblem) -> PlanResult:
    """The search in turn alone, run to its end."""
    planner = SatPlanner(model)
    try:
        started = time.monotonic()
        unrolling = planner.unrolling(Mode.FAST)
        return finish(planner._in_turn(unrolling, problem, started, started + 10, CancelToken()))
    finally:
        planner.close()


def test_a_completion_fired_on_the_way_is_not_planned_again_and_the_goal_comes_last() -> None:
    model = two_jobs()
    problem = PlanningProblem(
        model.initial_state(),
        goal=resolve_predicate(model, "r.ok"),
        completions=frozenset({"r.fin_a", "r.fin_b"}),
        disabled=frozenset({"r.set_x", "r.set_y"}),
    )
    result = in_turn(model, problem)
    assert result.status is PlanStatus.FOUND and result.plan is not None
    assert replay(SatPlanner(model).system, problem, result.plan.steps).ok
    assert result.stats.detail == "2 completions in turn"
    # a's part sets both parts, so b is done on its way and only the goal is left
    assert sorted(result.plan.transitions[:3]) == ["r.both", "r.fin_a", "r.fin_b"]
    assert result.plan.transitions[3:] == ("r.confirm",)


def test_a_part_that_cannot_follow_the_one_before_is_no_plan_in_turn() -> None:
    model = two_jobs()
    problem = PlanningProblem(
        model.initial_state(),
        completions=frozenset({"r.fin_a", "r.fin_b"}),
        disabled=frozenset({"r.both"}),
        max_steps=6,
    )
    # in their order a comes first, and then b has no way
    assert in_turn(model, problem).status is not PlanStatus.FOUND
    joint = SatPlanner(model).plan(problem)  # b first, then a
    assert joint.plan is not None
    assert joint.plan.transitions == ("r.set_y", "r.fin_b", "r.set_x", "r.fin_a")
