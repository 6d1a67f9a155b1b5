"""The effect watchdog (SEMANTICS §8): effects that take too long are failed.

An effect is timed while the plan waits for it: its step's dependencies have happened and
its guard holds (or it is in progress: its first write may have falsified its own guard). An
effect in progress the plan does not wait for is timed from its first write. Past its
timeout (strictly) it is failed: disabled for planning until its guard has been false again
or an operator clears it. Effects with no timeout are never timed.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from seqplan.runtime.progress import PlanProgress
from seqplan.runtime.runner_state import EffectInProgress, FailedEffect
from seqplan.system import CompiledTransition, State


def plan_waits_for(
    effect: CompiledTransition,
    state: State,
    progress: PlanProgress | None,
    in_progress: frozenset[str],
    failed: frozenset[str],
) -> bool:
    if progress is None or effect.name in failed:
        return False
    if progress.awaited_step(effect.name) is None:
        return False
    return effect.name in in_progress or bool(effect.guard(state))


@dataclass(frozen=True)
class Expiry:
    in_progress: tuple[EffectInProgress, ...]
    failed: tuple[FailedEffect, ...]
    timed_out: tuple[str, ...]
    """Effects failed now, in model order."""


def expire(
    effects: tuple[CompiledTransition, ...],
    state: State,
    in_progress: tuple[EffectInProgress, ...],
    failed: tuple[FailedEffect, ...],
    waiting: Mapping[str, float],
    progress: PlanProgress | None,
    now: float,
) -> Expiry:
    """Fail every effect past its timeout: awaited since `waiting[name]`, or in progress since
    its first write."""
    running = {e.name: e for e in in_progress}
    failed_names = frozenset(f.name for f in failed)
    timed_out: list[str] = []
    for effect in effects:
        timeout = effect.transition.timeout
        if timeout is None or effect.name in failed_names:
            continue
        since: list[float] = []
        if effect.name in waiting and plan_waits_for(
            effect, state, progress, frozenset(running), failed_names
        ):
            since.append(waiting[effect.name])
        if effect.name in running:
            since.append(running[effect.name].started)
        if since and now - min(since) > timeout:
            timed_out.append(effect.name)
    new_failures = tuple(FailedEffect(name, now, state) for name in timed_out)
    return Expiry(
        tuple(e for e in in_progress if e.name not in timed_out),
        failed + new_failures,
        tuple(timed_out),
    )


def clear_left(
    effects: tuple[CompiledTransition, ...],
    failed: tuple[FailedEffect, ...],
    state: State,
    *,
    just_failed: tuple[str, ...] = (),
) -> tuple[tuple[FailedEffect, ...], tuple[str, ...]]:
    """Clear the failed effects whose guard is false in `state`: the state they failed in has
    been left. Effects that failed in this tick are kept until a later one looks again.
    Returns the failures kept and the names cleared."""
    guards = {e.name: e.guard for e in effects}
    kept: list[FailedEffect] = []
    cleared: list[str] = []
    for failure in failed:
        if failure.name not in just_failed and not guards[failure.name](state):
            cleared.append(failure.name)
        else:
            kept.append(failure)
    return tuple(kept), tuple(cleared)


def timers(
    effects: tuple[CompiledTransition, ...],
    state: State,
    in_progress: tuple[EffectInProgress, ...],
    failed: tuple[FailedEffect, ...],
    waiting: Mapping[str, float],
    progress: PlanProgress | None,
    now: float,
) -> dict[str, float]:
    """The watchdog's timers after a tick: effects the plan waits for keep the time they have
    been waited for since; newly awaited ones start now; the others are dropped."""
    running = frozenset(e.name for e in in_progress)
    failed_names = frozenset(f.name for f in failed)
    return {
        e.name: waiting.get(e.name, now)
        for e in effects
        if plan_waits_for(e, state, progress, running, failed_names)
    }
