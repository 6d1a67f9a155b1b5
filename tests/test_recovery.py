"""Recovery with maintenance (issue 10, item 1, SEMANTICS §10), in virtual time: an
operation in error gets a suggestion, the maintenance steps of a recovery plan in order
with what they unblock; nothing is done until an operator confirms; after the confirmation
the goal and memory writes are applied, the measured ones awaited, and the cell finishes."""

from __future__ import annotations

from pathlib import Path

from scenarios import Scenario, model_from, run_scenario

from seqplan.model import TransitionKind
from seqplan.recovery import maintenance_names, recovery_model
from seqplan.runtime import events as ev
from seqplan.runtime.commands import Action, Command
from seqplan.runtime.engine import Engine

JAM = """
model: jam
resources:
  belt:
    measured: {s2: bool = false, jammed: bool = false}
    goal: {motor: bool = false}
    estimated: {cleared: "0..3 = 0"}
    controlled:
      start: "!motor / motor := true"
      stop: "motor / motor := false"
    effects:
      arrive: {do: "motor && !jammed && !s2 / s2 := true", timeout: 3s}
    maintenance:
      clear_jam:
        do: "jammed && !motor / jammed := false, cleared := cleared + 1"
        doc: "clear the jam by hand"
      kick: {do: "jammed / motor := false", doc: "hit the emergency stop"}
decisions:
  product: "{s1, s2} = s1"
operations:
  move: {pre: "product == s1", goal: "belt.s2", effects: "product := s2"}
intentions:
  deliver: {goal: "product == s2", start: true}
"""
"""A belt that jams (a fault sets `jammed`): only a person can clear it, and only with the
motor off, which the controller can do itself (`stop`) or a person (`kick`)."""

JAMMED = "faults:\n  - {at: 100ms, set: {belt.jammed: true}}\n"


def suggestions(run: Scenario) -> list[ev.Suggested]:
    return [e for e in run.events if isinstance(e, ev.Suggested)]


def test_the_recovery_model_plans_maintenance_like_controlled_steps() -> None:
    model = model_from(JAM)
    assert maintenance_names(model) == {"belt.clear_jam", "belt.kick"}
    planned = recovery_model(model)
    kinds = {t.name: t.kind for t in planned.all_transitions}
    assert kinds["belt.clear_jam"] is TransitionKind.CONTROLLED
    assert kinds["belt.arrive"] is TransitionKind.EFFECT
    assert {t.name for t in planned.all_transitions} == {t.name for t in model.all_transitions}


def test_without_a_confirmation_the_suggestion_stands_and_no_maintenance_is_done() -> None:
    """The recovery plan's controlled step (`stop`) runs; its maintenance step never does:
    the run ends stuck, waiting for an operator to confirm it."""
    run = run_scenario(model_from(JAM), faults=JAMMED, until=20.0)
    assert run.summary.end_reason.startswith(
        "what remains is stuck: waiting for an operator to confirm belt.clear_jam"
    )
    assert run.final["belt.motor"] is False
    (suggestion,) = suggestions(run)  # made once, not at every recheck
    assert suggestion.operation == "move"
    assert "belt.clear_jam" in suggestion.steps
    clear = suggestion.steps.index("belt.clear_jam")
    assert suggestion.texts[clear] == "clear the jam by hand"
    assert "belt.arrive" in suggestion.unblocks[clear]
    assert run.final["belt.jammed"] is True and run.final["belt.cleared"] == 0
    assert not [e for e in run.events if isinstance(e, ev.MaintenanceDone)]
    assert run.intention_states("deliver")[-1] == "error"
    assert not run.violations


def test_a_recovery_plan_is_followed_and_waits_at_its_maintenance_step() -> None:
    """With nothing else to run, the engine follows `move`'s recovery plan: it stops the
    belt itself (a controlled step), then waits for the jam to be cleared by hand; the
    operator confirms; the estimated count is applied at once, the measured `jammed`
    awaited (the discrete plant plays the person: it clears after its delay)."""
    script = """
commands:
  - {when: "belt.jammed && !belt.motor", confirm: belt.clear_jam, by: anna, why: cleared it}
"""
    run = run_scenario(model_from(JAM), faults=JAMMED, commands=script, until=60.0)
    recovery = [e for e in run.events if isinstance(e, ev.PlanFound) and e.role == "recovery"]
    assert [(e.at, e.steps[:2]) for e in recovery] == [(2.0, ("belt.stop", "belt.clear_jam"))]
    taken = [(e.at, e.transition) for e in run.events if isinstance(e, ev.TransitionTaken)]
    assert (2.0, "belt.stop") in taken and "belt.clear_jam" not in [t for _, t in taken]
    restarted = [at for at, t in taken if t == "belt.start" and at >= 2.0]
    assert restarted and restarted[0] >= 2.5  # only once the jam is seen cleared
    (answer,) = [e for e in run.events if isinstance(e, ev.CommandAnswered)]
    assert answer.accepted and answer.by == "anna" and answer.at == 2.0
    assert answer.changed == (
        "belt.clear_jam confirmed by anna: cleared it",
        "belt.cleared := 1",
        "waiting for belt.jammed = false",
    )
    done = [e for e in run.events if isinstance(e, ev.MaintenanceDone)]
    assert [(e.transition, e.at) for e in done] == [("belt.clear_jam", 2.5)]
    unexpected = [e for e in run.events if isinstance(e, ev.Unexpected) and e.variable]
    assert [e.variable for e in unexpected] == ["belt.jammed"]  # the jam, not its clearing
    assert run.intention_states("deliver")[-2:] == ["executing", "done"]
    assert run.final["product"] == "s2" and run.final["belt.cleared"] == 1
    assert not run.violations


def test_a_maintenance_step_done_by_hand_without_the_plan_is_confirmed_too() -> None:
    """`kick` is in no plan: confirmed, its writes are applied all the same."""
    answers: list[str] = []

    def kick(engine: Engine) -> None:
        answers.append(str(engine.command(Command(Action.CONFIRM, "belt.kick", by="anna"))))

    run = run_scenario(model_from(JAM), faults=JAMMED, actions=[(1.0, kick)], until=3.0)
    assert answers == ["belt.kick confirmed by anna; belt.motor := false"]
    done = [e for e in run.events if isinstance(e, ev.MaintenanceDone)]
    assert [(e.transition, e.at) for e in done] == [("belt.kick", 1.0)]


def test_a_confirmation_is_refused_where_the_step_cannot_be_done() -> None:
    answers: list[str] = []

    def confirm(engine: Engine) -> None:
        for name in ("belt.clear_jam", "belt.start", "belt.nothing"):
            answers.append(str(engine.command(Command(Action.CONFIRM, name))))

    run_scenario(model_from(JAM), faults=JAMMED, actions=[(0.05, confirm)], until=1.0)
    assert answers == [
        "refused: belt.clear_jam cannot be done now: its guard is false: belt.jammed && "
        "!belt.motor",
        "refused: belt.start is not a maintenance transition (the model's: belt.clear_jam, "
        "belt.kick)",
        "refused: belt.nothing is not a maintenance transition (the model's: belt.clear_jam, "
        "belt.kick)",
    ]


def test_why_not_names_the_suggestion() -> None:
    found = []
    run_scenario(
        model_from(JAM),
        faults=JAMMED,
        actions=[(7.0, lambda e: found.append(e.why_not("move")))],
        until=8.0,
    )
    (answer,) = found
    assert answer.status == "error"
    (suggested,) = [r for r in answer.reasons if r.kind == "suggested"]
    assert "belt.clear_jam (clear the jam by hand)" in suggested.text


DOOR = """
model: door
resources:
  belt:
    measured: {s2: bool = false, door_open: bool = false}
    goal: {motor: bool = false}
    controlled:
      start: "!motor && !door_open / motor := true"
      stop: "motor / motor := false"
    effects:
      arrive: {do: "motor && !s2 / s2 := true", timeout: 3s}
    maintenance:
      close_door: {do: "door_open && !motor / door_open := false", doc: "close the guard door"}
    specs:
      guarded: "!motor || !door_open"
decisions:
  product: "{s1, s2} = s1"
operations:
  move: {pre: "product == s1", goal: "belt.s2", effects: "product := s2"}
intentions:
  deliver: {goal: "product == s2", start: true}
"""


def test_a_specification_violated_by_the_world_and_the_way_back() -> None:
    """The guard door opens with the belt running (the world violates `guarded`): the way
    back relaxes only that specification, its controlled step `stop` runs at once; then
    `move` is in error until the door is closed by hand, which the engine suggests and
    the operator confirms."""
    faults = "faults:\n  - {at: 100ms, set: {belt.door_open: true}}\n"
    script = "commands:\n  - {at: 5s, confirm: belt.close_door, by: anna}\n"
    run = run_scenario(model_from(DOOR), faults=faults, commands=script, until=30.0)
    recovery = [e for e in run.events if isinstance(e, ev.PlanFound) and e.role == "recovery"]
    assert [(e.at, e.steps) for e in recovery] == [
        (0.1, ("belt.stop",)),  # the way back to every specification holding
        (2.1, ("belt.close_door", "belt.start", "belt.arrive", "op.move")),  # move's
    ]
    stops = [
        e.at
        for e in run.events
        if isinstance(e, ev.TransitionTaken) and e.transition == "belt.stop"
    ]
    assert stops == [0.1]
    assert [t for t, _ in run.violations] == [0.1]  # the world's, and only until the stop
    (suggestion,) = suggestions(run)
    assert (suggestion.operation, suggestion.steps) == ("move", ("belt.close_door",))
    assert run.intention_states("deliver")[-3:] == ["error", "executing", "done"]


def test_the_assembly_cell_gets_its_gripper_back_from_an_operator_and_finishes() -> None:
    """The done-when of the operator-features issue, on the assembly cell: the gripper is
    knocked off its stand; the operator asks why `lift_frame` does not go on, is told the
    maintenance that would bring it back, confirms it step by step, and the engine
    assembles the engine. Without the confirmations the run ends stuck in error."""
    faults = Path("docs/examples/gripper_knocked_off.yaml").read_text()
    script = Path("docs/examples/gripper_recovery.yaml").read_text()
    model = model_from("examples/assembly_cell.yaml")
    run = run_scenario(model, faults=faults, commands=script, until=120.0)
    explained = [e for e in run.events if isinstance(e, ev.Explained) and e.at == 2.5]
    (question,) = explained
    kinds = [r["kind"] for r in question.answer["reasons"]]
    assert question.status == "error" and "suggested" in kinds
    first = suggestions(run)[0]
    assert first.operation == "lift_frame" and "robot.hang_up_gripper" in first.steps
    confirmed = [e.target for e in run.events if isinstance(e, ev.CommandAnswered) and e.accepted]
    assert confirmed == ["camera.recalibrate", "robot.hang_up_gripper", "operator.step_back"]
    assert run.summary.end_reason == "every intention finished"
    assert run.intention_states("assemble")[-1] == "done" and not run.violations

    alone = run_scenario(model, faults=faults, until=120.0)
    # the suggested plan stops the camera with its own `done` (no recalibration needed)
    assert alone.summary.end_reason.startswith(
        "what remains is stuck: waiting for an operator to confirm robot.hang_up_gripper"
    )
