"""The panels' contents, read from the engine's state: plain rows, no widgets.

Every state has a symbol as well as a colour (✔ ▶ ✖ ⏸ ⏳), so the dashboard reads without
colour. A row's key is what the operator's keys act on: an intention instance (`name#N`),
an operation, a transition, or a variable.
"""

from __future__ import annotations

from dataclasses import dataclass

from rich.text import Text

from seqplan.domains import format_value
from seqplan.expr import variables_of
from seqplan.model import VarKind
from seqplan.operation_planning import OperationStepKind
from seqplan.runtime.engine import Engine
from seqplan.runtime.intentions import IntentionRun
from seqplan.tui.dashboard.digest import Digest

SYMBOLS = {
    "executing": ("▶", "bold green"),
    "idle": ("·", "dim"),
    "waiting": ("⏳", "yellow"),
    "blocked": ("⏳", "yellow"),
    "held": ("⏸", "bold yellow"),
    "error": ("✖", "bold red"),
    "done": ("✔", "green"),
    "cancelled": ("⊘", "dim"),
}


def badge(state: str) -> Text:
    """`▶ executing`, coloured; the symbol alone carries the meaning without colour."""
    symbol, style = SYMBOLS.get(state, ("?", ""))
    return Text(f"{symbol} {state}", style=style)


@dataclass(frozen=True)
class Row:
    key: str
    cells: tuple[str | Text, ...]
    current: bool = False
    """A plan's step that happens now: the table keeps it in view."""

    def matches(self, text: str) -> bool:
        """The `/` filter: a case-insensitive substring of any cell."""
        needle = text.lower()
        return any(needle in str(cell).lower() for cell in self.cells)


def _age(engine: Engine, since: float) -> str:
    seconds = max(0.0, _now(engine) - since)
    minutes, rest = divmod(int(seconds), 60)
    return f"{minutes}:{rest:02d}"


def _now(engine: Engine) -> float:
    try:
        return engine.now()
    except RuntimeError:  # before the engine's loop runs
        return 0.0


def serves(engine: Engine, op: str) -> list[IntentionRun]:
    """The unfinished intention instances an operation works for: those whose goal reads what
    the operation's effects write, or that have completed it already; else, when the current
    operation plan still needs it, the executing ones (the plan is theirs, jointly)."""
    operation = engine.model.operation(op)
    writes = {a.target for v in operation.variants for a in v.effects}
    found = [
        run
        for run in engine.intentions
        if not run.finished and (writes & variables_of(run.intention.goal) or op in run.completed)
    ]
    if found or engine.schedule is None or not engine.schedule.needs(op):
        return found
    # a step on the way, not in a goal: the operation plan is the executing instances' joint one
    return [run for run in engine.intentions if run.state == "executing"]


def planned(engine: Engine, run: IntentionRun) -> int:
    """Operations done plus those the current operation plan still has for this instance."""
    if engine.schedule is None or run.state != "executing":
        return len(run.completed)
    plan = engine.schedule.plan
    pending = {
        step.operation
        for i, step in enumerate(plan.steps)
        if i not in engine.schedule.done and step.kind is OperationStepKind.COMPLETE
    }
    mine = {op for op in pending if any(r is run for r in serves(engine, op))}
    return len(run.completed | mine)


def intention_rows(engine: Engine) -> list[Row]:
    rows = []
    for run in reversed(engine.intentions):  # the newest first
        progress = f"{len(run.completed)}/{planned(engine, run)}"
        rows.append(
            Row(
                run.label,
                (badge(run.state), run.label, progress, _age(engine, run.since), run.reason),
            )
        )
    return rows


def operation_state(engine: Engine, op: str) -> str:
    """What the operator sees: held and blocked show over the engine's state."""
    state = engine.operation_states[op]
    if op in engine.held and state != "error":
        return "held"
    if op in engine.blocked and state == "executing":
        return "blocked"
    return state


def operation_rows(engine: Engine) -> list[Row]:
    rows = []
    for op in engine.operation_states:
        why = engine.held.get(op) or engine.blocked.get(op) or engine.operation_reasons.get(op, "")
        runs = ", ".join(r.label for r in serves(engine, op))
        rows.append(Row(op, (badge(operation_state(engine, op)), op, runs or "—", why)))
    rows.sort(key=lambda r: (_ORDER.get(operation_state(engine, r.key), 9), r.key))
    return rows


_ORDER = {"error": 0, "executing": 1, "blocked": 2, "held": 3, "idle": 4}


def operation_plan_rows(engine: Engine) -> list[Row]:
    """The current operation plan, a partial order: each step done, ready or waiting for
    the steps it depends on."""
    schedule = engine.schedule
    if schedule is None:
        return []
    plan = schedule.plan
    rows = []
    for i, step in enumerate(plan.steps):
        deps = plan.depends_on[i] if plan.depends_on else frozenset(range(i))
        waiting = sorted(deps - schedule.done)
        if i in schedule.done:
            mark = Text("✔ done", style="green")
        elif not waiting:
            mark = Text("▶ ready", style="bold green")
        else:
            mark = Text("⏳ after", style="yellow")
        kind = "start" if step.kind is OperationStepKind.START else "complete"
        after = ", ".join(_step_label(plan.steps[j].kind, plan.steps[j].operation) for j in waiting)
        current = i not in schedule.done and not waiting
        rows.append(Row(step.operation, (mark, f"{kind} {step.operation}", after), current))
    return rows


def _step_label(kind: OperationStepKind, op: str) -> str:
    return f"{'start' if kind is OperationStepKind.START else 'complete'} {op}"


def transition_plan_rows(engine: Engine) -> list[Row]:
    """The transition plan: steps done, ready (the current ones), the effects awaited with
    their timeouts running down, and the steps still to come."""
    progress = engine.runner.progress
    if progress is None:
        return []
    now = _now(engine)
    rows = []
    for i, step in enumerate(progress.plan.steps):
        name = step.transition
        timing = ""
        if i in progress.done:
            mark = Text("✔ done", style="green")
        elif name in engine.runner.waiting and progress.ready(i):
            mark = Text("⏳ waiting", style="bold yellow")
            compiled = engine.system.by_name.get(name)
            timeout = None if compiled is None else compiled.transition.timeout
            spent = now - engine.runner.waiting[name]
            timing = f"{spent:.1f}/{timeout:g} s" if timeout is not None else f"{spent:.1f} s"
        elif progress.ready(i):
            mark = Text("▶ current", style="bold green")
        else:
            mark = Text("· later", style="dim")
        current = i not in progress.done and progress.ready(i)
        rows.append(Row(name, (mark, f"{i + 1}. {name}", timing), current))
    return rows


def failed_effects(engine: Engine) -> list[str]:
    return sorted(engine.runner.failed_names)


def variable_rows(engine: Engine, digest: Digest) -> list[Row]:
    """Every variable: resource, name, kind, value; an unavailable resource's dimmed, a value
    that just changed highlighted (and marked `*`, for a screen without colour)."""
    now = _now(engine)
    state = engine.runner.state
    rows = []
    variables = [v for r in engine.model.resources for v in r.variables]
    for variable in [*variables, *engine.model.decisions]:
        resource = variable.resource or "(decisions)"
        value = format_value(state[variable.name])
        offline = variable.resource in engine.unavailable
        fresh = digest.just_changed(variable.name, now)
        style = "dim" if offline else "bold reverse" if fresh else ""
        shown = Text(value + (" *" if fresh else ""), style=style)
        where = resource + (" (offline)" if offline else "")
        rows.append(
            Row(
                variable.name,
                (
                    Text(where, style="dim" if offline else ""),
                    variable.local_name,
                    variable.kind.value,
                    shown,
                ),
            )
        )
    return rows


CORRECTABLE = (VarKind.ESTIMATED, VarKind.DECISION)


def correctable(engine: Engine) -> list[str]:
    """The variables an operator may correct (`e`): estimated and decision ones."""
    return [n for n, v in engine.model.variables.items() if v.kind in CORRECTABLE]


def header_text(engine: Engine, digest: Digest, commissioning: bool) -> Text:
    """`seqplan · model · running 00:03:12 · plan 14 ms · 3 events/s`."""
    if digest.stopped is not None:
        state = f"stopped ({digest.stopped})"
    elif engine.paused is not None:
        state = f"paused ({engine.paused})"
    elif digest.started:
        state = "running"
    else:
        state = "starting"
    seconds = int(_now(engine)) if digest.started else 0
    hours, rest = divmod(seconds, 3600)
    uptime = f"{hours:02d}:{rest // 60:02d}:{rest % 60:02d}"
    last = digest.last_plan_ms()
    text = Text(f" seqplan · {engine.model.name} · {state} {uptime}")
    text.append(f" · plan {last:.0f} ms" if last is not None else " · no plan yet")
    if digest.dropped:
        text.append(f" · {digest.dropped} events skipped", style="yellow")
    if commissioning:
        text.append("  COMMISSIONING ", style="bold black on yellow")
    return text


@dataclass(frozen=True)
class Problem:
    """One line of the error banner, and the maintenance steps suggested for it."""

    text: str
    steps: tuple[tuple[str, str], ...] = ()
    """(maintenance transition, its description), in order."""


def problems(engine: Engine, digest: Digest) -> list[Problem]:
    """What the banner shows: operations in error (why, and the suggestion), failed effects,
    unavailable resources, the maintenance that would end a specification violation, and
    the latest engine errors."""
    found = []
    for op, state in engine.operation_states.items():
        if state != "error":
            continue
        suggestion = engine.suggestions.get(op)
        steps = (
            ()
            if suggestion is None
            else tuple(zip(suggestion.steps, suggestion.texts, strict=False))
        )
        found.append(Problem(f"operation {op}: {engine.operation_reasons.get(op, 'error')}", steps))
    for effect in failed_effects(engine):
        found.append(Problem(f"effect {effect} failed (not seen in time)"))
    for resource in sorted(engine.unavailable):
        found.append(Problem(f"resource {resource} is unavailable (no heartbeat)"))
    violation = engine.violation_suggestion
    if violation is not None:
        steps = tuple(zip(violation.steps, violation.texts, strict=False))
        found.append(Problem(f"specifications violated: {', '.join(violation.violated)}", steps))
    for waiting in engine.awaiting:
        found.append(Problem(f"maintenance {waiting} confirmed: waiting to see it done"))
    if not found:
        found += [Problem(f"error: {e.message}") for e in list(digest.errors)[-2:]]
    return found


def suggested_steps(engine: Engine) -> list[tuple[str, str]]:
    """Every maintenance step suggested now, each once, for `d` (done)."""
    seen: dict[str, str] = {}
    for item in [*engine.suggestions.values(), engine.violation_suggestion]:
        if item is None:
            continue
        for step, text in zip(item.steps, item.texts, strict=False):
            if step not in engine.awaiting:
                seen.setdefault(step, text)
    return list(seen.items())
