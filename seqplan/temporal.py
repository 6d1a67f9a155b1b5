"""CTL and LTL formulas over the expression language (SEMANTICS §5, `verify:`).

A formula's state predicates are ordinary expressions (`Expr`): the largest subtrees without a
temporal operator stay plain expressions, so they are resolved and type checked like every
other predicate of a model. Only where a temporal operator sits below a connective does the
tree use `FNot` / `FBinary`. CTL and LTL share one grammar; `logic_errors` says which
operators do not belong to the logic a property is written in.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

from seqplan.expr import Binary, Const, Expr, Name, Not, Span, Var, format_expr

CTL_UNARY = ("AG", "AF", "AX", "EG", "EF", "EX")
LTL_UNARY = ("G", "F", "X")


@dataclass(frozen=True)
class FNot:
    operand: Formula
    span: Span | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class FBinary:
    """A connective (`&&`, `||`, `->`, `<->`) with a temporal formula below it."""

    op: str
    left: Formula
    right: Formula
    span: Span | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class Unary:
    """`AG φ`, `EF φ`, ... (CTL) or `G φ`, `F φ`, `X φ` (LTL)."""

    op: str
    operand: Formula
    span: Span | None = field(default=None, compare=False, repr=False)
    op_span: Span | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class Until:
    """`A [φ U ψ]`, `E [φ U ψ]` (CTL) or `φ U ψ`, `φ R ψ` (LTL: no quantifier)."""

    quantifier: str | None
    op: str
    left: Formula
    right: Formula
    span: Span | None = field(default=None, compare=False, repr=False)
    op_span: Span | None = field(default=None, compare=False, repr=False)


Formula = Const | Var | Name | Not | Binary | FNot | FBinary | Unary | Until
Temporal = FNot | FBinary | Unary | Until
TEMPORAL_TYPES = (FNot, FBinary, Unary, Until)


def is_state_predicate(formula: Formula) -> bool:
    return not isinstance(formula, TEMPORAL_TYPES)


def negate(formula: Formula) -> Formula:
    if isinstance(formula, TEMPORAL_TYPES):
        return FNot(formula)
    return Not(formula)


def connect(op: str, left: Formula, right: Formula, span: Span | None = None) -> Formula:
    """`left op right`: a plain expression when both sides are state predicates."""
    if isinstance(left, TEMPORAL_TYPES) or isinstance(right, TEMPORAL_TYPES):
        return FBinary(op, left, right, span)
    return Binary(op, left, right, span)


def predicates_of(formula: Formula) -> Iterator[Expr]:
    """The state predicates of a formula, left to right."""
    if isinstance(formula, FNot | Unary):
        yield from predicates_of(formula.operand)
    elif isinstance(formula, FBinary | Until):
        yield from predicates_of(formula.left)
        yield from predicates_of(formula.right)
    else:
        yield formula


def map_predicates(formula: Formula, change: Callable[[Expr], Expr]) -> Formula:
    """The formula with each state predicate replaced by `change(predicate)`."""
    if isinstance(formula, FNot):
        return FNot(map_predicates(formula.operand, change), formula.span)
    if isinstance(formula, Unary):
        return Unary(
            formula.op, map_predicates(formula.operand, change), formula.span, formula.op_span
        )
    if isinstance(formula, FBinary):
        left, right = map_predicates(formula.left, change), map_predicates(formula.right, change)
        return FBinary(formula.op, left, right, formula.span)
    if isinstance(formula, Until):
        left, right = map_predicates(formula.left, change), map_predicates(formula.right, change)
        return Until(formula.quantifier, formula.op, left, right, formula.span, formula.op_span)
    return change(formula)


def logic_errors(formula: Formula, logic: str) -> list[tuple[str, Span | None]]:
    """Operators that do not belong to `logic` ("ctl" or "ltl"), with where they are."""
    found: list[tuple[str, Span | None]] = []

    def visit(node: Formula) -> None:
        if isinstance(node, Unary):
            if logic == "ctl" and node.op in LTL_UNARY:
                found.append(
                    (
                        f"'{node.op}' is an LTL operator; in CTL say which paths:"
                        f" A{node.op} (all) or E{node.op} (some)",
                        node.op_span,
                    )
                )
            elif logic == "ltl" and node.op in CTL_UNARY:
                found.append(
                    (
                        f"'{node.op}' is a CTL operator; LTL formulas speak of every path:"
                        f" write {node.op[1]}",
                        node.op_span,
                    )
                )
            visit(node.operand)
        elif isinstance(node, Until):
            if logic == "ctl" and node.quantifier is None:
                found.append(
                    (
                        f"'{node.op}' needs a path quantifier in CTL: A [p U q] or E [p U q]",
                        node.op_span,
                    )
                )
            elif logic == "ctl" and node.op != "U":
                found.append(("CTL has only U under A [...] and E [...]", node.op_span))
            elif logic == "ltl" and node.quantifier is not None:
                found.append(
                    (
                        f"'{node.quantifier} [... U ...]' is CTL; in LTL write p U q",
                        node.op_span or node.span,
                    )
                )
            visit(node.left)
            visit(node.right)
        elif isinstance(node, FNot):
            visit(node.operand)
        elif isinstance(node, FBinary):
            visit(node.left)
            visit(node.right)

    visit(formula)
    return found


_LEVEL = {"->": 1, "<->": 2, "||": 3, "&&": 4, "U": 5, "R": 5, "unary": 6}


def _level(formula: Formula) -> int:
    if isinstance(formula, FBinary):
        return _LEVEL[formula.op]
    if isinstance(formula, Until):
        return 10 if formula.quantifier else _LEVEL[formula.op]
    if isinstance(formula, FNot | Unary):
        return _LEVEL["unary"]
    if isinstance(formula, Binary) and formula.op in ("->", "<->", "||", "&&"):
        return _LEVEL[formula.op]
    return 10 if isinstance(formula, Const | Var | Name) else _LEVEL["unary"]


def format_formula(formula: Formula) -> str:
    """The formula as text that parses back to the same tree."""
    if isinstance(formula, FNot):
        inner = format_formula(formula.operand)
        return f"!{inner}" if _level(formula.operand) >= _LEVEL["unary"] else f"!({inner})"
    if isinstance(formula, Unary):
        inner = format_formula(formula.operand)
        operand = inner if _level(formula.operand) >= _LEVEL["unary"] else f"({inner})"
        return f"{formula.op} {operand}"
    if isinstance(formula, Until):
        left, right = format_formula(formula.left), format_formula(formula.right)
        if formula.quantifier:
            return f"{formula.quantifier} [{left} {formula.op} {right}]"
        # right associative
        if _level(formula.left) <= _LEVEL["U"]:
            left = f"({left})"
        if _level(formula.right) < _LEVEL["U"]:
            right = f"({right})"
        return f"{left} {formula.op} {right}"
    if isinstance(formula, FBinary):
        level = _LEVEL[formula.op]
        left, right = format_formula(formula.left), format_formula(formula.right)
        if formula.op == "->":
            left_needs, right_needs = _level(formula.left) <= level, _level(formula.right) < level
        else:
            left_needs, right_needs = _level(formula.left) < level, _level(formula.right) <= level
        if left_needs:
            left = f"({left})"
        if right_needs:
            right = f"({right})"
        return f"{left} {formula.op} {right}"
    return format_expr(formula)
