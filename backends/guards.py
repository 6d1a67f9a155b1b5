"""Guard extraction: resource specifications enforced by supervisor synthesis (SEMANTICS §6).

The forbidden states are the least fixed point of the states that violate a specification,
closed under every uncontrollable transition that leads into them: automatic ones (the
operations' too) and effects, spontaneous ones included, since the world does not stop.
Every controlled transition gets the extra guard "the state after it is not forbidden",
simplified under what is known when it is considered (its own guard holds, the current state
is not forbidden) and written as a sum of products over the model's own names, the way a
control engineer would write it. `guarded(model)` is the model with those guards: what the
planners, the checker and the runner use.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

from seqplan.backends.bdd import Encoding, Function, bdd_or
from seqplan.domains import BoolDomain, Domain, RangeDomain, Value, format_value
from seqplan.errors import ModelErrors
from seqplan.expr import TRUE, Binary, Const, Expr, Not, Var, variables_of
from seqplan.model import Model, Spec, Transition, TransitionKind, VarKind
from seqplan.semantics import holds
from seqplan.system import System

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


@dataclass(frozen=True)
class Supervisor:
    model: Model
    forbidden: Expr
    """The states no controlled step may enter: a sum of products."""
    guards: tuple[ExtractedGuard, ...]
    seconds: float

    def guarded(self) -> Model:
        """The model with every controlled transition's guard extended."""
        extra = {g.transition: g.extra for g in self.guards if g.extra != TRUE}

        def extend(t: Transition) -> Transition:
            if t.kind is not TransitionKind.CONTROLLED:
                return t
            return replace(t, extracted=extra.get(t.name))  # None: nothing (any more)

        return replace(
            self.model,
            resources=tuple(
                replace(r, transitions=tuple(extend(t) for t in r.transitions))
                for r in self.model.resources
            ),
            transitions=tuple(extend(t) for t in self.model.transitions),
            forbidden=self.forbidden,
        )


def guarded(model: Model) -> Model:
    """The model with its extracted guards; raises `ModelErrors` for the diagnostics."""
    return extract_guards(model).guarded()


def extract_guards(model: Model) -> Supervisor:
    """Synthesize the supervisor; a forbidden initial state, a specification no controller can
    protect, or specifications that forbid every state are `ModelErrors` with a witness."""
    started = time.monotonic()
    enc = Encoding(model)
    uncontrollable = [
        t
        for t in (*model.all_transitions, *(t for op in model.operations for t in op.transitions()))
        if t.kind in _UNCONTROLLABLE
    ]
    enabled = {t.name: enc.enabled(t) & enc.valid for t in uncontrollable}
    bad = _fixed_point(enc, uncontrollable, enabled, _violations(enc, model.all_specs))
    _check_initial(model, enc, bad)
    good = enc.valid & ~bad
    order = _literal_order(model)
    controlled = [t for t in model.all_transitions if t.kind is TransitionKind.CONTROLLED]
    per_spec: dict[str, Function] = {}
    guards = []
    for t in controlled:
        care = enc.valid & enc.enabled(t) & enc.changes(t) & ~bad
        allowed = enc.after(t, good)
        if care & ~allowed == enc.bdd.false:
            guards.append(ExtractedGuard(t.name, t.guard, TRUE))
            continue
        extra = readable(enc, allowed, order, care)
        assert enc.pred(extra) & care == allowed & care, t.name
        causes = []
        for spec in model.all_specs:
            if spec.name not in per_spec:
                own = _violations(enc, (spec,))
                per_spec[spec.name] = _fixed_point(enc, uncontrollable, enabled, own)
            if care & ~enc.after(t, enc.valid & ~per_spec[spec.name]) != enc.bdd.false:
                causes.append(spec.name)
        guards.append(ExtractedGuard(t.name, t.guard, extra, tuple(causes)))
    forbidden = readable(enc, bad, order)
    return Supervisor(model, forbidden, tuple(guards), time.monotonic() - started)


def _violations(enc: Encoding, specs: Sequence[Spec]) -> Function:
    ok = enc.bdd.true
    for spec in specs:
        ok &= enc.pred(spec.predicate)
    return enc.valid & ~ok


def _fixed_point(
    enc: Encoding,
    uncontrollable: Sequence[Transition],
    enabled: dict[str, Function],
    start: Function,
) -> Function:
    bad = start
    while True:
        grown = bad
        for t in uncontrollable:
            grown |= enabled[t.name] & enc.after(t, bad)
        if grown == bad:
            return bad
        bad = grown


# diagnostics ---------------------------------------------------------------------------


def _check_initial(model: Model, enc: Encoding, bad: Function) -> None:
    state = model.initial_state()
    if not _holds(enc, bad, state):
        return
    if enc.valid & ~bad == enc.bdd.false:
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


def _holds(enc: Encoding, u: Function, state: dict[str, Value]) -> bool:
    point = enc.bdd.true
    for name, value in state.items():
        point &= enc.equals(name, value)
    return bool(point & u != enc.bdd.false)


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
    enc: Encoding, u: Function, order: Sequence[str], care: Function | None = None
) -> Expr:
    """A BDD as a sum of products of literals over model variables (never bits or `ite`),
    equal to `u` wherever `care` holds. The products come from Minato and Morreale's
    irredundant sum of products between `u && care` and `u || !care`; each is then widened as
    far as the don't-cares allow and the redundant ones dropped (Espresso's two moves)."""
    care = enc.valid if care is None else care
    owner = {bit: name for name, bits in enc.bits.items() for bit in bits}
    cubes = _isop(enc, u & care, u | ~care, {})
    found = [t for t in (_term_of_cube(enc, cube, owner) for cube in cubes) if t is not None]
    # already irredundant; widening pays for guards, not for a forbidden set of hundreds
    terms = _minimize(enc, found, u, care) if len(found) <= MINIMIZE_UP_TO else found
    if not terms:
        return Const(False)
    rank = {name: i for i, name in enumerate(order)}
    exprs = []
    for term in terms:
        literals = sorted(term, key=lambda lit: rank[lit[0]])
        exprs.append(_conjunction([_literal(enc.domains[n], n, vs) for n, vs in literals]))
    result = exprs[0]
    for e in exprs[1:]:
        result = Binary("||", result, e)
    return result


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
    levels = [bdd.level_of_var(v) for v in bdd.support(lower) | bdd.support(upper)]
    bit = bdd.var_at_level(min(levels))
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
    return bdd_or(bdd, (bdd.cube(c) for c in cubes))


def _term_of_cube(enc: Encoding, cube: Cube, owner: dict[str, str]) -> Term | None:
    """A cube over bits as literals over variables (the values whose codes fit the cube)."""
    fixed: dict[str, dict[str, bool]] = {}
    for bit, value in cube.items():
        fixed.setdefault(owner[bit], {})[bit] = value
    term: Term = []
    for name, bits in fixed.items():
        values = tuple(
            v
            for v in enc.domains[name].values()
            if all(dict(_bits_of(enc, name, v))[b] == want for b, want in bits.items())
        )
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


def _bits_of(enc: Encoding, name: str, value: Value) -> list[tuple[str, bool]]:
    bits = enc.bits[name]
    if isinstance(enc.domains[name], BoolDomain):
        return [(bits[0], bool(value))]
    code = enc.code(name, value)
    return [(bit, bool(code >> k & 1)) for k, bit in enumerate(bits)]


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
    result: Expr = Binary("==", var, Const(values[0]))
    for v in values[1:]:
        result = Binary("||", result, Binary("==", var, Const(v)))
    return result


def _conjunction(parts: list[Expr]) -> Expr:
    if not parts:
        return TRUE
    result = parts[0]
    for p in parts[1:]:
        result = Binary("&&", result, p)
    return result
