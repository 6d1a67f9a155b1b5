"""A model's states as BDDs (dd's CUDD), for guard extraction.

Each variable is binary-encoded (with a second set of bits for the new values of free
actions); predicates become BDDs over those bits; the states from which a transition leads
into a set are that set with the transition's right-hand sides substituted for its targets,
a free action an existential choice. Symbolic throughout: no state is enumerated.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from functools import cached_property
from typing import Any

from seqplan.backends.cudd import cudd
from seqplan.domains import BoolDomain, Domain, Value
from seqplan.expr import ARITH_OPS, Binary, Const, Expr, Not, Var
from seqplan.model import Model, Transition

Function = Any
"""A BDD node of dd.cudd (untyped)."""


class Encoding:
    """Model variables as bits of one BDD manager, and expressions as BDDs."""

    def __init__(self, model: Model) -> None:
        self.bdd = cudd.BDD()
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
            return {v: self.equals(expr.name, v) for v in self.domains[expr.name].values()}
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
        u = self.pred(t.guard)
        for action in t.actions:
            if action.value is not None:
                domain = self.domains[action.target]
                u &= bdd_or(
                    self.bdd,
                    (lit for v, lit in self.values(action.value).items() if domain.contains(v)),
                )
        return u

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
        free = [a.target for a in t.actions if a.value is None]
        u = target_set
        if free:  # the free targets' new values: fresh bits, chosen at the end
            u = self.bdd.let(
                {
                    b: self.bdd.var(s)
                    for x in free
                    for b, s in zip(self.bits[x], self.spare[x], strict=True)
                },
                u,
            )
        substitution: dict[str, Function] = {}
        for action in t.actions:
            if action.value is None:
                continue
            domain = self.domains[action.target]
            options = [
                (v, lit) for v, lit in self.values(action.value).items() if domain.contains(v)
            ]
            bits = self.bits[action.target]
            for k, bit in enumerate(bits):
                if isinstance(domain, BoolDomain):
                    substitution[bit] = bdd_or(self.bdd, (lit for v, lit in options if v))
                else:
                    substitution[bit] = bdd_or(
                        self.bdd,
                        (lit for v, lit in options if self.code(action.target, v) >> k & 1),
                    )
        if substitution:
            u = self.bdd.let(substitution, u)
        if free:
            spare = [s for x in free for s in self.spare[x]]
            choices = self.bdd.true
            for x in free:
                choices &= self._valid(x, self.spare[x])
            u = self.bdd.exist(spare, u & choices)
        return u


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
