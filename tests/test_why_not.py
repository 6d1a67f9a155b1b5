"""Why not? (issue 10, item 4): for each reason that can block a transition, an operation
or an intention, a run in virtual time that stops at that moment and asks the engine."""

from __future__ import annotations

from collections.abc import Callable

import pytest
from scenarios import Scenario, model_from, run_scenario

from seqplan.adhoc import with_goal_intention
from seqplan.runtime import events as ev
from seqplan.runtime.commands import Action, Command
from seqplan.runtime.engine import Engine
from seqplan.runtime.why_not import UnknownSubject, WhyNot

CONVEYOR = "examples/conveyor.yaml"


def ask_at(
    model_text_or_path: str,
    goal: str,
    at: float,
    subject: str,
    *,
    faults: str = "",
    before: Callable[[Engine], None] | None = None,
) -> tuple[WhyNot, Scenario]:
    """Run the model toward `goal` and ask about `subject` at `at` seconds."""
    model, name = with_goal_intention(model_from(model_text_or_path), goal)
    answers: list[WhyNot] = []

    def ask(engine: Engine) -> None:
        answers.append(engine.why_not(subject))

    actions = [(at, ask)] if before is None else [(at - 0.01, before), (at, ask)]
    run = run_scenario(model, intents=[name], faults=faults, actions=actions, until=60.0)
    return answers[0], run


def kinds(answer: WhyNot) -> list[str]:
    return [r.kind for r in answer.reasons]


def test_a_controlled_step_whose_guard_is_false_names_the_false_conjunct() -> None:
    answer, _ = ask_at(CONVEYOR, "product == s2", 0.2, "conveyor.start")
    assert answer.subject == "transition conveyor.start"
    assert answer.status == "cannot happen now"
    assert answer.reasons[0].kind == "guard"
    assert answer.reasons[0].text == "its guard is false: !conveyor.motor"
    assert answer.reasons[0].detail == {"false": ["!conveyor.motor"]}
    assert answer.reasons[1].text == "its steps of the current plan have happened"


SAFE = """
model: safe
resources:
  m:
    measured: {a: bool = false}
    goal: {b: bool = false, c: bool = false}
    controlled: {on: "!m.b / m.b := true", arm: "!m.c / m.c := true"}
    automatic: {spread: "m.c && !m.b / m.b := true"}
    effects:
      e: {do: "m.b && !m.a / m.a := true", timeout: 2s}
    specs: {safe: "m.a || !m.b"}
"""


def test_an_extracted_guard_names_the_specification_and_how_the_world_would_get_there() -> None:
    """`on` would violate `safe` at once; `arm` would let the automatic `spread` do it."""
    model, _ = with_goal_intention(model_from(SAFE), "m.a")
    found: dict[str, WhyNot] = {}

    def ask(engine: Engine) -> None:
        found["on"] = engine.why_not("m.on")
        found["arm"] = engine.why_not("m.arm")

    run_scenario(model, intents=[], actions=[(0.0, ask)], until=1.0)
    on, arm = found["on"], found["arm"]
    (reason,) = [r for r in on.reasons if r.kind == "extracted_guard"]
    assert reason.detail["violates"] == ["m.safe"]
    assert "(the step would violate m.safe)" in reason.text
    (reason,) = [r for r in arm.reasons if r.kind == "extracted_guard"]
    assert reason.detail["then"] == ["m.spread"] and reason.detail["violates"] == ["m.safe"]
    assert "after it, m.spread could happen and violate m.safe" in reason.text


def test_an_unavailable_resource_and_a_paused_cell() -> None:
    frozen, _ = ask_at(
        CONVEYOR,
        "product == s2",
        6.5,
        "conveyor.stop",
        faults="faults:\n  - {at: 0.2s, freeze: conveyor}\n",
    )
    assert "conveyor is unavailable" in [r.text for r in frozen.reasons]

    def pause(engine: Engine) -> None:
        assert engine.command(Command(Action.PAUSE, "cell", by="lead", why="inspection")).accepted

    model, name = with_goal_intention(model_from(CONVEYOR), "product == s2")
    answers: list[WhyNot] = []
    run_scenario(
        model,
        intents=[name],
        actions=[(0.0, pause), (0.5, lambda e: answers.append(e.why_not("conveyor.start")))],
        until=2.0,
    )
    (answer,) = answers
    assert [r.text for r in answer.reasons if r.kind == "paused"] == [
        "the cell is paused (by lead: inspection)"
    ]
    assert "guard" not in kinds(answer)  # the motor is off: only the pause holds it back


def test_a_plan_step_waiting_for_another_and_an_effect_the_plan_does_not_wait_for() -> None:
    """At 0.2 s the motor is on and the product has not departed: `arrive` is not awaited
    (its step waits for `depart`) and its guard is false; `stop` is in no plan."""
    answer, _ = ask_at(CONVEYOR, "product == s2", 0.2, "conveyor.arrive")
    assert kinds(answer) == ["guard", "not_awaited"]
    assert answer.reasons[0].text == "its guard is false: conveyor.between"
    stop, _ = ask_at(CONVEYOR, "product == s2", 0.2, "conveyor.stop")
    assert kinds(stop) == ["not_in_plan"]
    depart, _ = ask_at(CONVEYOR, "product == s2", 0.2, "conveyor.depart")
    assert depart.status == "awaited" and kinds(depart) == ["awaited"]


def test_a_controlled_step_waiting_for_an_effect_in_the_plan() -> None:
    """`release` is the plan's third step; it reads what the `grip` effect writes."""
    text = """
model: clamp
resources:
  c:
    goal: {close: bool = false, open: bool = false}
    measured: {gripped: bool = false}
    controlled:
      clamp: "!close / close := true"
      release: "close && gripped && !open / open := true"
    effects:
      grip: {do: "close && !gripped / gripped := true", timeout: 5s}
"""
    answer, _ = ask_at(text, "c.open && c.gripped", 0.2, "c.release")
    assert kinds(answer) == ["guard", "plan_dependency"]
    (dependency,) = [r for r in answer.reasons if r.kind == "plan_dependency"]
    assert dependency.detail["waits_for"] == ["c.grip"]
    assert dependency.text == "step 2 of the plan waits for c.grip"


LIFTED = "faults:\n  - {when: conveyor.between, drop: conveyor.arrive}\n"


def test_a_failed_effect_and_an_operation_in_error_say_what_is_missing() -> None:
    effect, _ = ask_at(CONVEYOR, "product == s2", 11.0, "conveyor.arrive", faults=LIFTED)
    assert effect.reasons[0].kind == "failed"
    assert "`clear: conveyor.arrive`" in effect.reasons[0].text
    move, run = ask_at(CONVEYOR, "product == s2", 11.0, "move", faults=LIFTED)
    assert move.status == "error"
    assert kinds(move) == ["error", "goal"]
    assert move.reasons[0].text.startswith("no plan completes it: no plan: ")
    assert move.reasons[1].text == "its goal does not hold yet: conveyor.s2"
    explained = [e for e in run.of(ev.Explained) if isinstance(e, ev.Explained)]
    assert [(e.subject, e.status) for e in explained][:1] == [("operation move", "error")]
    assert explained[0].answer["reasons"][1]["false"] == ["conveyor.s2"]


def test_a_held_operation_and_an_intention_with_its_operations() -> None:
    def hold(engine: Engine) -> None:
        assert engine.command(Command(Action.HOLD, "move", by="anna", why="jam")).accepted

    model, name = with_goal_intention(model_from(CONVEYOR), "product == s2")
    answers: list[WhyNot] = []
    run_scenario(
        model,
        intents=[name],
        actions=[(0.2, hold), (0.5, lambda e: answers.append(e.why_not(f"{name}#1")))],
        until=3.0,
    )
    (intention,) = answers
    assert intention.subject == f"intention {name}#1" and intention.status == "executing"
    assert kinds(intention) == ["goal"]
    (move,) = intention.parts
    assert move.status == "blocked" and kinds(move) == ["held", "goal"]
    assert move.reasons[0].text == "it is held by anna: jam"
    lines = intention.lines()
    assert lines[0] == f"intention {name}#1: executing"
    assert "  operation move: blocked" in lines


def test_an_operation_waiting_for_its_turn_names_the_operation_specification() -> None:
    """In the assembly cell `lift_frame` comes after `locate_nutrunner`
    (`look_before_lifting`); at 0.6 s the nutrunner is not located yet."""
    model = model_from("examples/assembly_cell.yaml")
    answers: list[WhyNot] = []
    run_scenario(
        model, actions=[(0.6, lambda e: answers.append(e.why_not("lift_frame")))], until=2.0
    )
    (answer,) = answers
    assert answer.status == "idle"
    waits = [r for r in answer.reasons if r.kind == "operation_plan"]
    assert waits and "complete locate_nutrunner" in waits[0].detail["waits_for"]
    specs = [r.detail["specification"] for r in answer.reasons if r.kind == "operation_spec"]
    assert specs == ["look_before_lifting"]


def test_a_second_instance_waits_for_the_first_and_unknown_names_are_refused() -> None:
    model = model_from(
        """
model: twice
resources:
  m:
    goal: {on: bool = false}
    measured: {s: bool = false}
    controlled: {go: "!on / on := true"}
    effects:
      see: {do: "on && !s / s := true", timeout: 5s}
decisions:
  done: bool = false
operations:
  work: {pre: "!done", goal: "m.s", effects: "done := true"}
intentions:
  finish: {goal: "done"}
"""
    )
    answers: list[WhyNot] = []

    def start_two(engine: Engine) -> None:
        engine.start_intention("finish")
        engine.start_intention("finish")
        answers.append(engine.why_not("finish#2"))
        with pytest.raises(UnknownSubject, match="no transition, operation or intention 'nope'"):
            engine.why_not("nope")

    run_scenario(model, actions=[(0.1, start_two)], until=5.0)
    (second,) = answers
    assert second.status == "waiting"
    assert second.reasons[0].text == "finish#1 is not finished (one instance runs at a time)"


def test_an_awaited_effect_says_how_long_and_a_script_can_ask() -> None:
    model, name = with_goal_intention(model_from(CONVEYOR), "product == s2")
    script = "commands:\n  - {at: 5s, explain: conveyor.arrive}\n  - {at: 5s, explain: move}\n"
    run = run_scenario(model, intents=[name], faults=LIFTED, commands=script, until=6.0)
    arrive, move = [e for e in run.of(ev.Explained) if isinstance(e, ev.Explained)]
    assert (arrive.at, arrive.subject, arrive.status) == (
        5.0,
        "transition conveyor.arrive",
        "awaited",
    )
    (reason,) = arrive.answer["reasons"]
    assert reason["kind"] == "awaited" and reason["waited"] == pytest.approx(4.5)
    assert reason["timeout"] == 10.0
    assert (move.subject, move.status) == ("operation move", "executing")


def test_a_script_that_asks_about_an_unknown_name_is_located() -> None:
    from seqplan.errors import ModelErrors
    from seqplan.runtime.command_script import load_commands_text

    model, _ = with_goal_intention(model_from(CONVEYOR), "product == s2")
    with pytest.raises(ModelErrors) as raised:
        load_commands_text("commands:\n  - {at: 1s, explain: belt}\n", model, "c.yaml")
    (error,) = list(raised.value)
    assert "`explain:` names a transition, operation or intention of the model, not 'belt'" in (
        error.message
    )
    assert error.location is not None and (error.location.line, error.location.column) == (2, 23)
