"""The delete relaxation of a model: facts, and transitions as actions that only add them.

A planning problem's relaxation is easier than the problem itself in every respect, so what
it says cannot be reached cannot be, and its plans' lengths say how far a goal is: the
lower bound of optimal mode (`seqplan.lower_bound`) and the heuristic that guides fast
mode's greedy search (`seqplan.heuristic_search`) are both computed on it.

What is relaxed:
- a variable may hold several values at once, and never loses one (delete relaxation);
- a transition needs only what its guard says about each variable on its own (the guard's
  projection onto it, computed exactly for small domains, else dropped); extracted guards,
  forbidden states, stability of the goal, frozen variables and switched-off transitions
  are left out;
- an assignment whose value depends on variables becomes one copy per value of them (when
  few), or adds every value of its target.
"""

from __future__ import annotations

import heapq
import itertools
import math
from collections.abc import Callable, Collection, Iterable, Mapping, Sequence
from dataclasses import dataclass

from seqplan.domains import Domain, Value
from seqplan.expr import Action, Binary, Expr, variables_of
from seqplan.system import Evaluator, System, compile_expr

ENUMERATE_UP_TO = 4096
"""Assignments tried when projecting a guard's conjunct onto its variables."""
COPIES_UP_TO = 64
"""Values of the variables an assignment reads, each its own copy of the transition."""


@dataclass(frozen=True)
class RelaxedAction:
    pre: tuple[int, ...]
    add: tuple[int, ...]
    transition: int = -1
    """The index of the transition it is a copy of in `System.transitions` (-1: none, a
    fact's free consequence)."""


class RelaxedTask:
    """Facts (a variable's value, or "one of these values") and the actions over them, with
    the indices a search over them needs; built once per system, grown by `condition`."""

    def __init__(self, system: System) -> None:
        self.domains: Mapping[str, Domain] = system.domains
        self.ids: dict[tuple[str, object], int] = {}
        self.actions: list[RelaxedAction] = []
        self.costs: list[float] = []
        self.users: list[list[int]] = []
        """For each fact, the actions that need it."""
        self.needs: list[int] = []
        """For each action, how many different facts it needs."""
        self.copies: list[list[int]] = [[] for _ in system.transitions]
        """For each transition, its actions."""
        self._compiled: dict[Expr, Evaluator] = {}
        for index, t in enumerate(system.transitions):
            self._add_transition(index, t.transition.guard, t.transition.actions)

    @property
    def size(self) -> int:
        return len(self.ids)

    def facts_of(self, state: Mapping[str, Value]) -> list[int]:
        """The facts that hold in a state."""
        return [self.fact(name, value) for name, value in state.items()]

    def fact(self, name: str, value: Value) -> int:
        return self._id((name, value))

    def _id(self, key: tuple[str, object]) -> int:
        found = self.ids.get(key)
        if found is None:
            found = self.ids[key] = len(self.ids)
            self.users.append([])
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

    def _add(
        self, pre: tuple[int, ...], add: tuple[int, ...], cost: float, transition: int = -1
    ) -> None:
        index = len(self.actions)
        self.actions.append(RelaxedAction(pre, add, transition))
        self.costs.append(cost)
        needed = set(pre)
        for fact in needed:
            self.users[fact].append(index)
        self.needs.append(len(needed))
        if transition >= 0:
            self.copies[transition].append(index)

    def condition(self, expr: Expr, fixed: Mapping[str, Value] | None = None) -> list[int] | None:
        """Facts every state where `expr` holds has (None: it holds nowhere)."""
        projected = _projection(expr, self.domains, fixed or {}, self.compiled)
        if projected is None:
            return None
        facts = [self.one_of(name, values) for name, values in projected.items()]
        return [f for f in facts if f is not None]

    def _add_transition(self, index: int, guard: Expr, assigned: Sequence[Action]) -> None:
        reads = sorted(
            frozenset().union(*(variables_of(a.value) for a in assigned if a.value is not None))
        )
        if math.prod(len(self.domains[r].values()) for r in reads) > COPIES_UP_TO:
            self._copy(index, guard, assigned, {})
            return
        for values in itertools.product(*(self.domains[r].values() for r in reads)):
            self._copy(index, guard, assigned, dict(zip(reads, values, strict=True)))

    def _copy(
        self, index: int, guard: Expr, assigned: Sequence[Action], fixed: dict[str, Value]
    ) -> None:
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
        self._add(tuple(dict.fromkeys(pre)), tuple(dict.fromkeys(add)), 1.0, index)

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


@dataclass(frozen=True)
class Costs:
    """What `cheapest` found: each fact's cost, the action that reached it at that cost
    (-1: none, a fact given), and each action's cost (inf: never applicable)."""

    fact: list[float]
    supporter: list[int]
    action: list[float]


def cheapest(
    size: int,
    actions: Sequence[RelaxedAction],
    costs: Sequence[float],
    users: Sequence[Sequence[int]],
    needs: Sequence[int],
    given: Iterable[int],
    combine: Callable[[Iterable[float]], float],
    off: Collection[int] = (),
) -> Costs:
    """The cost of reaching each of `size` facts from the `given` ones, an action costing its
    own cost plus `combine` of its preconditions' (max: h_max, sum: h_add), by a
    generalized Dijkstra: an action is applied once its last precondition is settled
    (`needs`: how many different preconditions each has). Actions in `off` are never
    applied. The greedy search calls it once per state it expands, so its loop is inlined."""
    fact = [math.inf] * size
    supporter = [-1] * size
    action = [math.inf] * len(actions)
    waiting = list(needs)
    of = fact.__getitem__
    push, pop = heapq.heappush, heapq.heappop
    start = sorted(set(given))
    for f in start:
        fact[f] = 0.0
    queue = [(0.0, f) for f in start]  # sorted and all equal: already a heap
    ready = [i for i, n in enumerate(waiting) if n == 0]  # needing nothing
    settled = [False] * size
    while True:
        for i in ready:
            if i in off:
                continue
            a = actions[i]
            reached = costs[i] + (combine(map(of, a.pre)) if a.pre else 0.0)
            action[i] = reached
            for q in a.add:
                if reached < fact[q]:
                    fact[q] = reached
                    supporter[q] = i
                    push(queue, (reached, q))
        ready = []
        while queue and not ready:
            _, f = pop(queue)
            if settled[f]:
                continue
            settled[f] = True
            for i in users[f]:
                waiting[i] -= 1
                if not waiting[i]:
                    ready.append(i)
        if not ready:
            return Costs(fact, supporter, action)
