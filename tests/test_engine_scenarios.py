"""Scenario tests: whole cells run by the engine against the discrete plant, in virtual time.

Each asserts the events that matter, the final state, and that no resource specification
was violated in any state the controller passed through (`Scenario.violations`).
"""

from __future__ import annotations

from scenarios import PRESS, model_from, run_scenario

from seqplan.adhoc import with_goal_intention
from seqplan.runtime import events as ev
from seqplan.runtime.engine import Engine

CONVEYOR = "examples/conveyor.yaml"


def test_conveyor_nominal_moves_the_product_with_one_plan() -> None:
    model, name = with_goal_intention(model_from(CONVEYOR), "product == s2")
    run = run_scenario(model, intents=[name])
    assert run.summary.ok and run.summary.end_reason == "every intention finished"
    assert run.intention_states(name) == ["waiting", "executing", "done"]
    assert run.operation_changes("move") == [("idle", "executing"), ("executing", "idle")]
    transition_plans = [
        e for e in run.of(ev.PlanFound) if isinstance(e, ev.PlanFound) and e.role == "transitions"
    ]
    assert [p.steps for p in transition_plans] == [
        ("conveyor.start", "conveyor.depart", "conveyor.arrive", "op.move")
    ]
    assert run.final["product"] == "s2" and run.final["conveyor.s2"] is True
    assert not run.violations
    assert not run.of(ev.EffectFailed) and not run.of(ev.Unexpected)


def test_cancel_mid_way_stops_the_belt_so_the_product_does_not_arrive() -> None:
    """SEMANTICS §12: with the motor on and the product between the sensors, cancelling
    plans `stop`: the goal `!s2` holds but `arrive` would falsify it."""
    model, name = with_goal_intention(model_from(CONVEYOR), "product == s2")

    def cancel(engine: Engine) -> None:
        assert engine.runner.state["conveyor.between"] is True
        assert engine.cancel_intention(name)

    run = run_scenario(model, intents=[name], actions=[(0.7, cancel)])
    assert run.intention_states(name)[-1] == "cancelled"
    assert run.summary.ok  # cancelled on request
    quiet = [
        e for e in run.of(ev.PlanFound) if isinstance(e, ev.PlanFound) and e.subject == "quiet"
    ]
    assert [p.steps for p in quiet] == [("conveyor.stop",)]
    assert run.final["conveyor.motor"] is False
    assert run.final["conveyor.s2"] is False and run.final["product"] == "s1"
    observed = [e.effect for e in run.of(ev.EffectObserved) if isinstance(e, ev.EffectObserved)]
    assert observed == ["conveyor.depart"]
    assert run.operation_changes("move")[-1] == ("executing", "idle")
    assert not run.violations


def test_product_lifted_off_the_belt_goes_to_error_and_comes_back_by_itself() -> None:
    """SEMANTICS §12: `arrive` times out, the replan fails, `move` goes to error, and it
    leaves error by itself once a product reaches s2."""
    model, name = with_goal_intention(model_from(CONVEYOR), "product == s2")
    faults = """
faults:
  - {when: "conveyor.between", drop: conveyor.arrive}
  - {at: 14s, set: {conveyor.s2: true}}
"""
    run = run_scenario(model, intents=[name], faults=faults)
    failed = [e for e in run.of(ev.EffectFailed) if isinstance(e, ev.EffectFailed)]
    assert [e.effect for e in failed] == ["conveyor.arrive"]
    assert 10.0 < failed[0].at < 11.0  # the model's default timeout of 10 s
    changes = run.operation_changes("move")
    assert ("executing", "error") in changes
    assert changes[-1][0] == "error" and changes[-1][1] == "idle"
    assert run.intention_states(name) == ["waiting", "executing", "error", "done"]
    done_at = [
        e.at
        for e in run.of(ev.IntentionChanged)
        if isinstance(e, ev.IntentionChanged) and e.after == "done"
    ]
    assert done_at and done_at[0] >= 14.0
    assert run.final["product"] == "s2"
    assert run.final["conveyor.motor"] is True  # an error does not stop the belt by itself
    assert not run.violations


TWO_BELTS = """
model: two_belts
resources:
  a:
    measured: {s1: bool = true, s2: bool = false}
    goal: {motor: bool = false}
    estimated: {between: bool = false}
    controlled: {start: "!motor / motor := true", stop: "motor / motor := false"}
    effects:
      depart: "motor && s1 && !between / s1 := false, between := true"
      arrive: "motor && between / between := false, s2 := true"
  b:
    measured: {s1: bool = true, s2: bool = false}
    goal: {motor: bool = false}
    estimated: {between: bool = false}
    controlled: {start: "!motor / motor := true", stop: "motor / motor := false"}
    effects:
      depart: {do: "motor && s1 && !between / s1 := false, between := true", timeout: 20s}
      arrive: {do: "motor && between / between := false, s2 := true", timeout: 20s}
decisions:
  pa: "{s1, s2} = s1"
  pb: "{s1, s2} = s1"
operations:
  move_a: {pre: "pa == s1", goal: "a.s2", effects: "pa := s2"}
  move_b: {pre: "pb == s1", goal: "b.s2", effects: "pb := s2"}
intentions:
  deliver_a: {goal: "pa == s2", start: true}
  deliver_b: {goal: "pb == s2", start: true}
"""


def test_two_intentions_one_cancelled_mid_way_the_other_completes() -> None:
    faults = "delays: {effects: {b.depart: 2s, b.arrive: 5s}}"
    run = run_scenario(
        model_from(TWO_BELTS),
        faults=faults,
        actions=[(3.0, lambda engine: engine.cancel_intention("deliver_b"))],
    )
    assert run.intention_states("deliver_a")[-1] == "done"
    assert run.intention_states("deliver_b")[-1] == "cancelled"
    assert run.final["pa"] == "s2" and run.final["pb"] == "s1"
    assert run.final["b.motor"] is False and run.final["b.s2"] is False
    observed = {e.effect for e in run.of(ev.EffectObserved) if isinstance(e, ev.EffectObserved)}
    assert "b.arrive" not in observed and "b.depart" in observed
    # both operations ran at once: move_b started before move_a completed
    starts = {
        e.operation: e.at
        for e in run.of(ev.OperationChanged)
        if isinstance(e, ev.OperationChanged) and e.after == "executing"
    }
    assert starts["move_a"] == starts["move_b"] == 0.0
    assert not run.violations


BY_HAND = """
model: by_hand
resources:
  robot:
    goal: {ref: "{home, work} = home"}
    measured: {act: "{home, work} = home"}
    controlled: {to_work: "act == ref && ref == home / ref := work",
                 to_home: "act == ref && ref == work / ref := home"}
    effects: {reach: "act != ref / act := ref"}
  operator:
    operator: true
    goal: {instruction: "{none, fit} = none"}
    measured: {fitted: bool = false}
    controlled: {ask_fit: "instruction == none && !fitted / instruction := fit",
                 thank: "instruction == fit && fitted / instruction := none"}
    effects:
      fit: {do: "instruction == fit && !fitted / fitted := true", timeout: 30s}
      fit_unasked: {do: "instruction == none && !fitted / fitted := true", timeout: none}
decisions:
  part: "{loose, fitted, checked} = loose"
operations:
  fit_part: {pre: "part == loose", goal: "operator.fitted", effects: "part := fitted"}
  check: {pre: "part == fitted", goal: "robot.act == work", effects: "part := checked"}
intentions:
  build: {goal: "part == checked", start: true}
operation_specs:
  fit_first: {before: [fit_part, check]}
"""


def test_the_operator_does_work_out_of_sequence_and_the_controller_keeps_in_step() -> None:
    """The operator fits the part before being asked: fit_part completes by hand, and the
    operation plan goes on with check instead of asking for the fit."""
    faults = "faults:\n  - {at: 0s, do: operator.fit_unasked}\n"
    run = run_scenario(model_from(BY_HAND), faults=faults)
    assert run.summary.ok
    assert run.final["part"] == "checked"
    fit = run.operation_changes("fit_part")
    assert fit in ([("executing", "idle")], [("idle", "executing"), ("executing", "idle")])
    instructions = [
        e.transition for e in run.of(ev.TransitionTaken) if isinstance(e, ev.TransitionTaken)
    ]
    assert "operator.ask_fit" not in instructions
    assert not run.violations


def test_effects_in_another_order_than_planned_are_no_failure() -> None:
    """The plan awaits `first` then `second` (they depend on each other through the
    specification); the world does `second` first: no failure and no replan, since the
    rest of the plan still reaches the goal."""
    run = run_scenario(
        model_from(PRESS), faults="delays: {effects: {press.first: 2s, press.second: 1s}}"
    )
    plans = [
        e for e in run.of(ev.PlanFound) if isinstance(e, ev.PlanFound) and e.role == "transitions"
    ]
    assert len(plans) == 1
    assert plans[0].steps.index("press.first") < plans[0].steps.index("press.second")
    observed = [
        (e.effect, e.in_order)
        for e in run.of(ev.EffectObserved)
        if isinstance(e, ev.EffectObserved)
    ]
    assert observed == [("press.second", False), ("press.first", True)]
    assert [e.transition for e in run.of(ev.Unexpected) if isinstance(e, ev.Unexpected)] == [
        "press.second"
    ]
    assert run.summary.ok and not run.of(ev.EffectFailed)
    assert not run.violations


ROBOT_CELL = "examples/conveyor_robot.yaml"


def test_a_variant_operation_with_the_other_outcome_is_no_error() -> None:
    """The operation plan assumes one colour; the camera sees the other: `scan` completes
    as that variant, the operation level is planned again and the product still arrives."""
    nominal = run_scenario(model_from(ROBOT_CELL))
    assumed = next(
        e.steps
        for e in nominal.of(ev.PlanFound)
        if isinstance(e, ev.PlanFound) and e.role == "operations"
    )
    planned = next(s for s in assumed if s.startswith("complete scan"))
    other = "green" if "red" in planned else "red"
    dropped = "red" if other == "green" else "green"
    run = run_scenario(
        model_from(ROBOT_CELL), faults=f"faults:\n  - {{at: 0s, drop: camera.see_{dropped}}}\n"
    )
    assert run.summary.ok
    assert run.final["color"] == other and run.final["product"] == "bin"
    scan = [
        e
        for e in run.of(ev.OperationChanged)
        if isinstance(e, ev.OperationChanged) and e.operation == "scan"
    ]
    assert scan[-1].reason == f"completed as {other}"
    replans = [
        e
        for e in run.of(ev.PlanRequested)
        if isinstance(e, ev.PlanRequested) and e.role == "operations"
    ]
    assert any("not as planned" in e.reason for e in replans)
    assert not run.of(ev.EffectFailed) and not run.violations


def test_a_resource_offline_blocks_its_operations_and_they_go_on_when_it_is_back() -> None:
    """The camera stops answering (no heartbeat) before the scan: scan is blocked, not in
    error; when the camera is back everything is replanned and the product delivered."""
    faults = """
delays: {effects: {conveyor.arrive: 4s}}
faults:
  - {at: 0s, freeze: camera, for: 12s}
"""
    run = run_scenario(model_from(ROBOT_CELL), faults=faults)
    availability = [
        (e.resource, e.available, e.at)
        for e in run.of(ev.AvailabilityChanged)
        if isinstance(e, ev.AvailabilityChanged)
    ]
    assert [(r, a) for r, a, _ in availability] == [("camera", False), ("camera", True)]
    assert 5.0 < availability[0][2] < 6.0 and 12.0 <= availability[1][2] < 14.0
    blocked = [
        (e.operation, e.reason)
        for e in run.of(ev.OperationBlocked)
        if isinstance(e, ev.OperationBlocked)
    ]
    assert ("scan", "waiting for camera") in blocked and ("scan", "") in blocked
    assert ("executing", "error") not in run.operation_changes("scan")
    assert run.summary.ok and run.final["product"] == "bin"
    scanned = [
        e.at
        for e in run.of(ev.OperationChanged)
        if isinstance(e, ev.OperationChanged) and e.operation == "scan" and e.after == "idle"
    ]
    assert scanned and scanned[0] > availability[1][2]
    assert not run.violations


def test_effects_that_failed_while_their_resource_was_away_are_forgiven_when_it_is_back() -> None:
    """The camera goes silent just as the scan starts: its effects time out (1 s) before its
    heartbeat does (5 s), so scan goes to error; when the camera is back it gets its goal
    values again, its failed effects are cleared, and the error is rechecked at once."""
    faults = "faults:\n  - {at: 0s, freeze: camera, for: 12s}\n"
    run = run_scenario(model_from(ROBOT_CELL), faults=faults)
    assert ("executing", "error") in run.operation_changes("scan")
    back = [
        e.at
        for e in run.of(ev.AvailabilityChanged)
        if isinstance(e, ev.AvailabilityChanged) and e.available
    ]
    cleared = [e.at for e in run.of(ev.EffectCleared) if isinstance(e, ev.EffectCleared)]
    assert back and cleared and cleared[0] == back[0]
    resent = [
        e
        for e in run.of(ev.GoalsSent)
        if isinstance(e, ev.GoalsSent) and e.resource == "camera" and e.at == back[0]
    ]
    assert resent and resent[0].values["camera.snap"] is True
    assert run.summary.ok and run.final["product"] == "bin"
    assert not run.violations


def test_the_next_instance_of_an_intention_resets_first_and_runs_again() -> None:
    """SEMANTICS §7: a second `deliver` waits for the first, then its `reset:` puts the
    product back to s1, so it runs (it once went `done` at once: the goal the first instance
    reached was checked before the reset)."""
    faults = """
faults:
  - {when: "bin.full && product == s1", set: {conveyor.s1: true, bin.full: false}}
"""
    run = run_scenario(
        model_from("examples/conveyor_robot.yaml"), intents=["deliver", "deliver"], faults=faults
    )
    assert [(o.number, o.state) for o in run.summary.intentions] == [(1, "done"), (2, "done")]
    second = [
        e.after
        for e in run.events
        if isinstance(e, ev.IntentionChanged) and e.intention == "deliver" and e.instance == 2
    ]
    assert second == ["waiting", "executing", "done"]
    assert run.summary.completed_operations["place"] == 2
