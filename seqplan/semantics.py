"""What a transition means: evaluating expressions, "enabled" and "apply" (SEMANTICS §2).

Written once and used by the runner and by the oracles in tests; every encoder (SAT, SMV, BDD)
must agree with it. A transition is enabled where its guard holds and at least one way of
applying its actions changes the state; arithmetic that would leave a range is not enabled.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterator, Mapping

from seqplan.domains import Domain, Value
from seqplan.expr import Const, Expr, Name, Not, Var
from seqplan.model import Transition

State = Mapping[str, Value]


def evaluate(expr: Expr, state: State) -> Value:
    """The value of a resolved expression in a state."""
    if isinstance(expr, Const):
        return expr.value
    if isinstance(expr, Var):
        return state[expr.name]
    if isinstance(expr, Not):
        return not evaluate(expr.operand, state)
    if isinstance(expr, Name):
        raise TypeError(f"unresolved name {expr.text!r}")
    op = expr.op
    if op == "&&":
        return bool(evaluate(expr.left, state)) and bool(evaluate(expr.right, state))
    if op == "||":
        return bool(evaluate(expr.left, state)) or bool(evaluate(expr.right, state))
    if op == "->":
        return (not evaluate(expr.left, state)) or bool(evaluate(expr.right, state))
    left, right = evaluate(expr.left, state), evaluate(expr.right, state)
    return _BINARY[op](left, right)


def _int(value: Value) -> int:
    assert isinstance(value, int)
    return value


_BINARY: dict[str, Callable[[Value, Value], Value]] = {
    "<->": lambda a, b: bool(a) == bool(b),
    "==": lambda a, b: a == b,
    "!=": lambda a, b: a != b,
    "<": lambda a, b: _int(a) < _int(b),
    "<=": lambda a, b: _int(a) <= _int(b),
    ">": lambda a, b: _int(a) > _int(b),
    ">=": lambda a, b: _int(a) >= _int(b),
    "+": lambda a, b: _int(a) + _int(b),
    "-": lambda a, b: _int(a) - _int(b),
}


def holds(expr: Expr, state: State) -> bool:
    return bool(evaluate(expr, state))


def successors(
    transition: Transition, state: State, domains: Mapping[str, Domain]
) -> Iterator[dict[str, Value]]:
    """Every state the transition can lead to from `state` (several for `x := ?`).

    Empty where the guard is false, where a value would leave its domain, and where applying
    the actions would not change the state.
    """
    if not holds(transition.guard, state):
        return
    fixed: dict[str, Value] = {}
    free: list[str] = []
    for action in transition.actions:
        if action.value is None:
            free.append(action.target)
            continue
        value = evaluate(action.value, state)
        if not domains[action.target].contains(value):
            return
        fixed[action.target] = value
    choices = [domains[name].values() for name in free]
    for picked in itertools.product(*choices):
        after = dict(state)
        after.update(fixed)
        after.update(zip(free, picked, strict=True))
        if after != state:
            yield after


def changes(
    transition: Transition, state: State, domains: Mapping[str, Domain]
) -> dict[str, Value]:
    """What taking `transition` from `state` changes (its first successor); nothing where it
    is not enabled. For a step a person takes, whose writes the controller applies or
    awaits."""
    after = next(successors(transition, state, domains), None)
    return {} if after is None else {n: v for n, v in after.items() if state[n] != v}


def is_enabled(transition: Transition, state: State, domains: Mapping[str, Domain]) -> bool:
    return next(successors(transition, state, domains), None) is not None
