"""A proven lower bound on the length of any plan: LM-cut on the delete relaxation.

Optimal mode proves a plan shortest by refuting every shorter horizon, and the refutations
are what cost (docs/performance.md). A bound L that no plan can beat lets it start at L:
where L is the optimum, which LM-cut often finds, nothing is refuted at all.

The relaxation, each step of it making planning only easier (so the bound holds for the
model's plans, whatever else a planning problem asks of them):
- a variable may hold several values at once, and never loses one (delete relaxation);
- a transition needs only what its guard says about each variable on its own (the guard's
  projection onto it, computed exactly for small domains, else dropped); extracted guards,
  forbidden states, stability of the goal, frozen variables and switched-off transitions
  are left out;
- an assignment whose value depends on variables becomes one copy per value of them (when
  few), or adds every value of its target.

LM-cut (Helmert and Domshlak, "Landmarks, critical paths and abstractions: what's the
difference anyway?", ICAPS 2009) then finds disjunctive action landmarks one cut at a time;
the sum of their costs is at most the relaxed optimum, which is at most every real plan's
length (every transition costs 1).
"""

from __future__ import annotations

import heapq
import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

from seqplan.domains import Domain, Value
from seqplan.expr import Action, Binary, Expr, variables_of
from seqplan.system import Evaluator, System, compile_expr

ENUMERATE_UP_TO = 4096
"""Assignments tried when projecting a guard's conjunct onto its variables."""
COPIES_UP_TO = 64
"""Values of the variables an assignment reads, each its own copy of the transition."""


@dataclass(frozen=True)
class _Action:
    pre: tuple[int, ...]
    add: tuple[int, ...]


def lower_bound(system: System, initial: Mapping[str, Value], goal: Expr) -> int | None:
    """At most the length of every plan from `initial` to `goal` (None: the relaxation
    cannot reach the goal, so no plan can)."""
    task = _Relaxed(system.domains)
    facts = [task.fact(name, value) for name, value in initial.items()]
    for t in system.transitions:
        task.transition(t.transition.guard, t.transition.actions)
    goal_facts = task.condition(goal)
    if goal_facts is None:
        return None
    return lm_cut(task.size, facts, goal_facts, task.actions, task.costs)


class _Relaxed:
    """Facts (a variable's value, or "one of these values") and the actions over them."""

    def __init__(self, domains: Mapping[str, Domain]) -> None:
        self.domains = domains
        self.ids: dict[tuple[str, object], int] = {}
        self.actions: list[_Action] = []
        self.costs: list[float] = []
        self._compiled: dict[Expr, Evaluator] = {}

    @property
    def size(self) -> int:
        return len(self.ids)

    def fact(self, name: str, value: Value) -> int:
        return self._id((name, value))

    def _id(self, key: tuple[str, object]) -> int:
        found = self.ids.get(key)
        if found is None:
            found = self.ids[key] = len(self.ids)
        return found

    def one_of(self, name: str, values: frozenset[Value]) -> int | None:
        """A fact for "`name` has one of `values`" (None: any value does)."""
        domain = self.domains[name].values()
        if len(values) == len(domain):
            return None
        if len(values) == 1:
            return self.fact(name, next(iter(values)))
        key = (name, values)
        if key not in self.ids:
            fact = self._id(key)
            for value in domain:  # free: having a value that is one of them
                if value in values:
                    self._add((self.fact(name, value),), (fact,), 0.0)
        return self.ids[key]

    def _add(self, pre: tuple[int, ...], add: tuple[int, ...], cost: float) -> None:
        self.actions.append(_Action(pre, add))
        self.costs.append(cost)

    def condition(self, expr: Expr, fixed: Mapping[str, Value] | None = None) -> list[int] | None:
        """Facts every state where `expr` holds has (None: it holds nowhere)."""
        projected = _projection(expr, self.domains, fixed or {}, self.compiled)
        if projected is None:
            return None
        facts = [self.one_of(name, values) for name, values in projected.items()]
        return [f for f in facts if f is not None]

    def transition(self, guard: Expr, assigned: Sequence[Action]) -> None:
        reads = sorted(
            frozenset().union(*(variables_of(a.value) for a in assigned if a.value is not None))
        )
        if math.prod(len(self.domains[r].values()) for r in reads) > COPIES_UP_TO:
            self._copy(guard, assigned, {})
            return
        for values in itertools.product(*(self.domains[r].values() for r in reads)):
            self._copy(guard, assigned, dict(zip(reads, values, strict=True)))

    def _copy(self, guard: Expr, assigned: Sequence[Action], fixed: dict[str, Value]) -> None:
        """One action: the guard's conditions with `fixed` values, and what it adds (every
        value of a target whose new value depends on variables not fixed)."""
        pre = self.condition(guard, fixed)
        if pre is None:
            return
        pre += [self.fact(name, value) for name, value in fixed.items()]
        add: list[int] = []
        for a in assigned:
            domain = self.domains[a.target].values()
            if a.value is None or not variables_of(a.value) <= fixed.keys():
                add += [self.fact(a.target, v) for v in domain]
                continue
            value = self.compiled(a.value)(fixed)
            if value not in domain:  # out of its domain: no such step
                return
            add.append(self.fact(a.target, value))
        self._add(tuple(dict.fromkeys(pre)), tuple(dict.fromkeys(add)), 1.0)

    def compiled(self, expr: Expr) -> Evaluator:
        """`compile_expr`, once per expression (the copies evaluate the same ones)."""
        found = self._compiled.get(expr)
        if found is None:
            found = self._compiled[expr] = compile_expr(expr)
        return found


def _projection(
    expr: Expr,
    domains: Mapping[str, Domain],
    fixed: Mapping[str, Value],
    compiled: Callable[[Expr], Evaluator],
) -> dict[str, frozenset[Value]] | None:
    """For each variable, the values it can have where `expr` holds (with `fixed` values
    taken as given), conjunct by conjunct; a conjunct over too many assignments is left out.
    None when some conjunct holds nowhere."""
    allowed: dict[str, frozenset[Value]] = {}
    for part in _conjuncts(expr):
        names = sorted(variables_of(part) - fixed.keys())
        if math.prod(len(domains[n].values()) for n in names) > ENUMERATE_UP_TO:
            continue
        test = compiled(part)
        seen: dict[str, set[Value]] = {n: set() for n in names}
        any_holds = False
        for values in itertools.product(*(domains[n].values() for n in names)):
            state = {**fixed, **dict(zip(names, values, strict=True))}
            if test(state):
                any_holds = True
                for n, v in zip(names, values, strict=True):
                    seen[n].add(v)
        if not any_holds:
            return None
        for n, values_seen in seen.items():
            allowed[n] = allowed.get(n, frozenset(values_seen)) & frozenset(values_seen)
            if not allowed[n]:
                return None
    return allowed


def _conjuncts(expr: Expr) -> list[Expr]:
    if isinstance(expr, Binary) and expr.op == "&&":
        return [*_conjuncts(expr.left), *_conjuncts(expr.right)]
    return [expr]


def lm_cut(
    size: int,
    initial: Sequence[int],
    goal: Sequence[int],
    actions: Sequence[_Action],
    costs: Sequence[float],
) -> int | None:
    """The LM-cut heuristic of a STRIPS task with facts 0..size-1 (None: unreachable)."""
    start, end = size, size + 1  # the artificial initial and goal facts
    acts = [
        *(_Action(a.pre or (start,), a.add) for a in actions),
        _Action((start,), tuple(initial)),
        _Action(tuple(goal) or (start,), (end,)),
    ]
    cost = [*costs, 0.0, 0.0]
    achievers: list[list[int]] = [[] for _ in range(size + 2)]
    users: list[list[int]] = [[] for _ in range(size + 2)]
    for i, a in enumerate(acts):
        for q in a.add:
            achievers[q].append(i)
        for p in set(a.pre):
            users[p].append(i)
    total = 0.0
    while True:
        h = _hmax(size + 2, start, acts, cost, users)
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


def _hmax(
    size: int, start: int, acts: Sequence[_Action], cost: Sequence[float], users: list[list[int]]
) -> list[float]:
    """h^max of every fact from `start` (Dijkstra over the actions' last preconditions)."""
    h = [math.inf] * size
    waiting = [len(set(a.pre)) for a in acts]
    h[start] = 0.0
    queue = [(0.0, start)]
    settled = [False] * size
    while queue:
        value, fact = heapq.heappop(queue)
        if settled[fact]:
            continue
        settled[fact] = True
        for i in users[fact]:
            waiting[i] -= 1
            if waiting[i] == 0:
                reached = value + cost[i]  # `fact` is the last (largest) precondition
                for q in acts[i].add:
                    if reached < h[q]:
                        h[q] = reached
                        heapq.heappush(queue, (reached, q))
    return h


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
    acts: Sequence[_Action],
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
