"""The SAT planner on hand-written problems: the thesis' conveyor, each rule of §9, budgets."""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest
from pigeons import pigeon_goal, pigeon_model

from seqplan import Model, ModelBuilder, load_model
from seqplan.backends.sat import SatPlanner, encoding
from seqplan.backends.sat.planner import WINDOW
from seqplan.planning import Mode, PlanningProblem, PlanResult, PlanStatus, replay
from seqplan.protocols import CancelToken
from seqplan.query import resolve_predicate

ROOT = Path(__file__).resolve().parent.parent
MODES = [Mode.FAST, Mode.OPTIMAL]
Conveyor = tuple[Model, SatPlanner]


@pytest.fixture(scope="module")
def conveyor() -> Conveyor:
    model = load_model(ROOT / "examples" / "conveyor.yaml")
    return model, SatPlanner(model)


@pytest.mark.parametrize("mode", MODES)
def test_conveyor_to_s2_is_start_depart_arrive(conveyor: Conveyor, mode: Mode) -> None:
    model, planner = conveyor
    goal = resolve_predicate(model, "conveyor.s2")
    result = planner.plan(PlanningProblem(model.initial_state(), goal, mode=mode))
    assert result.status is PlanStatus.FOUND and result.plan is not None
    assert result.plan.transitions == ("conveyor.start", "conveyor.depart", "conveyor.arrive")
    assert result.stats.proven_shortest is (mode is Mode.OPTIMAL)
    # depart waits for start, arrive for depart: a chain
    assert result.plan.depends_on == (frozenset(), frozenset({0}), frozenset({0, 1}))


@pytest.mark.parametrize("mode", MODES)
def test_cancelling_the_move_stops_the_motor(conveyor: Conveyor, mode: Mode) -> None:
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


def test_a_stable_goal_needs_no_plan(conveyor: Conveyor) -> None:
    model, planner = conveyor
    goal = resolve_predicate(model, "conveyor.s1")
    result = planner.plan(PlanningProblem(model.initial_state(), goal))
    assert result.status is PlanStatus.FOUND
    assert result.plan is not None and result.plan.steps == ()


def test_a_switched_off_effect_leaves_no_plan(conveyor: Conveyor) -> None:
    model, planner = conveyor
    goal = resolve_predicate(model, "conveyor.s2")
    problem = PlanningProblem(model.initial_state(), goal, disabled=frozenset({"conveyor.depart"}))
    for mode in MODES:
        result = planner.plan(replace(problem, mode=mode, max_steps=12))
        assert result.status is PlanStatus.NO_PLAN
        unit = "rounds" if mode is Mode.FAST else "transitions"
        assert result.reason == f"no plan within 12 {unit}"


def test_the_precheck_answers_without_search(conveyor: Conveyor) -> None:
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


def test_completions_are_latched_and_monotonicity_freezes(
    conveyor: Conveyor,
) -> None:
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


def urgent_cell() -> Model:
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


class SolverSpy:
    """Watches a planner's solver: when a search has started, and how often it was
    interrupted (by a budget or a cancel)."""

    def __init__(self, solver: Any) -> None:
        self.searching = threading.Event()
        self.interrupts = 0
        solve, interrupt = solver.solve_limited, solver.interrupt

        def watched_solve(*args: Any, **options: Any) -> Any:
            self.searching.set()
            return solve(*args, **options)

        def counted_interrupt() -> None:
            self.interrupts += 1
            interrupt()

        solver.solve_limited = watched_solve
        solver.interrupt = counted_interrupt


def pigeons_planner(mode: Mode) -> tuple[Model, SatPlanner, SolverSpy]:
    """A planner on a problem without a plan that takes minutes to refute, and its spy."""
    model = pigeon_model(9)
    planner = SatPlanner(model)
    return model, planner, SolverSpy(planner.unrolling(mode).solver)


@contextmanager
def planning(
    planner: SatPlanner, problem: PlanningProblem, token: CancelToken
) -> Iterator[tuple[threading.Thread, list[PlanResult]]]:
    """`plan` in a thread of its own; a test that fails half-way still cancels and joins it."""
    results: list[PlanResult] = []
    worker = threading.Thread(target=lambda: results.append(planner.plan(problem, token)))
    worker.start()
    try:
        yield worker, results
    finally:
        token.cancel()
        worker.join(timeout=30)


def hard_problem(model: Model, mode: Mode) -> PlanningProblem:
    goal = resolve_predicate(model, pigeon_goal(9))
    return PlanningProblem(model.initial_state(), goal, mode=mode, budget=60.0)


def easy_problem(model: Model, mode: Mode) -> PlanningProblem:
    """One pigeon into a hole: a search finds it at once."""
    goal = resolve_predicate(model, "cell.p0 != none")
    return PlanningProblem(model.initial_state(), goal, mode=mode)


CANCEL_LATENCY = 2.0
"""Seconds from a cancel to the answer: glucose4 stops within 0.1 s, a lost interrupt costs
at most one slice; far below the 60 s budget either way."""


@pytest.mark.parametrize("mode", MODES)
def test_a_running_search_can_be_cancelled_from_another_thread(mode: Mode) -> None:
    model, planner, spy = pigeons_planner(mode)
    token = CancelToken()
    with planning(planner, hard_problem(model, mode), token) as (worker, results):
        assert spy.searching.wait(timeout=30), "the search never started"
        cancelled = time.monotonic()
        token.cancel()
        worker.join(timeout=30)
        assert not worker.is_alive()
        assert time.monotonic() - cancelled < CANCEL_LATENCY
    assert spy.interrupts >= 1  # the token reached the solver
    (result,) = results
    assert result.status is PlanStatus.UNKNOWN and result.reason == "cancelled"
    # the same planner, solver and encoding included, is usable again afterwards
    again = planner.plan(easy_problem(model, mode))
    assert again.status is PlanStatus.FOUND
    assert again.plan is not None and len(again.plan.steps) == 1


def test_a_token_cancelled_before_the_call_answers_unknown_without_a_search() -> None:
    model, planner, spy = pigeons_planner(Mode.FAST)
    token = CancelToken()
    token.cancel()
    result = planner.plan(easy_problem(model, Mode.FAST), token)  # a search would find a plan
    assert result.status is PlanStatus.UNKNOWN and result.reason == "cancelled"
    assert not spy.searching.is_set()
    assert planner.unrolling(Mode.FAST).states == 0  # not even a layer was built


def test_a_late_cancel_does_not_reach_the_next_call() -> None:
    model, planner, spy = pigeons_planner(Mode.FAST)
    first = CancelToken()
    assert planner.plan(easy_problem(model, Mode.FAST), first).status is PlanStatus.FOUND
    second = CancelToken()
    spy.searching.clear()
    with planning(planner, hard_problem(model, Mode.FAST), second) as (worker, results):
        assert spy.searching.wait(timeout=30), "the second search never started"
        first.cancel()  # its callbacks, if any were left, run here and now
        assert spy.interrupts == 0
        assert worker.is_alive()
        second.cancel()
        worker.join(timeout=30)
        assert not worker.is_alive()
        assert spy.interrupts >= 1  # the second call's own cancel does interrupt
    (result,) = results
    assert result.status is PlanStatus.UNKNOWN and result.reason == "cancelled"


def test_prepare_builds_the_fast_encoding_and_close_frees_it() -> None:
    model = load_model(ROOT / "examples" / "conveyor.yaml")
    planner = SatPlanner(model)
    planner.prepare()
    fast = planner.unrolling(Mode.FAST)
    assert fast.states == min(WINDOW, model.defaults.max_steps) + 1
    goal = resolve_predicate(model, "conveyor.s2")
    result = planner.plan(PlanningProblem(model.initial_state(), goal))
    assert result.status is PlanStatus.FOUND
    assert planner.unrolling(Mode.FAST) is fast  # the plan used the prepared encoding
    planner.close()
    assert planner._unrollings == {}


def test_without_commuting_pairs_optimal_plans_keep_their_length(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Large models get no commuting-pair clauses (their number grows with the square of the
    transitions); they only prune the search, so each optimum stays what it was."""
    model = load_model(ROOT / "examples" / "conveyor_robot.yaml")
    goals = ["bin.full", "robot.holding && camera.color != none", "conveyor.s2 && robot.grip"]

    def optimal_lengths() -> list[int]:
        planner = SatPlanner(model)
        try:
            found = []
            for text in goals:
                problem = PlanningProblem(
                    model.initial_state(), resolve_predicate(model, text), mode=Mode.OPTIMAL
                )
                result = planner.plan(problem)
                assert result.status is PlanStatus.FOUND and result.plan is not None
                assert replay(planner.system, problem, list(result.plan.steps)).ok
                found.append(len(result.plan.steps))
            return found
        finally:
            planner.close()

    with_pairs = optimal_lengths()
    monkeypatch.setattr(encoding, "COMMUTING_UP_TO", 0)
    assert optimal_lengths() == with_pairs
