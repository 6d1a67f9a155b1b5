"""Operator commands on a running engine (issue 10, item 2), in virtual time: hold and
release, pause and resume, corrections, clearing a failed effect, intentions started and
cancelled by a script; each answered, each refusal changing nothing, every script mistake
located before the run."""

from __future__ import annotations

import pytest
from scenarios import Scenario, model_from, run_scenario

from seqplan.adhoc import with_goal_intention
from seqplan.errors import ModelErrors
from seqplan.runtime import events as ev
from seqplan.runtime.command_script import load_commands_text
from seqplan.runtime.commands import Action, Command
from seqplan.runtime.engine import Engine

CONVEYOR = "examples/conveyor.yaml"


def conveyor(commands: str = "", **kwargs: object) -> tuple[Scenario, str]:
    model, name = with_goal_intention(model_from(CONVEYOR), "product == s2")
    run = run_scenario(model, intents=[name], commands=commands, **kwargs)  # type: ignore[arg-type]
    return run, name


def answers(run: Scenario) -> list[ev.CommandAnswered]:
    return [e for e in run.events if isinstance(e, ev.CommandAnswered)]


def times_of(run: Scenario, kind: type[ev.Event]) -> list[float]:
    return [e.at for e in run.of(kind)]


def test_a_held_operation_brings_its_resources_to_rest_and_goes_on_when_released() -> None:
    """`move` is held with the belt running (0.2 s): it is blocked, not in error, the
    belt stops before the product departs, and nothing moves until it is released (3 s)."""
    run, name = conveyor(
        """
commands:
  - {at: 200ms, hold: move, by: anna, why: the product is misplaced}
  - {at: 3s, release: move, by: anna}
"""
    )
    hold, release = answers(run)
    assert (hold.command, hold.target, hold.by, hold.accepted) == ("hold", "move", "anna", True)
    assert hold.changed == ("move held: blocked, no longer planned for",)
    assert (release.command, release.accepted, release.at) == ("release", True, 3.0)
    blocked = [e for e in run.of(ev.OperationBlocked) if isinstance(e, ev.OperationBlocked)]
    assert [(e.at, e.reason) for e in blocked] == [
        (0.2, "held by anna: the product is misplaced"),
        (3.0, ""),
    ]
    assert ("executing", "error") not in run.operation_changes("move")
    quiet = [e for e in run.of(ev.PlanFound) if isinstance(e, ev.PlanFound) and 0.2 <= e.at < 3]
    assert [p.steps for p in quiet] == [("conveyor.stop",)]
    observed = times_of(run, ev.EffectObserved)
    assert observed and min(observed) > 3.0  # nothing departed while held
    assert run.intention_states(name) == ["waiting", "executing", "done"]
    assert run.final["product"] == "s2" and not run.violations


def test_a_paused_cell_takes_no_controlled_step_but_plans_and_goes_on_when_resumed() -> None:
    def pause(engine: Engine) -> None:
        answer = engine.command(Command(Action.PAUSE, "cell", by="shift lead"))
        assert answer.accepted, answer
        again = engine.command(Command(Action.PAUSE, "cell"))
        assert not again.accepted and "already paused (by shift lead)" in again.refusal

    def resume(engine: Engine) -> None:
        assert engine.command(Command(Action.RESUME, "cell")).accepted

    run, name = conveyor(actions=[(0.0, pause), (2.0, resume)])
    taken = [
        e.at
        for e in run.of(ev.TransitionTaken)
        if isinstance(e, ev.TransitionTaken) and e.transition_kind == "controlled"
    ]
    assert taken and min(taken) >= 2.0
    assert min(times_of(run, ev.PlanFound)) < 2.0  # planning went on while paused
    assert run.intention_states(name) == ["waiting", "executing", "done"]
    assert run.summary.ok and not run.violations


def test_a_correction_of_a_decision_variable_replans_the_operations() -> None:
    """The operator has put the product at s2 by hand (0.2 s, the belt running): the
    controller's `product` is corrected, the intention is done, `move` is no longer needed."""
    run, _ = conveyor(
        """
commands:
  - {at: 200ms, correct: {product: s2}, why: carried there by hand}
"""
    )
    (answer,) = answers(run)
    assert answer.accepted and answer.changed == ("product := s2",)
    assert answer.why == "carried there by hand" and answer.by == "operator"
    done = [
        e.at
        for e in run.of(ev.IntentionChanged)
        if isinstance(e, ev.IntentionChanged) and e.after == "done"
    ]
    assert done == [0.2]
    assert run.operation_changes("move")[-1] == ("executing", "idle")
    assert run.summary.completed_operations.get("move", 0) == 0


LIFTED = """
faults:
  - {when: "conveyor.between", drop: conveyor.arrive, for: 11s}
"""


def test_a_cleared_effect_is_planned_with_again_at_once() -> None:
    """`arrive` is dropped for 11 s (until 11.5 s): it fails at its 10 s timeout (10.5 s),
    and a failed effect is not planned with while its guard holds (SEMANTICS §8). Cleared at
    11 s, it is in the next plan at once; without the clear, no plan has it before the world
    does it by itself."""

    def plans_with_arrive(run: Scenario) -> list[float]:
        return [
            e.at
            for e in run.of(ev.PlanFound)
            if isinstance(e, ev.PlanFound) and "conveyor.arrive" in e.steps and e.at > 1.0
        ]

    clear = "commands:\n  - {at: 11s, clear: conveyor.arrive, by: anna}\n"
    cleared, name = conveyor(clear, faults=LIFTED, until=60.0)
    (answer,) = answers(cleared)
    assert answer.accepted and answer.changed == ("conveyor.arrive cleared: planned with again",)
    assert min(times_of(cleared, ev.EffectFailed)) == pytest.approx(10.5, abs=0.1)
    assert times_of(cleared, ev.EffectCleared) == [11.0]
    assert plans_with_arrive(cleared)[0] == 11.0
    states = ["waiting", "executing", "error", "executing", "done"]
    assert cleared.intention_states(name) == states  # back from error once cleared
    assert cleared.final["product"] == "s2" and not cleared.violations

    uncleared, name = conveyor("", faults=LIFTED, until=60.0)
    assert not [t for t in plans_with_arrive(uncleared) if t < 11.5]
    assert "error" in uncleared.intention_states(name)


def test_refused_commands_change_nothing_and_say_why() -> None:
    def refuse(engine: Engine) -> None:
        before = (dict(engine.runner.state), dict(engine.held), engine.paused)
        refusals = [
            engine.command(Command(Action.RELEASE, "move")),
            engine.command(Command(Action.HOLD, "lift")),
            engine.command(Command(Action.RESUME, "cell")),
            engine.command(Command(Action.CLEAR, "conveyor.arrive")),
            engine.command(Command(Action.CORRECT, values={"conveyor.s1": False})),
            engine.command(Command(Action.CORRECT, values={"product": "s3"})),
            engine.command(Command(Action.CANCEL, "nothing")),
        ]
        assert [a.accepted for a in refusals] == [False] * len(refusals)
        assert refusals[0].refusal == "move is not held (held: none)"
        assert refusals[1].refusal.startswith("no operation 'lift' (the model has: move")
        assert refusals[2].refusal == "the cell is not paused"
        assert refusals[3].refusal == "conveyor.arrive has not failed (failed effects: none)"
        assert "conveyor.s1 is a measured variable" in refusals[4].refusal
        assert "'s3' is not a value of product" in refusals[5].refusal
        assert refusals[6].refusal == "no unfinished intention nothing to cancel"
        assert (dict(engine.runner.state), dict(engine.held), engine.paused) == before

    run, name = conveyor(actions=[(0.2, refuse)])
    assert [a.accepted for a in answers(run)] == [False] * 7
    assert run.intention_states(name) == ["waiting", "executing", "done"]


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
decisions:
  pa: "{s1, s2} = s1"
operations:
  move_a: {pre: "pa == s1", goal: "a.s2", effects: "pa := s2"}
intentions:
  deliver_a: {goal: "pa == s2"}
"""


def test_a_script_starts_cancels_and_restarts_intentions() -> None:
    model = model_from(TWO_BELTS)
    script = """
commands:
  - {at: 100ms, start: deliver_a}
  - {when: "a.between", cancel: deliver_a, why: wrong product}
  - {at: 5s, restart: deliver_a}
"""
    run = run_scenario(model, commands=script, until=60.0)
    start, cancel, restart = answers(run)
    assert start.changed == ("deliver_a#1 started (executing)",)
    assert cancel.changed == ("deliver_a#1 cancelled",) and 0.5 <= cancel.at < 1.0
    assert restart.changed == ("deliver_a#2 started (executing)",) and restart.at == 5.0
    states = [
        (e.instance, e.after)
        for e in run.of(ev.IntentionChanged)
        if isinstance(e, ev.IntentionChanged)
    ]
    assert (1, "cancelled") in states and states[-1] == (2, "done")
    assert run.final["pa"] == "s2" and not run.violations


@pytest.mark.parametrize(
    ("line", "message", "points_at"),
    [
        ("{at: 1s, hold: lift}", "unknown operation 'lift' (the model's: move)", "lift"),
        ("{at: 1s, pause: belt}", "`pause:` takes `cell` (the whole cell)", "belt"),
        (
            "{at: 1s, correct: {conveyor.s1: false}}",
            "conveyor.s1 is a measured variable: corrections are for estimated and decision "
            "variables",
            "conveyor.s1",
        ),
        ("{at: 1s, clear: conveyor.go}", "unknown effect 'conveyor.go'", "conveyor.go"),
        ("{at: 1s, hold: move, release: move}", "a command needs exactly one of", "{"),
        ("{hold: move}", "a command needs exactly one of at (a time) or when", "{"),
        ('{when: "conveyor.s3", hold: move}', "unknown variable 'conveyor.s3'", "conveyor.s3"),
        ("{at: 1s, hold: move, who: anna}", "unknown key 'who'", "who"),
    ],
)
def test_script_mistakes_are_located_before_the_run(
    line: str, message: str, points_at: str
) -> None:
    model, _ = with_goal_intention(model_from(CONVEYOR), "product == s2")
    text = f"  - {line}"
    with pytest.raises(ModelErrors) as raised:
        load_commands_text(f"commands:\n{text}\n", model, "cmds.yaml")
    (error,) = list(raised.value)
    assert message in error.message
    assert error.location is not None
    assert (error.location.file, error.location.line) == ("cmds.yaml", 2)
    assert error.location.column == text.index(points_at) + 1
