"""Plans and traces as step tables, the way the thesis' Example 2.3 shows a run.

A column per variable that changes, a row per state, and in the last column the transition
taken from that state (`-` in the last row). JSON helpers give scripts the same data.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from rich.table import Table

from seqplan.domains import Value, format_value
from seqplan.planning import Plan, PlanResult


def changing_variables(plan: Plan) -> list[str]:
    """The variables whose value differs somewhere along the plan, in model order."""
    states = plan.states()
    first = states[0]
    return [name for name in first if any(s[name] != first[name] for s in states[1:])]


def step_table(plan: Plan, title: str = "", loop_start: int | None = None) -> Table:
    # a path without steps (a start state that fails a check) shows the whole state
    columns = changing_variables(plan) if plan.steps else list(plan.initial)
    table = Table(title=title or None, title_justify="left", show_edge=False, pad_edge=False)
    table.add_column("#", justify="right")
    for name in columns:
        table.add_column(name)
    table.add_column("transition")
    states = plan.states()
    for index, state in enumerate(states):
        taken = plan.steps[index].transition if index < len(plan.steps) else "-"
        marker = f"{index}" + (" ↺" if loop_start == index else "")
        table.add_row(marker, *(format_value(state[name]) for name in columns), taken)
    return table


def state_json(state: Mapping[str, Value]) -> dict[str, Value]:
    return dict(state)


def plan_json(plan: Plan) -> dict[str, Any]:
    return {
        "initial": state_json(plan.initial),
        "steps": [
            {"transition": step.transition, "state": state_json(step.state)}
            | ({"depends_on": sorted(plan.depends_on[i])} if plan.depends_on else {})
            for i, step in enumerate(plan.steps)
        ],
        "transitions": list(plan.transitions),
    }


def result_json(result: PlanResult) -> dict[str, Any]:
    stats = result.stats
    return {
        "status": result.status.value,
        "reason": result.reason,
        "plan": None if result.plan is None else plan_json(result.plan),
        "stats": {
            "backend": stats.backend,
            "mode": stats.mode.value,
            "horizon": stats.horizon,
            "seconds": round(stats.seconds, 6),
            "proven_shortest": stats.proven_shortest,
            "search": stats.detail or f"{stats.mode.value} mode",
        },
    }
