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

from dd import cudd

from seqplan.backends.bdd import Encoding, Function, bdd_or
from seqplan.domains import BoolDomain, Domain, RangeDomain, Value, format_value
from seqplan.errors import ModelError, ModelErrors
from seqplan.expr import TRUE, Binary, Const, Expr, Not, Var, variables_of
from seqplan.model import Model, Spec, Transition, TransitionKind, VarKind
from seqplan.semantics import holds
from seqplan.system import System

_UNCONTROLLABLE = (TransitionKind.AUTOMATIC, TransitionKind.EFFECT)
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
            if t.name not in extra:
                return t
            return replace(t, guard=Binary("&&", t.guard, extra[t.name]))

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
    _check_satisfiable(model, enc)
    bad = _fixed_point(enc, uncontrollable, enabled, _violations(enc, model.all_specs))
    _check_initial(model, enc, bad)
    good = enc.valid & ~bad
    order = _literal_order(model)
    controlled = [t for t in model.all_transitions if t.kind is TransitionKind.CONTROLLED]
    per_spec: dict[str, Function] = {}
    guards = []
    for t in controlled:
        care = enc.valid & enc.enabled(t) & ~bad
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


def _check_satisfiable(model: Model, enc: Encoding) -> None:
    errors = []
    for spec in model.all_specs:
        if enc.valid & enc.pred(spec.predicate) == enc.bdd.false:
            errors.append(
                ModelError(
                    f"the specification {spec.name} holds in no state: it forbids everything",
                    spec.location,
                    _spec_path(spec),
                )
            )
    if errors:
        raise ModelErrors(errors)


def _check_initial(model: Model, enc: Encoding, bad: Function) -> None:
    state = model.initial_state()
    if not _holds(enc, bad, state):
        return
    if enc.valid & ~bad == enc.bdd.false:
        message = "the specifications together forbid every state"
        raise ModelErrors.single(message, model.all_specs[0].location, "specs")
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
    equal to `u` wherever `care` holds; each product made as large, and the sum as short,
    as the don't-cares allow (expand, then drop redundant products: Espresso's two moves)."""
    care = enc.valid if care is None else care
    bit_owner = {bit: name for name, bits in enc.bits.items() for bit in bits}
    terms = _minimize(enc, _terms(enc, cudd.restrict(u, care), order, bit_owner), u, care)
    if not terms:
        return Const(False)
    exprs = [_conjunction([_literal(enc.domains[n], n, vs) for n, vs in term]) for term in terms]
    result = exprs[0]
    for e in exprs[1:]:
        result = Binary("||", result, e)
    return result


Term = list[tuple[str, tuple[Value, ...]]]


def _terms(enc: Encoding, u: Function, order: Sequence[str], owner: dict[str, str]) -> list[Term]:
    if u == enc.bdd.false:
        return []
    if u == enc.bdd.true:
        return [[]]
    support = {owner[b] for b in enc.bdd.support(u)}
    name = next(n for n in order if n in support)
    domain = enc.domains[name]
    groups: dict[Function, list[Value]] = {}
    for value in domain.values():
        point = {b: (enc.bdd.true if c else enc.bdd.false) for b, c in _bits_of(enc, name, value)}
        groups.setdefault(enc.bdd.let(point, u), []).append(value)
    found: list[Term] = []
    for cofactor, values in groups.items():
        head: Term = [] if len(values) == domain.size() else [(name, tuple(values))]
        found += [head + tail for tail in _terms(enc, cofactor, order, owner)]
    return found


def _term_bdd(enc: Encoding, term: Term) -> Function:
    u = enc.bdd.true
    for name, values in term:
        u &= bdd_or(enc.bdd, (enc.equals(name, v) for v in values))
    return u


def _minimize(enc: Encoding, terms: list[Term], target: Function, care: Function) -> list[Term]:
    outside = care & ~target  # no product may reach into these states

    def fits(term: Term) -> bool:
        return bool(_term_bdd(enc, term) & outside == enc.bdd.false)

    expanded: list[Term] = []
    for term in terms:
        current = list(term)
        for index in range(len(current) - 1, -1, -1):  # drop literals, last first
            without = current[:index] + current[index + 1 :]
            if fits(without):
                current = without
                continue
            name, values = current[index]
            for value in enc.domains[name].values():  # or widen the literal's values
                if value in values:
                    continue
                wider = (name, (*values, value))
                trial = [*current[:index], wider, *current[index + 1 :]]
                if fits(trial):
                    current, values = trial, wider[1]
        if current not in expanded:
            expanded.append(current)
    needed = care & target
    kept = list(expanded)
    for term in sorted(expanded, key=len, reverse=True):  # the longest products go first
        others = [t for t in kept if t is not term]
        cover = bdd_or(enc.bdd, (_term_bdd(enc, t) for t in others))
        if needed & ~cover == enc.bdd.false:
            kept = others
    return [[(n, _in_domain_order(enc, n, vs)) for n, vs in t] for t in kept]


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
