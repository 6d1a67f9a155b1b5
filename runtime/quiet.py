"""The quiet goal of a cancel (SEMANTICS §9): a state where nothing would happen by itself.

Quiet means no automatic transition and no effect with a timeout is enabled: for the
conveyor, the motor off, so a product does not arrive after all. It is written as an
ordinary predicate, so the transition planner needs nothing new: "t is not enabled" is
"its guard is false, or none of its writes would change a variable (to a value in the
variable's domain)".
"""

from __future__ import annotations

from collections.abc import Collection

from seqplan.domains import BoolDomain, Domain, RangeDomain
from seqplan.expr import TRUE, Binary, Const, Expr, Not, Var
from seqplan.model import Transition, TransitionKind
from seqplan.system import System


def quiet_goal(
    system: System, *, resources: Collection[str] | None = None, disabled: Collection[str] = ()
) -> Expr:
    """No automatic transition and no timed effect enabled, among those of `resources`
    (None: all, model-level and operations' transitions included) that are not `disabled`
    (a failed effect is not expected to happen)."""
    parts: list[Expr] = []
    for compiled in system.transitions:
        t = compiled.transition
        if t.name in disabled:
            continue
        if t.kind is TransitionKind.EFFECT and t.timeout is None:
            continue
        if t.kind not in (TransitionKind.AUTOMATIC, TransitionKind.EFFECT):
            continue
        if resources is not None and t.resource is not None and t.resource not in resources:
            continue
        if resources is not None and t.resource is None and t.name.startswith("op."):
            continue
        parts.append(Not(_enabled(t, system.domains)))
    return _conjunction(parts)


def _enabled(t: Transition, domains: dict[str, Domain]) -> Expr:
    """Its guard holds, every fixed write stays inside its domain (else the transition is
    not enabled at all), and some write changes its variable."""
    inside: list[Expr] = []
    changes: list[Expr] = []
    for action in t.actions:
        domain = domains[action.target]
        if action.value is None:
            if domain.size() > 1:
                changes.append(TRUE)
            continue
        if isinstance(domain, RangeDomain) and not _stays_inside(action.value, domain):
            inside.append(Binary(">=", action.value, Const(domain.low)))
            inside.append(Binary("<=", action.value, Const(domain.high)))
        if isinstance(domain, BoolDomain):
            changes.append(Not(Binary("<->", Var(action.target), action.value)))
        else:
            changes.append(Binary("!=", Var(action.target), action.value))
    if not changes:
        return Const(False)
    return _conjunction([t.guard, *inside, _disjunction(changes)])


def _stays_inside(value: Expr, domain: RangeDomain) -> bool:
    """A constant inside the range, or a variable of the same range, cannot leave it."""
    if isinstance(value, Const):
        return isinstance(value.value, int) and domain.contains(value.value)
    return isinstance(value, Var)


def _conjunction(parts: list[Expr]) -> Expr:
    if not parts:
        return TRUE
    result = parts[0]
    for part in parts[1:]:
        result = Binary("&&", result, part)
    return result


def _disjunction(parts: list[Expr]) -> Expr:
    result = parts[0]
    for part in parts[1:]:
        result = Binary("||", result, part)
    return result
