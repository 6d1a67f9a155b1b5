"""A brute-force, explicit-state oracle for the planners (SEMANTICS §9).

Written from the rules of SEMANTICS §2, §3 and §9, independently of `seqplan.planning.replay`:
the only things borrowed from seqplan are `System.successors` (what a transition does, §2),
`System.violated_specs` (the resource specifications, §5) and `compile_expr` (what an
expression means). Breadth first, so a plan found is a shortest one.

The rules, as read from SEMANTICS §9:
- steps: the system's transitions minus `problem.disabled`;
- a state violating a resource specification is never entered (a violating initial state
  has no plan at all);
- urgency: in a state where some automatic step is enabled, only automatic steps may be taken;
- no step may change a variable in `problem.frozen`;
- every transition in `problem.completions` fires at some step (latched);
- at the end the goal is stable: it holds, and no enabled automatic step and no enabled
  effect step with a timeout has a successor in which it is false.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterator, Mapping

from seqplan.domains import Value
from seqplan.model import TransitionKind
from seqplan.planning import PlanningProblem
from seqplan.system import CompiledTransition, Evaluator, System, compile_expr

Key = tuple[Value, ...]
"""A state as a tuple of values in `system.variables` order."""
Plan = list[tuple[str, dict[str, Value]]]
"""A plan as (transition name, state after it) pairs."""
Node = tuple[Key, frozenset[str]]
"""A search node: the state and the required completions fired so far."""


def key_of(system: System, state: Mapping[str, Value]) -> Key:
    return tuple(state[name] for name in system.variables)


def state_of(system: System, key: Key) -> dict[str, Value]:
    return dict(zip(system.variables, key, strict=True))


def _steps(system: System, disabled: frozenset[str]) -> list[CompiledTransition]:
    return [t for t in system.transitions if t.name not in disabled]


def _is_automatic(t: CompiledTransition) -> bool:
    return t.transition.kind is TransitionKind.AUTOMATIC


def _has_successor(system: System, t: CompiledTransition, state: dict[str, Value]) -> bool:
    return any(True for _ in system.successors(t, state))


def _moves(
    system: System,
    steps: list[CompiledTransition],
    state: dict[str, Value],
    frozen: frozenset[str] = frozenset(),
) -> Iterator[tuple[CompiledTransition, dict[str, Value]]]:
    """Every (step, state after) allowed from `state`: urgency, specifications, frozen."""
    urgent = any(_is_automatic(t) and _has_successor(system, t, state) for t in steps)
    for t in steps:
        if urgent and not _is_automatic(t):
            continue
        for after in system.successors(t, state):
            if any(after[name] != state[name] for name in frozen):
                continue
            if system.violated_specs(after):
                continue
            yield t, after


def _stable(
    system: System, steps: list[CompiledTransition], goal: Evaluator, state: dict[str, Value]
) -> bool:
    if not goal(state):
        return False
    for t in steps:
        kind = t.transition.kind
        uncontrollable_timed = kind is TransitionKind.AUTOMATIC or (
            kind is TransitionKind.EFFECT and t.transition.timeout is not None
        )
        if uncontrollable_timed and any(not goal(a) for a in system.successors(t, state)):
            return False
    return True


def shortest_plan(system: System, problem: PlanningProblem) -> Plan | None:
    """A shortest plan for `problem`, or None when none has at most `problem.max_steps` steps."""
    steps = _steps(system, problem.disabled)
    goal = compile_expr(problem.goal)
    initial = {name: problem.initial[name] for name in system.variables}
    if system.violated_specs(initial):
        return None
    wanted = frozenset(problem.completions)

    start: Node = (key_of(system, initial), frozenset())
    # node -> (previous node, transition name) on a shortest path to it; None for the start
    parent: dict[Node, tuple[Node, str] | None] = {start: None}
    frontier: deque[tuple[Node, int]] = deque([(start, 0)])
    while frontier:
        node, depth = frontier.popleft()
        key, fired = node
        state = state_of(system, key)
        if fired >= wanted and _stable(system, steps, goal, state):
            return _path(system, parent, node)
        if depth == problem.max_steps:
            continue
        for t, after in _moves(system, steps, state, problem.frozen):
            nxt: Node = (key_of(system, after), fired | ({t.name} & wanted))
            if nxt not in parent:
                parent[nxt] = (node, t.name)
                frontier.append((nxt, depth + 1))
    return None


def _path(
    system: System,
    parent: Mapping[Node, tuple[Node, str] | None],
    node: Node,
) -> Plan:
    plan: Plan = []
    link = parent[node]
    while link is not None:
        previous, name = link
        plan.append((name, state_of(system, node[0])))
        node = previous
        link = parent[node]
    plan.reverse()
    return plan


def reachable_states(
    system: System,
    start: Mapping[str, Value],
    disabled: frozenset[str] = frozenset(),
) -> list[dict[str, Value]]:
    """Every state reachable from `start` by the step rules above (no goal, nothing frozen).

    `start` itself is always included; violating states are never entered, so if `start`
    violates a specification it is the only state returned.
    """
    steps = _steps(system, disabled)
    first = {name: start[name] for name in system.variables}
    seen: dict[Key, dict[str, Value]] = {key_of(system, first): first}
    if system.violated_specs(first):
        return [first]
    queue: deque[dict[str, Value]] = deque([first])
    while queue:
        state = queue.popleft()
        for _, after in _moves(system, steps, state):
            k = key_of(system, after)
            if k not in seen:
                seen[k] = after
                queue.append(after)
    return list(seen.values())
