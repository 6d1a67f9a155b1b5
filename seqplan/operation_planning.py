"""Planning problems and plans at the operation level (SEMANTICS §9, the operation planner).

The operation planner works on decision variables, operation states and, per intention, the
operations completed in it (for `before`). An operation is two steps, start and complete, so
operation invariants over `op.X == executing` mean what they say; a variant operation may
complete with any of its variants (optimistic: the engine replans when the world picks
another). The goal is every given intention's goal. A plan is a total order of steps with a
partial order over it (`depends_on`): operations that share no variable may run at once.

`replay_operations` is the one judge of an operation plan; the rules it applies:
- A start needs the operation `idle`, its precondition true and, for every `before` that puts
  an operation `a` (directly or further up the list) ahead of it, `a` completed in every
  intention of `goals`. Completion is per intention: with several executing intentions the
  constraint holds in each, so an operation completed for one intention only does not let a
  successor start while another intention is executing.
- A completion needs the operation `executing` and its precondition still true (its automatic
  transition is `pre && goal`). It applies one variant's effects (a plain operation's only
  variant is named None) as `seqplan.semantics` applies actions: together, reading the state
  before; `x := ?` is any value of x's domain; a value outside the domain means that variant
  cannot complete there. A value that reads a resource variable is unknown at this level and
  is planned as a free choice (`planned_effects`). A completion that changes no decision
  variable is still a step: the operation's state changes, and whether its goal is
  reachable is the transition planner's question. The operation is then `idle` and
  completed in every intention of `goals`. Operations in `error` or `held` take no step.
- Operation invariants hold in every state, the first included. `op.NAME` reads an
  operation's state, `intention.NAME` an intention's, which is constant: as given, else
  `executing` for an intention in `goals` and `waiting` for any other.
- Every goal holds at the end. `OperationStep.decisions` must be every decision variable's
  value after the step (for a free choice, the value the plan assumes).

`operation_dependencies` orders two steps when they concern the same operation or their
operations conflict (`conflicting_operations`): they share a variable (decision variables read
or written, resource variables their goals, actions and their right-hand sides mention), or
one `before` or one operation invariant concerns both. An invariant concerns an operation it
names (`op.NAME`) or one that reads or writes one of its decision variables. That is safe:
two adjacent steps of operations that do not conflict can be swapped without changing
whether either may be taken, what it does, or any invariant in the state between them, so
every order the partial order allows replays.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from enum import Enum

from seqplan.domains import Value
from seqplan.expr import Action, Expr, variables_of
from seqplan.model import (
    INTENTION_STATES,
    OPERATION_STATES,
    Model,
    Operation,
    OperationInvariant,
    Precedence,
    Variant,
)
from seqplan.planning import PlanStatus, Replay
from seqplan.semantics import evaluate, holds


class OperationStepKind(Enum):
    START = "start"
    """The operation goes from `idle` to `executing`: its precondition holds."""
    COMPLETE = "complete"
    """Its goal is reached (by the transition planner's plan): its effects are applied and it
    is `idle` again, completed in every executing intention."""


@dataclass(frozen=True)
class OperationStep:
    kind: OperationStepKind
    operation: str
    variant: str | None = None
    """For the completion of a variant operation: the outcome the plan assumes."""
    decisions: Mapping[str, Value] = field(default_factory=dict)
    """The decision variables after the step."""


@dataclass(frozen=True)
class OperationProblem:
    """Reach every intention's goal in `goals` from the given operation-level state."""

    decisions: Mapping[str, Value]
    """The decision variables now."""
    operation_states: Mapping[str, str] = field(default_factory=dict)
    """Each operation's state (`idle`, `executing`, `error`, `held`); a missing one is idle.
    Operations in `error` or `held` take no step."""
    intention_states: Mapping[str, str] = field(default_factory=dict)
    """Each intention's state, constant during the plan (operation invariants may read it)."""
    completed: Mapping[str, frozenset[str]] = field(default_factory=dict)
    """Per intention in `goals`: the operations that have completed in it so far (`before`)."""
    goals: Mapping[str, Expr] = field(default_factory=dict)
    """Intention name → its goal over decision variables; all must hold at the end."""
    max_steps: int = 30
    """Bound on the number of steps (each start and each completion is one)."""
    budget: float = 2.0


@dataclass(frozen=True)
class OperationPlan:
    steps: tuple[OperationStep, ...]
    depends_on: tuple[frozenset[int], ...] = ()
    """For each step, the earlier steps that must have happened before it."""

    @property
    def operations(self) -> tuple[str, ...]:
        """The operations the plan starts or completes, in plan order, each once."""
        return tuple(dict.fromkeys(step.operation for step in self.steps))


@dataclass(frozen=True)
class OperationResult:
    status: PlanStatus
    plan: OperationPlan | None = None
    seconds: float = 0.0
    reason: str = ""
    """Why there is no plan or no answer, in words."""


# the rules of an operation plan (see the module docstring) ---------------------------------

_BLOCKED = ("error", "held")


def check_operation_problem(model: Model, problem: OperationProblem) -> None:
    """Raise `ValueError` for a problem that does not fit the model: a caller's bug, which no
    answer of a planner could make sense of."""
    declared = {v.name: v.domain for v in model.decisions}
    for name, domain in declared.items():
        if name not in problem.decisions:
            raise ValueError(f"no value for the decision variable {name}")
        if not domain.contains(problem.decisions[name]):
            raise ValueError(f"{problem.decisions[name]!r} is not a value of {name} ({domain})")
    unknown = sorted(set(problem.decisions) - set(declared))
    if unknown:
        raise ValueError(f"{unknown[0]} is not a decision variable")
    operations = {op.name for op in model.operations}
    for name, state in problem.operation_states.items():
        if name not in operations or state not in OPERATION_STATES:
            raise ValueError(f"no operation state {name} = {state}")
    intentions = {i.name for i in model.intentions}
    for name, state in problem.intention_states.items():
        if name not in intentions or state not in INTENTION_STATES:
            raise ValueError(f"no intention state {name} = {state}")
    for name, goal in problem.goals.items():
        if not variables_of(goal) <= set(declared):
            raise ValueError(f"the goal of {name} reads more than decision variables")


def predecessors(model: Model) -> dict[str, frozenset[str]]:
    """For each operation, the operations a `before` puts ahead of it, directly or further up
    the list: each must have completed (in every intention planned for) before it starts."""
    found: dict[str, set[str]] = {op.name: set() for op in model.operations}
    for spec in model.operation_specs:
        if isinstance(spec, Precedence):
            for index, name in enumerate(spec.order):
                found[name].update(spec.order[:index])
    return {name: frozenset(before) for name, before in found.items()}


def planned_effects(model: Model, variant: Variant) -> tuple[Action, ...]:
    """A variant's effects as this level plans them: a value that reads a resource variable
    is unknown here, so it is a free choice (optimistic, as the choice of variant is)."""
    decisions = {v.name for v in model.decisions}
    return tuple(
        a if a.value is None or variables_of(a.value) <= decisions else Action(a.target, None)
        for a in variant.effects
    )


def activity_states(model: Model, problem: OperationProblem) -> dict[str, Value]:
    """`op.NAME` and `intention.NAME` at the start, missing ones filled in: an operation is
    `idle`, an intention `executing` if it is planned for (in `goals`), else `waiting`."""
    states: dict[str, Value] = {
        f"op.{op.name}": problem.operation_states.get(op.name, "idle") for op in model.operations
    }
    for intention in model.intentions:
        default = "executing" if intention.name in problem.goals else "waiting"
        states[f"intention.{intention.name}"] = problem.intention_states.get(
            intention.name, default
        )
    return states


def completed_everywhere(problem: OperationProblem) -> frozenset[str]:
    """The operations already completed in every intention of `goals` (none without goals)."""
    if not problem.goals:
        return frozenset()
    sets = [problem.completed.get(name, frozenset()) for name in problem.goals]
    return frozenset.intersection(*map(frozenset, sets))


def operation_invariants(model: Model) -> tuple[OperationInvariant, ...]:
    return tuple(s for s in model.operation_specs if isinstance(s, OperationInvariant))


def violated_invariant(model: Model, state: Mapping[str, Value]) -> str | None:
    """The name of the first operation invariant false in the state (decision variables,
    `op.NAME` and `intention.NAME`), or None."""
    for invariant in operation_invariants(model):
        if not holds(invariant.predicate, state):
            return invariant.name
    return None


def replay_operations(
    model: Model, problem: OperationProblem, steps: Sequence[OperationStep]
) -> Replay:
    """Judge an operation plan by the rules of the module docstring: `ok`, or the first step
    that fails (None: the start or the end) and why."""
    check_operation_problem(model, problem)
    decisions = dict(problem.decisions)
    activities = activity_states(model, problem)
    completed = {name: set(problem.completed.get(name, ())) for name in problem.goals}
    before = predecessors(model)
    violated = violated_invariant(model, {**decisions, **activities})
    if violated is not None:
        return Replay(False, None, f"the start state violates {violated}")
    for index, step in enumerate(steps):
        failure = _step_failure(model, decisions, activities, completed, before, step)
        if failure:
            return Replay(False, index, failure)
        decisions = dict(step.decisions)
        if step.kind is OperationStepKind.START:
            activities[f"op.{step.operation}"] = "executing"
        else:
            activities[f"op.{step.operation}"] = "idle"
            for done in completed.values():
                done.add(step.operation)
        violated = violated_invariant(model, {**decisions, **activities})
        if violated is not None:
            return Replay(
                False, index, f"{_label(step)} leads into a state that violates {violated}"
            )
    missing = [name for name, goal in problem.goals.items() if not holds(goal, decisions)]
    if missing:
        return Replay(False, None, f"the goal of {', '.join(missing)} does not hold at the end")
    return Replay(True)


def _label(step: OperationStep) -> str:
    variant = f" ({step.variant})" if step.variant is not None else ""
    return f"{step.kind.value} {step.operation}{variant}"


def _step_failure(
    model: Model,
    decisions: dict[str, Value],
    activities: Mapping[str, Value],
    completed: Mapping[str, set[str]],
    before: Mapping[str, frozenset[str]],
    step: OperationStep,
) -> str:
    label = _label(step)
    op = next((o for o in model.operations if o.name == step.operation), None)
    if op is None:
        return f"{step.operation} is not an operation"
    state = activities[f"op.{op.name}"]
    if state in _BLOCKED:
        return f"{op.name} is {state}: it takes no step"
    if not holds(op.pre, decisions):
        return f"{label}: the precondition of {op.name} does not hold"
    if step.kind is OperationStepKind.START:
        if step.variant is not None:
            return f"{label}: a start names no variant"
        if state != "idle":
            return f"{label}: {op.name} is {state}, not idle"
        for first in sorted(before[op.name]):
            waiting = sorted(name for name, done in completed.items() if first not in done)
            if waiting:
                return f"{label}: {first} has not completed in {', '.join(waiting)}"
        expected: dict[str, Value] | None = decisions
    else:
        if state != "executing":
            return f"{label}: {op.name} is {state}, not executing"
        variant = next((v for v in op.variants if v.name == step.variant), None)
        if variant is None:
            return f"{label}: {op.name} has no such variant"
        expected = _after_effects(model, decisions, variant, step.decisions)
        if expected is None:
            return f"{label}: an effect leaves its variable's domain"
    if dict(step.decisions) != expected:
        return f"{label}: the decisions recorded after it are not the ones it leaves"
    return ""


def _after_effects(
    model: Model,
    decisions: Mapping[str, Value],
    variant: Variant,
    recorded: Mapping[str, Value],
) -> dict[str, Value] | None:
    """The decisions after the variant's effects, free choices as recorded; None where a value
    leaves its domain (that variant cannot complete here)."""
    domains = {v.name: v.domain for v in model.decisions}
    after = dict(decisions)
    for action in planned_effects(model, variant):
        if action.value is None:
            value = recorded.get(action.target)
        else:
            value = evaluate(action.value, decisions)
        if not domains[action.target].contains(value):
            return None
        assert value is not None
        after[action.target] = value
    return after


def operation_variables(op: Operation) -> frozenset[str]:
    """Every variable the operation reads or writes: decision variables in its precondition
    and effects, resource variables in its goals and actions."""
    names = set(variables_of(op.pre))
    for variant in op.variants:
        names |= variables_of(variant.goal)
        for action in (*variant.actions, *variant.effects):
            names.add(action.target)
            if action.value is not None:
                names |= variables_of(action.value)
    return frozenset(names)


def conflicting_operations(model: Model) -> dict[str, frozenset[str]]:
    """For each operation, those whose steps keep their plan order relative to its own (it
    included): a shared variable, or a `before` or an operation invariant concerning both."""
    variables = {op.name: operation_variables(op) for op in model.operations}
    groups: list[set[str]] = []
    for spec in model.operation_specs:
        if isinstance(spec, Precedence):
            groups.append(set(spec.order))
            continue
        names = variables_of(spec.predicate)
        groups.append({op for op, used in variables.items() if f"op.{op}" in names or used & names})
    result: dict[str, frozenset[str]] = {}
    for op, used in variables.items():
        related = {op} | {other for other, theirs in variables.items() if used & theirs}
        for group in groups:
            if op in group:
                related |= group
        result[op] = frozenset(related)
    return result


def operation_dependencies(
    model: Model, steps: Sequence[OperationStep]
) -> tuple[frozenset[int], ...]:
    """The partial order of a plan: for each step, the earlier steps it must wait for (those
    of its own operation and of every operation it conflicts with)."""
    related = conflicting_operations(model)
    return tuple(
        frozenset(i for i in range(j) if steps[i].operation in related[step.operation])
        for j, step in enumerate(steps)
    )
