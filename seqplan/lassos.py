"""LTL formulas on lassos: the ultimately periodic paths NuSMV's counterexamples are.

Used to make counterexamples shorter (`seqplan.backends.nusmv.traces.shortest_lasso`): a
candidate lasso is kept only if the formula still fails on it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from seqplan.domains import Value
from seqplan.semantics import evaluate
from seqplan.temporal import FBinary, FNot, Formula, Unary, Until


def holds_on_lasso(
    formula: Formula, states: Sequence[Mapping[str, Value]], loop_start: int
) -> bool:
    """An LTL formula on the infinite path `states[:-1]` whose last state, `states[-1]`, is
    `states[loop_start]` again (so position n - 1 is followed by `loop_start`). U and R are
    the least and greatest fixed points on the finite lasso."""
    n = len(states) - 1
    following = [*range(1, n), loop_start]

    def values(node: Formula) -> list[bool]:
        if isinstance(node, FNot):
            return [not v for v in values(node.operand)]
        if isinstance(node, FBinary):
            a, b = values(node.left), values(node.right)
            return [_connect(node.op, x, y) for x, y in zip(a, b, strict=True)]
        if isinstance(node, Unary):
            inner = values(node.operand)
            if node.op == "X":
                return [inner[following[i]] for i in range(n)]
            if node.op == "F":
                return _fixpoint([True] * n, inner, following, least=True)
            if node.op == "G":
                return _fixpoint([False] * n, inner, following, least=False)
            raise ValueError(f"{node.op} is not an LTL operator")
        if isinstance(node, Until):
            if node.quantifier is not None:
                raise ValueError("A [...] and E [...] are not LTL")
            left, right = values(node.left), values(node.right)
            if node.op == "U":
                return _fixpoint(left, right, following, least=True)
            return _fixpoint(left, right, following, least=False)
        return [bool(evaluate(node, states[i])) for i in range(n)]

    return values(formula)[0]


def _fixpoint(
    left: list[bool], right: list[bool], following: list[int], *, least: bool
) -> list[bool]:
    """`left U right` (least: right or left and next) or `left R right` (greatest: right and
    (left or next)), iterated to the fixed point over the lasso's positions."""
    n = len(right)
    current = [not least] * n
    for _ in range(n + 1):
        if least:
            new = [right[i] or (left[i] and current[following[i]]) for i in range(n)]
        else:
            new = [right[i] and (left[i] or current[following[i]]) for i in range(n)]
        if new == current:
            break
        current = new
    return current


def _connect(op: str, a: bool, b: bool) -> bool:
    if op == "&&":
        return a and b
    if op == "||":
        return a or b
    if op == "->":
        return (not a) or b
    return a == b
