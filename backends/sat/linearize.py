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
    """Remove a step, or a step and the next one that depends on it (a move and its arrival),
    while the plan still replays; from the first step to the last, repeatedly."""
    current = steps
    shortened = True
    while shortened:  # a removal late in the plan can make an earlier step unneeded
        shortened = False
        index = 0
        while index < len(current):
            for removed in _removals(system, current, index):
                candidate = _without(system, problem.initial, current, removed)
                if candidate is not None and replay(system, problem, candidate, trusted=index).ok:
                    current, shortened = candidate, True
                    break
            else:
                index += 1
    return current


def _removals(system: System, steps: list[PlanStep], index: int) -> list[tuple[int, ...]]:
    t = system.by_name[steps[index].transition].transition
    touched = reads_of(t) | t.writes
    for later in range(index + 1, len(steps)):
        u = system.by_name[steps[later].transition].transition
        if u.writes & touched or t.writes & reads_of(u):
            return [(index,), (index, later)]
    return [(index,)]


def _without(
    system: System, initial: Mapping[str, Value], steps: list[PlanStep], removed: tuple[int, ...]
) -> list[PlanStep] | None:
    """The plan without the steps `removed`, later states recomputed (free choices kept)."""
    first = removed[0]
    state = dict(steps[first - 1].state) if first else dict(initial)
    rest = []
    for index in range(first + 1, len(steps)):
        if index in removed:
            continue
        step = steps[index]
        t = system.by_name[step.transition]
        if not t.guard(state):
            return None
        state = apply(system, t, state, step.state)
        rest.append(PlanStep(step.transition, state))
    return [*steps[:first], *rest]
