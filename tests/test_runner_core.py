"""The runner's tick (SEMANTICS §8) and the plan check after unexpected events (§9), on
hand-written cases. Time is a number passed in; nothing sleeps."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import pytest

from seqplan import ModelBuilder, load_model
from seqplan.domains import Value
from seqplan.expr import Var
from seqplan.planning import Plan, PlanningProblem, PlanStep, dependencies, replay
from seqplan.runtime.effects import UnexpectedEvent
from seqplan.runtime.plan_check import plan_still_reaches
from seqplan.runtime.runner_state import (
    RunnerState,
    clear_failed,
    initial_runner_state,
    start_plan,
)
from seqplan.runtime.tick import TickResult, tick
from seqplan.system import System

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def hand_plan(
    system: System,
    names: Sequence[str],
    initial: Mapping[str, Value] | None = None,
    choices: Mapping[int, Mapping[str, Value]] | None = None,
) -> Plan:
    """A plan of `names` from `initial`, each step's state the transition's first successor
    (or the one with the values in `choices[step]`), with the dependencies of §9."""
    state = dict(system.model.initial_state() if initial is None else initial)
    steps = []
    for index, name in enumerate(names):
        wanted = (choices or {}).get(index, {})
        after = next(
            s
            for s in system.successors(system.by_name[name], state)
            if all(s[k] == v for k, v in wanted.items())
        )
        steps.append(PlanStep(name, after))
        state = after
    return Plan(
        system.model.initial_state() if initial is None else initial,
        tuple(steps),
        dependencies(system, names),
    )


def names(result: TickResult) -> list[str]:
    return [t.transition for t in result.taken]


# --- the thesis' conveyor (SEMANTICS §12) ---------------------------------------------------


def conveyor() -> System:
    return System(load_model(EXAMPLES / "conveyor.yaml"))


def conveyor_plan(system: System) -> Plan:
    initial = system.model.initial_state()
    s_start = {**initial, "conveyor.motor": True}
    s_depart = {**s_start, "conveyor.s1": False, "conveyor.between": True}
    s_arrive = {**s_depart, "conveyor.between": False, "conveyor.s2": True}
    names = ("conveyor.start", "conveyor.depart", "conveyor.arrive")
    steps = (
        PlanStep("conveyor.start", s_start),
        PlanStep("conveyor.depart", s_depart),
        PlanStep("conveyor.arrive", s_arrive),
    )
    return Plan(initial, steps, dependencies(system, names))


def test_conveyor_runs_start_depart_arrive_then_move_completes() -> None:
    system = conveyor()
    plan = conveyor_plan(system)
    assert plan.depends_on == (frozenset(), frozenset({0}), frozenset({0, 1}))
    runner = start_plan(system, initial_runner_state(system), plan)

    first = tick(system, runner, {}, 0.0)
    assert [(t.transition, t.step) for t in first.taken] == [("conveyor.start", 0)]
    assert first.goals == {"conveyor.motor": True}
    assert first.runner.waiting == {"conveyor.depart": 0.0}

    second = tick(system, first.runner, {"conveyor.s1": False}, 1.0)
    assert [(o.effect, o.step) for o in second.observed] == [("conveyor.depart", 1)]
    assert second.state["conveyor.between"] is True
    assert second.unexpected == () and second.taken == () and second.goals == {}
    assert second.runner.waiting == {"conveyor.arrive": 1.0}

    third = tick(system, second.runner, {"conveyor.s2": True}, 2.0)
    assert [(o.effect, o.step) for o in third.observed] == [("conveyor.arrive", 2)]
    assert [(t.transition, t.step) for t in third.taken] == [("op.move", None)]
    assert third.state["conveyor.between"] is False
    assert third.state["product"] == "s2"
    assert third.runner.progress is not None and third.runner.progress.finished
    assert third.runner.waiting == {}


def test_two_effects_in_one_update_are_both_observed_in_order() -> None:
    system = conveyor()
    runner = initial_runner_state(system, {**system.model.initial_state(), "conveyor.motor": True})
    result = tick(system, runner, {"conveyor.s1": False, "conveyor.s2": True}, 0.0)
    # arrive's guard needs between, which only depart's estimated write makes true
    assert [o.effect for o in result.observed] == ["conveyor.depart", "conveyor.arrive"]
    assert result.unexpected == ()
    assert result.state["conveyor.between"] is False


def test_an_effect_the_plan_does_not_wait_for_is_observed_as_no_step() -> None:
    system = conveyor()
    runner = initial_runner_state(system, {**system.model.initial_state(), "conveyor.motor": True})
    result = tick(system, runner, {"conveyor.s1": False}, 0.0)
    assert [(o.effect, o.step) for o in result.observed] == [("conveyor.depart", None)]
    assert result.state["conveyor.between"] is True


def test_a_change_no_effect_explains_is_unexpected_and_taken_as_truth() -> None:
    system = conveyor()
    result = tick(system, initial_runner_state(system), {"conveyor.s1": False}, 0.0)
    assert result.unexpected == (UnexpectedEvent("conveyor.s1", True, False),)
    assert result.observed == ()
    assert result.state["conveyor.s1"] is False
    assert result.state["conveyor.between"] is False  # depart's estimated write not applied


def test_an_update_that_changes_nothing_is_no_event() -> None:
    system = conveyor()
    result = tick(system, initial_runner_state(system), {"conveyor.s1": True}, 0.0)
    assert result.unexpected == () and result.observed == ()


@pytest.mark.parametrize(
    ("update", "message"),
    [
        ({"conveyor.motor": True}, "not measured"),
        ({"conveyor.nope": True}, "unknown"),
        ({"conveyor.s1": 3}, "not a value"),
    ],
)
def test_bad_measured_updates_are_refused(update: dict[str, Value], message: str) -> None:
    system = conveyor()
    with pytest.raises(ValueError, match=message):
        tick(system, initial_runner_state(system), update, 0.0)


# --- effects whose writes arrive apart ------------------------------------------------------


def two_writes() -> System:
    b = ModelBuilder("two")
    r = b.resource("r")
    r.measured("a", bool, False)
    r.measured("b", bool, False)
    r.goal("go", bool, False)
    r.estimated("done", bool, False)
    r.controlled("fire", "!go / go := true")
    r.effect("e", "go && !a / a := true, b := true, done := true", timeout=5)
    return System(b.build())


def test_an_effect_whose_first_write_falsifies_its_guard_completes_in_a_later_tick() -> None:
    system = two_writes()
    runner = start_plan(system, initial_runner_state(system), hand_plan(system, ["r.fire", "r.e"]))
    fired = tick(system, runner, {}, 0.0)
    assert names(fired) == ["r.fire"]

    half = tick(system, fired.runner, {"r.a": True}, 1.0)
    assert not system.by_name["r.e"].guard(half.state)  # its own write made its guard false
    assert half.runner.waiting == {"r.e": 0.0}  # still awaited, timed since fire
    assert half.observed == () and half.unexpected == ()
    assert [(e.name, e.seen) for e in half.runner.in_progress] == [("r.e", frozenset({"r.a"}))]
    assert half.state["r.done"] is False  # estimated writes wait for the observation

    whole = tick(system, half.runner, {"r.b": True}, 2.0)
    assert [(o.effect, o.step, o.started) for o in whole.observed] == [("r.e", 1, 1.0)]
    assert whole.unexpected == ()
    assert whole.state["r.done"] is True
    assert whole.runner.in_progress == ()


def test_the_second_write_alone_is_unexpected_when_the_effect_was_never_started() -> None:
    system = two_writes()
    state = {**system.model.initial_state(), "r.a": True, "r.go": True}
    result = tick(system, initial_runner_state(system, state), {"r.b": True}, 0.0)
    assert result.unexpected == (UnexpectedEvent("r.b", False, True),)
    assert result.state["r.done"] is False


def test_an_effect_in_progress_the_plan_does_not_wait_for_times_out_from_its_first_write() -> None:
    system = two_writes()
    state = {**system.model.initial_state(), "r.go": True}
    half = tick(system, initial_runner_state(system, state), {"r.a": True}, 10.0)
    assert [e.name for e in half.runner.in_progress] == ["r.e"]
    assert tick(system, half.runner, {}, 15.0).timed_out == ()
    late = tick(system, half.runner, {}, 15.5)
    assert late.timed_out == ("r.e",)
    assert late.runner.in_progress == ()
    assert late.runner.failed_names == {"r.e"}


def test_of_two_effects_explaining_a_change_the_one_the_plan_waits_for_is_observed() -> None:
    b = ModelBuilder("alike")
    r = b.resource("r")
    r.measured("s", bool, False)
    r.goal("go", bool, False)
    r.estimated("gripped", bool, False)
    r.controlled("fire", "!go / go := true")
    r.effect("slip", "go && !s / s := true")
    r.effect("grip", "go && !s / s := true, gripped := true")
    system = System(b.build())
    plan = hand_plan(system, ["r.fire", "r.grip"])
    runner = start_plan(system, initial_runner_state(system), plan)
    fired = tick(system, runner, {}, 0.0)
    seen = tick(system, fired.runner, {"r.s": True}, 1.0)
    assert [(o.effect, o.step) for o in seen.observed] == [("r.grip", 1)]
    assert seen.state["r.gripped"] is True


# --- the automatic fixpoint ----------------------------------------------------------------


def test_automatic_transitions_fire_until_none_is_enabled() -> None:
    b = ModelBuilder("chain")
    r = b.resource("r")
    r.estimated("p", bool, False)
    r.estimated("q", bool, False)
    r.automatic("second", "p && !q / q := true")  # listed first: needs a second round
    r.automatic("first", "!p / p := true")
    system = System(b.build())
    result = tick(system, initial_runner_state(system), {}, 0.0)
    assert names(result) == ["r.first", "r.second"]
    assert result.state["r.q"] is True
    assert result.livelock is None
    assert system.enabled_automatic(result.state) == []


def test_a_livelock_names_the_transitions_and_stops_the_tick() -> None:
    b = ModelBuilder("flipflop")
    r = b.resource("r")
    r.estimated("x", bool, False)
    r.goal("y", bool, False)
    r.automatic("flip", "!x / x := true")
    r.automatic("flop", "x / x := false")
    r.controlled("set", "!y / y := true")
    system = System(b.build())
    runner = start_plan(system, initial_runner_state(system), hand_plan(system, ["r.set"]))
    result = tick(system, runner, {}, 0.0, livelock_bound=3)
    assert result.livelock is not None
    assert result.livelock.transitions == ("r.flip", "r.flop")
    assert "r.flip, r.flop" in str(result.livelock)
    assert len(result.taken) == 2 * 4  # three rounds allowed, the fourth is the error
    assert "r.set" not in names(result)  # no controlled step after a livelock


def test_the_livelock_bound_defaults_to_the_model() -> None:
    b = ModelBuilder("flip")
    r = b.resource("r")
    r.estimated("x", bool, False)
    r.automatic("flip", "!x / x := true")
    r.automatic("flop", "x / x := false")
    system = System(b.build())
    result = tick(system, initial_runner_state(system), {}, 0.0)
    assert result.livelock is not None and result.livelock.bound == 100


def test_an_automatic_transition_that_is_a_plan_step_counts_as_it() -> None:
    b = ModelBuilder("auto")
    r = b.resource("r")
    r.goal("x", bool, False)
    r.estimated("seen", bool, False)
    r.controlled("set", "!x / x := true")
    r.automatic("note", "x && !seen / seen := true")
    system = System(b.build())
    plan = hand_plan(system, ["r.set", "r.note"])
    result = tick(system, start_plan(system, initial_runner_state(system), plan), {}, 0.0)
    assert [(t.transition, t.step) for t in result.taken] == [("r.set", 0), ("r.note", 1)]
    assert result.runner.progress is not None and result.runner.progress.finished


# --- plan gating -----------------------------------------------------------------------------


def gated() -> System:
    b = ModelBuilder("gated")
    r = b.resource("r")
    r.measured("m", bool, False)
    r.goal("x", bool, False)
    r.goal("z", bool, False)
    r.goal("latched", bool, False)
    r.controlled("c1", "!x / x := true")
    r.effect("e", "x && !m / m := true")
    r.controlled("c3", "!z / z := true, latched := m")
    return System(b.build())


def test_a_controlled_step_waits_for_the_steps_it_depends_on() -> None:
    system = gated()
    plan = hand_plan(system, ["r.c1", "r.e", "r.c3"])
    assert plan.depends_on == (frozenset(), frozenset({0}), frozenset({1}))
    runner = start_plan(system, initial_runner_state(system), plan)

    first = tick(system, runner, {}, 0.0)
    assert names(first) == ["r.c1"]
    assert system.enabled(system.by_name["r.c3"], first.state)  # it could, but may not yet
    assert tick(system, first.runner, {}, 1.0).taken == ()

    second = tick(system, first.runner, {"r.m": True}, 1.0)
    assert [(t.transition, t.step) for t in second.taken] == [("r.c3", 2)]
    assert second.state["r.latched"] is True  # taken after e, as the plan says


def test_no_plan_takes_no_controlled_transition() -> None:
    system = gated()
    result = tick(system, initial_runner_state(system), {}, 0.0)
    assert result.taken == () and result.goals == {}


def test_disabled_controlled_transitions_are_not_taken() -> None:
    system = gated()
    runner = start_plan(system, initial_runner_state(system), hand_plan(system, ["r.c1"]))
    assert tick(system, runner, {}, 0.0, disabled=frozenset({"r.c1"})).taken == ()


def test_two_independent_steps_are_taken_in_one_tick() -> None:
    b = ModelBuilder("pair")
    r = b.resource("r")
    r.goal("x", bool, False)
    r.goal("y", bool, False)
    r.controlled("cx", "!x / x := true")
    r.controlled("cy", "!y / y := true")
    system = System(b.build())
    plan = hand_plan(system, ["r.cx", "r.cy"])
    assert plan.depends_on == (frozenset(), frozenset())
    result = tick(system, start_plan(system, initial_runner_state(system), plan), {}, 0.0)
    assert names(result) == ["r.cx", "r.cy"]
    assert result.goals == {"r.x": True, "r.y": True}


def test_a_free_action_takes_the_value_the_plan_recorded() -> None:
    b = ModelBuilder("free")
    r = b.resource("r")
    r.goal("pos", "{a, b, c}", "a")
    r.controlled("choose", "/ pos := ?")
    system = System(b.build())
    first_choice = next(system.successors(system.by_name["r.choose"], system.model.initial_state()))
    assert first_choice["r.pos"] == "b"
    plan = hand_plan(system, ["r.choose"], choices={0: {"r.pos": "c"}})
    result = tick(system, start_plan(system, initial_runner_state(system), plan), {}, 0.0)
    assert result.state["r.pos"] == "c"
    assert result.goals == {"r.pos": "c"}


# --- the watchdog ----------------------------------------------------------------------------


def watched() -> System:
    b = ModelBuilder("watched")
    r = b.resource("r")
    r.measured("permit", bool, False)
    r.measured("done", bool, False)
    r.goal("go", bool, False)
    r.controlled("fire", "permit && !go / go := true")
    r.controlled("stop", "go / go := false")
    r.effect("e", "go && !done / done := true", timeout=2)
    return System(b.build())


def permitted_plan(system: System) -> Plan:
    """fire, then e: planned for when the permit comes."""
    return hand_plan(system, ["r.fire", "r.e"], {**system.model.initial_state(), "r.permit": True})


def failed_run(system: System) -> TickResult:
    """e awaited from t=100 (when fire could be taken), failed at t=102.5."""
    plan = permitted_plan(system)
    runner = start_plan(system, initial_runner_state(system), plan)
    fired = tick(system, runner, {"r.permit": True}, 100.0)
    assert names(fired) == ["r.fire"]
    return tick(system, fired.runner, {}, 102.5)


def test_an_effect_is_timed_only_while_the_plan_waits_for_it() -> None:
    system = watched()
    plan = permitted_plan(system)
    runner = start_plan(system, initial_runner_state(system), plan)
    # fire cannot be taken without permit, so e's dependency has not happened: not timed
    early = tick(system, runner, {}, 0.0)
    assert early.runner.waiting == {}
    assert tick(system, early.runner, {}, 50.0).timed_out == ()

    fired = tick(system, early.runner, {"r.permit": True}, 100.0)
    assert fired.runner.waiting == {"r.e": 100.0}
    on_time = tick(system, fired.runner, {}, 102.0)  # exactly the timeout: not past it
    assert on_time.timed_out == ()
    assert on_time.runner.waiting == {"r.e": 100.0}  # the timer keeps running
    late = tick(system, on_time.runner, {}, 102.5)
    assert late.timed_out == ("r.e",)
    assert late.runner.failed_names == {"r.e"}
    assert late.runner.waiting == {}


def test_an_effect_with_its_guard_true_but_no_plan_waiting_is_not_timed() -> None:
    system = watched()
    state = {**system.model.initial_state(), "r.go": True}
    runner = initial_runner_state(system, state)
    assert tick(system, runner, {}, 1000.0).timed_out == ()
    # the timer starts when a plan starts waiting, not when the guard became true
    waiting = tick(system, start_plan(system, runner, hand_plan(system, ["r.e"], state)), {}, 1000)
    assert waiting.runner.waiting == {"r.e": 1000}
    assert tick(system, waiting.runner, {}, 1001.0).timed_out == ()
    assert tick(system, waiting.runner, {}, 1002.5).timed_out == ("r.e",)


def test_an_effect_whose_guard_is_false_is_not_timed_though_its_step_is_ready() -> None:
    system = watched()
    go = {**system.model.initial_state(), "r.go": True}
    plan = hand_plan(system, ["r.e"], go)  # planned for a state where go holds
    runner = start_plan(system, initial_runner_state(system), plan)  # but go is false
    first = tick(system, runner, {}, 0.0)
    assert first.runner.waiting == {}
    assert tick(system, first.runner, {}, 50.0).timed_out == ()


def test_a_failed_effect_stays_failed_while_its_guard_holds_and_is_not_failed_twice() -> None:
    system = watched()
    late = failed_run(system)
    later = tick(system, late.runner, {}, 200.0)
    assert later.timed_out == () and later.cleared == ()
    assert later.runner.failed_names == {"r.e"}
    assert later.runner.waiting == {}  # a failed effect is not awaited


def test_a_failed_effect_is_cleared_when_its_guard_is_false_again() -> None:
    system = watched()
    late = failed_run(system)
    stopping = start_plan(system, late.runner, hand_plan(system, ["r.stop"], late.state))
    stopped = tick(system, stopping, {}, 103.0)
    assert names(stopped) == ["r.stop"]
    assert stopped.cleared == ("r.e",)
    assert stopped.runner.failed_names == frozenset()


def test_a_failed_effect_that_happens_after_all_is_observed_and_cleared() -> None:
    system = watched()
    late = failed_run(system)
    result = tick(system, late.runner, {"r.done": True}, 110.0)
    assert [o.effect for o in result.observed] == ["r.e"]
    assert result.cleared == ("r.e",)
    assert result.unexpected == ()


def test_an_operator_clears_a_failed_effect_and_it_is_timed_afresh() -> None:
    system = watched()
    late = failed_run(system)
    cleared = clear_failed(late.runner, "r.e")
    assert cleared.failed_names == frozenset()
    again = tick(system, cleared, {}, 103.0)
    assert again.timed_out == ()
    assert again.runner.waiting == {"r.e": 103.0}
    assert tick(system, again.runner, {}, 105.5).timed_out == ("r.e",)
    with pytest.raises(KeyError):
        clear_failed(cleared, "r.e")


def test_effects_without_a_timeout_are_never_timed_but_still_observed() -> None:
    b = ModelBuilder("spont")
    r = b.resource("r")
    r.measured("zone", bool, False)
    r.estimated("occupied", bool, False)
    r.effect("enter", "!zone / zone := true, occupied := true", timeout=None)
    system = System(b.build())
    assert "r.enter" not in system.by_name  # left out of planning
    result = tick(system, initial_runner_state(system), {"r.zone": True}, 0.0)
    assert [o.effect for o in result.observed] == ["r.enter"]
    assert result.state["r.occupied"] is True


# --- goals and specifications -------------------------------------------------------------


def guarded() -> System:
    b = ModelBuilder("guarded")
    r = b.resource("r")
    r.measured("blocked", bool, False)
    r.goal("motor", bool, False)
    r.estimated("runs", bool, False)
    r.controlled("start", "!motor && !blocked / motor := true, runs := true")
    r.spec("safe", "!(motor && blocked)")
    return System(b.build())


def test_only_changed_goal_variables_are_reported() -> None:
    system = guarded()
    runner = start_plan(system, initial_runner_state(system), hand_plan(system, ["r.start"]))
    first = tick(system, runner, {}, 0.0)
    assert first.goals == {"r.motor": True}  # not the estimated r.runs
    assert tick(system, first.runner, {}, 1.0).goals == {}


def test_a_specification_the_world_violates_is_reported() -> None:
    system = guarded()
    runner = start_plan(system, initial_runner_state(system), hand_plan(system, ["r.start"]))
    first = tick(system, runner, {}, 0.0)
    assert first.violations == ()
    second = tick(system, first.runner, {"r.blocked": True}, 1.0)
    assert [s.name for s in second.violations] == ["r.safe"]
    assert second.unexpected == (UnexpectedEvent("r.blocked", False, True),)


def test_the_runner_never_commands_a_state_that_violates_a_specification() -> None:
    b = ModelBuilder("cell")
    arm = b.resource("arm")
    arm.measured("at_belt", bool, False)
    belt = b.resource("belt")
    belt.goal("motor", bool, False)
    belt.controlled("start", "!motor / motor := true")
    b.spec("apart", "!(belt.motor && arm.at_belt)")
    system = System(b.build())
    runner = start_plan(system, initial_runner_state(system), hand_plan(system, ["belt.start"]))
    # the arm is at the belt before the motor could start: the start waits
    result = tick(system, runner, {"arm.at_belt": True}, 0.0)
    assert names(result) == [] and result.state["belt.motor"] is False
    assert result.violations == ()
    # once the arm is away again the step is taken
    later = tick(system, result.runner, {"arm.at_belt": False}, 1.0)
    assert names(later) == ["belt.start"] and later.goals == {"belt.motor": True}


# --- does the rest of the plan still reach the goal? ---------------------------------------


def to_s2(system: System, state: Mapping[str, Value]) -> PlanningProblem:
    return PlanningProblem(initial=state, goal=Var("conveyor.s2"))


def test_the_rest_of_the_plan_no_longer_reaches_after_the_product_is_lifted() -> None:
    system = conveyor()
    plan = conveyor_plan(system)
    runner = start_plan(system, initial_runner_state(system), plan)
    fine = tick(system, runner, {}, 0.0)
    assert plan_still_reaches(system, to_s2(system, fine.state), plan, {0}, fine.state)

    lifted = tick(system, runner, {"conveyor.s1": False}, 0.0)  # before the motor started
    assert lifted.unexpected == (UnexpectedEvent("conveyor.s1", True, False),)
    assert names(lifted) == ["conveyor.start"]
    assert not plan_still_reaches(system, to_s2(system, lifted.state), plan, {0}, lifted.state)


def test_the_rest_of_the_plan_still_reaches_from_states_its_records_did_not_foresee() -> None:
    b = ModelBuilder("lit")
    c = b.resource("conveyor")
    c.measured("s1", bool, True)
    c.measured("s2", bool, False)
    c.measured("light", bool, False)
    c.goal("motor", bool, False)
    c.estimated("between", bool, False)
    c.controlled("start", "!motor / motor := true")
    c.effect("depart", "motor && s1 && !between / s1 := false, between := true")
    c.effect("arrive", "motor && between / between := false, s2 := true")
    system = System(b.build())
    plan = hand_plan(system, ["conveyor.start", "conveyor.depart", "conveyor.arrive"])
    runner = start_plan(system, initial_runner_state(system), plan)
    started = tick(system, runner, {}, 0.0)
    flicker = tick(system, started.runner, {"conveyor.light": True}, 1.0)
    assert flicker.unexpected == (UnexpectedEvent("conveyor.light", False, True),)
    state = flicker.state
    # the recorded states still have the light off, so they do not replay as they are
    assert not replay(system, to_s2(system, state), plan.steps[1:]).ok
    assert plan_still_reaches(system, to_s2(system, state), plan, {0}, state)


def test_done_completions_are_not_asked_for_again() -> None:
    system = conveyor()
    plan = conveyor_plan(system)
    problem = PlanningProblem(
        initial=plan.initial, goal=Var("conveyor.s2"), completions=frozenset({"conveyor.start"})
    )
    after_start = plan.steps[0].state
    assert plan_still_reaches(system, problem, plan, {0}, after_start)
    never = PlanningProblem(initial=plan.initial, completions=frozenset({"op.move"}))
    assert not plan_still_reaches(system, never, plan, {0}, after_start)


def test_runner_state_cannot_be_changed_behind_its_back() -> None:
    system = conveyor()
    runner: RunnerState = initial_runner_state(system)
    with pytest.raises(TypeError):
        runner.state["conveyor.s1"] = False  # type: ignore[index]
