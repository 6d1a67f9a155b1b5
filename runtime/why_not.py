"""Why not? What keeps a transition, an operation or an intention from going on now, in the
model's names (the operator's question when the cell stands still).

Each answer is structured (`WhyNot`: a status and its `Reason`s, each with a kind, words and
data) so that the dashboard can draw it and `run --json` can carry it; `lines()` gives the
words. The reasons, for a controlled transition: its own guard (the conjuncts that are
false), its extracted guard (the specification behind it: the one the step would violate,
or the way the world could go on to violate one from there), an unavailable resource, a
paused cell, a held operation's plan, an automatic transition that must fire first, and the
plan (not a step of it, or a step waiting for others). For an effect: it failed, its guard,
its resource, whether the plan waits for it. For an operation: held, blocked, in error (and
what its goal still lacks), its precondition, the operation plan (a start waiting for other
steps, an operation specification), or no intention needing it. For an intention: an
earlier instance, its precondition, its error, and the why-not of each of its operations.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

from seqplan.domains import Value
from seqplan.expr import Binary, Expr, format_expr
from seqplan.model import Model, Precedence, TransitionKind
from seqplan.operation_planning import OperationStepKind
from seqplan.runtime.intentions import IntentionRun
from seqplan.runtime.runner_state import RunnerState
from seqplan.runtime.schedule import Schedule
from seqplan.semantics import holds, successors
from seqplan.system import CompiledTransition, State, System


class Suggestion(Protocol):
    """A maintenance suggestion (`events.Suggested`), as an answer reads it."""

    @property
    def steps(self) -> tuple[str, ...]: ...

    @property
    def texts(self) -> tuple[str, ...]: ...


class Engine(Protocol):
    """What an answer reads of the engine (`seqplan.runtime.engine.Engine`)."""

    model: Model
    system: System
    runner: RunnerState
    operation_states: dict[str, str]
    operation_reasons: dict[str, str]
    blocked: dict[str, str]
    held: dict[str, str]
    paused: str | None
    unavailable: set[str]
    intentions: list[IntentionRun]
    schedule: Schedule | None

    @property
    def suggestions(self) -> Mapping[str, Suggestion]: ...

    def now(self) -> float: ...


SEARCH_LIMIT = 2000
"""States the search for "how the world could then violate a specification" may visit."""


@dataclass(frozen=True)
class Reason:
    kind: str
    """guard, extracted_guard, unavailable, paused, held, blocked, urgency, no_plan,
    not_in_plan, plan_dependency, failed, not_awaited, error, precondition, goal,
    operation_plan, operation_spec, not_needed, earlier_instance, finished"""
    text: str
    detail: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class WhyNot:
    subject: str
    """What was asked about: `transition conveyor.start`, `operation move`, `intention x#2`."""
    status: str
    """Where it stands: for a transition `can happen now` or `cannot happen now`; for an
    operation or intention its state (`blocked` included)."""
    reasons: tuple[Reason, ...] = ()
    parts: tuple[WhyNot, ...] = ()
    """For an intention, its executing operations' answers."""

    def data(self) -> dict[str, Any]:
        return {
            "subject": self.subject,
            "status": self.status,
            "reasons": [{"kind": r.kind, "text": r.text, **r.detail} for r in self.reasons],
            "parts": [p.data() for p in self.parts],
        }

    def lines(self, indent: int = 0) -> list[str]:
        pad = "  " * indent
        found = [f"{pad}{self.subject}: {self.status}"]
        found += [f"{pad}  - {r.text}" for r in self.reasons]
        for part in self.parts:
            found += part.lines(indent + 1)
        return found


class UnknownSubject(LookupError):
    pass


def conjuncts(expr: Expr) -> Iterator[Expr]:
    pending = [expr]
    while pending:
        e = pending.pop()
        if isinstance(e, Binary) and e.op == "&&":
            pending += [e.right, e.left]
        else:
            yield e


def false_conjuncts(expr: Expr, state: Mapping[str, Value]) -> list[str]:
    return [format_expr(c) for c in conjuncts(expr) if not holds(c, state)]


def explain(engine: Engine, name: str) -> WhyNot:
    """The answer for `name`: a transition, an operation, an intention (by name, or one
    instance as `name#N`)."""
    if name in engine.system.by_name:
        return _transition(engine, engine.system.by_name[name])
    if name in engine.operation_states:
        return _operation(engine, name)
    runs = [r for r in engine.intentions if name in (r.name, r.label)]
    if runs:
        unfinished = [r for r in runs if not r.finished]
        return _intention(engine, (unfinished or runs)[0].label)
    if any(i.name == name for i in engine.model.intentions):
        return WhyNot(
            f"intention {name}",
            "not started",
            (Reason("not_started", f"no instance of {name} was started"),),
        )
    raise UnknownSubject(
        f"no transition, operation or intention '{name}' (try a name from `seqplan show`)"
    )


# transitions -------------------------------------------------------------------------------


def _transition(engine: Engine, t: CompiledTransition) -> WhyNot:
    state = engine.runner.state
    reasons: list[Reason] = []
    own = t.transition.guard
    false = false_conjuncts(own, state)
    if false:
        reasons.append(
            Reason("guard", "its guard is false: " + " && ".join(false), {"false": false})
        )
    resource = t.transition.resource
    if resource is not None and resource in engine.unavailable:
        reasons.append(Reason("unavailable", f"{resource} is unavailable", {"resource": resource}))
    if t.kind is TransitionKind.EFFECT:
        reasons += _effect(engine, t)
    elif t.kind is TransitionKind.CONTROLLED:
        if not false:
            reasons += _extracted(engine, t, state)
        if engine.paused is not None:
            reasons.append(Reason("paused", f"the cell is paused ({engine.paused})"))
        urgent = engine.system.enabled_automatic(state)
        if urgent:
            first = urgent[0].name
            reasons.append(
                Reason("urgency", f"{first} is enabled and fires first", {"automatic": first})
            )
        reasons += _plan_step(engine, t.name)
    status = "cannot happen now" if reasons else "can happen now"
    if t.kind is TransitionKind.AUTOMATIC and not reasons:
        status = "fires now"
    since = engine.runner.waiting.get(t.name)
    if t.kind is TransitionKind.EFFECT and not reasons and since is not None:
        status = "awaited"
        waited = engine.now() - since
        timeout = t.transition.timeout
        limit = "" if timeout is None else f" of its {timeout:g} s timeout"
        reasons.append(
            Reason(
                "awaited",
                f"the plan waits for the world to do it: {waited:.1f} s{limit} so far",
                {"waited": waited, "timeout": timeout},
            )
        )
    return WhyNot(f"transition {t.name}", status, tuple(reasons))


def _extracted(engine: Engine, t: CompiledTransition, state: State) -> list[Reason]:
    """Its own guard holds and it would change the state, but every way of taking it ends in
    a forbidden state: its extracted guard is false (`seqplan guards` shows it)."""
    system = engine.system
    if system.forbidden is None or system.enabled(t, state):
        return []
    # what the step would do if guard extraction allowed it: its own guard and actions
    after = next(successors(t.transition, state, system.domains), None)
    if after is None:
        return []
    text = "its extracted guard is false: the state after it is forbidden"
    detail: dict[str, Any] = {}
    violated = [s.name for s in system.violated_specs(after)]
    if violated:
        text += f" (the step would violate {', '.join(violated)})"
        detail["violates"] = violated
    else:
        path = _way_to_violation(engine, after)
        if path is not None:
            steps, spec = path
            text += f" (after it, {', then '.join(steps)} could happen and violate {spec})"
            detail |= {"then": steps, "violates": [spec]}
    return [Reason("extracted_guard", text, detail)]


def _way_to_violation(engine: Engine, start: State) -> tuple[list[str], str] | None:
    """A shortest way by uncontrollable transitions (automatic, effects) from `start` into a
    state that violates a specification: (the transitions, the specification)."""
    system = engine.system
    world = [
        t for t in system.transitions if t.kind in (TransitionKind.AUTOMATIC, TransitionKind.EFFECT)
    ]
    key = tuple(start[n] for n in system.variables)
    seen = {key}
    queue: deque[tuple[State, list[str]]] = deque([(start, [])])
    while queue and len(seen) < SEARCH_LIMIT:
        state, path = queue.popleft()
        for t in world:
            for after in system.successors(t, state):
                violated = system.violated_specs(after)
                if violated:
                    return [*path, t.name], violated[0].name
                k = tuple(after[n] for n in system.variables)
                if k not in seen:
                    seen.add(k)
                    queue.append((after, [*path, t.name]))
    return None


def _effect(engine: Engine, t: CompiledTransition) -> list[Reason]:
    reasons = []
    if t.name in engine.runner.failed_names:
        reasons.append(
            Reason(
                "failed",
                f"it failed (not seen within its timeout); it is planned with again once its "
                f"guard has been false, or when cleared (`clear: {t.name}`)",
            )
        )
    progress = engine.runner.progress
    if progress is None or progress.awaited_step(t.name) is None:
        reasons.append(Reason("not_awaited", "the current plan does not wait for it now"))
    return reasons


def _plan_step(engine: Engine, name: str) -> list[Reason]:
    progress = engine.runner.progress
    if progress is None:
        executing = [o for o, s in engine.operation_states.items() if s == "executing"]
        if any(o not in engine.blocked for o in executing):
            return [Reason("no_plan", "there is no transition plan (one is being made)")]
        return [Reason("no_plan", "no operation executes: nothing is planned")]
    index = progress.earliest_pending(name)
    if index is None:
        if name in progress.plan.transitions:
            return [Reason("not_in_plan", "its steps of the current plan have happened")]
        return [Reason("not_in_plan", "it is not a step of the current plan")]
    waiting = sorted(progress.depends_on[index] - progress.done)
    if not waiting:
        return []
    steps = [progress.plan.steps[i].transition for i in waiting]
    return [
        Reason(
            "plan_dependency",
            f"step {index} of the plan waits for {', '.join(steps)}",
            {"step": index, "waits_for": steps},
        )
    ]


# operations ------------------------------------------------------------------------------


def _operation(engine: Engine, op: str) -> WhyNot:
    state = engine.runner.state
    op_state = engine.operation_states[op]
    operation = engine.model.operation(op)
    reasons: list[Reason] = []
    if op in engine.held:
        reasons.append(Reason("held", f"it is held {engine.held[op]}"))
    if op in engine.blocked and op not in engine.held:
        reasons.append(Reason("blocked", f"it is blocked: {engine.blocked[op]}"))
    status = "blocked" if op in engine.blocked else op_state
    if op_state == "error":
        reasons.append(Reason("error", f"no plan completes it: {engine.operation_reasons[op]}"))
        suggestion = engine.suggestions.get(op)
        if suggestion is not None:
            steps = ", then ".join(
                f"{n} ({t})" for n, t in zip(suggestion.steps, suggestion.texts, strict=False)
            )
            reasons.append(
                Reason(
                    "suggested",
                    f"maintenance would bring it back: {steps} (confirm each when done)",
                    {"steps": list(suggestion.steps)},
                )
            )
    if op_state in ("executing", "error"):
        lacking = {
            variant.name or op: false_conjuncts(variant.goal, state)
            for variant in operation.variants
        }
        for variant, false in lacking.items():
            if false:
                label = "its goal" if variant == op else f"variant {variant}'s goal"
                reasons.append(
                    Reason(
                        "goal",
                        f"{label} does not hold yet: " + " && ".join(false),
                        {"variant": variant, "false": false},
                    )
                )
    if op_state == "idle":
        reasons += _idle(engine, op, state)
    return WhyNot(f"operation {op}", status, tuple(reasons))


def _idle(engine: Engine, op: str, state: State) -> list[Reason]:
    reasons = []
    operation = engine.model.operation(op)
    false = false_conjuncts(operation.pre, state)
    if false:
        reasons.append(
            Reason(
                "precondition", "its precondition is false: " + " && ".join(false), {"false": false}
            )
        )
    schedule = engine.schedule
    if schedule is None or not schedule.needs(op):
        reasons.append(Reason("not_needed", "no executing intention's operation plan needs it"))
        return reasons
    steps = schedule.plan.steps
    for index, step in enumerate(steps):
        if index in schedule.done or step.operation != op:
            continue
        if step.kind is not OperationStepKind.START:
            break
        deps = schedule.plan.depends_on[index] if schedule.plan.depends_on else set(range(index))
        waiting = [
            f"{steps[i].kind.value} {steps[i].operation}" for i in sorted(deps - schedule.done)
        ]
        if waiting:
            reasons.append(
                Reason(
                    "operation_plan",
                    f"the operation plan starts it after {', '.join(waiting)}",
                    {"waits_for": waiting},
                )
            )
            for spec in engine.model.operation_specs:
                if isinstance(spec, Precedence) and op in spec.order[1:]:
                    earlier = spec.order[: spec.order.index(op)]
                    reasons.append(
                        Reason(
                            "operation_spec",
                            f"the operation specification {spec.name} puts it after "
                            + ", ".join(earlier),
                            {"specification": spec.name},
                        )
                    )
        break
    return reasons


# intentions ------------------------------------------------------------------------------


def _intention(engine: Engine, label: str) -> WhyNot:
    run = next(r for r in engine.intentions if r.label == label)
    state = engine.runner.state
    reasons: list[Reason] = []
    parts: list[WhyNot] = []
    if run.finished:
        reasons.append(Reason("finished", f"it is {run.state} ({run.reason})"))
    elif run.state == "waiting":
        earlier = [
            r.label
            for r in engine.intentions
            if r.name == run.name and r.number < run.number and not r.finished
        ]
        if earlier:
            reasons.append(
                Reason(
                    "earlier_instance",
                    f"{', '.join(earlier)} is not finished (one instance runs at a time)",
                )
            )
        pre = run.intention.pre
        if pre is not None and not holds(pre, state):
            false = false_conjuncts(pre, state)
            reasons.append(
                Reason("precondition", "its precondition is false: " + " && ".join(false))
            )
    else:
        if run.state == "error":
            reasons.append(Reason("error", run.reason))
        false = false_conjuncts(run.intention.goal, state)
        if false:
            reasons.append(Reason("goal", "its goal does not hold yet: " + " && ".join(false)))
        for op, op_state in engine.operation_states.items():
            if op_state in ("executing", "error") or op in engine.held:
                parts.append(_operation(engine, op))
    return WhyNot(f"intention {label}", run.state, tuple(reasons), tuple(parts))
