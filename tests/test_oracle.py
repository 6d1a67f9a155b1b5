"""The explicit-state planning oracle (tests/oracle.py) on hand-written cases, exact results."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from oracle import reachable_states, shortest_plan
from planning_models import MAX_STEPS, planning_cases

from seqplan import Model, ModelBuilder, load_model
from seqplan.domains import Value
from seqplan.expr import TRUE, Binary, Const, Expr, Not, Var
from seqplan.planning import PlanningProblem
from seqplan.system import System, compile_expr

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
S1, S2, MOTOR, BETWEEN = "conveyor.s1", "conveyor.s2", "conveyor.motor", "conveyor.between"


def conveyor() -> System:
    return System(load_model(EXAMPLES / "conveyor.yaml"))


def names(plan: list[tuple[str, dict[str, Value]]] | None) -> list[str] | None:
    return None if plan is None else [name for name, _ in plan]


def problem(
    system: System,
    goal: Expr,
    state: Mapping[str, Value] | None = None,
    *,
    completions: frozenset[str] = frozenset(),
    disabled: frozenset[str] = frozenset(),
    frozen: frozenset[str] = frozenset(),
    max_steps: int = 30,
) -> PlanningProblem:
    """From the model's initial state, changed by `state`."""
    initial = {**system.model.initial_state(), **(state or {})}
    return PlanningProblem(
        initial,
        goal,
        completions=completions,
        disabled=disabled,
        frozen=frozen,
        max_steps=max_steps,
    )


# the worked example (SEMANTICS §12) ----------------------------------------------------------


def test_conveyor_to_s2_is_start_depart_arrive() -> None:
    system = conveyor()
    plan = shortest_plan(system, problem(system, Var(S2)))
    after_start = {S1: True, S2: False, MOTOR: True, BETWEEN: False, "product": "s1"}
    after_depart = {**after_start, S1: False, BETWEEN: True}
    after_arrive = {**after_depart, BETWEEN: False, S2: True}
    assert plan == [
        ("conveyor.start", after_start),
        ("conveyor.depart", after_depart),
        ("conveyor.arrive", after_arrive),
    ]


def test_cancel_with_the_product_between_is_stop() -> None:
    system = conveyor()
    moving = {MOTOR: True, S1: False, BETWEEN: True}
    plan = shortest_plan(system, problem(system, Not(Var(S2)), state=moving))
    # `!s2` holds already, but `arrive` would falsify it: the empty plan is not stable
    assert plan == [
        ("conveyor.stop", {S1: False, S2: False, MOTOR: False, BETWEEN: True, "product": "s1"})
    ]


def test_a_stable_goal_that_holds_already_needs_no_step() -> None:
    system = conveyor()
    assert shortest_plan(system, problem(system, Not(Var(S2)))) == []


def test_max_steps_bounds_the_search() -> None:
    system = conveyor()
    assert shortest_plan(system, problem(system, Var(S2), max_steps=2)) is None
    assert names(shortest_plan(system, problem(system, Var(S2), max_steps=3))) == [
        "conveyor.start",
        "conveyor.depart",
        "conveyor.arrive",
    ]


def test_a_frozen_variable_blocks_the_only_plan() -> None:
    system = conveyor()
    assert shortest_plan(system, problem(system, Var(S2), frozen=frozenset({BETWEEN}))) is None
    # freezing a variable the plan does not change costs nothing
    kept = shortest_plan(system, problem(system, Var(S2), frozen=frozenset({"product"})))
    assert names(kept) == ["conveyor.start", "conveyor.depart", "conveyor.arrive"]


def test_a_disabled_transition_blocks_the_only_plan() -> None:
    system = conveyor()
    off = frozenset({"conveyor.depart"})
    assert shortest_plan(system, problem(system, Var(S2), disabled=off)) is None


def test_a_disabled_effect_does_not_make_a_goal_unstable() -> None:
    system = conveyor()
    moving = {MOTOR: True, S1: False, BETWEEN: True}
    off = frozenset({"conveyor.arrive"})
    assert shortest_plan(system, problem(system, Not(Var(S2)), state=moving, disabled=off)) == []


def test_conveyor_reachable_states_respect_urgency() -> None:
    system = conveyor()
    reached = reachable_states(system, system.model.initial_state())
    as_tuples = {(s[S1], s[S2], s[MOTOR], s[BETWEEN], s["product"]) for s in reached}
    assert as_tuples == {
        (True, False, False, False, "s1"),  # initial
        (True, False, True, False, "s1"),  # start
        (False, False, True, True, "s1"),  # depart
        (False, False, False, True, "s1"),  # stop midway
        (False, True, True, False, "s1"),  # arrive
        (False, True, True, False, "s2"),  # op.move, before anything else
        (False, True, False, False, "s2"),  # stop
    }
    # not (False, True, False, False, "s1"): stopping before `move` fires breaks urgency


# urgency, specifications, completions ---------------------------------------------------------


def two_flags(guard_of_go: str) -> Model:
    model = ModelBuilder("urgent")
    m = model.resource("m")
    m.goal("x", bool, False)
    m.goal("y", bool, False)
    m.automatic("auto", "!x / x := true")
    m.controlled("go", f"{guard_of_go} / y := true")
    return model.build()


def test_urgency_blocks_a_controlled_step_while_an_automatic_one_is_enabled() -> None:
    system = System(two_flags("!m.x"))
    # `go` alone would do (one step), but `auto` must fire first and then disables it
    assert shortest_plan(system, problem(system, Var("m.y"))) is None


def test_urgency_puts_the_automatic_step_first() -> None:
    system = System(two_flags("true"))
    assert shortest_plan(system, problem(system, Var("m.y"))) == [
        ("m.auto", {"m.x": True, "m.y": False}),
        ("m.go", {"m.x": True, "m.y": True}),
    ]


def test_a_disabled_automatic_transition_is_not_urgent() -> None:
    system = System(two_flags("!m.x"))
    off = frozenset({"m.auto"})
    assert shortest_plan(system, problem(system, Var("m.y"), disabled=off)) == [
        ("m.go", {"m.x": False, "m.y": True})
    ]


def detour() -> Model:
    """A short way through `a` (which the specification forbids) and a long way through b, c."""
    model = ModelBuilder("detour")
    m = model.resource("m")
    for name in ("a", "b", "c", "done"):
        m.goal(name, bool, False)
    m.controlled("s1", "!a / a := true")
    m.controlled("s2", "a / done := true")
    m.controlled("t1", "!b / b := true")
    m.controlled("t2", "b / c := true")
    m.controlled("t3", "c / done := true")
    m.spec("no_a", "!(a && !done)")
    return model.build()


def test_a_state_violating_a_specification_is_never_entered() -> None:
    system = System(detour())
    start = system.model.initial_state()
    assert names(shortest_plan(system, problem(system, Var("m.done")))) == ["m.t1", "m.t2", "m.t3"]
    assert all(not system.violated_specs(s) for s in reachable_states(system, start))
    # `s1` is taken only once `done` holds, never first
    reached = reachable_states(system, start)
    assert not any(s["m.a"] and not s["m.done"] for s in reached)
    assert any(s["m.a"] for s in reached)


def test_a_violating_initial_state_has_no_plan() -> None:
    system = System(detour())
    assert shortest_plan(system, problem(system, TRUE, state={"m.a": True})) is None


def with_operation() -> Model:
    model = ModelBuilder("complete")
    m = model.resource("m")
    m.goal("x", bool, False)
    m.controlled("set", "!x / x := true")
    m.controlled("reset", "x / x := false")
    model.decision("done", bool, False)
    model.operation("work", pre="!done", goal="m.x", effects="done := true")
    return model.build()


def test_a_completion_forces_its_transition_to_fire() -> None:
    system = System(with_operation())
    goal = Not(Var("m.x"))
    assert shortest_plan(system, problem(system, goal)) == []
    plan = shortest_plan(system, problem(system, goal, completions=frozenset({"op.work"})))
    assert plan == [
        ("m.set", {"m.x": True, "done": False}),
        ("op.work", {"m.x": True, "done": True}),
        ("m.reset", {"m.x": False, "done": True}),
    ]


def test_a_completion_that_cannot_fire_means_no_plan() -> None:
    system = System(with_operation())
    op, frozen = frozenset({"op.work"}), frozenset({"done"})
    assert shortest_plan(system, problem(system, TRUE, completions=op)) == [
        ("m.set", {"m.x": True, "done": False}),
        ("op.work", {"m.x": True, "done": True}),
    ]
    assert shortest_plan(system, problem(system, TRUE, completions=op, frozen=frozen)) is None


# stability ---------------------------------------------------------------------------------


def drifting(timeout: float | None) -> Model:
    """A level the world raises by itself while the valve is open."""
    model = ModelBuilder("drift")
    m = model.resource("m")
    m.goal("valve", bool, True)
    m.measured("level", "0..2", 0)
    m.controlled("close", "valve / valve := false")
    m.effect("fill", "valve / level := level + 1", timeout=timeout)
    return model.build()


def test_an_unstable_goal_needs_an_extra_step() -> None:
    system = System(drifting(timeout=5.0))
    low = Binary("==", Var("m.level"), Const(0))
    assert shortest_plan(system, problem(system, low)) == [
        ("m.close", {"m.valve": False, "m.level": 0})
    ]
    # the effect fills up to 2 and then is not enabled any more: that goal is stable
    full = Binary("==", Var("m.level"), Const(2))
    assert names(shortest_plan(system, problem(system, full))) == ["m.fill", "m.fill"]


def test_an_effect_without_timeout_does_not_make_a_goal_unstable() -> None:
    system = System(drifting(timeout=None))
    low = Binary("==", Var("m.level"), Const(0))
    assert shortest_plan(system, problem(system, low)) == []


def test_an_automatic_transition_that_would_falsify_the_goal_makes_it_unstable() -> None:
    model = ModelBuilder("auto_falsify")
    m = model.resource("m")
    m.goal("x", bool, False)
    m.goal("y", bool, False)
    m.controlled("set_x", "!x / x := true")
    m.automatic("follow", "x && !y / y := true")
    system = System(model.build())
    # after set_x, `follow` fires at once: `x && !y` is never stable
    goal = Binary("&&", Var("m.x"), Not(Var("m.y")))
    assert shortest_plan(system, problem(system, goal)) is None
    both = Binary("&&", Var("m.x"), Var("m.y"))
    assert names(shortest_plan(system, problem(system, both))) == ["m.set_x", "m.follow"]


def test_free_actions_branch() -> None:
    model = ModelBuilder("free")
    m = model.resource("m")
    m.goal("pos", "{home, left, right}", "home")
    m.controlled("move", "pos == home / pos := ?")
    system = System(model.build())
    right = Binary("==", Var("m.pos"), Const("right"))
    assert shortest_plan(system, problem(system, right)) == [("m.move", {"m.pos": "right"})]
    reached = {s["m.pos"] for s in reachable_states(system, system.model.initial_state())}
    assert reached == {"home", "left", "right"}


# the generated cases ----------------------------------------------------------------------


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(planning_cases())
def test_oracle_plans_on_generated_cases_are_shortest_and_consistent(
    case: tuple[Model, PlanningProblem],
) -> None:
    model, planning = case
    system = System(model)
    assert planning.max_steps == MAX_STEPS
    plan = shortest_plan(system, planning)
    if plan is None:
        return
    assert len(plan) <= planning.max_steps
    goal = compile_expr(planning.goal)
    final = plan[-1][1] if plan else dict(planning.initial)
    assert goal(final)
    assert planning.completions <= {name for name, _ in plan}
    for name, after in plan:
        assert name not in planning.disabled
        assert not system.violated_specs(after)
        assert all(after[v] == planning.initial[v] for v in planning.frozen)
    if plan:
        shorter = dataclasses.replace(planning, max_steps=len(plan) - 1)
        assert shortest_plan(system, shorter) is None
