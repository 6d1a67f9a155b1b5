"""Guard extraction: resource specifications enforced by supervisor synthesis (SEMANTICS §6).

The forbidden states are the least fixed point of the states that violate a specification,
closed under every uncontrollable transition that leads into them: automatic ones (the
operations' too) and effects, spontaneous ones included, since the world does not stop.
Every controlled transition gets the extra guard "the state after it is not forbidden":
`guarded(model)` is the model with the forbidden set, which the planners, the checkers and
the runner check on each controlled step's successor. Only `seqplan guards` asks for the
guards as people read them (`Supervisor.guards`): simplified under what is known when the
transition is considered (its own guard holds, the current state is not forbidden) and
written as a sum of products over the model's own names, the way a control engineer would.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from functools import cached_property
from typing import Any

from seqplan.backends.bdd import Encoding, Function, bdd_and, bdd_or
from seqplan.domains import BoolDomain, Domain, RangeDomain, Value, format_value
from seqplan.errors import ModelErrors
from seqplan.expr import TRUE, Binary, Const, Expr, Not, Var, variables_of
from seqplan.model import Model, Spec, Transition, TransitionKind, VarKind
from seqplan.semantics import holds
from seqplan.system import System, reads_of

_UNCONTROLLABLE = (TransitionKind.AUTOMATIC, TransitionKind.EFFECT)
MINIMIZE_UP_TO = 64
"""Sums of more products than this are printed as the irredundant cover found, unwidened."""
_LITERAL_ORDER = {VarKind.GOAL: 0, VarKind.ESTIMATED: 1, VarKind.DECISION: 2, VarKind.MEASURED: 3}


@dataclass(frozen=True)
class ExtractedGuard:
    transition: str
    guard: Expr
    """The transition's own guard."""
    extra: Expr
    """What guard extraction adds (`true`: nothing)."""
    causes: tuple[str, ...] = ()
    """The specifications that need the extra guard."""


class Supervisor:
    """The forbidden set, computed at once; the readable guards, only when asked for."""

    def __init__(
        self,
        model: Model,
        enc: Encoding,
        cones: Sequence[_Cone],
        forbidden: Expr,
        seconds: float,
    ) -> None:
        self.model = model
        self._enc = enc
        self._cones = tuple(cones)
        self._rank = _rank(model)
        self.forbidden = forbidden
        """The states no controlled step may enter: what the runtime and planners check."""
        self._seconds = seconds
        self._readable_seconds = 0.0

    @property
    def seconds(self) -> float:
        """The time spent so far: the forbidden set, and the readable guards once asked."""
        return self._seconds + self._readable_seconds

    @cached_property
    def guards(self) -> tuple[ExtractedGuard, ...]:
        """Each controlled transition's extra guard as a sum of products, with its causes:
        what `seqplan guards` shows; the runtime never needs them."""
        started = time.monotonic()
        found = tuple(self.guard_of(t) for t in self.model.all_transitions if _controlled(t))
        self._readable_seconds += time.monotonic() - started
        return found

    @cached_property
    def readable_forbidden(self) -> Expr:
        """The forbidden set as one sum of products, for people (`forbidden` may read
        "a specification is violated, or ...")."""
        started = time.monotonic()
        enc = self._enc
        bad = bdd_or(enc.bdd, (c.bad for c in self._cones))
        parts = [readable(enc, bad, self._rank, enc.valid)] if self._cones else []
        self._readable_seconds += time.monotonic() - started
        return _disjunction(parts)

    def guard_of(self, t: Transition) -> ExtractedGuard:
        """The extra guard "the state after `t` is not forbidden", simplified under its care
        set, and the specifications that need it (those whose own forbidden states it could
        enter)."""
        enc = self._enc
        touched = [c for c in self._cones if c.variables & t.writes]
        near = bdd_or(enc.bdd, (c.bad for c in touched))
        support = reads_of(t).union(*(c.variables for c in touched))
        valid = enc.valid_of(support)
        # the current state is not forbidden: by the cones over the guard's variables (the
        # others are independent of it), a don't-care that keeps the guard short
        around = bdd_or(enc.bdd, (c.bad for c in self._cones if c.variables & support))
        care = valid & enc.enabled(t) & enc.changes(t) & ~around
        allowed = enc.after(t, valid & ~near)
        if care & ~allowed == enc.bdd.false:
            return ExtractedGuard(t.name, t.guard, TRUE)
        extra = readable(enc, allowed, self._rank, care)
        causes = [
            c.spec.name for c in touched if care & ~enc.after(t, valid & ~c.bad) != enc.bdd.false
        ]
        return ExtractedGuard(t.name, t.guard, extra, tuple(dict.fromkeys(causes)))

    def guarded(self) -> Model:
        """The model with its forbidden set: every controlled step must end outside it."""
        return replace(self.model, forbidden=self.forbidden)


def guarded(model: Model) -> Model:
    """The model with its forbidden set; raises `ModelErrors` for the diagnostics."""
    return extract_guards(model).guarded()


def extract_guards(model: Model) -> Supervisor:
    """Synthesize the supervisor; a forbidden initial state, a specification no controller can
    protect, or specifications that forbid every state are `ModelErrors` with a witness.

    The forbidden set is computed per specification, over its cone: its variables and, again
    and again, what the uncontrollable transitions that write into them read. The step "some
    uncontrollable transition leads into the set" distributes over unions, so the least fixed
    point from all violations is the union of each specification's own; and each one's is
    over a few resources, however large the model. A controlled transition then needs only
    the cones it writes into."""
    started = time.monotonic()
    enc = Encoding(model)
    uncontrollable = [
        t
        for t in (*model.all_transitions, *(t for op in model.operations for t in op.transitions()))
        if t.kind in _UNCONTROLLABLE
    ]
    writers: dict[str, list[Transition]] = {}
    for t in uncontrollable:
        for name in t.writes:
            writers.setdefault(name, []).append(t)
    reads = {t.name: reads_of(t) for t in uncontrollable}
    cones = [_Cone(enc, spec, writers, reads) for spec in model.all_specs]
    _check_initial(model, enc, cones)
    forbidden = _forbidden_expr(enc, cones, _rank(model))
    return Supervisor(model, enc, cones, forbidden, time.monotonic() - started)


def _rank(model: Model) -> dict[str, int]:
    """The place of each variable in a readable product (`_literal_order`)."""
    return {name: i for i, name in enumerate(_literal_order(model))}


def _controlled(t: Transition) -> bool:
    return t.kind is TransitionKind.CONTROLLED


def _forbidden_expr(enc: Encoding, cones: Sequence[_Cone], rank: Mapping[str, int]) -> Expr:
    """Per specification, "it is violated" as written, or where the world alone takes the
    state into a violation as a sum of products over the rest: exact, and as small as the
    specifications (one sum of products of their union can run to thousands of products)."""
    parts: list[Expr] = []
    for c in cones:
        if c.bad & ~c.violations == enc.bdd.false:
            parts.append(Not(c.spec.predicate))
        else:
            rest = readable(enc, c.bad, rank, c.valid & ~c.violations)
            parts.append(Binary("||", Not(c.spec.predicate), rest))
    return _disjunction(parts)


class _Cone:
    """One specification with the states it forbids, over its cone's variables only."""

    def __init__(
        self,
        enc: Encoding,
        spec: Spec,
        writers: Mapping[str, Sequence[Transition]],
        reads: Mapping[str, frozenset[str]],
    ) -> None:
        """`writers`: the uncontrollable transitions that write each variable; `reads`: the
        variables each of them reads."""
        self.spec = spec
        variables = set(variables_of(spec.predicate))
        moves: dict[str, Transition] = {}
        frontier = list(variables)
        while frontier:
            for t in writers.get(frontier.pop(), ()):
                if t.name not in moves:
                    moves[t.name] = t
                    new = reads[t.name] - variables
                    variables |= new
                    frontier += new
        self.variables = frozenset(variables)
        self.valid = enc.valid_of(sorted(self.variables))
        ordered = [moves[name] for name in sorted(moves)]
        # the fixed point over every code, the domains' invalid ones too: the world's steps
        # from a valid state end in valid ones, so restricted to them it is the same set,
        # and without the domains' constraints each round's new states depend only on the
        # variables that made them new
        violated = ~enc.pred(spec.predicate)
        self.violations = self.valid & violated
        self.bad = self.valid & _fixed_point(enc, ordered, violated)


def _fixed_point(
    enc: Encoding,
    uncontrollable: Sequence[Transition],
    start: Function,
) -> Function:
    """The least set holding `start` and every state from which an uncontrollable transition
    leads into it. Each round takes back only the states the last one added: the step
    distributes over unions, and what leads into the older states is in already."""
    bad = new = start
    while new != enc.bdd.false:
        grown = bad
        # a transition that writes none of the variables the new states depend on leads from
        # them only to themselves
        touched = {enc.owner[bit] for bit in enc.bdd.support(new)}
        for t in uncontrollable:
            if t.writes.isdisjoint(touched):
                continue
            grown |= enc.enabled(t) & enc.after(t, new)
        new = grown & ~bad
        bad = grown
    return bad


# diagnostics ---------------------------------------------------------------------------


def _check_initial(model: Model, enc: Encoding, cones: Sequence[_Cone]) -> None:
    state = model.initial_state()
    # each cone on its own variables: a whole state substituted into each would be quadratic
    if not any(enc.holds(c.bad, {n: state[n] for n in c.variables}) for c in cones):
        return
    if enc.valid & ~bdd_or(enc.bdd, (c.bad for c in cones)) == enc.bdd.false:
        listed = ", ".join(s.name for s in model.all_specs)
        message = (
            f"the specifications ({listed}) forbid every state: from each, the world alone can"
            " reach a violation"
        )
        first = model.all_specs[0]
        raise ModelErrors.single(message, first.location, _spec_path(first))
    path, end = _witness(model, state)
    spec = next(s for s in model.all_specs if not holds(s.predicate, end))
    steps = ", ".join(path) if path else "nothing"
    names = sorted(variables_of(spec.predicate))
    values = ", ".join(f"{n} = {format_value(end[n])}" for n in names)
    raise ModelErrors.single(
        f"no controlled transition can protect the specification {spec.name}: from the initial"
        f" state the world alone can take {steps} into a state that violates it ({values})",
        spec.location,
        _spec_path(spec),
    )


def _witness(model: Model, start: dict[str, Value]) -> tuple[list[str], dict[str, Value]]:
    """A shortest path of uncontrollable transitions from `start` into a violation."""
    system = System(model, spontaneous=True)
    moves = [t for t in system.transitions if t.kind in _UNCONTROLLABLE]
    names = system.variables
    seen = {tuple(start[n] for n in names)}
    queue: deque[tuple[dict[str, Value], list[str]]] = deque([(dict(start), [])])
    while queue:
        state, path = queue.popleft()
        if system.violated_specs(state):
            return path, state
        for t in moves:
            for after in system.successors(t, state):
                key = tuple(after[n] for n in names)
                if key not in seen:
                    seen.add(key)
                    queue.append((after, [*path, t.name]))
    raise AssertionError("a forbidden state with no path into a violation")


def _spec_path(spec: Spec) -> str:
    local = spec.name.rsplit(".", 1)[-1]
    return f"resources.{spec.resource}.specs.{local}" if spec.resource else f"specs.{spec.name}"


# readable guards ---------------------------------------------------------------------------


def _literal_order(model: Model) -> list[str]:
    """Goal variables first: a guard reads "where the controller is headed, then what it
    sees", as engineers write them (`robot.ref != conveyor && robot.act != conveyor`)."""
    variables = list(model.variables.values())
    return [v.name for v in sorted(variables, key=lambda v: _LITERAL_ORDER[v.kind])]


def readable(
    enc: Encoding,
    u: Function,
    rank: Mapping[str, int],
    care: Function | None = None,
) -> Expr:
    """A BDD as a sum of products of literals over model variables (never bits or `ite`),
    equal to `u` wherever `care` holds. The products come from Minato and Morreale's
    irredundant sum of products between `u && care` and `u || !care`; each is then widened as
    far as the don't-cares allow and the redundant ones dropped (Espresso's two moves)."""
    care = enc.valid if care is None else care
    cubes = _isop(enc, u & care, u | ~care, {})
    found = [t for t in (_term_of_cube(enc, cube, enc.owner) for cube in cubes) if t is not None]
    # already irredundant; widening pays for guards, not for a forbidden set of hundreds
    terms = _minimize(enc, found, u, care) if len(found) <= MINIMIZE_UP_TO else found
    if not terms:
        return Const(False)
    exprs = []
    for term in terms:
        literals = sorted(term, key=lambda lit: rank[lit[0]])
        exprs.append(_conjunction([_literal(enc.domains[n], n, vs) for n, vs in literals]))
    return _disjunction(exprs)


Cube = dict[str, bool]
Term = list[tuple[str, tuple[Value, ...]]]


def _isop(
    enc: Encoding,
    lower: Function,
    upper: Function,
    memo: dict[tuple[Function, Function], list[Cube]],
) -> list[Cube]:
    """Cubes over bits whose sum lies between `lower` and `upper` (Minato–Morreale)."""
    bdd = enc.bdd
    if lower == bdd.false:
        return []
    if upper == bdd.true:
        return [{}]
    key = (lower, upper)
    if key in memo:
        return memo[key]
    # the topmost variable of either (never `support`, `cube` or a substitution of Python
    # booleans: in dd those cost time in the number of declared variables)
    bit = bdd.var_at_level(min(lower.level, upper.level))
    l0, l1 = bdd.let({bit: bdd.false}, lower), bdd.let({bit: bdd.true}, lower)
    u0, u1 = bdd.let({bit: bdd.false}, upper), bdd.let({bit: bdd.true}, upper)
    c0 = _isop(enc, l0 & ~u1, u0, memo)
    c1 = _isop(enc, l1 & ~u0, u1, memo)
    covered0 = _cover(bdd, c0)
    covered1 = _cover(bdd, c1)
    rest = (l0 & ~covered0) | (l1 & ~covered1)
    cd = _isop(enc, rest, u0 & u1, memo)
    result = [{**c, bit: False} for c in c0] + [{**c, bit: True} for c in c1] + cd
    memo[key] = result
    return result


def _cover(bdd: Any, cubes: list[Cube]) -> Function:
    return bdd_or(bdd, (_cube(bdd, c) for c in cubes))


def _cube(bdd: Any, cube: Cube) -> Function:
    return bdd_and(bdd, (bdd.var(bit) if value else ~bdd.var(bit) for bit, value in cube.items()))


def _term_of_cube(enc: Encoding, cube: Cube, owner: dict[str, str]) -> Term | None:
    """A cube over bits as literals over variables (the values whose codes fit the cube)."""
    fixed: dict[str, tuple[int, int]] = {}  # per variable: the bits the cube fixes, and to what
    for bit, value in cube.items():
        name = owner[bit]
        mask, want = fixed.get(name, (0, 0))
        k = 1 << enc.bits[name].index(bit)
        fixed[name] = (mask | k, want | k if value else want)
    term: Term = []
    for name, (mask, want) in fixed.items():
        values = tuple(v for v in enc.domains[name].values() if _code(enc, name, v) & mask == want)
        if not values:
            return None  # only codes no value has: the cube covers no state
        if len(values) < enc.domains[name].size():
            term.append((name, values))
    return term


def _minimize(enc: Encoding, terms: list[Term], target: Function, care: Function) -> list[Term]:
    outside = care & ~target  # no product may reach into these states
    literals: dict[tuple[str, tuple[Value, ...]], Function] = {}

    def term_bdd(term: Term) -> Function:
        u = enc.bdd.true
        for literal in term:
            if literal not in literals:
                name, values = literal
                literals[literal] = bdd_or(enc.bdd, (enc.equals(name, v) for v in values))
            u &= literals[literal]
        return u

    def fits(term: Term) -> bool:
        return bool(term_bdd(term) & outside == enc.bdd.false)

    expanded: list[Term] = []
    for term in terms:
        current = list(term)
        for index in range(len(current) - 1, -1, -1):  # drop literals, last first
            without = current[:index] + current[index + 1 :]
            if fits(without):
                current = without
                continue
            name, values = current[index]
            if isinstance(enc.domains[name], BoolDomain):
                continue  # a boolean literal widens only by being dropped
            for value in enc.domains[name].values():  # or widen the literal's values
                if value in values:
                    continue
                wider = (name, _in_domain_order(enc, name, (*values, value)))
                trial = [*current[:index], wider, *current[index + 1 :]]
                if fits(trial):
                    current, values = trial, wider[1]
        if current not in expanded:
            expanded.append(current)
    return _irredundant(enc, expanded, care & target, term_bdd)


def _irredundant(enc: Encoding, terms: list[Term], needed: Function, term_bdd: Any) -> list[Term]:
    """Drop, in one pass with the longest first, each product that the ones kept so far and
    the ones still to come cover."""
    ordered = sorted(terms, key=len, reverse=True)
    bdds = [term_bdd(t) for t in ordered]
    after = [enc.bdd.false] * (len(bdds) + 1)  # after[i]: the products from i on
    for index in range(len(bdds) - 1, -1, -1):
        after[index] = after[index + 1] | bdds[index]
    kept: list[Term] = []
    covered = enc.bdd.false
    for index, term in enumerate(ordered):
        if needed & ~(covered | after[index + 1]) != enc.bdd.false:
            kept.append(term)
            covered |= bdds[index]
    order = {id(t): i for i, t in enumerate(terms)}
    return sorted(kept, key=lambda t: order[id(t)])


def _in_domain_order(enc: Encoding, name: str, values: tuple[Value, ...]) -> tuple[Value, ...]:
    return tuple(v for v in enc.domains[name].values() if v in values)


def _code(enc: Encoding, name: str, value: Value) -> int:
    """The value's code in the variable's bits (a boolean is its one bit)."""
    if isinstance(enc.domains[name], BoolDomain):
        return int(bool(value))
    return enc.code(name, value)


def _literal(domain: Domain, name: str, values: tuple[Value, ...]) -> Expr:
    var = Var(name)
    if isinstance(domain, BoolDomain):
        return var if values == (True,) else Not(var)
    others = [v for v in domain.values() if v not in values]
    if len(values) == 1:
        return Binary("==", var, Const(values[0]))
    if len(others) == 1:
        return Binary("!=", var, Const(others[0]))
    if isinstance(domain, RangeDomain):
        ints = sorted(v for v in values if isinstance(v, int))
        if ints == list(range(ints[0], ints[-1] + 1)):
            if ints[0] == domain.low:
                return Binary("<=", var, Const(ints[-1]))
            if ints[-1] == domain.high:
                return Binary(">=", var, Const(ints[0]))
            return Binary(
                "&&", Binary(">=", var, Const(ints[0])), Binary("<=", var, Const(ints[-1]))
            )
    if len(others) < len(values):
        return _conjunction([Binary("!=", var, Const(v)) for v in others])
    return _disjunction([Binary("==", var, Const(v)) for v in values])


FLAT_UP_TO = 64
"""Longer sums and products are built as balanced trees of flat runs: an extracted expression
of thousands of products must not nest thousands deep (every tree walk recurses)."""


def _disjunction(parts: list[Expr]) -> Expr:
    return _join("||", [p for p in parts if p != Const(False)], Const(False))


def _conjunction(parts: list[Expr]) -> Expr:
    return _join("&&", parts, TRUE)


def _join(op: str, parts: list[Expr], empty: Expr) -> Expr:
    if not parts:
        return empty
    if len(parts) > FLAT_UP_TO:
        half = len(parts) // 2
        return Binary(op, _join(op, parts[:half], empty), _join(op, parts[half:], empty))
    result = parts[0]
    for p in parts[1:]:
        result = Binary(op, result, p)
    return result
