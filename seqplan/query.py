"""Expressions and values given on the command line or through the API, checked against a model.

`--goal '!conveyor.s2'` and `--from conveyor.motor=true` are read with the same parser and
resolver as the model file, at model level (full names), and their mistakes are located in
the text the user typed.
"""

from __future__ import annotations

import re
from dataclasses import replace

from seqplan.domains import BoolDomain, RangeDomain, Value
from seqplan.draft import Src
from seqplan.errors import ErrorSink, Location, ModelErrors
from seqplan.expr import Expr
from seqplan.model import Model, Spec
from seqplan.parser import ExprSyntaxError, parse_predicate
from seqplan.resolve import Resolver, Scope
from seqplan.semantics import holds


def resolve_predicate(model: Model, text: str, source: str = "<expression>") -> Expr:
    """A predicate over the model's variables (full names); raises `ModelErrors`."""
    sink = ErrorSink()
    src = Src(text, Location(source, None, None, text, 1))
    try:
        parsed = parse_predicate(text)
    except ExprSyntaxError as error:
        sink.add(error.message, src.locate((error.offset, error.offset + error.width)))
        sink.raise_if_any()
        raise AssertionError("unreachable") from None
    operations = frozenset(op.name for op in model.operations)
    resolved = Resolver(sink, model.variables, operations, set()).predicate(
        parsed, src, "", Scope(), "the expression"
    )
    sink.raise_if_any()
    assert resolved is not None
    return resolved


def add_spec(model: Model, name: str, text: str) -> Model:
    """The model with one more model-level resource specification, checked like the others
    (SEMANTICS §11: a running system's specifications can change; extract the guards of the
    new model again)."""
    where = Location("<spec>", None, None, text, 1, max(1, len(text)))
    if any(s.name == name for s in model.all_specs):
        raise ModelErrors.single(f"duplicate specification '{name}'", where)
    predicate = resolve_predicate(model, text, "<spec>")
    if not holds(predicate, model.initial_state()):
        raise ModelErrors.single(f"the initial state violates the specification {name}", where)
    return replace(model, specs=(*model.specs, Spec(name, predicate)), forbidden=None)


_SMALL_INTEGER = re.compile(r"-?[0-9]{1,18}")


def parse_assignment(model: Model, text: str, source: str = "--from") -> tuple[str, Value]:
    """`NAME=VALUE` with a full variable name and a value of its domain."""
    where = Location(source, None, None, text, 1, max(1, len(text)))
    name, sep, raw = text.partition("=")
    name, raw = name.strip(), raw.strip()
    if not sep or not name or not raw:
        raise ModelErrors.single(f"expected NAME=VALUE, like conveyor.motor=true: '{text}'", where)
    variable = model.variables.get(name)
    if variable is None:
        close = sorted(n for n in model.variables if n.endswith(f".{name}"))
        hint = f" (did you mean {', '.join(close)}?)" if close else ""
        raise ModelErrors.single(f"unknown variable '{name}'{hint}", where.shifted(0, len(name)))
    domain = variable.domain
    value: Value = raw
    if isinstance(domain, BoolDomain) and raw in ("true", "false"):
        value = raw == "true"
    elif isinstance(domain, RangeDomain) and _SMALL_INTEGER.fullmatch(raw):
        value = int(raw)  # a longer number is in no range: reported below, not converted
    if not domain.contains(value):
        offset = len(text) - len(text.lstrip()) + text.index("=") + 1
        raise ModelErrors.single(
            f"'{raw}' is not in the domain {domain} of {name}",
            where.shifted(offset, len(raw), columns=False),
        )
    return name, value
