"""Expressions and CTL/LTL formulas as SMV text, through a `NameMap`.

Every operator is written with parentheses, so SMV's own precedence never matters; long runs
of `&&` and `||` (guard extraction's sums of products) are written flat, not nested.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from seqplan.backends.smv.names import NameMap
from seqplan.domains import Value
from seqplan.expr import Binary, Const, Expr, Name, Not, Var
from seqplan.temporal import FBinary, FNot, Formula, Unary, Until

_OPS = {
    "&&": "&",
    "||": "|",
    "->": "->",
    "<->": "<->",
    "==": "=",
    "!=": "!=",
    "<": "<",
    "<=": "<=",
    ">": ">",
    ">=": ">=",
    "+": "+",
    "-": "-",
}

Rename = Callable[[str], str]
"""A variable's full name to the SMV text that stands for it (`x`, `next(x)`)."""


def value_text(names: NameMap, value: Value) -> str:
    if isinstance(value, bool):
        return "TRUE" if value else "FALSE"
    if isinstance(value, int):
        return str(value)
    return names.smv("literal", value)


def expr_text(names: NameMap, expr: Expr, rename: Rename | None = None) -> str:
    """The expression in SMV syntax; `rename` decides what a variable is written as."""
    variable = rename or (lambda name: names.smv("variable", name))

    def text(node: Expr) -> str:
        if isinstance(node, Const):
            return value_text(names, node.value)
        if isinstance(node, Var):
            return variable(node.name)
        if isinstance(node, Not):
            return f"!{text(node.operand)}"
        if isinstance(node, Name):
            raise TypeError(f"unresolved name {node.text!r}")
        if node.op in ("&&", "||"):
            parts = _chain(node, node.op)
            return "(" + f" {_OPS[node.op]} ".join(text(p) for p in parts) + ")"
        return f"({text(node.left)} {_OPS[node.op]} {text(node.right)})"

    return text(expr)


def _chain(expr: Expr, op: str) -> list[Expr]:
    """The operands of a run of one associative operator, left to right (no recursion)."""
    found: list[Expr] = []
    stack = [expr]
    while stack:
        node = stack.pop()
        if isinstance(node, Binary) and node.op == op:
            stack.append(node.right)
            stack.append(node.left)
        else:
            found.append(node)
    return found


def formula_text(names: NameMap, formula: Formula) -> str:
    """A CTL or LTL formula in NuSMV syntax (`R` is NuSMV's `V`)."""
    if isinstance(formula, FNot):
        return f"!({formula_text(names, formula.operand)})"
    if isinstance(formula, FBinary):
        left, right = formula_text(names, formula.left), formula_text(names, formula.right)
        return f"({left} {_OPS[formula.op]} {right})"
    if isinstance(formula, Unary):
        return f"{formula.op} ({formula_text(names, formula.operand)})"
    if isinstance(formula, Until):
        left, right = formula_text(names, formula.left), formula_text(names, formula.right)
        op = "V" if formula.op == "R" else "U"
        if formula.quantifier:
            return f"{formula.quantifier} [({left}) {op} ({right})]"
        return f"(({left}) {op} ({right}))"
    return expr_text(names, formula)


def substitute(expr: Expr, values: Mapping[str, Expr]) -> Expr:
    """The expression with each variable in `values` replaced (the state after a step)."""
    if isinstance(expr, Var):
        return values.get(expr.name, expr)
    if isinstance(expr, Not):
        return Not(substitute(expr.operand, values))
    if isinstance(expr, Binary):
        if expr.op in ("&&", "||"):
            parts = [substitute(part, values) for part in _chain(expr, expr.op)]
            result = parts[0]
            for part in parts[1:]:
                result = Binary(expr.op, result, part)
            return result
        return Binary(expr.op, substitute(expr.left, values), substitute(expr.right, values))
    return expr
