"""The SAT planner on hand-written problems: the thesis' conveyor, each rule of §9, budgets."""

from __future__ import annotations

import threading
from dataclasses import replace
from pathlib import Path

import pytest
from pigeons import pigeon_goal, pigeon_model

from seqplan import ModelBuilder, load_model
from seqplan.backends.sat import SatPlanner
from seqplan.planning import Mode, PlanningProblem, PlanStatus, replay
from seqplan.query import resolve_predicate

ROOT = Path(__file__).resolve().parent.parent
MODES = [Mode.FAST, Mode.OPTIMAL]


@pytest.fixture(scope="module")
def conveyor():  # type: ignore[no-untyped-def]
    model = load_model(ROOT / "examples" / "conveyor.yaml")
    return model, SatPlanner(model)


@pytest.mark.parametrize("mode", MODES)
def test_conveyor_to_s2_is_start_depart_arrive(conveyor, mode: Mode) -> None:  # type: ignore[no-untyped-def]
    model, planner = conveyor
    goal = resolve_predicate(model, "conveyor.s2")
    result = planner.plan(PlanningProblem(model.initial_state(), goal, mode=mode))
    assert result.status is PlanStatus.FOUND
    assert result.plan.transitions == ("conveyor.start", "conveyor.depart", "conveyor.arrive")
    assert result.stats.proven_shortest is (mode is Mode.OPTIMAL)
    # depart waits for start, arrive for depart: a chain
    assert result.plan.depends_on == (frozenset(), frozenset({0}), frozenset({0, 1}))


@pytest.mark.parametrize("mode", MODES)
def test_cancelling_the_move_stops_the_motor(conveyor, mode: Mode) -> None:  # type: ignore[no-untyped-def]
    model, planner = conveyor
    start = {
        **model.initial_state(),
        "conveyor.motor": True,
        "conveyor.s1": False,
        "conveyor.between": True,
    }
    goal = resolve_predicate(model, "!conveyor.s2")
    # the goal holds already but arrive would falsify it: not stable, so stop the motor
    result = planner.plan(PlanningProblem(start, goal, mode=mode))
    assert result.plan is not None and result.plan.transitions == ("conveyor.stop",)


def test_a_stable_goal_needs_no_plan(conveyor) -> None:  # type: ignore[no-untyped-def]
    model, planner = conveyor
    goal = resolve_predicate(model, "conveyor.s1")
    result = planner.plan(PlanningProblem(model.initial_state(), goal))
    assert result.status is PlanStatus.FOUND and result.plan.steps == ()


def test_a_switched_off_effect_leaves_no_plan(conveyor) -> None:  # type: ignore[no-untyped-def]
    model, planner = conveyor
    goal = resolve_predicate(model, "conveyor.s2")
    problem = PlanningProblem(model.initial_state(), goal, disabled=frozenset({"conveyor.depart"}))
    for mode in MODES:
        result = planner.plan(replace(problem, mode=mode, max_steps=12))
        assert result.status is PlanStatus.NO_PLAN
        unit = "rounds" if mode is Mode.FAST else "transitions"
        assert result.reason == f"no plan within 12 {unit}"


def test_the_precheck_answers_without_search(conveyor) -> None:  # type: ignore[no-untyped-def]
    model, planner = conveyor
    goal = resolve_predicate(model, "conveyor.s2")
    problem = PlanningProblem(model.initial_state(), goal, disabled=frozenset({"conveyor.arrive"}))
    result = planner.plan(problem)
    assert result.status is PlanStatus.NO_PLAN
    assert result.reason == "no transition can make conveyor.s2"
    frozen = planner.plan(
        PlanningProblem(model.initial_state(), goal, frozen=frozenset({"conveyor.s2"}))
    )
    assert frozen.reason == "the goal needs conveyor.s2, but conveyor.s2 may not change"


def test_completions_are_latched_and_monotonicity_freezes(conveyor) -> None:  # type: ignore[no-untyped-def]
    model, planner = conveyor
    problem = PlanningProblem(model.initial_state(), completions=frozenset({"op.move"}))
    result = planner.plan(problem)
    assert result.plan is not None
    assert result.plan.transitions == (
        "conveyor.start",
        "conveyor.depart",
        "conveyor.arrive",
        "op.move",
    )
    assert result.plan.steps[-1].state["product"] == "s2"
    frozen = planner.plan(
        PlanningProblem(
            model.initial_state(), completions=frozenset({"op.move"}), frozen=frozenset({"product"})
        )
    )
    assert frozen.status is PlanStatus.NO_PLAN


def urgent_cell():  # type: ignore[no-untyped-def]
    b = ModelBuilder("urgent")
    r = b.resource("r")
    r.goal("a", bool, False)
    r.goal("b", bool, False)
    r.goal("c", bool, False)
    r.controlled("set_a", "!a / a := true")
    r.controlled("set_c", "a && !c / c := true")
    r.automatic("follow", "a && !b && !c / b := true")
    r.controlled("undo_b", "b / b := false")
    return b.build()


@pytest.mark.parametrize("mode", MODES)
def test_urgency_automatic_transitions_go_first(mode: Mode) -> None:
    model = urgent_cell()
    planner = SatPlanner(model)
    goal = resolve_predicate(model, "r.c && !r.b")
    result = planner.plan(PlanningProblem(model.initial_state(), goal, mode=mode))
    # after set_a, follow is enabled and fires before anything else; undoing b before c is
    # set would only enable it again
    assert result.plan is not None
    assert result.plan.transitions == ("r.set_a", "r.follow", "r.set_c", "r.undo_b")
    assert replay(
        planner.system, PlanningProblem(model.initial_state(), goal), result.plan.steps
    ).ok


def test_free_actions_are_chosen_by_the_planner() -> None:
    b = ModelBuilder("free")
    r = b.resource("r")
    r.goal("pos", "{a, b, c, d}", "a")
    r.goal("done", bool, False)
    r.controlled("pick", "!done / pos := ?, done := true")
    model = b.build()
    planner = SatPlanner(model)
    for mode in MODES:
        goal = resolve_predicate(model, "r.pos == c")
        result = planner.plan(PlanningProblem(model.initial_state(), goal, mode=mode))
        assert result.plan is not None and result.plan.transitions == ("r.pick",)
        assert result.plan.steps[0].state["r.pos"] == "c"


def test_specifications_hold_in_every_state_of_a_plan() -> None:
    b = ModelBuilder("two_arms")
    for arm in ("left", "right"):
        r = b.resource(arm)
        r.goal("at", "{home, bin}", "home")
        r.controlled("to_bin", "at == home / at := bin")
        r.controlled("to_home", "at == bin / at := home")
    b.spec("one_at_bin", "!(left.at == bin && right.at == bin)")
    model = b.build()
    planner = SatPlanner(model)
    goal = resolve_predicate(model, "right.at == bin")
    start = {**model.initial_state(), "left.at": "bin"}
    for mode in MODES:
        result = planner.plan(PlanningProblem(start, goal, mode=mode))
        assert result.plan is not None
        assert result.plan.transitions == ("left.to_home", "right.to_bin")
        assert all(
            not (s["left.at"] == "bin" and s["right.at"] == "bin") for s in result.plan.states()
        )


def test_the_budget_gives_an_honest_unknown() -> None:
    model = pigeon_model(9)
    planner = SatPlanner(model)
    goal = resolve_predicate(model, pigeon_goal(9))
    result = planner.plan(
        PlanningProblem(model.initial_state(), goal, mode=Mode.OPTIMAL, budget=0.3)
    )
    assert result.status is PlanStatus.UNKNOWN
    assert result.reason == "no answer within the budget of 0.3 s"
    assert result.stats.seconds < 2.0


def test_a_running_search_can_be_cancelled_from_another_thread() -> None:
    model = pigeon_model(9)
    planner = SatPlanner(model)
    goal = resolve_predicate(model, pigeon_goal(9))
    results = []
    worker = threading.Thread(
        target=lambda: results.append(
            planner.plan(PlanningProblem(model.initial_state(), goal, budget=60.0))
        )
    )
    worker.start()
    while planner._active is None and worker.is_alive():
        worker.join(0.01)
    planner.cancel()
    worker.join(10.0)
    assert not worker.is_alive()
    (result,) = results
    assert result.status is PlanStatus.UNKNOWN and result.reason == "cancelled"
    # the planner is usable again afterwards
    small = pigeon_model(2)
    assert (
        SatPlanner(small)
        .plan(PlanningProblem(small.initial_state(), resolve_predicate(small, "cell.p0 != none")))
        .status
        is PlanStatus.FOUND
    )
