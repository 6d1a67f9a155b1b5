"""`seqplan guards`: each controlled transition's own guard and the one extracted for it."""

from __future__ import annotations

from typing import Any

from rich.console import Console
from rich.table import Table

from seqplan.backends.guards import Supervisor
from seqplan.expr import TRUE, format_expr
from seqplan.tui.show import console


def render_guards(supervisor: Supervisor, out: Console | None = None) -> None:
    out = out or console()
    table = Table(show_edge=False, pad_edge=False)
    for column in ("transition", "guard", "extracted guard", "caused by"):
        table.add_column(column, overflow="fold")
    for g in supervisor.guards:  # computed here: only this table needs them readable
        extra = "" if g.extra == TRUE else format_expr(g.extra)
        table.add_row(g.transition, format_expr(g.guard), extra, ", ".join(g.causes))
    out.print(table)
    count = sum(1 for g in supervisor.guards if g.extra != TRUE)
    noun = "transition" if count == 1 else "transitions"
    forbidden = format_expr(supervisor.readable_forbidden)
    out.print(
        f"{count} controlled {noun} guarded, in {supervisor.seconds * 1000:.1f} ms."
        f" Forbidden states: {forbidden}"
    )


def supervisor_json(supervisor: Supervisor) -> dict[str, Any]:
    forbidden = format_expr(supervisor.readable_forbidden)
    guards = [
        {
            "transition": g.transition,
            "guard": format_expr(g.guard),
            "extracted": None if g.extra == TRUE else format_expr(g.extra),
            "caused_by": list(g.causes),
        }
        for g in supervisor.guards
    ]
    return {
        "forbidden": forbidden,
        "seconds": round(supervisor.seconds, 6),  # the readable guards' time included
        "guards": guards,
    }
