"""Why there is no plan, where the reason is cheap to find (issue 14, class 7).

A bounded search that finds nothing says only "no plan within 30 rounds", which invites a
larger `--max-steps` that may not help. Before the search, `impossible` finds what rules
every plan out without one: the start state violates a specification, a goal literal no
transition the planner uses can write (and whether an effect without a timeout could), a
start state from which automatic transitions never come to rest (a livelock), a start state
from which nothing may move. After a bounded refutation, `beyond_the_bound` explores the
states reachable under the planning semantics (SEMANTICS §9), a few thousand within the
budget left: if none of them is a stable goal state there is no plan at any length; if one
is, the plan it ends is longer than the bound; only when the exploration cannot finish does
it suggest a larger bound. Both are judged on the planner's `System`, as `replay` is.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Iterator

from seqplan.domains import Value
from seqplan.expr import Binary, Const, Expr, Not, Var
from seqplan.model import TransitionKind
from seqplan.planning import PlanningProblem
from seqplan.system import CompiledTransition, Evaluator, State, System, compile_expr

EXPLORED_STATES = 20_000
"""How many reachable states `beyond_the_bound` looks at before it gives up."""
EXPLORE_SECONDS = 0.5
"""The most time it takes (less when the search's budget has less left)."""

Key = tuple[Value, ...]


def goal_literals(goal: Expr) -> list[tuple[str, Value, str]]:
    """The conjuncts of a goal that fix one variable to one value: (variable, value, text)."""
    if isinstance(goal, Binary) and goal.op == "&&":
        return goal_literals(goal.left) + goal_literals(goal.right)
    if isinstance(goal, Var):
        return [(goal.name, True, goal.name)]
    if isinstance(goal, Not) and isinstance(goal.operand, Var):
        return [(goal.operand.name, False, f"!{goal.operand.name}")]
    if isinstance(goal, Binary) and goal.op == "==":
        for var, const in ((goal.left, goal.right), (goal.right, goal.left)):
            if isinstance(var, Var) and isinstance(const, Const):
                return [(var.name, const.value, f"{var.name} == {const.value}")]
    return []


def impossible(system: System, problem: PlanningProblem) -> str:
    """Why no plan can exist, found without search; empty when there may be one."""
    if not system.specs_hold(problem.initial):
        names = ", ".join(s.name for s in system.violated_specs(problem.initial))
        return f"the start state violates {names}"
    for name in sorted(problem.completions):
        if name not in system.by_name or name in problem.disabled:
            return f"{name} must fire but is switched off"
    for choice in problem.completion_choices:
        if all(n not in system.by_name or n in problem.disabled for n in choice):
            return f"one of {', '.join(sorted(choice))} must fire but all are switched off"
    for variable, value, text in goal_literals(problem.goal):
        if problem.initial.get(variable) == value:
            continue
        if variable in problem.frozen:
            return f"the goal needs {text}, but {variable} may not change"
        if not any(
            can_write(t, variable, value)
            for t in system.transitions
            if t.name not in problem.disabled
        ):
            return f"no transition can make {text}" + _untimed_writers(system, variable, value)
    goal = compile_expr(problem.goal)
    if system.stable(goal, problem.initial, problem.disabled):
        return ""  # the empty plan
    looping = start_livelock(system, problem)
    if looping:
        return (
            "from the start state the automatic transitions never come to rest: "
            f"{_keep_firing(looping)} (a livelock; the runner stops after "
            f"livelock_bound = {system.model.defaults.livelock_bound} rounds)"
        )
    if next(_moves(system, problem, problem.initial), None) is None and not problem.completions:
        return _stuck(system, problem)
    return ""


def can_write(t: CompiledTransition, variable: str, value: Value) -> bool:
    """Some action of t may set the variable to the value."""
    for action in t.transition.actions:
        if action.target != variable:
            continue
        if isinstance(action.value, Const) and action.value.value != value:
            continue
        return True
    return False


def _untimed_writers(system: System, variable: str, value: Value) -> str:
    """The effects without a timeout that could: planning never waits for one."""
    untimed = [
        t.name
        for t in System(system.model, spontaneous=True).transitions
        if t.kind is TransitionKind.EFFECT
        and t.transition.timeout is None
        and can_write(t, variable, value)
    ]
    if not untimed:
        return ""
    which = ", ".join(untimed)
    verb = "has" if len(untimed) == 1 else "have"
    return (
        f" that a plan may wait for: {which} could, but {verb} no timeout (`timeout: none`:"
        " a world event no plan waits for; give it a timeout to plan with it)"
    )


def _moves(
    system: System, problem: PlanningProblem, state: State
) -> Iterator[tuple[CompiledTransition, dict[str, Value]]]:
    """The steps a plan may take from `state`: `System.moves` with the problem's switched
    off transitions and frozen variables."""
    off = problem.disabled
    urgent = bool(system.enabled_automatic(state, off))
    for t in system.transitions:
        if t.name in off or (urgent and t.kind is not TransitionKind.AUTOMATIC):
            continue
        for after in system.successors(t, state):
            if any(after[x] != state[x] for x in problem.frozen):
                continue
            if system.specs_hold(after):
                yield t, after


def start_livelock(system: System, problem: PlanningProblem) -> list[str]:
    """The automatic transitions that keep firing when, from the start state, they can never
    come to rest (every state they lead to enables one again); empty otherwise or when
    there are too many such states to tell."""
    if not system.enabled_automatic(problem.initial, problem.disabled):
        return []
    seen = {_key(problem.initial)}
    queue = deque([problem.initial])
    fired: set[str] = set()
    while queue:
        state = queue.popleft()
        moves = list(_moves(system, problem, state))
        if not moves or not system.enabled_automatic(state, problem.disabled):
            return []  # at rest (or stuck, which is not a livelock)
        for t, after in moves:
            fired.add(t.name)
            key = _key(after)
            if key not in seen:
                if len(seen) >= EXPLORED_STATES:
                    return []
                seen.add(key)
                queue.append(after)
    return sorted(fired)


def _stuck(system: System, problem: PlanningProblem) -> str:
    """Nothing may move from the start state: say what stops the transitions enabled there."""
    everything = System(system.model, spontaneous=True, maintenance=False)
    blocked = []
    for t in everything.transitions:
        if t.name in problem.disabled:
            continue
        outcomes = list(everything.successors(t, problem.initial))
        if not outcomes:
            continue
        broken = sorted({s.name for after in outcomes for s in system.violated_specs(after)})
        if broken:
            blocked.append(f"{t.name} would violate {', '.join(broken)}")
        elif t.name not in system.by_name:
            blocked.append(f"{t.name} has no timeout")
    why = f" ({'; '.join(blocked)})" if blocked else ""
    if blocked:
        return f"nothing may move from the start state: the specifications forbid every move{why}"
    guards = (
        " (the guards extracted from the specifications included: `seqplan guards` shows them)"
        if system.forbidden
        else ""
    )
    return f"nothing may move from the start state: no transition is enabled there{guards}"


def beyond_the_bound(
    system: System, problem: PlanningProblem, refuted: str, deadline: float
) -> str:
    """`refuted` ("no plan within 30 rounds"), told whether a longer plan could exist."""
    if problem.completions or problem.completion_choices:
        return refuted
    stop = min(deadline, time.monotonic() + EXPLORE_SECONDS)
    goal = compile_expr(problem.goal)
    found = _shortest_goal(system, problem, goal, stop)
    if found is None:
        return f"{refuted}; a longer plan may exist (raise --max-steps)"
    length, explored, looping = found
    if length is None:
        livelock = ""
        if looping:
            livelock = (
                f"; in {looping[0]} of them automatic transitions never come to rest"
                f" ({_keep_firing(looping[1])}: a livelock), and no plan passes them"
            )
        states = f"{explored} state{'s' if explored != 1 else ''}"
        return (
            f"{refuted}, and none at any length: no stable goal state among the {states}"
            f" reachable from the start{livelock}"
        )
    if length > problem.max_steps:
        return f"{refuted}; a plan of {length} transitions exists: raise --max-steps to {length}"
    return refuted


def _shortest_goal(
    system: System, problem: PlanningProblem, goal: Evaluator, stop: float
) -> tuple[int | None, int, tuple[int, list[str]] | None] | None:
    """Breadth first over the reachable states: (transitions to the nearest stable goal
    state, or None when there is none; how many states; the livelock among them, if any).
    None when the states are too many or the time ran out."""
    start = _key(problem.initial)
    depth = {start: 0}
    queue = deque([problem.initial])
    edges: dict[Key, list[tuple[str, Key]]] = {}
    urgent: set[Key] = set()
    while queue:
        if time.monotonic() >= stop:
            return None
        state = queue.popleft()
        key = _key(state)
        if system.stable(goal, state, problem.disabled):
            return depth[key], len(depth), None
        if system.enabled_automatic(state, problem.disabled):
            urgent.add(key)
        out = edges[key] = []
        for t, after in _moves(system, problem, state):
            next_key = _key(after)
            out.append((t.name, next_key))
            if next_key not in depth:
                if len(depth) >= EXPLORED_STATES:
                    return None
                depth[next_key] = depth[key] + 1
                queue.append(after)
    return None, len(depth), _livelock(edges, urgent)


def _livelock(
    edges: dict[Key, list[tuple[str, Key]]], urgent: set[Key]
) -> tuple[int, list[str]] | None:
    """The states from which automatic transitions fire for ever whichever one fires (the
    greatest set of urgent states whose every step stays in it), and the ones that fire."""
    trapped = {k for k in urgent if edges.get(k)}
    changed = True
    while changed:
        changed = False
        for key in list(trapped):
            if any(after not in trapped for _, after in edges[key]):
                trapped.discard(key)
                changed = True
    if not trapped:
        return None
    fired = sorted({name for key in trapped for name, _ in edges[key]})
    return len(trapped), fired


def _keep_firing(names: list[str]) -> str:
    return f"{', '.join(names)} {'keeps' if len(names) == 1 else 'keep'} firing"


def _key(state: State) -> Key:
    return tuple(state.values())
