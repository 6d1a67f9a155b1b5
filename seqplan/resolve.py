"""Name resolution and type checking of expressions and actions (SEMANTICS §2).

A bare name inside a resource is that resource's variable, then a decision variable; a dotted
name is a full variable name; `op.NAME` is an operation's state where operation states may be
read. A name that is no variable is an enumeration literal if it is compared with (or assigned
to) an enumeration, resolved against that domain. Every mistake is reported with its span.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from seqplan.domains import MAX_INTEGER, BoolDomain, EnumDomain, RangeDomain, format_value
from seqplan.draft import Src
from seqplan.errors import ErrorSink
from seqplan.expr import (
    ARITH_OPS,
    COMPARE_OPS,
    ORDER_OPS,
    Action,
    Binary,
    Const,
    Expr,
    Name,
    Not,
    Span,
    Var,
    format_expr,
)
from seqplan.model import INTENTION_STATES, OPERATION_STATES, Variable, VarKind

OPERATION_STATE_DOMAIN = EnumDomain(OPERATION_STATES)
INTENTION_STATE_DOMAIN = EnumDomain(INTENTION_STATES)


class _Int:
    """The type of integer constants and arithmetic."""

    def __str__(self) -> str:
        return "integer"


class _Pending:
    """A bare name that is not a variable: an enumeration literal if the context has one."""


INT = _Int()
PENDING = _Pending()
Type = BoolDomain | EnumDomain | RangeDomain | _Int | _Pending


class _Failed(Exception):
    """An error was reported; stop checking this expression."""


@dataclass(frozen=True)
class Scope:
    """What names mean where an expression is written and which variables it may read."""

    resource: str | None = None
    readable: frozenset[VarKind] | None = None
    """Kinds of variables the expression may read; None: any."""
    operations: frozenset[str] | None = None
    """Operations whose state (`op.NAME`) may be read; None: no operation states here."""
    intentions: frozenset[str] | None = None
    """Intentions whose state (`intention.NAME`) may be read; None: none here."""
    readable_hint: str = ""
    """Why some kinds are not readable, added to the message."""


def _describe_type(t: Type) -> str:
    if isinstance(t, BoolDomain):
        return "bool"
    if isinstance(t, EnumDomain | RangeDomain):
        return str(t)
    return str(t)


def _is_int(t: Type) -> bool:
    return isinstance(t, RangeDomain | _Int)


class Resolver:
    """Resolves and checks the expressions of one model against its variables."""

    def __init__(
        self,
        sink: ErrorSink,
        variables: Mapping[str, Variable],
        operations: frozenset[str],
        broken: set[str],
    ) -> None:
        self.sink = sink
        self.variables = variables
        self.operations = operations
        self.broken = broken
        """Variables whose declaration was reported wrong: their uses are not reported again."""

    def predicate(self, expr: Expr, src: Src, path: str, scope: Scope, what: str) -> Expr | None:
        """The resolved predicate, or None after reporting what is wrong with it."""
        check = _Check(self, src, path, scope, what)
        try:
            resolved, typ = check.infer(expr)
            check.require_bool(resolved, typ, expr)
        except _Failed:
            return None
        return resolved

    def actions(
        self, actions: tuple[Action, ...], src: Src, path: str, scope: Scope, what: str
    ) -> tuple[Action, ...] | None:
        """The resolved actions (targets by full name), or None after reporting errors."""
        check = _Check(self, src, path, scope, what)
        result: list[Action] = []
        seen: set[str] = set()
        ok = True
        for action in actions:
            try:
                resolved = check.action(action)
            except _Failed:
                ok = False
                continue
            if resolved.target in seen:
                check.error(f"{resolved.target} is written twice", action.target_span)
                ok = False
            seen.add(resolved.target)
            result.append(resolved)
        return tuple(result) if ok else None

    def lookup(self, text: str, scope: Scope) -> Variable | None:
        if "." not in text:
            if scope.resource is not None:
                local = self.variables.get(f"{scope.resource}.{text}")
                if local is not None:
                    return local
            decision = self.variables.get(text)
            return decision if decision is not None and decision.resource is None else None
        return self.variables.get(text)


class _Check:
    def __init__(self, resolver: Resolver, src: Src, path: str, scope: Scope, what: str) -> None:
        self.r = resolver
        self.src = src
        self.path = path
        self.scope = scope
        self.what = what

    def error(self, message: str, span: Span | None, hint: str = "") -> _Failed:
        tail = f"; {hint}" if hint else ""
        self.r.sink.add(f"{message} in {self.what}{tail}", self.src.locate(span), self.path)
        return _Failed()

    # names -----------------------------------------------------------------------------

    def name(self, node: Name) -> tuple[Expr, Type]:
        text = node.text
        if text.startswith(("op.", "intention.")) and text.count(".") == 1:
            return self.activity_state(node)
        variable = self.r.lookup(text, self.scope)
        if variable is None:
            return node, PENDING
        readable = self.scope.readable
        if readable is not None and variable.kind not in readable:
            kinds = " or ".join(sorted(k.value for k in readable))
            raise self.error(
                f"{variable.name} is a {variable.kind.value} variable",
                node.span,
                self.scope.readable_hint or f"only {kinds} variables may be read here",
            )
        return Var(variable.name, node.span), variable.domain

    def activity_state(self, node: Name) -> tuple[Expr, Type]:
        """`op.NAME` or `intention.NAME`: the state of an operation or an intention."""
        prefix, name = node.text.split(".", 1)
        what = "operation" if prefix == "op" else "intention"
        if self.scope.operations is None or self.scope.intentions is None:
            raise self.error(
                f"{what} state {node.text} read",
                node.span,
                f"{what} states may only be read in operation_specs",
            )
        known = self.scope.operations if prefix == "op" else self.scope.intentions
        if name not in known:
            raise self.error(f"unknown {what} '{name}' in {node.text}", node.span)
        domain = OPERATION_STATE_DOMAIN if prefix == "op" else INTENTION_STATE_DOMAIN
        return Var(node.text, node.span), domain

    def unknown(self, node: Name) -> _Failed:
        text = node.text
        if self.is_broken(text):
            return _Failed()
        if "." not in text and self.scope.resource is not None:
            return self.error(
                f"unknown variable '{text}' (no {self.scope.resource}.{text}"
                f" and no decision variable {text})",
                node.span,
            )
        if "." not in text:
            hint = self.resource_variable_hint(text)
            return self.error(f"unknown variable '{text}'{hint}", node.span)
        return self.error(f"unknown variable '{text}'", node.span)

    def is_broken(self, text: str) -> bool:
        local = f"{self.scope.resource}.{text}" if self.scope.resource else text
        return text in self.r.broken or local in self.r.broken

    def resource_variable_hint(self, text: str) -> str:
        owners = sorted(v.name for v in self.r.variables.values() if v.local_name == text)
        if owners:
            return f" (outside a resource write the full name: {', '.join(owners)})"
        return ""

    def literal(self, node: Name, domain: EnumDomain, other: Expr) -> Expr:
        if node.text in domain.names:
            return Const(node.text, node.span)
        if "." in node.text or self.is_broken(node.text):
            raise self.unknown(node)
        owner = f"{other.name}'s domain" if isinstance(other, Var) else "the domain"
        raise self.error(
            f"'{node.text}' is neither a variable nor a value of {owner} {domain}", node.span
        )

    # expressions -------------------------------------------------------------------------

    def infer(self, expr: Expr) -> tuple[Expr, Type]:
        if isinstance(expr, Const):
            return expr, (BoolDomain() if isinstance(expr.value, bool) else INT)
        if isinstance(expr, Name):
            return self.name(expr)
        if isinstance(expr, Var):
            variable = self.r.variables[expr.name]
            return expr, variable.domain
        if isinstance(expr, Not):
            operand, typ = self.infer(expr.operand)
            self.require_bool(operand, typ, expr.operand)
            return Not(operand, expr.span), BoolDomain()
        if expr.op in COMPARE_OPS:
            return self.compare(expr)
        if expr.op in ARITH_OPS:
            left = self.integer(expr.left, expr.op)
            right = self.integer(expr.right, expr.op)
            result = Binary(expr.op, left, right, expr.span)
            low, high = self.bounds(result)
            if max(-low, high) > MAX_INTEGER:
                reach = high if high > MAX_INTEGER else low
                raise self.error(
                    f"{_show(result)} can reach {reach}, beyond the integers a model may use"
                    f" ({-MAX_INTEGER}..{MAX_INTEGER}); narrow the variables' ranges",
                    expr.span,
                )
            return result, INT
        left, ltyp = self.infer(expr.left)
        self.require_bool(left, ltyp, expr.left)
        right, rtyp = self.infer(expr.right)
        self.require_bool(right, rtyp, expr.right)
        return Binary(expr.op, left, right, expr.span), BoolDomain()

    def bounds(self, expr: Expr) -> tuple[int, int]:
        """The least and greatest value a resolved integer expression can take, so that no
        sum a model writes overflows the 32-bit integers of NuSMV (and of a PLC)."""
        if isinstance(expr, Const):
            assert isinstance(expr.value, int)
            return expr.value, expr.value
        if isinstance(expr, Var):
            domain = self.r.variables[expr.name].domain
            assert isinstance(domain, RangeDomain)
            return domain.low, domain.high
        assert isinstance(expr, Binary)
        (a, b), (c, d) = self.bounds(expr.left), self.bounds(expr.right)
        return (a + c, b + d) if expr.op == "+" else (a - d, b - c)

    def integer(self, expr: Expr, op: str) -> Expr:
        resolved, typ = self.infer(expr)
        if isinstance(typ, _Pending):
            assert isinstance(expr, Name)
            raise self.unknown(expr)
        if not _is_int(typ):
            raise self.error(
                f"'{op}' needs integers, but {_show(resolved)} is {_describe_type(typ)}", expr.span
            )
        return resolved

    def require_bool(self, resolved: Expr, typ: Type, original: Expr) -> None:
        if isinstance(typ, BoolDomain):
            return
        if isinstance(typ, _Pending):
            assert isinstance(original, Name)
            raise self.unknown(original)
        if isinstance(typ, EnumDomain):
            example = f"{_show(resolved)} == {typ.names[0]}"
            raise self.error(
                f"{_show(resolved)} is not a boolean but has the domain {typ}",
                original.span,
                f"compare it, for example {example}",
            )
        raise self.error(
            f"{_show(resolved)} is an integer, not a boolean",
            original.span,
            f"compare it, for example {_show(resolved)} > 0",
        )

    def compare(self, expr: Binary) -> tuple[Expr, Type]:
        left, ltyp = self.infer(expr.left)
        right, rtyp = self.infer(expr.right)
        if isinstance(ltyp, _Pending) and isinstance(rtyp, _Pending):
            assert isinstance(expr.left, Name)
            raise self.unknown(expr.left)
        if isinstance(ltyp, _Pending):
            assert isinstance(expr.left, Name)
            left, ltyp = self.pending(expr.left, rtyp, right)
        elif isinstance(rtyp, _Pending):
            assert isinstance(expr.right, Name)
            right, rtyp = self.pending(expr.right, ltyp, left)
        else:
            self.not_ambiguous(expr.left, left, rtyp)
            self.not_ambiguous(expr.right, right, ltyp)
        self.comparable(expr, left, ltyp, right, rtyp)
        return Binary(expr.op, left, right, expr.span), BoolDomain()

    def pending(self, node: Name, other_type: Type, other: Expr) -> tuple[Expr, Type]:
        if isinstance(other_type, EnumDomain):
            return self.literal(node, other_type, other), other_type
        raise self.unknown(node)

    def not_ambiguous(self, original: Expr, resolved: Expr, other_type: Type) -> None:
        """A bare name that is a variable and also a value of the compared domain."""
        if (
            isinstance(original, Name)
            and "." not in original.text
            and isinstance(other_type, EnumDomain)
            and original.text in other_type.names
            and isinstance(resolved, Var)
        ):
            raise self.error(
                f"'{original.text}' is ambiguous: the variable {resolved.name} and a value of"
                f" {other_type}",
                original.span,
                "rename one of them",
            )

    def comparable(self, expr: Binary, left: Expr, ltyp: Type, right: Expr, rtyp: Type) -> None:
        if _is_int(ltyp) and _is_int(rtyp):
            self.in_range(expr.op, left, right)
            self.in_range(expr.op, right, left)
            return
        if expr.op in ORDER_OPS:
            culprit, typ = (left, ltyp) if not _is_int(ltyp) else (right, rtyp)
            raise self.error(
                f"'{expr.op}' compares integers, but {_show(culprit)} is {_describe_type(typ)}",
                expr.span,
            )
        same = (isinstance(ltyp, BoolDomain) and isinstance(rtyp, BoolDomain)) or (
            isinstance(ltyp, EnumDomain) and isinstance(rtyp, EnumDomain) and ltyp.same_values(rtyp)
        )
        if not same:
            raise self.error(
                f"cannot compare {_show(left)} ({_describe_type(ltyp)}) with"
                f" {_show(right)} ({_describe_type(rtyp)})",
                expr.span,
            )

    def in_range(self, op: str, var: Expr, const: Expr) -> None:
        if op not in ("==", "!=") or not isinstance(var, Var) or not isinstance(const, Const):
            return
        domain = self.r.variables[var.name].domain
        if not domain.contains(const.value):
            raise self.error(
                f"value {format_value(const.value)} is not in the domain {domain} of {var.name}",
                const.span,
            )

    # actions -----------------------------------------------------------------------------

    def action(self, action: Action) -> Action:
        variable = self.r.lookup(action.target, self.scope)
        if variable is None:
            raise self.unknown(Name(action.target, action.target_span))
        if action.value is None:
            return Action(variable.name, None, action.span, action.target_span)
        value = self.assigned(variable, action.value)
        return Action(variable.name, value, action.span, action.target_span)

    def assigned(self, target: Variable, value: Expr) -> Expr:
        domain = target.domain
        resolved, typ = self.infer(value)
        if isinstance(typ, _Pending):
            assert isinstance(value, Name)
            if isinstance(domain, EnumDomain):
                return self.literal(value, domain, Var(target.name))
            raise self.unknown(value)
        if isinstance(domain, EnumDomain) and isinstance(typ, EnumDomain):
            self.not_ambiguous(value, resolved, domain)
            if domain.same_values(typ):
                return resolved
        elif isinstance(domain, BoolDomain) and isinstance(typ, BoolDomain):
            return resolved
        elif isinstance(domain, RangeDomain) and _is_int(typ):
            if isinstance(resolved, Const) and not domain.contains(resolved.value):
                raise self.error(
                    f"value {format_value(resolved.value)} is not in the domain {domain}"
                    f" of {target.name}",
                    value.span,
                )
            return resolved
        raise self.error(
            f"cannot assign {_show(resolved)} ({_describe_type(typ)}) to {target.name}"
            f" ({_describe_type(domain)})",
            value.span,
        )


def _show(expr: Expr) -> str:
    return format_expr(expr)
