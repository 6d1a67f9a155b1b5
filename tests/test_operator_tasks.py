"""Operator tasks (issue 10, item 5, SEMANTICS §7): goal values for a person become work
instructions (who, what, and the work the plan expects, in order), and the person's work
is seen by sensors or acknowledged (`ack`), which supplies the measured update."""

from __future__ import annotations

from scenarios import model_from, run_scenario

from seqplan.runtime import events as ev
from seqplan.runtime.commands import Action, Command
from seqplan.runtime.engine import Engine

DESK = """
model: desk
resources:
  person:
    operator: true
    doc: "the fitter at the desk"
    goal: {task: "{none, fit} = none"}
    measured: {fitted: bool = false}
    controlled:
      ask_fit: {do: "task == none && !fitted / task := fit", doc: "fit the bracket"}
      thank: "task != none && fitted / task := none"
    effects:
      fit:
        do: "task == fit && !fitted / fitted := true"
        timeout: 1min
        doc: "acknowledged on the watch"
decisions:
  done: bool = false
operations:
  work: {pre: "!done", goal: "person.fitted", effects: "done := true"}
intentions:
  finish: {goal: "done", start: true}
"""
UNSEEN = "faults:\n  - {at: 0s, drop: person.fit}\n"
"""No sensor sees the fitting: only the person's acknowledgement tells the controller."""


def instructions(events: list[ev.Event]) -> list[ev.WorkInstruction]:
    return [e for e in events if isinstance(e, ev.WorkInstruction)]


def test_goal_values_for_a_person_are_work_instructions_with_the_work_expected() -> None:
    run = run_scenario(model_from(DESK), until=10.0)
    (first,) = instructions(run.events)
    assert (first.resource, first.who, first.instruction) == (
        "person",
        "the fitter at the desk",
        "fit the bracket",
    )
    assert first.values == {"person.task": "fit"}
    assert first.expected == ("person.fit",) and first.texts == ("acknowledged on the watch",)
    assert first.where == {"person.fitted": True}
    assert run.intention_states("finish")[-1] == "done"  # the plant's person did it (seen)


def test_an_acknowledgement_supplies_what_no_sensor_saw() -> None:
    script = "commands:\n  - {at: 5s, ack: person.fit, by: anna}\n"
    run = run_scenario(model_from(DESK), faults=UNSEEN, commands=script, until=30.0)
    (answer,) = [e for e in run.events if isinstance(e, ev.CommandAnswered)]
    assert answer.accepted and answer.changed == (
        "person.fit acknowledged by anna: person.fitted = true",
    )
    observed = [e for e in run.events if isinstance(e, ev.EffectObserved)]
    assert [(e.effect, e.at, e.step is not None) for e in observed] == [("person.fit", 5.0, True)]
    assert not [e for e in run.events if isinstance(e, ev.Unexpected) and e.variable]
    done = [e.at for e in run.events if isinstance(e, ev.IntentionChanged) and e.after == "done"]
    assert done == [5.0] and run.plant.state["person.fitted"] is True

    unacknowledged = run_scenario(model_from(DESK), faults=UNSEEN, until=30.0)
    assert "done" not in unacknowledged.intention_states("finish")
    assert unacknowledged.summary.end_reason == "reached 30 s"


def test_an_acknowledgement_that_cannot_be_true_is_refused() -> None:
    answers: list[str] = []

    def ack(engine: Engine) -> None:
        answers.append(str(engine.command(Command(Action.ACK, "person.fit"))))
        answers.append(str(engine.command(Command(Action.ACK, "person.ask_fit"))))

    run_scenario(model_from(DESK), faults=UNSEEN, actions=[(0.0, ack)], until=1.0)
    assert answers == [
        "refused: person.fit cannot have happened: its guard is false: person.task == fit",
        "refused: person.ask_fit is not a person's work (the effects of operator resources: "
        "person.fit)",
    ]


def test_the_assembly_cell_instructs_its_operator() -> None:
    run = run_scenario(model_from("examples/assembly_cell.yaml"))
    shown = [(e.instruction, e.expected) for e in instructions(run.events)]
    assert shown[0][0] == "task = lift"
    assert shown[0][1][:2] == ("operator.go_left", "operator.take_frame")
    # letting go is expected with the lift, or with the next instruction if the plan
    # thanks the operator first
    assert "operator.let_go" in shown[0][1] + shown[1][1]
    assert ("task = place_bolts", ("operator.place_bolts",)) in shown
    lift = instructions(run.events)[0]
    assert lift.where["operator.at"] == "left"  # where the plan has the person lift
    assert run.summary.end_reason == "every intention finished"
