"""Does the rest of a plan still reach its goal from where the world now is? (SEMANTICS §9)

Checked cheaply after every unexpected event, by replaying the steps not yet done. Their
recorded states are stale once the world has moved on its own (a sensor nobody planned for
flickered), so each remaining step's state is derived afresh from the current state by
applying its transition; only free choices (`x := ?`) keep the value the plan recorded.
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import replace

from seqplan.domains import Value
from seqplan.planning import Plan, PlanningProblem, PlanStep, replay
from seqplan.system import State, System


def plan_still_reaches(
    system: System,
    problem: PlanningProblem,
    plan: Plan,
    done_steps: Collection[int],
    state: State,
) -> bool:
    """Whether the steps of `plan` not in `done_steps`, in plan order, replay from `state` to
    `problem`'s goal. Completions the done steps already fired are not asked for again."""
    remaining = [step for i, step in enumerate(plan.steps) if i not in done_steps]
    steps: list[PlanStep] = []
    current: State = state
    for step in remaining:
        after = _apply(system, step, current)
        if after is None:
            return False
        steps.append(PlanStep(step.transition, after))
        current = after
    fired = {plan.steps[i].transition for i in done_steps}
    rest = replace(
        problem,
        initial=state,
        completions=problem.completions - fired,
        completion_choices=tuple(c for c in problem.completion_choices if not c & fired),
    )
    return replay(system, rest, steps).ok


def _apply(system: System, step: PlanStep, state: State) -> dict[str, Value] | None:
    """The state after `step`'s transition from `state`, guard aside (replay judges that);
    None where the transition is unknown to the system."""
    transition = system.by_name.get(step.transition)
    if transition is None:
        return None
    after = dict(state)
    for target, value_of in transition.fixed:
        after[target] = value_of(state)
    for target in transition.free:
        after[target] = step.state[target]
    return after
