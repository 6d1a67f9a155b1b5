"""`seqplan plan`: a plan as a step table, or why there is none."""

from __future__ import annotations

from rich.console import Console

from seqplan.planning import Mode, PlanResult, PlanStatus
from seqplan.tui.show import console
from seqplan.tui.tables import step_table


def describe_search(result: PlanResult) -> str:
    stats = result.stats
    millis = f"{stats.seconds * 1000:.1f} ms, {stats.backend}"
    optimal = stats.mode is Mode.OPTIMAL or stats.proven_shortest
    if result.status is not PlanStatus.FOUND:
        how = f"{stats.mode.value} mode" if stats.backend == "sat" else "BMC"
        return f"{how}, {millis}"
    if result.plan is not None and not result.plan.steps:
        return f"the goal is reached and stable already, {millis}"
    if optimal:
        how = "optimal mode" if stats.backend == "sat" else "BMC"
        return f"{how}, proven shortest, {millis}"
    rounds = "round" if stats.horizon == 1 else "rounds"
    how = f" by {stats.detail}" if stats.detail else ""
    return f"fast mode, {stats.horizon} {rounds}{how}, not proven shortest, {millis}"


def render_plan(result: PlanResult, goal_text: str, out: Console | None = None) -> None:
    out = out or console()
    if result.status is PlanStatus.FOUND:
        assert result.plan is not None
        count = len(result.plan.steps)
        noun = "step" if count == 1 else "steps"
        out.print(f"Plan to {goal_text}: {count} {noun} ({describe_search(result)})")
        out.print(step_table(result.plan))
    elif result.status is PlanStatus.NO_PLAN:
        out.print(f"No plan to {goal_text}: {result.reason} ({describe_search(result)})")
    else:
        out.print(
            f"Unknown: {result.reason} ({describe_search(result)}); "
            "a larger --budget or --max-steps may find one"
        )
