"""The engine's properties on random models (issue 9, item 7): the planner's random models
(`planning_models.planning_cases`) run by the engine against the discrete plant, in virtual
time, with random effect delays and seeds (`engine_models.engine_cases`).

1. No state the controller passes through violates a resource specification, whatever the
   delays, and also when effects are dropped, come too late or are done by the world out of
   the plan's order; nor is any of them a state from which the world alone could go on to
   violate one (SEMANTICS §6's Bad, found here by explicit search, not by the BDDs): a much
   finer net, since the world rarely takes the way into a violation that it could.
2. A run never hangs: it ends by itself or at `until` (virtual seconds), never spins at one
   instant of virtual time, and ends with a reason; every intention is `done`, or `error`,
   `waiting` or `cancelled` with a reason, and a run that ends stuck names what is stuck.
3. It ends `done`, with no effect failed, no intention in error on the way and no error
   reported, whenever the brute-force oracle finds a plan for the engine's first transition
   problem and the world is a deterministic reply to the controller: no free choice in
   effects and at most one effect enabled in every reachable state, delays below the
   timeouts, no faults. (Models whose automatic transitions can go round for ever are left
   out: the runner rightly reports a livelock where the oracle takes another order.)
Along the way, every controlled step the runner takes is a step of its plan whose
dependencies have happened (SEMANTICS §3, §9).

The engine bugs these properties found are fixed, and each one's minimal example is an
ordinary test below: a race of automatic transitions, where the runner fired them in model
order and not in the order the plan chose (bug 1); an effect awaited twice in a row, timed
from its first wait (bug 2); an automatic free choice made without a plan, which took the
first value that changes the state even where that livelocks (bug 3); and the plant's first
readings, taken in without an event, so that the harness checked states that never were
(bug 4).
"""

from __future__ import annotations

import time

from engine_models import (
    EngineCase,
    automatic_cycle,
    automatic_free_choice,
    automatic_race,
    deterministic_world,
    engine_cases,
    forbidden_states,
    has_extracted_guards,
    oracle_finds_plan,
    world_of,
)
from hypothesis import HealthCheck, assume, event, given, note, settings
from scenarios import Scenario, model_from, run_scenario

from seqplan.adhoc import with_goal_intention
from seqplan.backends.guards import guarded
from seqplan.planning import dependencies
from seqplan.runtime import events as ev
from seqplan.runtime.engine import Engine

SAFE_UNTIL = 90.0
"""Virtual seconds for parts 1 and 2: runs whose effects fail need a few recheck periods."""
DONE_UNTIL = 150.0
"""Virtual seconds for part 3: at most 30 steps of effects that take under 8 s each."""

CHEAP = settings(
    max_examples=150,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
"""Parts 1 and 2: one run each."""
EXPENSIVE = settings(CHEAP, max_examples=90, suppress_health_check=list(HealthCheck))
"""Part 3, the expensive part: every state the model reaches explored, the oracle's search,
then the run; about half the drawn cases qualify (`assume`)."""


class Spinning(AssertionError):
    """The engine went on and on without virtual time moving, or took far too long."""


class Watchdog:
    """Listens to a run's events: too many at one instant of virtual time, or too many, or
    too long on the wall clock, is a hang. (In virtual time a hang does not reach `until`:
    the clock only moves when nothing else is ready.)"""

    PER_INSTANT = 2000
    IN_ALL = 200_000
    WALL_SECONDS = 30.0

    def __init__(self) -> None:
        self.deadline = time.monotonic() + self.WALL_SECONDS
        self.instant = -1.0
        self.here = 0
        self.total = 0
        self.tripped = False
        self.last: list[str] = []

    def attach(self, engine: Engine) -> None:
        engine.bus.listen(self)

    def __call__(self, event: ev.Event) -> None:
        if self.tripped:
            return
        if event.at != self.instant:
            self.instant, self.here = event.at, 0
        self.here += 1
        self.total += 1
        self.last = [*self.last[-5:], repr(event)[:200]]
        if (
            self.here > self.PER_INSTANT
            or self.total > self.IN_ALL
            or time.monotonic() > self.deadline
        ):
            self.tripped = True
            raise Spinning(
                f"{self.here} events at {event.at} s, {self.total} in all; the last:\n"
                + "\n".join(self.last)
            )


def run_case(case: EngineCase, until: float) -> Scenario:
    note(case.describe())
    dog = Watchdog()
    return run_scenario(
        case.model,
        intents=case.intents,
        faults=case.script,
        commands=case.command_script,
        seed=case.seed,
        until=until,
        actions=[(0.0, dog.attach)],
    )


def assert_never_forbidden(run: Scenario) -> None:
    """No state the controller passes through is one where the world alone could go on to
    violate a specification (SEMANTICS §6's Bad): the extracted guards keep the controller's
    steps out, and the world's steps cannot lead in from outside. Checked where every change
    of the world was an effect the controller could explain (no unexpected measured value)."""
    surprises = [e for e in run.of(ev.Unexpected) if isinstance(e, ev.Unexpected) and e.variable]
    event(f"measured values no effect explains: {'yes' if surprises else 'no'}")
    bad = forbidden_states(run.engine.model)
    if surprises or bad is None:
        return
    names = run.engine.system.variables
    for state in run.states:
        key = tuple(state[n] for n in names)
        assert key not in bad, f"the controller entered a forbidden state: {state}"


def assert_controlled_steps_follow_plans(run: Scenario) -> None:
    """Every controlled transition the runner took was a step of the plan it followed, and
    the steps that step depends on (SEMANTICS §9's partial order) had happened (§3: only
    when the plan allows it)."""
    steps: dict[int, tuple[str, ...]] = {}
    depends: dict[int, tuple[frozenset[int], ...]] = {}
    happened: dict[int, set[int]] = {}
    for e in run.events:
        if isinstance(e, ev.PlanFound) and e.mode != "operations":
            steps[e.plan] = e.steps
            depends[e.plan] = dependencies(run.engine.system, e.steps)
            happened[e.plan] = set()
        elif isinstance(e, ev.TransitionTaken | ev.EffectObserved) and e.step is not None:
            name = e.transition if isinstance(e, ev.TransitionTaken) else e.effect
            if isinstance(e, ev.TransitionTaken) and e.transition_kind == "controlled":
                assert e.plan in steps, f"{name} taken for no plan found: {e}"
                plan = steps[e.plan]
                assert plan[e.step] == name, (e, plan)
                needed = depends[e.plan][e.step]
                assert needed <= happened[e.plan], (
                    f"{name} taken as step {e.step} of {plan} before steps "
                    f"{sorted(needed - happened[e.plan])}: {e}"
                )
            happened.setdefault(e.plan, set()).add(e.step)
        elif isinstance(e, ev.TransitionTaken) and e.transition_kind == "controlled":
            raise AssertionError(f"a controlled transition taken without a plan step: {e}")


def assert_safe_and_ended(run: Scenario, until: float) -> None:
    assert not run.violations, f"specifications violated (time, name): {run.violations[:5]}"
    summary = run.summary
    assert summary.end_reason, "the run ended without a reason"
    assert summary.ended_at <= until + 1e-6 + 10.0  # `until`, then at most the stop timeout
    assert summary.intentions, "the run has no intention"
    stuck = summary.end_reason.startswith("what remains is stuck: ")
    for outcome in summary.intentions:
        label = f"{outcome.name}#{outcome.number}"
        assert outcome.state in ("done", "error", "waiting", "cancelled"), outcome
        if outcome.state != "done":
            assert outcome.reason, f"{label} is {outcome.state} with no reason"
            if stuck:
                assert label in summary.end_reason, (label, summary.end_reason)


@CHEAP
@given(engine_cases(with_failures=True, with_commands=True))
def test_no_specification_is_violated_and_every_run_ends_with_a_reason(case: EngineCase) -> None:
    """Parts 1 and 2, with random delays and sometimes faults (effects dropped, late, or
    done the moment they can be) and an operator's commands (holds, releases, a pause, a
    clear, a correction) at random times."""
    run = run_case(case, SAFE_UNTIL)
    event(f"ended: {run.summary.end_reason.split(':')[0].split(' (')[0]}")
    event(f"faults: {'yes' if case.faults else 'no'}")
    event(f"operator commands: {'yes' if case.commands else 'no'}")
    guards = has_extracted_guards(run.engine.system.model)
    specs = "with extracted guards" if guards else "yes" if run.engine.system.specs else "no"
    event(f"specifications: {specs}")
    assert_safe_and_ended(run, SAFE_UNTIL)
    assert_never_forbidden(run)
    assert_controlled_steps_follow_plans(run)


@EXPENSIVE
@given(engine_cases())
def test_a_plan_and_a_deterministic_world_mean_done(case: EngineCase) -> None:
    """Part 3 (and 1 and 2 along the way), with random delays and no faults."""
    model = guarded(case.model)
    system, states = world_of(model)
    deterministic = deterministic_world(system, states)
    planned = oracle_finds_plan(model, case.operation)
    event(f"deterministic world: {deterministic}; oracle plan: {planned}")
    assume(deterministic and planned)
    # automatic transitions that can go round for ever: the runner must call it a livelock,
    # an error (SEMANTICS §8), where the oracle just takes another order; not part 3's case
    cycle = automatic_cycle(system, states)
    event(f"automatic transitions can livelock: {cycle}")
    assume(not cycle)
    # once bugs 1 and 3, now kept as labels: how often the runner's order matters
    event(f"a race of automatic transitions: {automatic_race(system, states) is not None}")
    event(f"an automatic free choice: {automatic_free_choice(system, states) is not None}")

    run = run_case(case, DONE_UNTIL)
    assert_safe_and_ended(run, DONE_UNTIL)
    assert_controlled_steps_follow_plans(run)
    summary = run.summary
    assert [o.state for o in summary.intentions] == ["done"], summary
    assert summary.end_reason == "every intention finished", summary
    history = run.intention_states(case.intention)
    assert "error" not in history, history
    failed = [e for e in run.of(ev.EffectFailed) if isinstance(e, ev.EffectFailed)]
    assert not failed, f"effects failed though the plant is within the timeouts: {failed}"
    assert not summary.errors, summary.errors


# the engine bugs these properties found --------------------------------------------------


RACE = """
model: race
resources:
  m:
    goal: {b: bool = false}
    measured: {s: bool = false}
    controlled: {go: "!m.b / m.b := true"}
    automatic: {back: "m.b / m.b := false"}
"""


def race() -> tuple[Scenario, str]:
    model, name = with_goal_intention(model_from(RACE), "m.b")
    dog = Watchdog()
    return run_scenario(model, intents=[name], until=30.0, actions=[(0.0, dog.attach)]), name


def test_a_race_of_automatic_transitions_goes_as_planned() -> None:
    """Bug 1, part 3: no effect at all, the oracle's plan is `go, op.reach_goal`. After `go`,
    `back` and the operation's completion are both enabled; the runner fired `back` first (model
    order), so every plan failed as soon as it was followed. Now it goes by the plan."""
    model, _ = with_goal_intention(model_from(RACE), "m.b")
    guarded_model = guarded(model)
    assert oracle_finds_plan(guarded_model, "reach_goal")
    assert deterministic_world(*world_of(guarded_model))
    run, name = race()
    assert run.summary.end_reason == "every intention finished", run.summary
    assert run.intention_states(name) == ["waiting", "executing", "done"]


TWICE = """
model: twice
resources:
  m:
    goal: {on: bool = false}
    measured: {n: "0..2 = 0"}
    controlled: {start: "!m.on / m.on := true"}
    effects:
      step: {do: "m.on && m.n < 2 / m.n := m.n + 1", timeout: 2s}
"""


def test_an_effect_awaited_twice_in_a_row_is_timed_afresh_the_second_time() -> None:
    """Found by part 3: each `step` takes 1.5 s of its 2 s and the plan is start, step,
    step; the watchdog timed the second `step` from the first one's wait and failed it."""
    model, name = with_goal_intention(model_from(TWICE), "m.n == 2")
    guarded_model = guarded(model)
    assert oracle_finds_plan(guarded_model, "reach_goal")
    assert deterministic_world(*world_of(guarded_model))
    run = run_scenario(model, intents=[name], faults="delays: {default: 1500ms}", until=30.0)
    assert_safe_and_ended(run, 30.0)
    assert not run.of(ev.EffectFailed)
    assert run.intention_states(name) == ["waiting", "executing", "done"]


PICK = """
model: pick
resources:
  m:
    goal: {b: "0..2 = 0"}
    measured: {s: bool = false}
    automatic:
      pick: "m.b != 2 / m.b := ?"
"""


def test_an_automatic_free_choice_made_without_a_plan_lets_the_goal_be_reached() -> None:
    """Bug 3, part 3 (found by it): `pick` is enabled at start-up, before any plan; the
    runner gave `m.b` the first value that changes the state (1, then 0, then 1, ...), a
    livelock, and the run ended stuck. Now it chooses a value that lets the automatic
    transitions rest: 2, as the oracle's plan does (`pick` choosing 2, `op.reach_goal`)."""
    model, name = with_goal_intention(model_from(PICK), "m.b == 2")
    guarded_model = guarded(model)
    assert oracle_finds_plan(guarded_model, "reach_goal")
    assert deterministic_world(*world_of(guarded_model))
    run = run_scenario(model, intents=[name], until=30.0)
    assert_safe_and_ended(run, 30.0)
    assert not run.summary.errors, run.summary.errors
    assert run.intention_states(name) == ["waiting", "executing", "done"]


EARLY = """
model: early
resources:
  m:
    measured: {a: bool = false}
    goal: {b: bool = false}
    controlled: {on: "!m.b / m.b := true"}
    effects:
      e: {do: "!m.a / m.a := true", timeout: 2s}
    specs: {safe: "m.a || !m.b"}
"""


def test_a_reading_taken_before_the_engine_runs_is_published_as_a_state_change() -> None:
    """Bug 4, found by part 1: the `when:` fault fires while the plant starts, so its first
    reading has m.a true. The engine took it in without a StateChanged event, the harness
    kept the model's m.a false, and `on` (allowed by m.a) looked like a violation of `safe`."""
    model, name = with_goal_intention(model_from(EARLY), "m.b")
    faults = 'faults:\n  - {when: "!m.a", do: m.e}\n'
    run = run_scenario(model, intents=[name], faults=faults, until=30.0)
    assert run.summary.ok and run.final["m.a"] is True
    first = run.of(ev.StateChanged)[0]
    assert isinstance(first, ev.StateChanged) and first.at == 0.0
    assert first.changes == {"m.a": True}
    assert not run.violations, run.violations
