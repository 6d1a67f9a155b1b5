"""Changing a running system (issue 10, item 3, SEMANTICS §11), through the engine's API in
virtual time: a specification added while running that the next plan obeys, resources
added with nothing in the state lost, and changes refused with located reasons while the
old model runs on."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from scenarios import Scenario, model_from, run_scenario

from seqplan import load_model_text
from seqplan.backends.guards import guarded
from seqplan.errors import ModelErrors
from seqplan.runtime import events as ev
from seqplan.runtime.engine import Engine

LAMP = """
model: lamp
resources:
  belt:
    measured: {s1: bool = true, s2: bool = false}
    goal: {motor: bool = false}
    estimated: {between: bool = false}
    controlled: {start: "!motor / motor := true", stop: "motor / motor := false"}
    effects:
      depart: "motor && s1 && !between / s1 := false, between := true"
      arrive: "motor && between / between := false, s2 := true"
  lamp:
    goal: {on: bool = false}
    controlled: {switch_on: "!on / on := true", switch_off: "on / on := false"}
decisions:
  product: "{s1, s2} = s1"
operations:
  move: {pre: "product == s1", goal: "belt.s2", effects: "product := s2"}
intentions:
  deliver: {goal: "product == s2"}
"""
SEQPLAN = Path(sys.executable).parent / "seqplan"

LIT = LAMP.replace(
    '      arrive: "motor && between / between := false, s2 := true"\n',
    '      arrive: "motor && between / between := false, s2 := true"\n'
    '    specs: {lit: "!motor || lamp.on"}\n',
)
"""The same cell with a specification: the belt runs only with the lamp on."""


def model_events(run: Scenario) -> list[ev.ModelChanged]:
    return [e for e in run.events if isinstance(e, ev.ModelChanged)]


def test_a_specification_added_while_running_is_obeyed_by_the_next_plan() -> None:
    def change(engine: Engine) -> None:
        engine.change_model(guarded(load_model_text(LIT, "<changed>")), by="anna")

    def start(engine: Engine) -> None:
        engine.start_intention("deliver")

    run = run_scenario(model_from(LAMP), actions=[(0.5, change), (1.0, start)], until=30.0)
    (event,) = model_events(run)
    assert event.accepted and event.by == "anna" and event.added == ("specification belt.lit",)
    plans = [e.steps for e in run.events if isinstance(e, ev.PlanFound) and e.role == "transitions"]
    assert plans[0][:2] == ("lamp.switch_on", "belt.start")
    assert run.intention_states("deliver")[-1] == "done"
    lit = [not state["belt.motor"] or state["lamp.on"] for state in run.states]
    assert all(lit), "the new specification was violated"


def test_a_change_the_running_state_violates_is_refused_and_the_old_model_runs_on() -> None:
    errors: list[ModelErrors] = []

    def change(engine: Engine) -> None:
        with pytest.raises(ModelErrors) as raised:
            engine.change_model(guarded(load_model_text(LIT, "<changed>")))
        errors.append(raised.value)
        assert "belt.lit" not in {s.name for s in engine.model.all_specs}

    def start(engine: Engine) -> None:
        engine.start_intention("deliver")

    run = run_scenario(model_from(LAMP), actions=[(0.0, start), (0.2, change)], until=30.0)
    (refused,) = errors
    (error,) = list(refused)
    assert error.message == "the running state violates the specification belt.lit"
    assert error.location is not None and error.location.file == "<changed>"
    assert error.location.line is not None  # at the specification in the new file
    (event,) = model_events(run)
    assert not event.accepted and "violates the specification belt.lit" in event.refusal
    assert run.intention_states("deliver")[-1] == "done"


def test_a_resource_added_while_running_keeps_memory_intentions_and_operations() -> None:
    """At 0.7 s the product is between the sensors (estimated memory), `move` executes; a
    lamp resource is added: the memory, the intention and the operation go on as they were
    and the product arrives."""
    without_lamp = LAMP.replace(
        "  lamp:\n    goal: {on: bool = false}\n"
        '    controlled: {switch_on: "!on / on := true", switch_off: "on / on := false"}\n',
        "",
    )
    seen: dict[str, object] = {}

    def change(engine: Engine) -> None:
        seen["before"] = (dict(engine.operation_states), [r.state for r in engine.intentions])
        engine.change_model(guarded(load_model_text(LAMP, "<changed>")))
        seen["after"] = (dict(engine.operation_states), [r.state for r in engine.intentions])
        seen["between"] = engine.runner.state["belt.between"]
        seen["lamp"] = engine.runner.state["lamp.on"]

    run = run_scenario(
        model_from(without_lamp),
        intents=["deliver"],
        actions=[(0.7, change)],
        until=30.0,
    )
    assert seen["before"] == seen["after"] == ({"move": "executing"}, ["executing"])
    assert seen["between"] is True and seen["lamp"] is False
    (event,) = model_events(run)
    assert event.added == (
        "resource lamp",
        "variable lamp.on",
        "transition lamp.switch_off",
        "transition lamp.switch_on",
    )
    assert run.intention_states("deliver")[-1] == "done" and run.final["product"] == "s2"


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (
            lambda text: text.replace("deliver: {goal:", "other: {goal:"),
            "the intention deliver has an unfinished instance: cancel it before removing it",
        ),
        (
            lambda text: text.replace("move: {pre", "carry: {pre"),
            "the operation move is executing: it cannot be removed",
        ),
        (
            lambda text: text.replace(
                "    measured: {s1: bool = true, s2: bool = false}\n"
                "    goal: {motor: bool = false}\n"
                "    estimated: {between: bool = false}\n",
                "    measured: {s1: bool = true, s2: bool = false, between: bool = false}\n"
                "    goal: {motor: bool = false}\n",
            ),
            "belt.between is estimated now and would be measured: remove it and add it under a "
            "new name",
        ),
    ],
)
def test_changes_that_would_drop_what_runs_are_refused(edit: object, message: str) -> None:
    errors: list[str] = []

    def change(engine: Engine) -> None:
        text = edit(LAMP)  # type: ignore[operator]
        with pytest.raises(ModelErrors) as raised:
            engine.change_model(guarded(load_model_text(text, "<changed>")))
        errors.extend(e.message for e in raised.value)

    run = run_scenario(model_from(LAMP), intents=["deliver"], actions=[(0.2, change)], until=30.0)
    assert errors == [message]
    assert run.intention_states("deliver")[-1] == "done"


def test_a_value_the_new_domain_lacks_is_refused() -> None:
    counting = LAMP.replace(
        "estimated: {between: bool = false}",
        'estimated: {between: bool = false, count: "0..5 = 3"}',
    )
    narrower = counting.replace('count: "0..5 = 3"', 'count: "0..2 = 0"')
    errors: list[str] = []

    def change(engine: Engine) -> None:
        with pytest.raises(ModelErrors) as raised:
            engine.change_model(guarded(load_model_text(narrower, "<changed>")))
        errors.extend(e.message for e in raised.value)

    run_scenario(model_from(counting), actions=[(0.1, change)], until=1.0)
    assert errors == ["belt.count is 3 now, which its new domain (0..2) does not have"]


def test_run_watch_takes_a_saved_change_and_reports_a_broken_one(tmp_path: Path) -> None:
    """A real `seqplan run --watch` (real time, sped up): the model file is saved with a
    mistake (reported, located; the old model runs on), then with a new specification,
    which the plan made afterwards obeys."""
    model = tmp_path / "lamp.yaml"
    model.write_text(LAMP)
    commands = tmp_path / "shift.yaml"
    commands.write_text(
        "commands:\n  - {at: 500ms, explain: move}\n  - {at: 10s, start: deliver}\n"
    )
    args = [str(SEQPLAN), "run", str(model), "--watch", "--speed", "2", "--no-journal"]
    with subprocess.Popen(
        [*args, "--commands", str(commands)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    ) as process:
        assert process.stdout is not None and process.stderr is not None
        lines = []
        for line in process.stdout:
            lines.append(line)
            if "why not operation move" in line:
                model.write_text(LIT.replace("lamp.on", "lamp.of"))  # a mistake first
                break
        error = process.stderr.readline() + process.stderr.readline()
        model.write_text(LIT)
        out, rest = process.communicate(timeout=60)
    assert process.returncode == 0, rest
    assert "the changed model does not load; the old one runs on:" in error
    assert f"{model}:" in error and "lamp.of" in error
    text = "".join(lines) + out
    assert "model changed by " in text and "added specification belt.lit" in text
    plan = next(line for line in text.splitlines() if "plan (transitions, fast) for move" in line)
    assert plan.index("lamp.switch_on") < plan.index("belt.start")
    assert "every intention finished" in text
