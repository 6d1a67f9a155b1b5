"""From parallel rounds to the runner's sequence, and then without the steps it does not need.

A round of a fast-mode plan is a set of transitions that may be applied one after another in
any order, except that one whose writes enable an automatic transition for the next round
goes last. The sequence is then shortened greedily: a step whose removal still replays to a
stable goal is dropped (parallel steps buy few rounds with some steps to spare).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from seqplan.domains import Value
from seqplan.model import TransitionKind
from seqplan.planning import PlanningProblem, PlanStep, replay
from seqplan.system import CompiledTransition, System, reads_of

Round = tuple[Sequence[str], Mapping[str, Value]]
"""The transitions of one round and the state after it."""


def linearize(
    system: System, initial: Mapping[str, Value], rounds: Sequence[Round]
) -> list[PlanStep]:
    steps: list[PlanStep] = []
    state = dict(initial)
    triggers = _triggers(system)
    for names, after in rounds:
        ordered = sorted(names, key=lambda n: (n in triggers, n))
        for name in ordered:
            state = apply(system, system.by_name[name], state, after)
            steps.append(PlanStep(name, state))
    return steps


def _triggers(system: System) -> frozenset[str]:
    reads = [reads_of(a.transition) for a in system.automatic]
    return frozenset(
        t.name
        for t in system.transitions
        if t.kind is not TransitionKind.AUTOMATIC and any(t.transition.writes & r for r in reads)
    )


def apply(
    system: System, t: CompiledTransition, state: Mapping[str, Value], chosen: Mapping[str, Value]
) -> dict[str, Value]:
    """The state after t, its free actions taking the values `chosen` has."""
    after = dict(state)
    for target, value_of in t.fixed:
        after[target] = value_of(state)
    for target in t.free:
        after[target] = chosen[target]
    return after


def drop_unneeded(
    system: System, problem: PlanningProblem, steps: list[PlanStep]
) -> list[PlanStep]:
    """Remove steps one at a time while the plan still replays (first to last, repeatedly)."""
    current = steps
    index = 0
    while index < len(current):
        candidate = _without(system, problem.initial, current, index)
        if candidate is not None and replay(system, problem, candidate).ok:
            current = candidate
        else:
            index += 1
    return current


def _without(
    system: System, initial: Mapping[str, Value], steps: list[PlanStep], index: int
) -> list[PlanStep] | None:
    """The plan without step `index`, later states recomputed (free choices kept)."""
    state = dict(steps[index - 1].state) if index else dict(initial)
    rest = []
    for step in steps[index + 1 :]:
        t = system.by_name[step.transition]
        if not t.guard(state):
            return None
        state = apply(system, t, state, step.state)
        rest.append(PlanStep(step.transition, state))
    return [*steps[:index], *rest]
