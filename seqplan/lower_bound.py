"""A proven lower bound on the length of any plan: LM-cut on the delete relaxation.

Optimal mode proves a plan shortest by refuting every shorter horizon, and the refutations
are what cost (docs/performance.md). A bound L that no plan can beat lets it start at L:
where L is the optimum, which LM-cut often finds, nothing is refuted at all.

The relaxation (`seqplan.relaxation`) makes planning only easier in every step, so the
bound holds for the model's plans, whatever else a planning problem asks of them.

LM-cut (Helmert and Domshlak, "Landmarks, critical paths and abstractions: what's the
difference anyway?", ICAPS 2009) then finds disjunctive action landmarks one cut at a time;
the sum of their costs is at most the relaxed optimum, which is at most every real plan's
length (every transition costs 1).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from seqplan.domains import Value
from seqplan.expr import Expr
from seqplan.relaxation import RelaxedAction, RelaxedTask, cheapest
from seqplan.system import System


def lower_bound(
    system: System, initial: Mapping[str, Value], goal: Expr, task: RelaxedTask | None = None
) -> int | None:
    """At most the length of every plan from `initial` to `goal` (None: the relaxation
    cannot reach the goal, so no plan can). `task`: the system's relaxation, if built."""
    task = task or RelaxedTask(system)
    goal_facts = task.condition(goal)
    if goal_facts is None:
        return None
    facts = task.facts_of(initial)
    return lm_cut(task.size, facts, goal_facts, task.actions, task.costs)


def lm_cut(
    size: int,
    initial: Sequence[int],
    goal: Sequence[int],
    actions: Sequence[RelaxedAction],
    costs: Sequence[float],
) -> int | None:
    """The LM-cut heuristic of a STRIPS task with facts 0..size-1 (None: unreachable)."""
    start, end = size, size + 1  # the artificial initial and goal facts
    acts = [
        *(RelaxedAction(a.pre or (start,), a.add) for a in actions),
        RelaxedAction((start,), tuple(initial)),
        RelaxedAction(tuple(goal) or (start,), (end,)),
    ]
    cost = [*costs, 0.0, 0.0]
    achievers: list[list[int]] = [[] for _ in range(size + 2)]
    users: list[list[int]] = [[] for _ in range(size + 2)]
    for i, a in enumerate(acts):
        for q in a.add:
            achievers[q].append(i)
        for p in set(a.pre):
            users[p].append(i)
    needs = [len(set(a.pre)) for a in acts]
    total = 0.0
    while True:
        h = cheapest(size + 2, acts, cost, users, needs, (start,), max).fact
        if h[end] == math.inf:
            return None
        if h[end] == 0:
            return round(total)
        chosen = [max(a.pre, key=h.__getitem__) for a in acts]  # the precondition choice
        near = _goal_zone(end, cost, chosen, achievers)
        cut = _cut(start, acts, chosen, near, h, users)
        least = min(cost[i] for i in cut)
        total += least
        for i in cut:
            cost[i] -= least


def _goal_zone(
    end: int, cost: Sequence[float], chosen: Sequence[int], achievers: list[list[int]]
) -> set[int]:
    """The facts from which the goal is reached over zero-cost justification edges."""
    zone = {end}
    stack = [end]
    while stack:
        fact = stack.pop()
        for i in achievers[fact]:
            if cost[i] == 0 and chosen[i] not in zone:
                zone.add(chosen[i])
                stack.append(chosen[i])
    return zone


def _cut(
    start: int,
    acts: Sequence[RelaxedAction],
    chosen: Sequence[int],
    near: set[int],
    h: Sequence[float],
    users: list[list[int]],
) -> list[int]:
    """The actions leading from what is reached before the goal zone into it."""
    before = {start}
    stack = [start]
    cut: set[int] = set()
    while stack:
        fact = stack.pop()
        for i in users[fact]:
            if chosen[i] != fact or h[fact] == math.inf:
                continue
            for q in acts[i].add:
                if q in near:
                    cut.add(i)
                elif q not in before:
                    before.add(q)
                    stack.append(q)
    return sorted(cut)
