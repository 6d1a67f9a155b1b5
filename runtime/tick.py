"""One tick of the runner (SEMANTICS §8 steps 1–5), as a pure function.

The asyncio engine calls `tick` whenever input arrives, a timer fires or a plan arrives, and
acts on the result: send `goals` to the resources, publish the events, replan after an
unexpected event, a failed effect or a violation. Time is an argument, so tests and replays
need no clock.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from seqplan.domains import Value
from seqplan.model import Spec, VarKind
from seqplan.runtime.effects import ObservedEffect, UnexpectedEvent, observe
from seqplan.runtime.runner_state import RunnerState
from seqplan.runtime.stepping import Livelock, Taken, run_plan
from seqplan.runtime.watchdog import clear_left, expire, timers
from seqplan.system import State, System


@dataclass(frozen=True)
class TickResult:
    """What one tick did and what the caller must act on."""

    runner: RunnerState
    """The runner's state for the next tick."""
    taken: tuple[Taken, ...] = ()
    """Transitions the runner took, in order: automatic and controlled."""
    observed: tuple[ObservedEffect, ...] = ()
    unexpected: tuple[UnexpectedEvent, ...] = ()
    """Measured changes no effect explains: check the plan (`plan_still_reaches`)."""
    timed_out: tuple[str, ...] = ()
    """Effects failed by the watchdog in this tick: replan without them."""
    cleared: tuple[str, ...] = ()
    """Failed effects whose guard has been false again: they may be planned with again."""
    goals: Mapping[str, Value] = field(default_factory=dict)
    """Goal variables whose values changed: send them to their resources (step 4)."""
    violations: tuple[Spec, ...] = ()
    """Resource specifications the final state violates (step 5): plan a recovery."""
    livelock: Livelock | None = None
    """The automatic fixpoint did not end; no controlled transition was taken after it."""

    @property
    def state(self) -> State:
        return self.runner.state

    @property
    def off_plan(self) -> tuple[str, ...]:
        """Effects and automatic transitions that happened where the running plan did not
        expect them (out of order, or not in it): check the rest with `plan_still_reaches`."""
        names = [o.effect for o in self.observed if not o.in_order]
        names += [t.transition for t in self.taken if not t.in_order]
        return tuple(dict.fromkeys(names))


def tick(
    system: System,
    runner: RunnerState,
    measured_updates: Mapping[str, Value],
    now: float,
    *,
    livelock_bound: int | None = None,
    disabled: frozenset[str] = frozenset(),
) -> TickResult:
    """Run one tick at time `now` (seconds, the caller's clock) with the measured values
    received since the last one. `livelock_bound` defaults to the model's; `disabled` are
    controlled transitions not to take now (an unavailable resource's)."""
    bound = system.model.defaults.livelock_bound if livelock_bound is None else livelock_bound
    effects = system.watched_effects

    # 1. Measured updates and effects; the watchdog looks at what is still awaited.
    seen = observe(
        system, effects, runner.state, measured_updates, runner.in_progress, runner.progress, now
    )
    observed_names = {o.effect for o in seen.observed}
    failed = tuple(f for f in runner.failed if f.name not in observed_names)
    cleared = [f.name for f in runner.failed if f.name in observed_names]
    failed, left = clear_left(effects, failed, seen.state)
    cleared.extend(left)
    # an effect seen now is timed afresh if the plan waits for it again (its next step)
    waiting = {n: t for n, t in runner.waiting.items() if n not in observed_names}
    expiry = expire(effects, seen.state, seen.in_progress, failed, waiting, seen.progress, now)

    # 2 and 3. Automatic fixpoint; controlled steps the plan allows, each followed by 2.
    stepped = run_plan(system, seen.state, seen.progress, bound, disabled)
    failed, left = clear_left(effects, expiry.failed, stepped.state, just_failed=expiry.timed_out)
    cleared.extend(left)

    # 4. Goal variables to send.
    goals = {
        name: stepped.state[name]
        for name, variable in system.model.variables.items()
        if variable.kind is VarKind.GOAL and stepped.state[name] != runner.state[name]
    }

    # 5. Resource specifications.
    violations = tuple(system.violated_specs(stepped.state))

    waiting = timers(
        effects, stepped.state, expiry.in_progress, failed, waiting, stepped.progress, now
    )
    after = RunnerState(
        state=stepped.state,
        in_progress=expiry.in_progress,
        failed=failed,
        waiting=waiting,
        progress=stepped.progress,
    )
    return TickResult(
        runner=after,
        taken=stepped.taken,
        observed=seen.observed,
        unexpected=seen.unexpected,
        timed_out=expiry.timed_out,
        cleared=tuple(dict.fromkeys(cleared)),
        goals=goals,
        violations=violations,
        livelock=stepped.livelock,
    )
