"""How far the runner is through a plan (SEMANTICS §9, "Plan execution").

A plan is a partial order: a step may happen once the steps it depends on have happened, so
progress is a set of happened steps, not a position in a list. The runner takes controlled
steps itself; effect and automatic steps are matched to what happens, always to the earliest
pending step of that transition (a later step of the same transition depends on it anyway,
since both write the same variables). That step need not be ready: the world may take its
effects in another order than the plan (SEMANTICS §9, "effects out of order"); the caller
then checks that the rest of the plan still reaches the goal.
"""

from __future__ import annotations

from dataclasses import dataclass

from seqplan.planning import Plan, dependencies
from seqplan.system import System


@dataclass(frozen=True)
class PlanProgress:
    """One plan and which of its steps have happened."""

    plan: Plan
    depends_on: tuple[frozenset[int], ...]
    """Per step, the steps that must have happened first (the plan's own, or computed)."""
    done: frozenset[int] = frozenset()

    @classmethod
    def start(cls, system: System, plan: Plan) -> PlanProgress:
        """Nothing done yet; a plan that carries no dependencies gets them computed."""
        if plan.depends_on:
            if len(plan.depends_on) != len(plan.steps):
                raise ValueError(
                    f"the plan has {len(plan.steps)} steps but dependencies for "
                    f"{len(plan.depends_on)}"
                )
            return cls(plan, plan.depends_on)
        return cls(plan, dependencies(system, plan.transitions))

    @property
    def finished(self) -> bool:
        return len(self.done) == len(self.plan.steps)

    def pending(self) -> list[int]:
        """Steps that have not happened, in plan order."""
        return [i for i in range(len(self.plan.steps)) if i not in self.done]

    def ready(self, index: int) -> bool:
        """A pending step whose dependencies have all happened: it may happen now."""
        return index not in self.done and self.depends_on[index] <= self.done

    def ready_steps(self) -> list[int]:
        return [i for i in self.pending() if self.ready(i)]

    def earliest_pending(self, transition: str) -> int | None:
        for i in self.pending():
            if self.plan.steps[i].transition == transition:
                return i
        return None

    def awaited_step(self, transition: str) -> int | None:
        """The step that `transition` happening now would be: its earliest pending step, if
        that step is ready; None when the plan does not wait for the transition now."""
        index = self.earliest_pending(transition)
        return index if index is not None and self.ready(index) else None

    def happened(self, index: int) -> PlanProgress:
        return PlanProgress(self.plan, self.depends_on, self.done | {index})
