"""The expression and action language (SEMANTICS §2) as an immutable syntax tree.

The parser builds these nodes with `Name` leaves; name resolution replaces every `Name` by a
`Var` (a variable's full name) or a `Const` (an enumeration literal), so a compiled model holds
no `Name`. Spans are offsets into the source text, kept for messages and left out of equality,
so two models written differently but meaning the same compare equal.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from seqplan.domains import Value, format_value

Span = tuple[int, int]
"""Start and end offsets of a node in the text it was parsed from."""


@dataclass(frozen=True)
class Const:
    """A literal: `true`, `false`, an integer, or an enumeration value."""

    value: Value
    span: Span | None = field(default=None, compare=False, repr=False)
    kind: type = field(init=False, repr=False)
    """The value's type, so that equality tells `1` from `true` (Python's `1 == True`)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", type(self.value))


@dataclass(frozen=True)
class Var:
    """A variable, by its full name (`conveyor.s1`, or `product` for a decision variable)."""

    name: str
    span: Span | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class Name:
    """A name as written, before resolution: a variable or an enumeration literal."""

    text: str
    span: Span | None = field(default=None, compare=False, repr=False)


def _cached_hash(node: Not | Binary) -> int:
    """A tree node's hash, computed once and without recursion: encoders key their caches by
    whole expressions (a dataclass's own hash walks the whole tree on every lookup), and a
    guard extracted from many specifications can be a chain thousands of operators long."""
    found: int | None = node.__dict__.get("_hash")
    if found is not None:
        return found
    stack: list[Not | Binary] = [node]
    while stack:
        top = stack[-1]
        children = (top.operand,) if isinstance(top, Not) else (top.left, top.right)
        pending = [c for c in children if isinstance(c, Not | Binary) and "_hash" not in c.__dict__]
        if pending:
            stack.extend(pending)
            continue
        stack.pop()
        key = ("!", top.operand) if isinstance(top, Not) else (top.op, top.left, top.right)
        object.__setattr__(top, "_hash", hash(key))  # the children's hashes are cached now
    cached: int = node.__dict__["_hash"]
    return cached


@dataclass(frozen=True)
class Not:
    operand: Expr
    span: Span | None = field(default=None, compare=False, repr=False)

    def __hash__(self) -> int:
        return _cached_hash(self)


@dataclass(frozen=True)
class Binary:
    """A binary operator: logic (`&&`, `||`, `->`, `<->`), comparison, or `+`/`-`."""

    op: str
    left: Expr
    right: Expr
    span: Span | None = field(default=None, compare=False, repr=False)

    def __hash__(self) -> int:
        return _cached_hash(self)


Expr = Const | Var | Name | Not | Binary

LOGIC_OPS = ("->", "<->", "||", "&&")
COMPARE_OPS = ("==", "!=", "<", "<=", ">", ">=")
ORDER_OPS = ("<", "<=", ">", ">=")
ARITH_OPS = ("+", "-")

_PRECEDENCE = {"->": 1, "<->": 2, "||": 3, "&&": 4, "!": 5, "cmp": 6, "+": 7, "-": 7}


@dataclass(frozen=True)
class Action:
    """`target := value`; a `value` of None is the free choice `target := ?`."""

    target: str
    value: Expr | None
    span: Span | None = field(default=None, compare=False, repr=False)
    target_span: Span | None = field(default=None, compare=False, repr=False)

    @property
    def is_free(self) -> bool:
        return self.value is None


TRUE = Const(True)


def _level(expr: Expr) -> int:
    if isinstance(expr, Not):
        return _PRECEDENCE["!"]
    if isinstance(expr, Binary):
        return _PRECEDENCE["cmp"] if expr.op in COMPARE_OPS else _PRECEDENCE[expr.op]
    return 10


def format_expr(expr: Expr) -> str:
    """The expression as text that parses back to the same tree (minimal parentheses)."""
    if isinstance(expr, Const):
        return format_value(expr.value)
    if isinstance(expr, Var):
        return expr.name
    if isinstance(expr, Name):
        return expr.text
    if isinstance(expr, Not):
        inner = format_expr(expr.operand)
        bare = isinstance(expr.operand, Not) or _level(expr.operand) > _PRECEDENCE["+"]
        return f"!{inner}" if bare else f"!({inner})"
    level = _level(expr)
    left, right = format_expr(expr.left), format_expr(expr.right)
    if expr.op == "->":
        # right associative: a -> b -> c is a -> (b -> c)
        left_needs, right_needs = _level(expr.left) <= level, _level(expr.right) < level
    elif expr.op in COMPARE_OPS:
        # comparisons do not chain
        left_needs, right_needs = _level(expr.left) <= level, _level(expr.right) <= level
    else:
        # left associative
        left_needs, right_needs = _level(expr.left) < level, _level(expr.right) <= level
    if left_needs:
        left = f"({left})"
    if right_needs:
        right = f"({right})"
    return f"{left} {expr.op} {right}"


def format_action(action: Action) -> str:
    value = "?" if action.value is None else format_expr(action.value)
    return f"{action.target} := {value}"


def format_actions(actions: tuple[Action, ...]) -> str:
    return ", ".join(format_action(a) for a in actions)


def format_transition(guard: Expr, actions: tuple[Action, ...]) -> str:
    """`GUARD / ACTIONS`, the thesis' g/A, as the model format writes a transition."""
    guard_text = "" if guard == TRUE else format_expr(guard)
    body = format_actions(actions)
    return f"{guard_text} / {body}".strip()


def variables_of(expr: Expr) -> frozenset[str]:
    """The full names of the variables an expression reads."""
    if isinstance(expr, Var):
        return frozenset((expr.name,))
    if isinstance(expr, Not):
        return variables_of(expr.operand)
    if isinstance(expr, Binary):
        return variables_of(expr.left) | variables_of(expr.right)
    return frozenset()
