"""Parse the expression language with lark; the result keeps every node's position.

Names are left unresolved (`Name`); `seqplan.resolve` decides what they mean. Syntax errors
become `ExprSyntaxError` with the offset of the offending text and a hint for the mistakes
people make most (`=` for `==`, `&` for `&&`, `and`/`or`/`not`).
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from functools import cache, lru_cache
from importlib import resources
from pathlib import Path
from typing import Literal, cast

import lark
from lark import Lark, Token, Transformer, v_args

from seqplan.domains import (
    MAX_INTEGER,
    BoolDomain,
    Domain,
    EnumDomain,
    RangeDomain,
    Value,
    range_problem,
)
from seqplan.expr import TRUE, Action, Binary, Const, Expr, Name, Not, Span
from seqplan.temporal import FNot, Formula, Unary, Until, connect

StartRule = Literal["predicate", "transition", "actions", "declaration", "temporal"]

_FRIENDLY = {
    "COMPARE": "a comparison (==, !=, <, <=, >, >=)",
    "ADDOP": "'+' or '-'",
    "NAME": "a name",
    "INT": "an integer",
    "ASSIGN": "':='",
    "SLASH": "'/'",
    "FREE": "'?'",
    "$END": "the end of the expression",
    "TEMPORAL_UNARY": "a temporal operator (AG, EF, G, F, ...)",
    "QUANTIFIER": "'A [' or 'E ['",
    "UNTIL": "'U' or 'R'",
}

_HINTS = {
    "=": "use '==' to compare and ':=' to assign",
    "&": "use '&&' for 'and'",
    "|": "use '||' for 'or'",
    "and": "use '&&' for 'and'",
    "or": "use '||' for 'or'",
    "not": "use '!' for 'not'",
    "=>": "use '->' for implication",
    "<=>": "use '<->' for equivalence",
}


TEMPORAL_OPERATORS = frozenset(
    {"A", "E", "G", "F", "X", "U", "R", "W", "AG", "AF", "AX", "EG", "EF", "EX", "AU", "EU"}
)
_TEMPORAL_HINT = (
    " (a state predicate has no temporal operators: AG, F, U and the like belong in a"
    " `verify` property)"
)

_TOKEN_HINTS = {
    "SLASH": " (there is no division; '/' separates a transition's guard from its actions)",
    "COMPARE": " (comparisons do not chain: write a == b && b == c)",
    "ASSIGN": " (':=' assigns: a transition is GUARD / ACTIONS, so actions come after the '/';"
    " to compare, write '==')",
}


MAX_DEPTH = 100
"""How deeply an expression may nest: operators inside operators, a chain `a && b && ...`
counting one level per operator. Everything after the parser (resolution, the compiled
guards, SMV, the SAT and BDD encodings) walks expressions recursively; at this depth all of
them still work, with room for the guards and specifications they are combined with."""


class ExprSyntaxError(Exception):
    """A syntax error at `offset` in the text, `width` characters wide."""

    def __init__(self, message: str, offset: int, width: int = 1) -> None:
        super().__init__(message)
        self.message = message
        self.offset = offset
        self.width = width


@dataclass(frozen=True)
class Declaration:
    """A variable written in short form: `bool = true`, `{a, b} = a`, `0..24 = 3`."""

    domain: Domain
    initial: Value | None
    initial_span: Span | None


@dataclass(frozen=True)
class ParsedTransition:
    guard: Expr
    actions: tuple[Action, ...]


@cache
def _parser() -> Lark:
    """Built from the grammar once per machine: lark keeps the analysed grammar in a cache
    file (building it costs 70 ms, loading it 6 ms, of every command's start-up). The file
    is checked against the grammar, lark's version and Python's; without a usable cache
    folder the grammar is built every time."""
    grammar = resources.files("seqplan").joinpath("grammar.lark").read_text()
    return Lark(
        grammar,
        start=["predicate", "transition", "actions", "declaration", "temporal"],
        parser="lalr",
        propagate_positions=True,
        maybe_placeholders=True,
        cache=_grammar_cache() or False,
    )


def _grammar_cache() -> str | None:
    folder = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "seqplan"
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except (OSError, RuntimeError):  # not writable, a file in the way, no home
        return None
    return str(folder / "grammar.lark-cache")


def _span(meta: lark.tree.Meta) -> Span:
    return (meta.start_pos, meta.end_pos)


def _token_span(token: Token) -> Span:
    start = token.start_pos or 0
    return (start, start + len(token))


@v_args(meta=True)
class _ToAst(Transformer[Token, object]):
    def implies(self, meta: lark.tree.Meta, c: list[Expr]) -> Expr:
        return Binary("->", c[0], c[1], _span(meta))

    def iff(self, meta: lark.tree.Meta, c: list[Expr]) -> Expr:
        return Binary("<->", c[0], c[1], _span(meta))

    def disj(self, meta: lark.tree.Meta, c: list[Expr]) -> Expr:
        return Binary("||", c[0], c[1], _span(meta))

    def conj(self, meta: lark.tree.Meta, c: list[Expr]) -> Expr:
        return Binary("&&", c[0], c[1], _span(meta))

    def negation(self, meta: lark.tree.Meta, c: list[Expr]) -> Expr:
        return Not(c[0], _span(meta))

    def compare(self, meta: lark.tree.Meta, c: list[object]) -> Expr:
        left, op, right = c
        assert isinstance(left, Expr) and isinstance(right, Expr)
        return Binary(str(op), left, right, _span(meta))

    def arith(self, meta: lark.tree.Meta, c: list[object]) -> Expr:
        left, op, right = c
        assert isinstance(left, Expr) and isinstance(right, Expr)
        return Binary(str(op), left, right, _span(meta))

    def name(self, meta: lark.tree.Meta, c: list[Token]) -> Expr:
        return Name(str(c[0]), _token_span(c[0]))

    def integer(self, meta: lark.tree.Meta, c: list[Token]) -> Expr:
        return Const(int(c[0]), _token_span(c[0]))

    def signed_integer(self, meta: lark.tree.Meta, c: list[Token]) -> Expr:
        return Const(int(f"{c[0]}{c[1]}"), _span(meta))

    def true(self, meta: lark.tree.Meta, c: list[Token]) -> Expr:
        return Const(True, _span(meta))

    def false(self, meta: lark.tree.Meta, c: list[Token]) -> Expr:
        return Const(False, _span(meta))

    def t_implies(self, meta: lark.tree.Meta, c: list[Formula]) -> Formula:
        return connect("->", c[0], c[1], _span(meta))

    def t_iff(self, meta: lark.tree.Meta, c: list[Formula]) -> Formula:
        return connect("<->", c[0], c[1], _span(meta))

    def t_disj(self, meta: lark.tree.Meta, c: list[Formula]) -> Formula:
        return connect("||", c[0], c[1], _span(meta))

    def t_conj(self, meta: lark.tree.Meta, c: list[Formula]) -> Formula:
        return connect("&&", c[0], c[1], _span(meta))

    def t_not(self, meta: lark.tree.Meta, c: list[Formula]) -> Formula:
        operand = c[0]
        if isinstance(operand, Const | Name | Not | Binary):
            return Not(operand, _span(meta))
        return FNot(operand, _span(meta))

    def t_unary_op(self, meta: lark.tree.Meta, c: list[object]) -> Formula:
        op, operand = c
        assert isinstance(op, Token)
        return Unary(str(op), cast(Formula, operand), _span(meta), _token_span(op))

    def t_until(self, meta: lark.tree.Meta, c: list[object]) -> Formula:
        left, op, right = c
        assert isinstance(op, Token)
        return Until(
            None, str(op), cast(Formula, left), cast(Formula, right), _span(meta), _token_span(op)
        )

    def t_path_until(self, meta: lark.tree.Meta, c: list[object]) -> Formula:
        quantifier, left, op, right = c
        assert isinstance(quantifier, Token) and isinstance(op, Token)
        return Until(
            str(quantifier),
            str(op),
            cast(Formula, left),
            cast(Formula, right),
            _span(meta),
            _token_span(op),
        )

    def transition(self, meta: lark.tree.Meta, c: list[object]) -> ParsedTransition:
        guard, _slash, actions = c
        return ParsedTransition(
            guard if isinstance(guard, Expr) else TRUE,
            actions if isinstance(actions, tuple) else (),
        )

    def actions(self, meta: lark.tree.Meta, c: list[Action]) -> tuple[Action, ...]:
        return tuple(c)

    def action(self, meta: lark.tree.Meta, c: list[object]) -> Action:
        target, _assign, value = c
        assert isinstance(target, Token)
        expr = value if isinstance(value, Expr) else None  # None: the free choice `?`
        return Action(str(target), expr, _span(meta), _token_span(target))

    def declaration(self, meta: lark.tree.Meta, c: list[object]) -> Declaration:
        domain, value = c
        assert isinstance(domain, BoolDomain | EnumDomain | RangeDomain)
        if value is None:
            return Declaration(domain, None, None)
        initial, span = cast(tuple[Value, Span], value)
        return Declaration(domain, initial, span)

    def bool_domain(self, meta: lark.tree.Meta, c: list[object]) -> Domain:
        return BoolDomain()

    def enum_domain(self, meta: lark.tree.Meta, c: list[Token]) -> Domain:
        return EnumDomain(tuple(str(t) for t in c))

    def range_domain(self, meta: lark.tree.Meta, c: list[int]) -> Domain:
        return RangeDomain(c[0], c[1])

    def signed(self, meta: lark.tree.Meta, c: list[Token]) -> int:
        return int("".join(str(t) for t in c))

    def name_value(self, meta: lark.tree.Meta, c: list[Token]) -> tuple[Value, Span]:
        return str(c[0]), _span(meta)

    def int_value(self, meta: lark.tree.Meta, c: list[int]) -> tuple[Value, Span]:
        return c[0], _span(meta)

    def true_value(self, meta: lark.tree.Meta, c: list[Token]) -> tuple[Value, Span]:
        return True, _span(meta)

    def false_value(self, meta: lark.tree.Meta, c: list[Token]) -> tuple[Value, Span]:
        return False, _span(meta)


def _describe_expected(expected: set[str]) -> str:
    names = sorted({_FRIENDLY.get(name, _terminal_text(name)) for name in expected})
    if "'&&'" in names:
        # after a complete operand lark lists every token that may follow in any context
        return "an operator (&&, ||, ->, <->, ==, ...) or the end of the expression"
    if len(names) > 6:
        names = [*names[:6], "..."]
    return ", ".join(names)


def _terminal_text(name: str) -> str:
    try:
        pattern = _parser().get_terminal(name).pattern
    except KeyError:
        return name.lower()
    return f"'{pattern.value}'"


def _hint(text: str, offset: int) -> str:
    for written in sorted(_HINTS, key=len, reverse=True):
        if text.startswith(written, offset):
            end = offset + len(written)
            if written.isalpha() and end < len(text) and (text[end].isalnum() or text[end] == "_"):
                continue
            if written == "=" and text.startswith("==", offset):
                continue
            return f" ({_HINTS[written]})"
    return ""


def _temporal_hint(text: str, offset: int, start: StartRule) -> str:
    """A temporal operator where a state predicate was expected (`--goal 'F s2'`): the word
    at the error or the one just before it."""
    if start == "temporal":
        return ""
    words = re.findall(r"[A-Za-z_][A-Za-z0-9_.]*", text[:offset])
    at = re.match(r"[A-Za-z_][A-Za-z0-9_.]*", text[offset:])
    candidates = [*words[-1:], *([at.group()] if at else [])]
    return _TEMPORAL_HINT if any(w in TEMPORAL_OPERATORS for w in candidates) else ""


def _syntax_error(
    text: str, error: lark.exceptions.UnexpectedInput, start: StartRule = "predicate"
) -> ExprSyntaxError:
    offset = error.pos_in_stream if error.pos_in_stream is not None else len(text)
    temporal = _temporal_hint(text, offset, start)
    if temporal:
        at = error.token if isinstance(error, lark.exceptions.UnexpectedToken) else None
        if at is not None and at.type == "$END":
            return ExprSyntaxError(f"the expression ends too early{temporal}", len(text), 1)
        width = len(at) if at is not None else 1
        return ExprSyntaxError(
            f"unexpected '{text[offset : offset + width]}'{temporal}", offset, width
        )
    if isinstance(error, lark.exceptions.UnexpectedToken):
        token = error.token
        if token.type == "$END":
            what = "the expression ends too early"
            offset, width = len(text), 1
        else:
            what = f"unexpected '{token}'"
            width = len(token)
        expected = _describe_expected(set(error.expected))
        if token.type == "COMPARE":  # a second comparison: do not suggest a third
            expected = expected.replace(", ==, ...", ", ...")
        if "ASSIGN" in error.expected and token.type == "COMPARE":
            hint = " (actions assign with ':=')"
        else:
            hint = _TOKEN_HINTS.get(token.type) or _hint(text, offset)
        if not expected:  # lark knows no token that may come here: name none
            return ExprSyntaxError(f"{what}{hint}", offset, width)
        return ExprSyntaxError(f"{what}{hint}; expected {expected}", offset, width)
    if isinstance(error, lark.exceptions.UnexpectedCharacters):
        hint = _hint(text, offset)
        char = text[offset] if offset < len(text) else ""
        return ExprSyntaxError(f"unexpected character '{char}'{hint}", offset, 1)
    return ExprSyntaxError("the expression ends too early", len(text), 1)


@lru_cache(maxsize=4096)
def _parse(text: str, start: StartRule) -> object:
    """Cached: generated and copied models repeat the same texts (`!m / m := true`) thousands
    of times, and the trees are immutable, their spans relative to the text."""
    if not text.strip():
        raise ExprSyntaxError("empty expression", 0, 1)
    try:
        tree = _parser().parse(text, start=start)
    except lark.exceptions.UnexpectedInput as error:
        raise _syntax_error(text, error, start) from None
    _check_limits(tree)
    return _ToAst().transform(tree)


def _check_limits(tree: lark.Tree[Token]) -> None:
    """The one place that bounds an expression's depth and its integers, before anything
    recursive (the transformer included) sees it. lark's LALR parser itself needs no stack."""
    stack: list[tuple[lark.Tree[Token], int]] = [(tree, 1)]
    while stack:
        node, depth = stack.pop()
        if depth > MAX_DEPTH:
            raise ExprSyntaxError(
                f"nested too deeply: more than {MAX_DEPTH} levels of operators; split it into"
                " several specifications, transitions or variables",
                node.meta.start_pos,
            )
        if node.data == "range_domain":
            _check_range(node)
        for child in reversed(node.children):  # the leftmost deepest node is found first
            if isinstance(child, lark.Tree):
                stack.append((child, depth + 1))
            elif isinstance(child, Token) and child.type == "INT":
                _check_integer(child)


def _check_integer(token: Token) -> None:
    digits = str(token).lstrip("0")
    if len(digits) > len(str(MAX_INTEGER)) or (digits and int(digits) > MAX_INTEGER):
        shown = str(token) if len(token) <= 30 else f"{str(token)[:12]}...({len(token)} digits)"
        raise ExprSyntaxError(
            f"the integer {shown} is too large: integers are between"
            f" {-MAX_INTEGER} and {MAX_INTEGER}",
            token.start_pos or 0,
            len(token),
        )


def _check_range(node: lark.Tree[Token]) -> None:
    low, high = (_signed_value(child) for child in node.children)
    problem = range_problem(low, high)
    if problem is not None:
        raise ExprSyntaxError(
            problem,
            node.meta.start_pos,
            node.meta.end_pos - node.meta.start_pos,
        )


def _signed_value(node: object) -> int:
    assert isinstance(node, lark.Tree)
    for child in node.children:
        assert isinstance(child, Token)
        if child.type == "INT":
            _check_integer(child)
    return int("".join(str(t) for t in node.children))


def parse_predicate(text: str) -> Expr:
    result = _parse(text, "predicate")
    assert isinstance(result, Expr)
    return result


def parse_transition(text: str) -> ParsedTransition:
    result = _parse(text, "transition")
    assert isinstance(result, ParsedTransition)
    return result


def parse_actions(text: str) -> tuple[Action, ...]:
    result = _parse(text, "actions")
    assert isinstance(result, tuple)
    return result


def parse_declaration(text: str) -> Declaration:
    result = _parse(text, "declaration")
    assert isinstance(result, Declaration)
    return result


def parse_temporal(text: str) -> Formula:
    """A CTL or LTL formula (which operators a logic allows: `seqplan.temporal.logic_errors`)."""
    return cast(Formula, _parse(text, "temporal"))
