"""A model's states as BDDs (dd's CUDD), for guard extraction.

Each variable is binary-encoded (with a second set of bits for the new values of free
actions); predicates become BDDs over those bits; the states from which a transition leads
into a set are that set with the transition's right-hand sides substituted for its targets,
a free action an existential choice. Symbolic throughout: no state is enumerated.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

from seqplan.backends.cudd import cudd
from seqplan.domains import BoolDomain, Domain, Value
from seqplan.expr import ARITH_OPS, Binary, Const, Expr, Not, Var
from seqplan.model import Model, Transition

Function = Any
"""A BDD node of dd.cudd (untyped)."""
MEMORY_ESTIMATE = 2**28
INITIAL_CACHE = 2**12
"""CUDD's defaults (1 GiB, 262,144 cache slots) cost 12-15 ms to set up, more than a small
model's whole extraction; from these the cache grows as it is used."""


class Encoding:
    """Model variables as bits of one BDD manager, and expressions as BDDs."""

    def __init__(self, model: Model) -> None:
        self.bdd = cudd.BDD(memory_estimate=MEMORY_ESTIMATE, initial_cache_size=INITIAL_CACHE)
        # the declaration order follows the resources, and each specification's sets stay
        # over a few of them; CUDD's dynamic reordering only costs time there (0.35 s
        # against 0.57 s for the bolt cell 6×10's forbidden set)
        self.bdd.configure(reordering=False)
        self.domains: dict[str, Domain] = {n: v.domain for n, v in model.variables.items()}
        self.bits: dict[str, list[str]] = {}
        self.spare: dict[str, list[str]] = {}
        for index, (name, domain) in enumerate(self.domains.items()):
            width = max(1, math.ceil(math.log2(domain.size())))
            self.bits[name] = [f"v{index}_{k}" for k in range(width)]
            self.spare[name] = [f"w{index}_{k}" for k in range(width)]
            self.bdd.declare(*self.bits[name], *self.spare[name])
        self._valid_of = {name: self._valid(name, self.bits[name]) for name in self.domains}
        self.valid = self.valid_of(self.domains)
        self._steps: dict[int, tuple[Transition, _Step]] = {}
        self._literals_of: dict[str, dict[Value, Function]] = {}

    def valid_of(self, names: Iterable[str]) -> Function:
        """The states where the variables `names` hold codes of values of their domains."""
        return bdd_and(self.bdd, (self._valid_of[name] for name in names))

    def holds(self, u: Function, state: Mapping[str, Value]) -> bool:
        """Whether the state (every variable `u` depends on given) lies in `u`."""
        assignment = {}
        for name, value in state.items():
            if isinstance(self.domains[name], BoolDomain):
                assignment[self.bits[name][0]] = bool(value)
            else:
                code = self.code(name, value)
                assignment.update((b, bool(code >> k & 1)) for k, b in enumerate(self.bits[name]))
        return bool(self.bdd.let(assignment, u) == self.bdd.true)

    @cached_property
    def owner(self) -> dict[str, str]:
        """The variable each bit encodes."""
        return {bit: name for name, bits in self.bits.items() for bit in bits}

    def code(self, name: str, value: Value) -> int:
        return self.domains[name].index(value)  # constant time: called once per value

    def _cube(self, bits: Sequence[str], number: int) -> Function:
        u = self.bdd.true
        for k, bit in enumerate(bits):
            var = self.bdd.var(bit)
            u &= var if number >> k & 1 else ~var
        return u

    def _valid(self, name: str, bits: Sequence[str]) -> Function:
        size = self.domains[name].size()
        if size == 2 ** len(bits):
            return self.bdd.true
        return bdd_or(self.bdd, (self._cube(bits, n) for n in range(size)))

    def equals(self, name: str, value: Value, *, spare: bool = False) -> Function:
        domain = self.domains[name]
        if not domain.contains(value):
            return self.bdd.false
        bits = self.spare[name] if spare else self.bits[name]
        if isinstance(domain, BoolDomain):
            var = self.bdd.var(bits[0])
            return var if value else ~var
        return self._cube(bits, self.code(name, value))

    def values(self, expr: Expr) -> dict[Value, Function]:
        """For each value the expression can take, the states where it does."""
        if isinstance(expr, Const):
            return {expr.value: self.bdd.true}
        if isinstance(expr, Var):
            return self._literals(expr.name)
        if isinstance(expr, Binary) and expr.op in ARITH_OPS:
            combined: dict[Value, Function] = {}
            for a, la in self.values(expr.left).items():
                for b, lb in self.values(expr.right).items():
                    assert isinstance(a, int) and isinstance(b, int)
                    v = a + b if expr.op == "+" else a - b
                    combined[v] = combined.get(v, self.bdd.false) | (la & lb)
            return combined
        p = self.pred(expr)
        return {True: p, False: ~p}

    def _literals(self, name: str) -> dict[Value, Function]:
        """Each value of the variable, as the states where it holds: built once, since every
        expression over the variable asks for them (callers do not change the dict)."""
        found = self._literals_of.get(name)
        if found is None:
            found = {v: self.equals(name, v) for v in self.domains[name].values()}
            self._literals_of[name] = found
        return found

    def pred(self, expr: Expr) -> Function:
        if isinstance(expr, Const):
            return self.bdd.true if expr.value else self.bdd.false
        if isinstance(expr, Var):
            return self.values(expr).get(True, self.bdd.false)
        if isinstance(expr, Not):
            return ~self.pred(expr.operand)
        assert isinstance(expr, Binary)
        op = expr.op
        if op in ("&&", "||", "->", "<->"):
            a, b = self.pred(expr.left), self.pred(expr.right)
            if op == "&&":
                return a & b
            if op == "||":
                return a | b
            if op == "->":
                return ~a | b
            return self.bdd.apply("equiv", a, b)
        left, right = self.values(expr.left), self.values(expr.right)
        if op in ("==", "!="):
            equal = bdd_or(self.bdd, (la & right[v] for v, la in left.items() if v in right))
            return equal if op == "==" else ~equal
        tests = {"<": int.__lt__, "<=": int.__le__, ">": int.__gt__, ">=": int.__ge__}
        test = tests[op]
        return bdd_or(
            self.bdd,
            (
                la & lb
                for a, la in left.items()
                for b, lb in right.items()
                if isinstance(a, int) and isinstance(b, int) and test(a, b)
            ),
        )

    # transitions ---------------------------------------------------------------------------

    def enabled(self, t: Transition) -> Function:
        """The guard holds and every fixed right-hand side is inside its target's domain."""
        return self._step(t).enabled

    def _step(self, t: Transition) -> _Step:
        """What taking `t` means as BDDs, built once per transition: a fixed point asks for
        the same transitions over and over."""
        known = self._steps.get(id(t))
        if known is not None and known[0] is t:
            return known[1]
        step = self._build_step(t)
        self._steps[id(t)] = (t, step)
        return step

    def _build_step(self, t: Transition) -> _Step:
        enabled = self.pred(t.guard)
        substitution: dict[str, Function] = {}
        for action in t.actions:
            if action.value is None:
                continue
            domain = self.domains[action.target]
            options = [
                (v, lit) for v, lit in self.values(action.value).items() if domain.contains(v)
            ]
            enabled &= bdd_or(self.bdd, (lit for _, lit in options))
            for k, bit in enumerate(self.bits[action.target]):
                if isinstance(domain, BoolDomain):
                    substitution[bit] = bdd_or(self.bdd, (lit for v, lit in options if v))
                else:
                    substitution[bit] = bdd_or(
                        self.bdd,
                        (lit for v, lit in options if self.code(action.target, v) >> k & 1),
                    )
        free = [a.target for a in t.actions if a.value is None]
        renaming = {
            b: self.bdd.var(s)
            for x in free
            for b, s in zip(self.bits[x], self.spare[x], strict=True)
        }
        choices = bdd_and(self.bdd, (self._valid(x, self.spare[x]) for x in free))
        spare = [s for x in free for s in self.spare[x]]
        return _Step(enabled, renaming, substitution, choices, spare)

    def changes(self, t: Transition) -> Function:
        """Taking t would change the state (SEMANTICS §2: where it would not, t is not
        enabled, so nothing needs guarding there)."""
        u = self.bdd.false
        for action in t.actions:
            if action.value is None:
                if self.domains[action.target].size() > 1:
                    return self.bdd.true
                continue
            current = self.values(Var(action.target))
            for v, lit in self.values(action.value).items():
                if v in current:
                    u |= lit & ~current[v]
        return u

    def after(self, t: Transition, target_set: Function) -> Function:
        """The states from which some way of taking t leads into `target_set` (t's guard not
        included)."""
        step = self._step(t)
        u = target_set
        if step.renaming:  # the free targets' new values: fresh bits, chosen at the end
            u = self.bdd.let(step.renaming, u)
        if step.substitution:
            u = self.bdd.let(step.substitution, u)
        if step.spare:
            u = self.bdd.exist(step.spare, u & step.choices)
        return u


@dataclass(frozen=True)
class _Step:
    """A transition as BDD operations: where it is enabled, and how to take a set back
    through it (free targets renamed to spare bits, fixed ones substituted, the spare bits'
    valid choices quantified)."""

    enabled: Function
    renaming: dict[str, Function]
    substitution: dict[str, Function]
    choices: Function
    spare: list[str]


def bdd_or(bdd: Any, items: Iterable[Function]) -> Function:
    """The disjunction, combined in pairs: a left fold over functions of the variables in
    declaration order rebuilds the growing result at every step (quadratic)."""
    return _balanced(list(items), bdd.false, lambda a, b: a | b)


def bdd_and(bdd: Any, items: Iterable[Function]) -> Function:
    """The conjunction, combined in pairs (see `bdd_or`)."""
    return _balanced(list(items), bdd.true, lambda a, b: a & b)


def _balanced(items: list[Function], empty: Function, op: Any) -> Function:
    if not items:
        return empty
    while len(items) > 1:
        paired = [op(items[k], items[k + 1]) for k in range(0, len(items) - 1, 2)]
        if len(items) % 2:
            paired.append(items[-1])
        items = paired
    return items[0]
