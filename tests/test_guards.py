"""Guard extraction: the worked example of SEMANTICS §6, a brute-force supervisor on random
models, the load diagnostics, and plans and runs that never enter a forbidden state."""

from __future__ import annotations

import itertools
import json
import random
import subprocess
import sys
from collections.abc import Mapping
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from planning_models import guarded_planning_cases, planning_cases
from test_planner_oracle import assert_agrees_with_breadth_first_search

from seqplan import Model, ModelBuilder, ModelErrors, dump_model, load_model
from seqplan.backends.guards import extract_guards, guarded
from seqplan.backends.sat import SatPlanner
from seqplan.domains import Value
from seqplan.expr import TRUE, format_expr
from seqplan.model import TransitionKind, VarKind
from seqplan.planning import Mode, PlanningProblem, PlanStatus
from seqplan.query import add_spec, resolve_predicate
from seqplan.runtime.runner_state import initial_runner_state, start_plan
from seqplan.runtime.tick import tick
from seqplan.semantics import holds
from seqplan.system import System, compile_expr

ROOT = Path(__file__).resolve().parent.parent


def worked_example() -> Model:
    """SEMANTICS §6: a conveyor, a robot whose reach effect follows its reference."""
    b = ModelBuilder("worked")
    conveyor = b.resource("conveyor")
    conveyor.goal("motor", bool, False)
    conveyor.controlled("start", "!motor / motor := true")
    conveyor.controlled("stop", "motor / motor := false")
    robot = b.resource("robot")
    robot.goal("ref", "{home, conveyor, bin}", "home")
    robot.goal("grip", bool, False)
    robot.measured("act", "{home, conveyor, bin}", "home")
    for place in ("conveyor", "home", "bin"):
        robot.controlled(f"to_{place}", f"act == ref / ref := {place}")
    robot.controlled("close", "!grip / grip := true")
    robot.controlled("open", "grip / grip := false")
    robot.effect("reach", "act != ref / act := ref")
    b.spec("no_motor_near_robot", "!(conveyor.motor && robot.act == conveyor)")
    return b.build()


def all_states(model: Model) -> list[dict[str, Value]]:
    names = list(model.variables)
    domains = [model.variables[n].domain.values() for n in names]
    return [dict(zip(names, values, strict=True)) for values in itertools.product(*domains)]


def test_the_worked_example_gets_exactly_the_guards_of_semantics() -> None:
    model = worked_example()
    supervisor = extract_guards(model)
    extra = {g.transition: format_expr(g.extra) for g in supervisor.guards}
    assert extra == {
        "conveyor.start": "robot.ref != conveyor && robot.act != conveyor",
        "conveyor.stop": "true",
        "robot.to_conveyor": "!conveyor.motor",
        "robot.to_home": "true",
        "robot.to_bin": "true",
        "robot.close": "true",
        "robot.open": "true",
    }
    causes = {g.transition: g.causes for g in supervisor.guards if g.extra != TRUE}
    assert causes == {
        "conveyor.start": ("no_motor_near_robot",),
        "robot.to_conveyor": ("no_motor_near_robot",),
    }
    # Bad = motor && (act == conveyor || ref == conveyor), state by state
    expected = resolve_predicate(
        model, "conveyor.motor && (robot.act == conveyor || robot.ref == conveyor)"
    )
    for state in all_states(model):
        assert holds(supervisor.forbidden, state) == holds(expected, state), state


def brute_force_forbidden(model: Model) -> set[tuple[Value, ...]]:
    """The fixed point of SEMANTICS §6 over explicit states."""
    system = System(model, spontaneous=True)
    names = system.variables

    def key(s: Mapping[str, Value]) -> tuple[Value, ...]:
        return tuple(s[n] for n in names)

    states = all_states(model)
    bad = {key(s) for s in states if system.violated_specs(s)}
    world = [
        t for t in system.transitions if t.kind in (TransitionKind.AUTOMATIC, TransitionKind.EFFECT)
    ]
    grown = True
    while grown:
        grown = False
        for s in states:
            if key(s) in bad:
                continue
            if any(key(after) in bad for t in world for after in system.successors(t, s)):
                bad.add(key(s))
                grown = True
    return bad


@settings(
    max_examples=150, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(planning_cases())
def test_extended_guards_allow_exactly_the_safe_controlled_moves(
    case: tuple[Model, PlanningProblem],
) -> None:
    """Maximally permissive and never unsafe: from every state that is not forbidden, the
    guarded controlled transitions lead to exactly the successors that are not forbidden."""
    model, _ = case
    assert_maximally_permissive(model)


def assert_maximally_permissive(model: Model) -> None:
    """The supervisor against the brute-force fixed point, state by state."""
    bad = brute_force_forbidden(model)
    names = list(model.variables)

    def key(s: Mapping[str, Value]) -> tuple[Value, ...]:
        return tuple(s[n] for n in names)

    if key(model.initial_state()) in bad:
        with pytest.raises(ModelErrors):
            extract_guards(model)
        return
    supervisor = extract_guards(model)
    plain = System(model)
    safe = System(supervisor.guarded())
    extra = {g.transition: g.extra for g in supervisor.guards}
    for state in all_states(model):
        assert holds(supervisor.forbidden, state) == (key(state) in bad)
        assert holds(supervisor.readable_forbidden, state) == (key(state) in bad)
        if key(state) in bad:
            continue
        for t in plain.transitions:
            if t.kind is not TransitionKind.CONTROLLED:
                continue
            unguarded = list(plain.successors(t, state))
            allowed = [a for a in unguarded if key(a) not in bad]
            assert list(safe.successors(safe.by_name[t.name], state)) == allowed, (t.name, state)
            # the readable guard `seqplan guards` shows says the same, under its care set
            if unguarded:
                assert holds(extra[t.name], state) == bool(allowed), (t.name, state)


@settings(
    max_examples=120, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(guarded_planning_cases())
def test_guarded_planning_agrees_with_breadth_first_search_on_the_guarded_system(
    case: tuple[Model, PlanningProblem],
) -> None:
    """The SAT planner states the forbidden set per state (less the specifications) where
    `System` checks each controlled successor: the same plans, from forbidden starts too."""
    assert_agrees_with_breadth_first_search(*case)


def grouped_cell(seed: int) -> Model:
    """Stations of a motor and a position each, with specifications of their own; some seeds
    join two stations by an effect that reads one and writes the other (the groups interact
    through that transition) or by a specification naming both."""
    rng = random.Random(seed)
    b = ModelBuilder(f"grouped{seed}")
    count = rng.choice((2, 3))
    for k in range(count):
        r = b.resource(f"s{k}")
        r.goal("on", bool, False)
        r.measured("at", "{a, b, c}", "a")
        r.controlled("start", "!on / on := true")
        r.controlled("stop", "on / on := false")
        r.effect("move", rng.choice(("on && at == a / at := b", "on && at != c / at := ?")))
        if rng.random() < 0.5:
            r.effect("back", "!on && at == c / at := a")
        r.spec("safe", rng.choice(("!(on && at == c)", "at != c || !on", "at == a || on")))
    link = rng.choice(("none", "effect", "spec", "both"))
    if link in ("effect", "both"):
        b.effect("push", "s0.at == b && !s1.on / s1.at := c")
    if link in ("spec", "both"):
        b.spec("apart", f"!(s0.at == c && s{count - 1}.at == c)")
    return b.build()


@pytest.mark.parametrize("seed", range(24))
def test_groups_of_specifications_give_the_supervisor_of_the_whole_model(seed: int) -> None:
    assert_maximally_permissive(grouped_cell(seed))


def test_a_thousand_independent_stations_are_guarded_one_group_at_a_time() -> None:
    """Per group, the work and the depth of the readable forms stay those of one station
    (a single forbidden set over every station once overflowed Python's stack)."""
    b = ModelBuilder("many")
    for k in range(1000):
        r = b.resource(f"s{k}")
        r.goal("on", bool, False)
        r.measured("seen", bool, False)
        r.controlled("start", "!on / on := true")
        r.effect("see", "on && !seen / seen := true")
        r.spec("safe", "!(seen && !on)")
        r.controlled("stop", "on / on := false")
    supervisor = extract_guards(b.build())
    extra = {g.transition: format_expr(g.extra) for g in supervisor.guards}
    assert extra["s0.stop"] == "!s0.seen" and extra["s999.stop"] == "!s999.seen"
    assert extra["s0.start"] == "true"
    state = supervisor.model.initial_state()
    assert not holds(supervisor.forbidden, state)
    assert holds(supervisor.forbidden, {**state, "s500.seen": True})
    assert not holds(supervisor.forbidden, {**state, "s500.seen": True, "s500.on": True})
    assert System(supervisor.guarded()).specs_hold(state)


def test_a_forbidden_initial_state_is_reported_with_its_witness() -> None:
    b = ModelBuilder("late")
    b.resource("conveyor").goal("motor", bool, True)
    robot = b.resource("robot")
    robot.goal("ref", "{home, conveyor}", "conveyor")
    robot.measured("act", "{home, conveyor}", "home")
    robot.effect("reach", "act != ref / act := ref")
    b.spec("apart", "!(conveyor.motor && robot.act == conveyor)")
    with pytest.raises(ModelErrors) as raised:
        guarded(b.build())
    (error,) = raised.value.errors
    assert error.path == "specs.apart"
    assert error.message == (
        "no controlled transition can protect the specification apart: from the initial state"
        " the world alone can take robot.reach into a state that violates it"
        " (conveyor.motor = true, robot.act = conveyor)"
    )


def test_specifications_the_world_always_breaks_forbid_every_state() -> None:
    b = ModelBuilder("drift")
    r = b.resource("r")
    r.measured("m", "0..2", 0)
    r.effect("drift", "m < 2 / m := m + 1")
    r.spec("low", "m < 2")
    with pytest.raises(ModelErrors) as raised:
        extract_guards(b.build())
    (error,) = raised.value.errors
    assert error.message == (
        "the specifications (r.low) forbid every state: from each, the world alone can reach"
        " a violation"
    )
    assert error.path == "resources.r.specs.low"


def test_guarded_plans_and_runs_never_enter_a_forbidden_state() -> None:
    model = load_model(ROOT / "examples" / "conveyor_robot.yaml")
    supervisor = extract_guards(model)
    safe = supervisor.guarded()
    forbidden = compile_expr(supervisor.forbidden)
    planner = SatPlanner(safe)
    goal = resolve_predicate(safe, "product == bin")
    for mode in (Mode.FAST, Mode.OPTIMAL):
        result = planner.plan(PlanningProblem(safe.initial_state(), goal, mode=mode))
        assert result.status is PlanStatus.FOUND and result.plan is not None
        assert not any(forbidden(state) for state in result.plan.states())
    # run the fast plan with the runner core, the world doing each effect when it is awaited
    fast = planner.plan(PlanningProblem(safe.initial_state(), goal))
    assert fast.plan is not None
    system = System(safe)
    runner = start_plan(system, initial_runner_state(system), fast.plan)
    now = 0.0
    for step in fast.plan.steps:
        t = system.by_name[step.transition]
        update = {}
        if t.kind is TransitionKind.EFFECT:
            measured = {n for n, v in safe.variables.items() if v.kind is VarKind.MEASURED}
            update = {n: step.state[n] for n in t.transition.writes & measured}
        ticked = tick(system, runner, update, now)
        runner, now = ticked.runner, now + 0.1
        assert not forbidden(runner.state), step.transition
        assert ticked.violations == ()
    assert runner.state["product"] == "bin"


def test_guards_and_unguarded_runs_from_the_command_line(tmp_path: Path) -> None:
    path = tmp_path / "worked.yaml"
    path.write_text(dump_model(worked_example()))
    seqplan = Path(sys.executable).parent / "seqplan"
    shown = subprocess.run(
        [str(seqplan), "guards", str(path), "--json"], capture_output=True, text=True, check=False
    )
    assert shown.returncode == 0, shown.stderr
    data = json.loads(shown.stdout)
    extracted = {g["transition"]: g["extracted"] for g in data["guards"]}
    assert extracted["conveyor.start"] == "robot.ref != conveyor && robot.act != conveyor"
    assert extracted["robot.close"] is None
    goal = ["--goal", "conveyor.motor && robot.ref == conveyor", "--json"]
    guarded_run = subprocess.run(
        [str(seqplan), "plan", str(path), *goal], capture_output=True, text=True, check=False
    )
    assert (
        guarded_run.returncode == 1
    )  # the guards forbid running the belt for a robot headed there
    unguarded = subprocess.run(
        [str(seqplan), "plan", str(path), *goal, "--unguarded"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert unguarded.returncode == 0
    assert sorted(json.loads(unguarded.stdout)["plan"]["transitions"]) == [
        "conveyor.start",
        "robot.to_conveyor",
    ]


def test_adding_a_specification_extracts_new_guards() -> None:
    model = worked_example()
    before = {g.transition: g.extra for g in extract_guards(model).guards}
    assert before["robot.close"] == TRUE
    stricter = add_spec(model, "no_grip_moving", "!(robot.grip && robot.act != robot.ref)")
    after = {g.transition: g.extra for g in extract_guards(stricter).guards}
    # moving with the gripper closed would let reach break the new specification, and so
    # would closing it while the robot moves
    assert format_expr(after["robot.to_bin"]) == "!robot.grip"
    still = resolve_predicate(stricter, "robot.act == robot.ref")
    assert all(holds(after["robot.close"], s) == holds(still, s) for s in all_states(stricter))
    with pytest.raises(ModelErrors, match="duplicate specification"):
        add_spec(stricter, "no_grip_moving", "true")


def test_from_a_forbidden_state_a_plan_leads_out_one_step_at_a_time() -> None:
    safe = guarded(worked_example())
    start = {**safe.initial_state(), "conveyor.motor": True, "robot.ref": "conveyor"}
    assert safe.forbidden is not None
    assert holds(safe.forbidden, start)  # the robot is headed for the running belt
    goal = resolve_predicate(safe, "!conveyor.motor")
    for mode in (Mode.FAST, Mode.OPTIMAL):
        result = SatPlanner(safe).plan(PlanningProblem(start, goal, mode=mode))
        assert result.plan is not None and result.plan.transitions == ("conveyor.stop",)


def test_a_guarded_plan_stops_the_belt_before_heading_for_it() -> None:
    """Heading for the running belt is forbidden beyond the specification (the robot would
    then reach it): the stop must come first, in both modes (the SAT encoding states the
    forbidden set's part beyond the specifications; `System` replays each step)."""
    safe = guarded(worked_example())
    start = {**safe.initial_state(), "conveyor.motor": True}
    forbidden = compile_expr(safe.forbidden or TRUE)
    assert not forbidden(start)
    goal = resolve_predicate(safe, "robot.act == conveyor && !conveyor.motor")
    planner = SatPlanner(safe)
    for mode in (Mode.FAST, Mode.OPTIMAL):
        result = planner.plan(PlanningProblem(start, goal, mode=mode))
        assert result.plan is not None, mode
        assert result.plan.transitions[0] == "conveyor.stop", mode
        assert not any(forbidden(state) for state in result.plan.states())
