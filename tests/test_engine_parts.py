"""The engine's parts on their own: the quiet goal, the event bus, effects out of order."""

from __future__ import annotations

import asyncio
import itertools
import threading
from dataclasses import replace

import pytest
from hypothesis import HealthCheck, given, settings
from model_strategies import GeneratedModel, models
from scenarios import PRESS, run_scenario

from seqplan import load_model, load_model_text
from seqplan.adhoc import with_goal_intention
from seqplan.backends.guards import guarded
from seqplan.backends.sat.operations import SatOperationPlanner
from seqplan.backends.sat.planner import SatPlanner
from seqplan.domains import Value
from seqplan.model import TransitionKind
from seqplan.planning import Plan, PlanningProblem, PlanResult, PlanStep, dependencies
from seqplan.protocols import CancelToken
from seqplan.runtime import events as ev
from seqplan.runtime.clock import virtual_event_loop
from seqplan.runtime.discrete_plant import DiscretePlant
from seqplan.runtime.engine import STORM, Engine
from seqplan.runtime.quiet import quiet_goal
from seqplan.runtime.runner_state import initial_runner_state, start_plan
from seqplan.runtime.tick import tick
from seqplan.system import System, compile_expr
from seqplan.tui.run import build_engine


def _states(system: System, limit: int = 400) -> list[dict[str, Value]]:
    names = list(system.domains)
    values = [system.domains[n].values() for n in names]
    found: list[dict[str, Value]] = []
    for combo in itertools.islice(itertools.product(*values), limit):
        found.append(dict(zip(names, combo, strict=True)))
    return found


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(models())
def test_the_quiet_goal_holds_exactly_where_nothing_would_happen_by_itself(
    generated: GeneratedModel,
) -> None:
    """Against the one meaning of "enabled": quiet ⇔ no automatic transition and no effect
    with a timeout is enabled (System.enabled decides, domains and free choices included)."""
    system = System(generated.model)
    quiet = compile_expr(quiet_goal(system))
    watched = [
        t
        for t in system.transitions
        if t.kind is TransitionKind.AUTOMATIC
        or (t.kind is TransitionKind.EFFECT and t.transition.timeout is not None)
    ]
    for state in _states(system):
        expected = not any(system.enabled(t, state) for t in watched)
        assert bool(quiet(state)) == expected, state


def test_the_quiet_goal_of_the_conveyor_is_the_motor_off_or_nothing_to_move() -> None:
    system = System(load_model("examples/conveyor.yaml"))
    quiet = compile_expr(quiet_goal(system))
    base: dict[str, Value] = {"conveyor.s1": False, "conveyor.s2": False, "product": "s1"}
    assert quiet({**base, "conveyor.motor": False, "conveyor.between": True})
    assert not quiet({**base, "conveyor.motor": True, "conveyor.between": True})
    assert quiet({**base, "conveyor.motor": True, "conveyor.between": False})


async def test_a_lagging_subscriber_gets_merged_state_changes_and_a_drop_count() -> None:
    bus = ev.EventBus()
    sub = bus.subscribe(maxsize=3)
    bus.publish(ev.StateChanged(0.0, {"a": 1}))
    bus.publish(ev.StateChanged(0.1, {"b": 2}))
    for i in range(5):
        bus.publish(ev.EffectFailed(0.2 + i, effect=f"e{i}"))
    bus.close()
    got = [e async for e in sub]
    assert isinstance(got[0], ev.EventsDropped) and got[0].count == 3
    assert isinstance(got[1], ev.StateChanged) and dict(got[1].changes) == {"a": 1, "b": 2}
    assert [e.effect for e in got[2:] if isinstance(e, ev.EffectFailed)] == ["e0", "e1"]


def test_an_effect_that_happens_early_is_matched_to_its_pending_step_and_flagged() -> None:
    """SEMANTICS §9: the plan awaits `first`, then `second` (dependent through the
    specification); the world does `second` first. It is matched to its earliest pending
    step although that step is not ready, so the plan does not stall on it, and the tick
    reports it off plan for the caller to check the rest."""
    system = System(load_model_text(PRESS))
    state = system.model.initial_state()
    names = ["press.start", "press.first", "press.second", "op.press_it"]
    steps, current = [], dict(state)
    for name in names:
        current = next(system.successors(system.by_name[name], current))
        steps.append(PlanStep(name, current))
    plan = Plan(state, tuple(steps), dependencies(system, names))
    assert 1 in plan.depends_on[2]
    runner = start_plan(system, initial_runner_state(system), plan)
    first = tick(system, runner, {}, 0.0)
    assert [t.transition for t in first.taken] == ["press.start"] and not first.off_plan
    early = tick(system, first.runner, {"press.y": True}, 0.5)
    assert [(o.effect, o.step, o.in_order) for o in early.observed] == [("press.second", 2, False)]
    assert early.off_plan == ("press.second",)
    assert early.runner.progress is not None and early.runner.progress.done == {0, 2}
    late = tick(system, early.runner, {"press.x": True}, 1.0)
    assert [(o.effect, o.step, o.in_order) for o in late.observed] == [("press.first", 1, True)]
    assert late.runner.progress is not None and late.runner.progress.finished
    assert late.off_plan == ()


def test_a_background_task_that_fails_ends_the_run_with_its_error() -> None:
    """A bug (here: a listener that raises inside the planning task) must not leave the run
    waiting for plans that never come; the drivers are still told the controller goes."""
    model, name = with_goal_intention(load_model("examples/conveyor.yaml"), "product == s2")
    engine, plant = build_engine(guarded(model), (), None, seed=0, virtual=True)
    engine.start_intention(name)

    def listener(event: ev.Event) -> None:
        if isinstance(event, ev.PlanFound):
            raise RuntimeError("a listener failed")

    engine.bus.listen(listener)
    loop = virtual_event_loop()
    with asyncio.Runner(loop_factory=lambda: loop) as runner:
        with pytest.raises(RuntimeError, match="a listener failed"):
            runner.run(engine.run(until=60.0))
        assert loop.time() < 1.0
    assert plant.stopped_by_controller


AUTOMATIC_BETWEEN = """
model: automatic_between
resources:
  n:
    measured: {a: "0..4 = 4"}
    goal: {c: bool = true}
    controlled:
      t7: "m.b != 0 / m.b := ?"
  m:
    estimated: {b: "0..2 = 2"}
    controlled:
      t5: "n.c / n.c := false, m.b := m.b - 1"
    automatic:
      t1: "m.b == 1 && n.a != 0 / m.b := m.b + 1"
    effects:
      t4: {do: "n.a != 0 && !n.c / n.a := 0", timeout: 2s}
decisions:
  done: bool = false
operations:
  reach: {pre: "!done", goal: "n.a == 0 && m.b == 1 && !n.c", effects: "done := true"}
intentions:
  go: {goal: "done", start: true}
"""


def test_steps_that_an_automatic_transition_reads_across_keep_their_order() -> None:
    """Found by the engine's property test: the plan awaits the effect t4 (n.a := 0), then
    takes t7 (m.b := 1). They share no variable, but the automatic t1 reads both: taking t7
    first enables t1, which fires at once and spoils the plan, again and again. t7 must wait
    for t4."""
    model = load_model_text(AUTOMATIC_BETWEEN)
    system = System(model)
    deps = dependencies(system, ["m.t5", "m.t4", "n.t7", "op.reach"])
    assert 1 in deps[2]
    run = run_scenario(model)
    assert run.summary.ok
    assert not [e for e in run.of(ev.Unexpected) if isinstance(e, ev.Unexpected)]
    plans = [e for e in run.of(ev.PlanFound) if isinstance(e, ev.PlanFound)]
    assert len(plans) == 2  # the operation plan and one transition plan


class _CompletionBlindPlanner(SatPlanner):
    """Leaves the operations' completions out of its plans: a planner that reads urgency
    differently from the runner, so each plan fails the moment it is followed."""

    def plan(self, problem: PlanningProblem, cancel: CancelToken | None = None) -> PlanResult:
        result = super().plan(problem, cancel)
        if result.plan is None:
            return result
        kept = tuple(s for s in result.plan.steps if not s.transition.startswith("op."))
        return replace(result, plan=Plan(result.plan.initial, kept))


BOUNCE = """
model: bounce
resources:
  m:
    goal: {b: bool = false}
    controlled: {go: "!m.b / m.b := true"}
    automatic: {back: "m.b / m.b := false"}
"""


def test_plans_that_keep_failing_at_once_stop_being_asked_for_at_that_instant() -> None:
    """Before commit 8c68c6f such a run replanned for ever at 0 s; now the engine stops
    asking after `STORM` plans at one instant, says so, and asks again at the next recheck,
    so virtual time moves on and the run ends at `until`."""
    model, name = with_goal_intention(load_model_text(BOUNCE, "<bounce>"), "m.b")
    plant = DiscretePlant(guarded(model), None, seed=0)
    engine = Engine(
        guarded(model),
        transition_planner=_CompletionBlindPlanner,
        operation_planner=SatOperationPlanner,
        drivers=[plant],
        inline_planning=True,
    )
    engine.start_intention(name)
    found: list[float] = []
    engine.bus.listen(lambda e: found.append(e.at) if isinstance(e, ev.PlanFound) else None)
    loop = virtual_event_loop()
    with asyncio.Runner(loop_factory=lambda: loop) as runner:
        summary = runner.run(engine.run(until=60.0))
    storms = [e for e in summary.errors if f"{STORM} plans in a row failed" in e]
    assert storms and storms[0].startswith(f"{STORM} plans in a row failed at 0 s")
    assert found.count(0.0) == STORM + 1  # the operation plan, then STORM transition plans
    assert len(storms) > 5 and summary.end_reason == "reached 60 s"


FLIP = """
model: flip
resources:
  n:
    measured: {b: bool = false, c: bool = false}
    goal: {a: bool = true}
    automatic:
      on: "!n.a && n.b / n.a := true"
      off: "n.a && n.b / n.a := false"
    effects:
      see: {do: "!n.b / n.b := true", timeout: 2s}
decisions:
  done: bool = false
operations:
  work: {pre: "!done", goal: "n.c", effects: "done := true"}
intentions:
  finish: {goal: "done", start: true}
"""


def test_a_livelock_is_not_gone_round_again_at_every_tick() -> None:
    """Found by the property test with operator commands: once `see` happens, `on` and
    `off` flip `a` for ever. The livelock is reported once; with the operation held (so the
    run is not ended as stuck), ticking again with nothing new went round the same circle
    at every tick, 200 transitions a tick, until the watchdog of the test gave up."""
    script = "commands:\n  - {at: 100ms, hold: work}\n"
    run = run_scenario(load_model_text(FLIP, "<flip>"), commands=script, until=30.0)
    livelocks = [e for e in run.summary.errors if "still firing after" in e]
    assert len(livelocks) == 1
    taken = [e for e in run.events if isinstance(e, ev.TransitionTaken)]
    assert 100 <= len(taken) <= 2 * 101 + 10, len(taken)  # one livelocked tick, not 300
    assert run.summary.end_reason == "reached 30 s"


TWO_STEPS = """
model: two_steps
resources:
  m:
    goal: {x: "0..2 = 0"}
    controlled: {up: "m.x < 2 / m.x := m.x + 1"}
decisions:
  one: bool = false
  two: bool = false
operations:
  first: {pre: "!one", goal: "m.x == 1", effects: "one := true"}
  second: {pre: "one && !two", goal: "m.x == 2", effects: "two := true"}
intentions:
  both: {goal: "two", start: true}
"""


class _HeldPlanner(SatPlanner):
    """Holds its second call (the plan for `second`, asked for when `first` completes)
    until the test releases it: a plan that takes longer than several ticks."""

    release = threading.Event()
    calls = 0

    def plan(self, problem: PlanningProblem, cancel: CancelToken | None = None) -> PlanResult:
        type(self).calls += 1
        if type(self).calls == 2:
            assert type(self).release.wait(timeout=60)
        return super().plan(problem, cancel)


def test_a_plan_that_takes_several_ticks_is_not_cancelled_by_the_ticks() -> None:
    """Found when fast mode's greedy search made a plan of the assembly cell take 0.2 s:
    while it was computed, every tick saw the old plan finished and an operation executing,
    asked for a plan again and so cancelled the one in progress, for ever. Here the second
    plan is held for a second of virtual time (ten ticks) on the planning thread."""
    model = guarded(load_model_text(TWO_STEPS, "<two_steps>"))
    plant = DiscretePlant(model, None, seed=0)
    engine = Engine(
        model,
        transition_planner=_HeldPlanner,
        operation_planner=SatOperationPlanner,
        drivers=[plant],
    )
    requests: list[str] = []
    engine.bus.listen(
        lambda e: requests.append(e.reason) if isinstance(e, ev.PlanRequested) else None
    )
    loop = virtual_event_loop()
    loop.call_later(1.0, _HeldPlanner.release.set)
    with asyncio.Runner(loop_factory=lambda: loop) as runner:
        summary = runner.run(engine.run(until=30.0))
    assert summary.end_reason == "every intention finished", summary
    assert _HeldPlanner.calls == 2
    assert not [r for r in requests if "operations still execute" in r], requests
