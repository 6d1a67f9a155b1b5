"""`seqplan show`: a model as a person reads it, in Rich tables."""

from __future__ import annotations

import math
import os

from rich.console import Console
from rich.markup import escape
from rich.table import Table

from seqplan.domains import format_value
from seqplan.durations import format_duration
from seqplan.expr import format_actions, format_expr
from seqplan.model import (
    Model,
    OperationInvariant,
    Transition,
    TransitionKind,
    Variable,
    VarKind,
)

_WIDE = 160
"""Width when the output is not a terminal, so tables in files and pipes do not wrap."""


class _Console(Console):
    """Rich's console, except that a closed standard output is left to the command line's
    one exit path (`seqplan.tui.cli`) instead of Rich's `SystemExit(1)`: 1 means "no plan"."""

    def on_broken_pipe(self) -> None:
        self.quiet = True
        raise BrokenPipeError


def console() -> Console:
    width = None if os.isatty(1) or "COLUMNS" in os.environ else _WIDE
    return _Console(width=width, highlight=False, soft_wrap=False)


def state_space_text(size: int) -> str:
    """`41,472 states (2^15.3)`: the exact count and its size in bits."""
    bits = math.log2(size) if size > 0 else 0.0
    return f"{size:,} states (2^{bits:.1f})"


def _counts(model: Model) -> str:
    variables = model.variables.values()
    by_kind = [
        f"{sum(1 for v in variables if v.kind is kind)} {kind.value}"
        for kind in VarKind
        if any(v.kind is kind for v in variables)
    ]
    transitions = model.all_transitions
    operators = sum(1 for r in model.resources if r.operator)
    people = f" ({operators} operator{'' if operators == 1 else 's'})" if operators else ""
    parts = [
        _plural(len(model.resources), "resource") + people,
        f"{_plural(len(model.variables), 'variable')} ({', '.join(by_kind) or 'none'})",
        _plural(len(transitions), "transition"),
        _plural(len(model.all_specs), "specification"),
        _plural(len(model.operations), "operation"),
        _plural(len(model.intentions), "intention"),
    ]
    return ", ".join(parts)


def _plural(count: int, word: str) -> str:
    return f"{count} {word}{'' if count == 1 else 's'}"


def _table(title: str, *columns: str) -> Table:
    table = Table(
        title=title, title_justify="left", title_style="bold", show_edge=False, pad_edge=False
    )
    for column in columns:
        table.add_column(column, overflow="fold")
    return table


def _variables_table(variables: list[Variable]) -> Table:
    table = _table("Variables", "kind", "name", "domain", "initial", "doc")
    order = {kind: i for i, kind in enumerate(VarKind)}
    for v in sorted(variables, key=lambda v: order[v.kind]):
        table.add_row(v.kind.value, v.name, str(v.domain), format_value(v.initial), v.doc)
    return table


def _transitions_table(transitions: list[Transition]) -> Table:
    table = _table("Transitions", "kind", "name", "guard", "actions", "timeout")
    order = {kind: i for i, kind in enumerate(TransitionKind)}
    for t in sorted(transitions, key=lambda t: order[t.kind]):
        timeout = format_duration(t.timeout) if t.kind is TransitionKind.EFFECT else ""
        table.add_row(
            t.kind.value, t.name, format_expr(t.guard), format_actions(t.actions), timeout
        )
    return table


def _resources_table(model: Model) -> Table:
    """Which resources are people and what each device does by itself without a controller."""
    table = _table("Resources", "name", "operator", "when the controller is lost", "doc")
    for r in model.resources:
        lost = ", ".join(f"{name} := {format_value(value)}" for name, value in r.controller_lost)
        table.add_row(r.name, "operator" if r.operator else "", lost, r.doc)
    return table


def render_model(model: Model, out: Console | None = None) -> None:
    out = out or console()
    where = f" ({model.source})" if model.source else ""
    out.print(f"[bold]Model {model.name}[/bold]{where}")
    out.print(f"  {_counts(model)}")
    out.print(f"  state space: {state_space_text(model.state_space_size())}")
    out.print()
    if any(r.operator or r.controller_lost for r in model.resources):
        out.print(_resources_table(model))
        out.print()
    out.print(_variables_table(list(model.variables.values())))
    out.print()
    out.print(_transitions_table(list(model.all_transitions)))
    if model.all_specs:
        out.print()
        specs = _table("Resource specifications", "name", "invariant")
        for spec in model.all_specs:
            specs.add_row(spec.name, format_expr(spec.predicate))
        out.print(specs)
    if model.operations:
        out.print()
        ops = _table("Operations", "name", "pre", "variant", "goal", "actions", "effects")
        for op in model.operations:
            for i, v in enumerate(op.variants):
                ops.add_row(
                    op.name if i == 0 else "",
                    format_expr(op.pre) if i == 0 else "",
                    v.name or "",
                    format_expr(v.goal),
                    format_actions(v.actions),
                    format_actions(v.effects),
                )
        out.print(ops)
    if model.intentions:
        out.print()
        intentions = _table("Intentions", "name", "goal", "pre", "start", "reset")
        for intention in model.intentions:
            pre = "" if intention.pre is None else format_expr(intention.pre)
            intentions.add_row(
                intention.name,
                format_expr(intention.goal),
                pre,
                "yes" if intention.start else "",
                ", ".join(intention.reset),
            )
        out.print(intentions)
    if model.operation_specs:
        out.print()
        op_specs = _table("Operation specifications", "name", "kind", "rule")
        for s in model.operation_specs:
            if isinstance(s, OperationInvariant):
                op_specs.add_row(s.name, "invariant", format_expr(s.predicate))
            else:
                op_specs.add_row(s.name, "before", " before ".join(s.order))
        out.print(op_specs)
    if model.properties or model.fairness:
        out.print()
        props = _table("Verification properties", "name", "kind", "formula", "from")
        for p in model.properties:
            where = "any state" if p.from_any else "initial"
            props.add_row(p.name, p.kind.value, escape(p.text), where)
        for f in model.fairness:
            props.add_row("", "fairness", format_expr(f), "")
        out.print(props)
    out.print()
    d = model.defaults
    out.print(
        "Defaults: "
        f"effect_timeout {format_duration(d.effect_timeout)}, max_steps {d.max_steps}, "
        f"tick_period {format_duration(d.tick_period)}, "
        f"recheck_period {format_duration(d.recheck_period)}, "
        f"availability_timeout {format_duration(d.availability_timeout)}, "
        f"livelock_bound {d.livelock_bound}, plan_budget {format_duration(d.plan_budget)}"
    )
