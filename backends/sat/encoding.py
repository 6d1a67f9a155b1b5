"""The unrolled transition relation as clauses: bounded model checking per SEMANTICS §9.

One `Unrolling` per model and mode, grown a layer at a time and kept: the initial state, the
goal, the transitions switched off and the frozen variables are all assumptions, so a replan
from a new state is incremental solving on the same solver, not a new encoding.

States are one-hot (booleans one literal); expressions are Tseitin gates, cached per layer.
Steps are sequential (one transition each up to the horizon: optimal mode, checking) or
parallel (a set of transitions that can be applied one after another in any order without
disturbing each other, the specifications or the automatic transitions: fast mode).
"""

from __future__ import annotations

import itertools
import operator
import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from functools import cached_property

from pysat.card import CardEnc, EncType

from seqplan.backends.sat.gates import Gates
from seqplan.domains import BoolDomain, Domain, Value
from seqplan.expr import ARITH_OPS, Binary, Const, Expr, Not, Var, variables_of
from seqplan.model import TransitionKind
from seqplan.protocols import CancelToken
from seqplan.system import CompiledTransition, System, reads_of

COMMUTING_UP_TO = 400
"""Models with more transitions get no commuting-pair clauses (`Unrolling.commuting`)."""
SLICE = 20_000
"""Conflicts per slice of a long solve."""

Subst = Mapping[str, Expr]
"""Variables replaced by expressions over the same layer: the state after a transition."""

_ORDER: dict[str, Callable[[int, int], bool]] = {
    "<": operator.lt,
    "<=": operator.le,
    ">": operator.gt,
    ">=": operator.ge,
}


class Unrolling(Gates):
    """States 0..n and the steps between them, as clauses on one incremental solver."""

    def __init__(
        self, system: System, *, parallel: bool, solver: str = "glucose4", recovery: bool = False
    ) -> None:
        self.system = system
        self.parallel = parallel
        self.recovery = recovery
        """Whether start states may be forbidden (a recovery, or a check from any state)."""
        self.top = 0
        self.solver = self._start_solver(solver)
        self.true = self._new()
        self.solver.add_clause([self.true])
        self.states = 0
        self.steps = 0
        self.switch = {t.name: self._new() for t in system.transitions}
        """`on_t`: assumed true unless the transition is switched off."""
        self._frozen: dict[str, int] = {}
        self._goals: dict[tuple[Expr, int], int] = {}
        self._completions: dict[tuple[str, int], int] = {}
        self._choices: dict[tuple[tuple[str, ...], int], int] = {}
        self._gates: dict[tuple[object, ...], int] = {}
        self._exprs: dict[tuple[Expr, int, tuple[tuple[str, Expr], ...]], int] = {}
        self._vars: dict[tuple[str, Value, int], int] = {}
        self._acts: dict[tuple[str, int], int] = {}
        self._changes: dict[tuple[str, int], int] = {}
        self._urgent: list[int] = []
        self._taken: list[int] = []
        self.clauses = 0
        self._analyse()

    # static analysis ---------------------------------------------------------------------

    def _analyse(self) -> None:
        ts = self.system.transitions
        self.writers: dict[str, list[str]] = {x: [] for x in self.system.variables}
        self.readers: dict[str, list[str]] = {x: [] for x in self.system.variables}
        for t in ts:
            for x in t.transition.writes:
                self.writers[x].append(t.name)
            for x in self.system.reads(t.transition):
                self.readers[x].append(t.name)
        automatic_reads = [reads_of(a.transition) for a in self.system.automatic]
        self.triggers = [
            t.name for t in ts if any(t.transition.writes & reads for reads in automatic_reads)
        ]
        """Transitions whose writes may enable or disable an automatic transition."""
        groups: list[list[str]] = []
        for spec in self.system.specs:
            names = variables_of(spec.predicate)
            groups.append(sorted({w for x in names for w in self.writers[x]}))
        for reads in automatic_reads:
            groups.append(sorted({w for x in reads for w in self.writers[x]}))
        pairs: set[tuple[str, str]] = set()
        for x in self.system.variables:
            for w in self.writers[x]:
                for r in self.readers[x]:
                    if w != r:
                        pairs.add((min(w, r), max(w, r)))
        self.exclusive_groups = [g for g in dict.fromkeys(map(tuple, groups)) if len(g) > 1]
        """Sets of transitions of which at most one may be in a parallel step."""
        self.exclusive_pairs = sorted(pairs)

    @cached_property
    def commuting(self) -> list[tuple[str, str]]:
        """Pairs (first, second), ordered by name, that may be swapped when adjacent in a
        sequential plan without changing what it does: they touch no common variable,
        specification or automatic transition, are of the same urgency class, and the
        first enables no automatic transition. Plans take them in this order only, which
        keeps every plan length and prunes the interleavings a deepening search refutes.

        Only sequential plans use them, and only up to `COMMUTING_UP_TO` transitions: the
        pairs grow with the square of the model, a clause each per step, and they only
        speed a search up (without them it finds the same plans)."""
        if len(self.system.transitions) > COMMUTING_UP_TO:
            return []
        dependent = set(self.exclusive_pairs)
        for group in self.exclusive_groups:
            dependent.update(itertools.combinations(sorted(group), 2))
        triggers = set(self.triggers)
        ts = self.system.transitions
        found = []
        for a, b in itertools.combinations(ts, 2):
            pair = (min(a.name, b.name), max(a.name, b.name))
            if pair in dependent:
                continue
            first, second = sorted((a, b), key=lambda t: t.name)
            automatic = first.kind is TransitionKind.AUTOMATIC
            if automatic != (second.kind is TransitionKind.AUTOMATIC):
                continue
            if not automatic and first.name in triggers:
                continue
            found.append((first.name, second.name))
        return found

    # literals and gates ------------------------------------------------------------------

    def lit(self, name: str, value: Value, i: int) -> int:
        """The literal `name == value` in state i."""
        domain = self.system.domains[name]
        if isinstance(domain, BoolDomain):
            base = self._vars[(name, True, i)]
            return base if value else -base
        if not domain.contains(value):
            return -self.true
        return self._vars[(name, value, i)]

    def act(self, name: str, i: int) -> int:
        """The literal "transition `name` is taken in step i" (from state i to i+1)."""
        return self._acts[(name, i)]

    def _iff(self, a: int, b: int) -> int:
        return self._or([self._and([a, b]), self._and([-a, -b])])

    # expressions -------------------------------------------------------------------------

    def values(self, expr: Expr, i: int, subst: Subst | None = None) -> dict[Value, int]:
        """For each value the expression can take in state i, the literal that it does."""
        if isinstance(expr, Const):
            return {expr.value: self.true}
        if isinstance(expr, Var):
            if subst is not None and expr.name in subst:
                return self.values(subst[expr.name], i)
            domain = self.system.domains.get(expr.name)
            assert domain is not None, expr.name
            return {v: self.lit(expr.name, v, i) for v in domain.values()}
        if isinstance(expr, Binary) and expr.op in ARITH_OPS:
            left, right = self.values(expr.left, i, subst), self.values(expr.right, i, subst)
            combined: dict[Value, list[int]] = {}
            for (a, la), (b, lb) in itertools.product(left.items(), right.items()):
                assert isinstance(a, int) and isinstance(b, int)
                value = a + b if expr.op == "+" else a - b
                combined.setdefault(value, []).append(self._and([la, lb]))
            return {v: self._or(ls) for v, ls in combined.items()}
        p = self.pred(expr, i, subst)
        return {True: p, False: -p}

    def pred(self, expr: Expr, i: int, subst: Subst | None = None) -> int:
        """The literal "the predicate holds in state i" (after `subst`, if given)."""
        key = (expr, i, tuple(sorted(subst.items())) if subst else ())
        found = self._exprs.get(key)
        if found is None:
            found = self._pred(expr, i, subst)
            self._exprs[key] = found
        return found

    def _pred(self, expr: Expr, i: int, subst: Subst | None) -> int:
        if isinstance(expr, Const):
            return self.true if expr.value else -self.true
        if isinstance(expr, Var):
            return self.values(expr, i, subst).get(True, -self.true)
        if isinstance(expr, Not):
            return -self.pred(expr.operand, i, subst)
        assert isinstance(expr, Binary)
        op = expr.op
        if op in ("&&", "||", "->", "<->"):
            a, b = self.pred(expr.left, i, subst), self.pred(expr.right, i, subst)
            if op == "&&":
                return self._and([a, b])
            if op == "||":
                return self._or([a, b])
            if op == "->":
                return self._or([-a, b])
            return self._iff(a, b)
        left, right = self.values(expr.left, i, subst), self.values(expr.right, i, subst)
        if op in ("==", "!="):
            equal = self._or(self._and([la, right[v]]) for v, la in left.items() if v in right)
            return equal if op == "==" else -equal
        test = _ORDER[op]
        return self._or(
            self._and([la, lb])
            for (a, la), (b, lb) in itertools.product(left.items(), right.items())
            if isinstance(a, int) and isinstance(b, int) and test(a, b)
        )

    def in_domain(self, t: CompiledTransition, i: int) -> int:
        """Every fixed action of t yields a value inside its target's domain, in state i."""
        outside = []
        for action in t.transition.actions:
            if action.value is None:
                continue
            domain = self.system.domains[action.target]
            outside += [
                lit for v, lit in self.values(action.value, i).items() if not domain.contains(v)
            ]
        return -self._or(outside)

    def can_change(self, t: CompiledTransition, i: int) -> int:
        """Taking t in state i would change the state (SEMANTICS §2: else not enabled)."""
        options = []
        for action in t.transition.actions:
            if action.value is None:
                if self.system.domains[action.target].size() > 1:
                    return self.true
                continue
            current = self.values(Var(action.target), i)
            options += [
                self._and([lit, -current[v]])
                for v, lit in self.values(action.value, i).items()
                if v in current
            ]
        return self._or(options)

    def enabled(self, t: CompiledTransition, i: int) -> int:
        return self._and(
            [
                self.switch[t.name],
                self.pred(t.transition.guard, i),
                self.in_domain(t, i),
                self.can_change(t, i),
            ]
        )

    # layers ------------------------------------------------------------------------------

    def ensure(self, horizon: int) -> None:
        """Encode states 0..horizon and the steps between them."""
        while self.states <= horizon:
            self._state(self.states)
            self.states += 1
        while self.steps < horizon:
            self._step(self.steps)
            self.steps += 1

    def _state(self, i: int) -> None:
        for name, domain in self.system.domains.items():
            if isinstance(domain, BoolDomain):
                self._vars[(name, True, i)] = self._new()
                continue
            lits = []
            for v in domain.values():
                self._vars[(name, v, i)] = lit = self._new()
                lits.append(lit)
            self._exactly_one(lits)
        for spec in self.system.specs:
            self._assert(spec.predicate, i)

        forbidden = self.system.forbidden_beyond_specs  # the specifications hold anyway
        if forbidden is not None and not self.recovery:
            # guard extraction's forbidden states, once per state, as clauses the solver
            # simplifies with: equivalent to every controlled step's extracted guard, since
            # from an allowed state the world never leads into a forbidden one
            self._assert(forbidden, i, holds=False)
        urgent = self._new()
        for a in self.system.automatic:
            self._add([-self.enabled(a, i), urgent])
        # `urgent` is true where an automatic transition is enabled (and may be where none
        # is: that only forbids more); non-automatic steps from state i are then excluded
        self._urgent.append(urgent)

    def _assert(self, expr: Expr, i: int, holds: bool = True) -> None:
        """Clauses saying that `expr` holds in state i (or, with `holds` off, that it does
        not), made for the formula's top: a conjunction part by part, a disjunction as one
        clause of its parts' literals. A unit clause on the whole formula's gate says the
        same, with a gate for every operator on the way down and both directions of each."""
        if isinstance(expr, Not):
            self._assert(expr.operand, i, not holds)
            return
        if isinstance(expr, Binary):
            op = expr.op
            if op == ("&&" if holds else "||"):
                for part in _operands(expr, op):
                    self._assert(part, i, holds)
                return
            if op == ("||" if holds else "&&"):
                sign = 1 if holds else -1
                self._add([sign * self.pred(part, i) for part in _operands(expr, op)])
                return
            if op == "->":
                if holds:
                    self._add([-self.pred(expr.left, i), self.pred(expr.right, i)])
                else:
                    self._assert(expr.left, i)
                    self._assert(expr.right, i, holds=False)
                return
        found = self.pred(expr, i)
        self._add([found if holds else -found])

    def _exactly_one(self, lits: Sequence[int], extra: Sequence[int] = ()) -> None:
        self._add([*extra, *lits])
        self._at_most_one(lits, extra)

    def _at_most_one(self, lits: Sequence[int], extra: Sequence[int] = ()) -> None:
        if len(lits) <= 5:
            for a, b in itertools.combinations(lits, 2):
                self._add([*extra, -a, -b])
            return
        encoded = CardEnc.atmost(list(lits), bound=1, top_id=self.top, encoding=EncType.seqcounter)
        self.top = max(self.top, int(encoded.nv))
        for clause in encoded.clauses:
            self._add([*extra, *clause])

    def _step(self, i: int) -> None:
        system = self.system
        acts: dict[str, int] = {}
        for t in system.transitions:
            acts[t.name] = self._acts[(t.name, i)] = a = self._new()
            self._add([-a, self.switch[t.name]])
            self._add([-a, self.pred(t.transition.guard, i)])
            for action in t.transition.actions:
                if action.value is None:
                    continue
                domain = system.domains[action.target]
                for v, lit in self.values(action.value, i).items():
                    if domain.contains(v):
                        self._add([-a, -lit, self.lit(action.target, v, i + 1)])
                    else:
                        self._add([-a, -lit])
            # in the actions' order: a set's order changes with the hash seed, and with it the
            # solver's variables and the plan it finds
            targets = dict.fromkeys(action.target for action in t.transition.actions)
            self._add([-a, *(self._differs(x, i) for x in targets)])
        for name, domain in system.domains.items():
            movers = [acts[w] for w in self.writers[name]]
            for v in _frame_values(domain):
                before, after = self.lit(name, v, i), self.lit(name, v, i + 1)
                self._add([*movers, -before, after])
                if isinstance(domain, BoolDomain):
                    self._add([*movers, before, -after])
        for name, switch in self._frozen.items():
            self._freeze_step(name, switch, i)
        self._stay_allowed(i, acts)
        urgent = self._urgent[i]
        others = [
            acts[t.name] for t in system.transitions if t.kind is not TransitionKind.AUTOMATIC
        ]
        for a in others:
            self._add([-urgent, -a])
        if not self.parallel:
            # one transition, at the steps a problem's horizon takes (`taken`); the steps after
            # it (encoded for a longer horizon before) may stand still, so a shorter problem
            # needs no continuation of the layers that happen to be there
            self._at_most_one(list(acts.values()))
            taken = self._new()
            self._taken.append(taken)
            self._add([-taken, *acts.values()])
            if i > 0:  # of two commuting steps in a row, the first by name goes first
                for first, second in self.commuting:
                    self._add([-self._acts[(second, i - 1)], -acts[first]])
            return
        for w, r in self.exclusive_pairs:
            self._add([-acts[w], -acts[r]])
        for group in self.exclusive_groups:
            self._at_most_one([acts[n] for n in group])
        if self.triggers and others:
            busy = self._new()
            for a in others:
                self._add([-a, busy])
            if len(self.triggers) > 1:
                # the next state has an automatic transition enabled: at most one step of this
                # round may have caused it, and the linearization puts that one last
                next_urgent = self._urgent[i + 1]
                self._at_most_one([acts[n] for n in self.triggers], [-busy, -next_urgent])

    def _stay_allowed(self, i: int, acts: dict[str, int]) -> None:
        """In a recovery unrolling (the start may be forbidden): a step ends in a forbidden
        state only if it started in one and took no controlled transition, which is what the
        extracted guards say; out of a forbidden state, one transition at a time."""
        forbidden = self.system.forbidden_beyond_specs  # the specifications hold anyway
        if forbidden is None or not self.recovery:
            return
        before, after = self.pred(forbidden, i), self.pred(forbidden, i + 1)
        self._add([-after, before])
        for t in self.system.transitions:
            if t.kind is TransitionKind.CONTROLLED:
                self._add([-after, -acts[t.name]])
        if self.parallel:
            self._at_most_one(list(acts.values()), [-before])

    def _differs(self, name: str, i: int) -> int:
        """The literal "the variable changes in step i", made once: every transition that
        writes it asks (the gates' own cache would answer the same, after sorting)."""
        key = (name, i)
        found = self._changes.get(key)
        if found is None:
            domain = self.system.domains[name]
            if isinstance(domain, BoolDomain):
                found = -self._iff(self.lit(name, True, i), self.lit(name, True, i + 1))
            else:
                found = self._or(
                    self._and([self.lit(name, v, i), -self.lit(name, v, i + 1)])
                    for v in domain.values()
                )
            self._changes[key] = found
        return found

    def _freeze_step(self, name: str, switch: int, i: int) -> None:
        domain = self.system.domains[name]
        for v in _frame_values(domain):
            before, after = self.lit(name, v, i), self.lit(name, v, i + 1)
            self._add([-switch, -before, after])
            if isinstance(domain, BoolDomain):
                self._add([-switch, before, -after])

    # selectors for one problem -----------------------------------------------------------

    def taken(self, k: int) -> list[int]:
        """Assume these literals for: each of the steps 0..k-1 takes a transition (sequential
        unrollings; a parallel round may be empty)."""
        self.ensure(k)
        return [] if self.parallel else self._taken[:k]

    def frozen(self, name: str) -> int:
        """Assume this literal to forbid every step to change the variable."""
        switch = self._frozen.get(name)
        if switch is None:
            switch = self._frozen[name] = self._new()
            for i in range(self.steps):
                self._freeze_step(name, switch, i)
        return switch

    def goal(self, goal: Expr, k: int) -> int:
        """Assume this literal for: the goal holds in state k and is stable there."""
        key = (goal, k)
        selector = self._goals.get(key)
        if selector is not None:
            return selector
        self.ensure(k)
        selector = self._goals[key] = self._new()
        self._add([-selector, self.pred(goal, k)])
        mentioned = variables_of(goal)
        for u in self.system.transitions:
            if u.kind not in (TransitionKind.AUTOMATIC, TransitionKind.EFFECT):
                continue
            if not (u.transition.writes & mentioned):
                continue
            for subst in self._outcomes(u):
                self._add(
                    [
                        -selector,
                        -self.switch[u.name],
                        -self.pred(u.transition.guard, k),
                        -self.in_domain(u, k),
                        self.pred(goal, k, subst),
                    ]
                )
        return selector

    def _outcomes(self, t: CompiledTransition) -> list[dict[str, Expr]]:
        """The state after t as substitutions, one per choice of its free actions."""
        fixed = {a.target: a.value for a in t.transition.actions if a.value is not None}
        free = [a.target for a in t.transition.actions if a.value is None]
        choices = [self.system.domains[x].values() for x in free]
        return [
            {**fixed, **{x: Const(v) for x, v in zip(free, picked, strict=True)}}
            for picked in itertools.product(*choices)
        ]

    def completion(self, name: str, k: int) -> int:
        """Assume this literal for: transition `name` is taken in some step before state k."""
        key = (name, k)
        selector = self._completions.get(key)
        if selector is None:
            self.ensure(k)
            selector = self._completions[key] = self._new()
            self._add([-selector, *(self.act(name, i) for i in range(k))])
        return selector

    def completion_choice(self, names: frozenset[str], k: int) -> int:
        """Assume this literal for: one of the transitions `names` is taken before state k
        (a variant operation completes with any one of its variants)."""
        key = (tuple(sorted(names)), k)
        selector = self._choices.get(key)
        if selector is None:
            self.ensure(k)
            selector = self._choices[key] = self._new()
            known = [n for n in key[0] if n in self.system.by_name]
            self._add([-selector, *(self.act(n, i) for n in known for i in range(k))])
        return selector

    def initial(self, state: Mapping[str, Value]) -> list[int]:
        self.ensure(0)
        start = [self.lit(name, value, 0) for name, value in state.items()]
        return start

    def switches(self, disabled: frozenset[str]) -> list[int]:
        return [-s if name in disabled else s for name, s in self.switch.items()]

    # solving ------------------------------------------------------------------------------

    def solve(self, assumptions: list[int], conflicts: int) -> bool | None:
        """One bounded call: True, False, or None when the conflicts ran out or it was
        interrupted (`solver.interrupt()` from another thread)."""
        self.solver.conf_budget(conflicts)
        answer = self.solver.solve_limited(assumptions=assumptions, expect_interrupt=True)
        if answer is None:
            self.solver.clear_interrupt()
            return None
        return bool(answer)

    def solve_until(
        self, assumptions: list[int], deadline: float, stopped: Callable[[], bool] = lambda: False
    ) -> bool | None:
        """Solve in slices, asking `stopped` before each and the clock after it (None: out of
        time or stopped).

        An interrupt stops a long slice early; the slices make sure the call ends even when
        an interrupt is lost because it came before the search had started.
        """
        while not stopped():
            answer = self.solve(assumptions, SLICE)
            if answer is not None:
                return answer
            if time.monotonic() >= deadline:
                return None
        return None

    @contextmanager
    def interruptible(self, cancel: CancelToken, deadline: float) -> Iterator[None]:
        """Inside: the token's cancel and the deadline interrupt the solver. Afterwards
        neither can any more (a late cancel or a late timer must not stop the next call) and
        no interrupt is left pending on the idle solver."""
        lock = threading.Lock()
        live = True

        def interrupt() -> None:
            with lock:
                if live:
                    self.solver.interrupt()

        self.solver.clear_interrupt()  # one that came after the last call returned
        timer = threading.Timer(max(0.0, deadline - time.monotonic()), interrupt)
        timer.start()
        forget = cancel.on_cancel(interrupt)
        try:
            yield
        finally:
            forget()
            timer.cancel()
            with lock:
                live = False
            self.solver.clear_interrupt()

    def delete(self) -> None:
        """Free the solver (its memory is outside Python's)."""
        self.solver.delete()

    # reading a model ---------------------------------------------------------------------

    def decode_state(self, true: set[int], i: int) -> dict[str, Value]:
        state: dict[str, Value] = {}
        for name, domain in self.system.domains.items():
            if isinstance(domain, BoolDomain):
                state[name] = self._vars[(name, True, i)] in true
            else:
                state[name] = next(v for v in domain.values() if self._vars[(name, v, i)] in true)
        return state

    def decode_step(self, true: set[int], i: int) -> list[str]:
        return [t.name for t in self.system.transitions if self._acts[(t.name, i)] in true]


def _frame_values(domain: Domain) -> tuple[Value, ...]:
    return (True,) if isinstance(domain, BoolDomain) else domain.values()


def _operands(expr: Expr, op: str) -> list[Expr]:
    """The operands of a run of one associative operator, without recursion (the forbidden
    set is a balanced tree of hundreds of parts)."""
    found: list[Expr] = []
    stack = [expr]
    while stack:
        top = stack.pop()
        if isinstance(top, Binary) and top.op == op:
            stack += (top.right, top.left)
        else:
            found.append(top)
    return found
