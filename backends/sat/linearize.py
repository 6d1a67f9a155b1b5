"""From parallel rounds to the runner's sequence, and then without the steps it does not need.

A round of a fast-mode plan is a set of transitions that may be applied one after another in
any order, except that one whose writes enable an automatic transition for the next round
goes last. The sequence is then shortened by action elimination: a step is removed together
with the later steps that can then no longer be taken, and the removal is kept if the plan
still replays to a stable goal (parallel rounds buy few rounds with some steps to spare).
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
    """Action elimination (Nakhost and Müller, 2010): remove a step, and with it every later
    step that can no longer be taken; keep the shorter plan if it still replays. From the
    first step to the last, until a whole pass removes nothing."""
    current = steps
    shortened = True
    while shortened:  # a removal late in the plan can make an earlier step unneeded
        shortened = False
        index = 0
        while index < len(current):
            candidate = _eliminate(system, problem.initial, current, index)
            if replay(system, problem, candidate, trusted=index).ok:
                current, shortened = candidate, True
            else:
                index += 1
    return current


def _eliminate(
    system: System, initial: Mapping[str, Value], steps: list[PlanStep], index: int
) -> list[PlanStep]:
    """The plan without step `index` and without the later steps that then cannot be taken
    (guard false, or nothing left to change); the others recomputed, free choices kept."""
    state = dict(steps[index - 1].state) if index else dict(initial)
    kept = []
    for step in steps[index + 1 :]:
        t = system.by_name[step.transition]
        if not t.guard(state):
            continue
        after = apply(system, t, state, step.state)
        if after == state or any(
            not system.domains[x].contains(after[x]) for x in t.transition.writes
        ):
            continue
        state = after
        kept.append(PlanStep(step.transition, state))
    return [*steps[:index], *kept]
