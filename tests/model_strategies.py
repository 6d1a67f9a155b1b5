"""Hypothesis strategies for random, valid models built through the Python API.

Expressions are generated as resolved syntax trees and handed to the builder as text, so a
test can compare the tree it meant with the tree the model ends up holding.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from hypothesis import strategies as st

from seqplan import Defaults, Model, ModelBuilder
from seqplan.api import DomainLike
from seqplan.domains import BoolDomain, Domain, EnumDomain, RangeDomain, Value
from seqplan.expr import Action, Binary, Const, Expr, Not, Var, format_actions, format_expr
from seqplan.model import VarKind
from seqplan.semantics import holds

VARIABLE_NAMES = ["a", "b", "c", "d", "e", "f"]
DECISION_NAMES = ["p", "q", "r"]
RESOURCE_NAMES = ["belt", "arm", "tool"]
ENUM_VALUES = ["home", "bin", "red", "green", "blue"]
TEXT = st.text(alphabet="abcdefghij klmnop,.:-'\"#!{}[]é", max_size=20)


@dataclass(frozen=True)
class Var_:
    name: str
    domain: Domain
    kind: VarKind
    initial: Value


@st.composite
def domains_and_initials(draw: st.DrawFn) -> tuple[Domain, Value]:
    choice = draw(st.sampled_from(["bool", "enum", "range"]))
    if choice == "bool":
        return BoolDomain(), draw(st.booleans())
    if choice == "enum":
        names = draw(st.lists(st.sampled_from(ENUM_VALUES), min_size=1, max_size=4, unique=True))
        return EnumDomain(tuple(names)), draw(st.sampled_from(names))
    low = draw(st.integers(-3, 3))
    high = draw(st.integers(low, low + 5))
    return RangeDomain(low, high), draw(st.integers(low, high))


def _of(variables: list[Var_], kind: type) -> list[Var_]:
    return [v for v in variables if isinstance(v.domain, kind)]


@st.composite
def int_terms(draw: st.DrawFn, variables: list[Var_], depth: int = 2) -> Expr:
    ranges = _of(variables, RangeDomain)
    leaves: list[st.SearchStrategy[Expr]] = [st.integers(-2, 6).map(lambda n: Const(n))]
    if ranges:
        leaves.append(st.sampled_from(ranges).map(lambda v: Var(v.name)))
    leaf: st.SearchStrategy[Expr] = st.one_of(*leaves)
    if depth == 0 or not ranges:
        return draw(leaf)
    op = draw(st.sampled_from(["+", "-"]))
    left = draw(st.one_of(leaf, int_terms(variables, depth - 1)))
    right = draw(st.one_of(leaf, int_terms(variables, depth - 1)))
    return draw(st.one_of(leaf, st.just(Binary(op, left, right))))


@st.composite
def predicates(draw: st.DrawFn, variables: list[Var_], depth: int = 3) -> Expr:
    bools = _of(variables, BoolDomain)
    enums = _of(variables, EnumDomain)
    ranges = _of(variables, RangeDomain)
    atoms: list[st.SearchStrategy[Expr]] = [st.booleans().map(lambda b: Const(b))]
    if bools:
        atoms.append(st.sampled_from(bools).map(lambda v: Var(v.name)))
    if enums:
        atoms.append(enum_comparisons(enums))
    if ranges:
        atoms.append(range_comparisons(variables))
    atom: st.SearchStrategy[Expr] = st.one_of(*atoms)
    if depth == 0:
        return draw(atom)
    sub = predicates(variables, depth - 1)
    shape = draw(st.sampled_from(["atom", "not", "binary", "binary", "bool_eq"]))
    if shape == "atom":
        return draw(atom)
    if shape == "not":
        return Not(draw(sub))
    if shape == "bool_eq":
        return Binary(draw(st.sampled_from(["==", "!="])), draw(sub), draw(sub))
    op = draw(st.sampled_from(["&&", "||", "->", "<->"]))
    return Binary(op, draw(sub), draw(sub))


@st.composite
def enum_comparisons(draw: st.DrawFn, enums: list[Var_]) -> Expr:
    var = draw(st.sampled_from(enums))
    assert isinstance(var.domain, EnumDomain)
    op = draw(st.sampled_from(["==", "!="]))
    same = [
        v for v in enums if isinstance(v.domain, EnumDomain) and v.domain.same_values(var.domain)
    ]
    other = draw(st.sampled_from(same)) if draw(st.booleans()) else None
    right: Expr = (
        Var(other.name) if other is not None else Const(draw(st.sampled_from(var.domain.names)))
    )
    if draw(st.booleans()):
        return Binary(op, Var(var.name), right)
    return Binary(op, right, Var(var.name))


@st.composite
def range_comparisons(draw: st.DrawFn, variables: list[Var_]) -> Expr:
    ranges = _of(variables, RangeDomain)
    var = draw(st.sampled_from(ranges))
    assert isinstance(var.domain, RangeDomain)
    op = draw(st.sampled_from(["==", "!=", "<", "<=", ">", ">="]))
    if op in ("==", "!=") and draw(st.booleans()):
        return Binary(op, Var(var.name), Const(draw(st.integers(var.domain.low, var.domain.high))))
    left, right = draw(int_terms(variables)), draw(int_terms(variables))
    if op in ("==", "!=") and (
        _outside(left, right, variables) or _outside(right, left, variables)
    ):
        op = "<="  # comparing a variable for equality with a value it cannot have is an error
    return Binary(op, left, right)


def _outside(var: Expr, const: Expr, variables: list[Var_]) -> bool:
    if not isinstance(var, Var) or not isinstance(const, Const):
        return False
    domain = next(v.domain for v in variables if v.name == var.name)
    return not domain.contains(const.value)


@st.composite
def assigned_values(draw: st.DrawFn, target: Var_, readable: list[Var_]) -> Expr | None:
    if draw(st.integers(0, 5)) == 0:
        return None
    domain = target.domain
    if isinstance(domain, BoolDomain):
        return draw(predicates(readable, 1))
    if isinstance(domain, EnumDomain):
        same = [
            v for v in readable if isinstance(v.domain, EnumDomain) and v.domain.same_values(domain)
        ]
        if bool(same) and draw(st.booleans()):  # bool(): else mypy types the draw as a list
            return Var(draw(st.sampled_from(same)).name)
        return Const(draw(st.sampled_from(domain.names)))
    if draw(st.booleans()):
        return Const(draw(st.integers(domain.low, domain.high)))
    return Binary(
        draw(st.sampled_from(["+", "-"])), Var(target.name), Const(draw(st.integers(0, 2)))
    )


@st.composite
def action_lists(
    draw: st.DrawFn,
    writable: list[Var_],
    readable: list[Var_],
    must_write: list[Var_] | None = None,
) -> tuple[Action, ...]:
    targets = draw(
        st.lists(st.sampled_from(writable), min_size=1, max_size=3, unique_by=lambda v: v.name)
    )
    if must_write and not any(t in must_write for t in targets):
        targets.append(draw(st.sampled_from([v for v in must_write if v not in targets])))
    return tuple(Action(t.name, draw(assigned_values(t, readable))) for t in targets)


WRITES = {
    "controlled": {VarKind.GOAL, VarKind.ESTIMATED, VarKind.DECISION},
    "automatic": {VarKind.GOAL, VarKind.ESTIMATED, VarKind.DECISION},
    "effect": {VarKind.MEASURED, VarKind.ESTIMATED, VarKind.DECISION},
    "maintenance": set(VarKind),
}


@dataclass
class GeneratedModel:
    model: Model
    variables: list[Var_] = field(default_factory=list)


@st.composite
def models(draw: st.DrawFn) -> GeneratedModel:
    builder = ModelBuilder(draw(st.sampled_from(["cell", "line", "station"])), draw(defaults()))
    all_vars: list[Var_] = []
    resources = draw(st.lists(st.sampled_from(RESOURCE_NAMES), min_size=1, max_size=3, unique=True))
    per_resource: dict[str, list[Var_]] = {}
    for resource in resources:
        names = draw(st.lists(st.sampled_from(VARIABLE_NAMES), min_size=1, max_size=4, unique=True))
        own = []
        for name in names:
            domain, first = draw(domains_and_initials())
            var_kind = draw(st.sampled_from([VarKind.MEASURED, VarKind.GOAL, VarKind.ESTIMATED]))
            own.append(Var_(f"{resource}.{name}", domain, var_kind, first))
        per_resource[resource] = own
        all_vars.extend(own)
    decisions = []
    for name in draw(st.lists(st.sampled_from(DECISION_NAMES), max_size=2, unique=True)):
        domain, first = draw(domains_and_initials())
        decisions.append(Var_(name, domain, VarKind.DECISION, first))
    all_vars.extend(decisions)
    initial = {v.name: v.initial for v in all_vars}

    for resource in resources:
        handle = builder.resource(resource, doc=draw(TEXT))
        for v in per_resource[resource]:
            declare = {
                VarKind.MEASURED: handle.measured,
                VarKind.GOAL: handle.goal,
                VarKind.ESTIMATED: handle.estimated,
            }[v.kind]
            written: DomainLike = v.domain if draw(st.booleans()) else str(v.domain)
            declare(
                v.name.split(".", 1)[1], written, v.initial, doc=draw(st.one_of(st.just(""), TEXT))
            )
        for index in range(draw(st.integers(0, 4))):
            kind = draw(st.sampled_from(list(WRITES)))
            writable = [v for v in all_vars if v.kind in WRITES[kind]]
            measured = [v for v in writable if v.kind is VarKind.MEASURED]
            if not writable or (kind == "effect" and not measured):
                continue
            guard = draw(predicates(all_vars, 2))
            acts = draw(action_lists(writable, all_vars, measured if kind == "effect" else None))
            body = f"{format_expr(guard)} / {format_actions(acts)}"
            name = f"t{index}"
            if kind == "effect":
                timeout = draw(st.one_of(st.none(), st.sampled_from([0.25, 2.0, 90.0])))
                handle.effect(name, body, timeout=timeout)
            else:
                getattr(handle, kind)(name, body, doc=draw(st.one_of(st.just(""), TEXT)))
        for index in range(draw(st.integers(0, 2))):
            handle.spec(
                f"s{index}", format_expr(_true_initially(draw(predicates(all_vars, 2)), initial))
            )

    for v in decisions:
        written = (
            v.domain
            if draw(st.booleans())
            else list(v.domain.names)
            if isinstance(v.domain, EnumDomain)
            else str(v.domain)
        )
        builder.decision(v.name, written, v.initial)

    if draw(st.booleans()):
        writable = [v for v in all_vars if v.kind in WRITES["automatic"]]
        if writable:
            guard = draw(predicates(all_vars, 1))
            builder.automatic(
                "top",
                f"{format_expr(guard)} / {format_actions(draw(action_lists(writable, all_vars)))}",
            )
    for index in range(draw(st.integers(0, 1))):
        builder.spec(
            f"global{index}", format_expr(_true_initially(draw(predicates(all_vars, 2)), initial))
        )

    resource_vars = [v for v in all_vars if v.kind is not VarKind.DECISION]
    goals_writable = [v for v in all_vars if v.kind in (VarKind.GOAL, VarKind.ESTIMATED)]
    operations = []
    if decisions:
        for index in range(draw(st.integers(0, 3))):
            name = f"op{index}"
            operations.append(name)
            pre = format_expr(draw(predicates(decisions, 1)))
            effects = format_actions(draw(action_lists(decisions, decisions)))
            if draw(st.booleans()):
                op_actions = (
                    format_actions(draw(action_lists(goals_writable, all_vars)))
                    if bool(goals_writable) and draw(st.booleans())
                    else None
                )
                builder.operation(
                    name,
                    pre=pre,
                    goal=format_expr(draw(predicates(resource_vars, 1))),
                    actions=op_actions,
                    effects=effects,
                )
            else:
                variants = {
                    f"v{i}": {
                        "goal": format_expr(draw(predicates(resource_vars, 1))),
                        "effects": format_actions(draw(action_lists(decisions, decisions))),
                    }
                    for i in range(draw(st.integers(1, 3)))
                }
                builder.operation(name, pre=pre, variants=variants)
        for index in range(draw(st.integers(0, 2))):
            builder.intention(
                f"i{index}",
                format_expr(draw(predicates(decisions, 1))),
                pre=format_expr(draw(predicates(decisions, 1))) if draw(st.booleans()) else None,
                start=draw(st.booleans()),
                reset=draw(
                    st.lists(st.sampled_from([d.name for d in decisions]), unique=True, max_size=2)
                ),
            )
    if len(operations) >= 2:
        builder.precedence(
            "order", *draw(st.permutations(operations))[: draw(st.integers(2, len(operations)))]
        )
    if operations:
        op = draw(st.sampled_from(operations))
        op_state = draw(st.sampled_from(["idle", "executing", "error", "held"]))
        builder.operation_invariant("ops", f"!(op.{op} == {op_state})")
    for index in range(draw(st.integers(0, 2))):
        logic = draw(st.sampled_from(["ctl", "ltl", "invar"]))
        if logic == "invar":
            builder.verify(
                f"prop{index}",
                invar=format_expr(draw(predicates(all_vars, 2))),
                from_any=draw(st.booleans()),
            )
        else:
            always = "AG" if logic == "ctl" else "G"
            formula = f"{always} {format_expr(draw(predicates(all_vars, 1)))}"
            if logic == "ctl":
                builder.verify(f"prop{index}", ctl=formula)
            else:
                builder.verify(f"prop{index}", ltl=formula)
    for _ in range(draw(st.integers(0, 2))):
        builder.fairness(format_expr(draw(predicates(all_vars, 1))))
    return GeneratedModel(builder.build(), all_vars)


def _true_initially(expr: Expr, initial: dict[str, Value]) -> Expr:
    return expr if holds(expr, initial) else Not(expr)


@st.composite
def defaults(draw: st.DrawFn) -> Defaults:
    durations = st.sampled_from([0.001, 0.1, 0.25, 1.5, 2.0, 60.0, 90.0])
    return Defaults(
        effect_timeout=draw(st.one_of(st.none(), durations)),
        max_steps=draw(st.integers(1, 100)),
        tick_period=draw(durations),
        recheck_period=draw(durations),
        availability_timeout=draw(durations),
        livelock_bound=draw(st.integers(1, 500)),
        plan_budget=draw(durations),
    )
