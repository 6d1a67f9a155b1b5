"""Following an operation plan: which operations may start now (SEMANTICS §9).

The operation planner returns a total order of start and complete steps with a partial order
over them; an operation starts as soon as the steps it depends on have happened, so
operations that share nothing run at the same time. Completions are matched to the earliest
pending completion of that operation; one the plan did not foresee (done by hand, or with
another variant than the plan assumed) means the operation level must be planned again.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

from seqplan.operation_planning import OperationPlan, OperationStepKind


class Completion(Enum):
    AS_PLANNED = "as_planned"
    OTHER_VARIANT = "other_variant"
    """The variant the world picked is not the one the plan assumed: plan again."""
    UNPLANNED = "unplanned"
    """The plan has no pending completion of this operation: plan again."""


@dataclass
class Schedule:
    plan: OperationPlan
    done: set[int] = field(default_factory=set)

    def _ready(self, index: int) -> bool:
        deps = self.plan.depends_on[index] if self.plan.depends_on else set(range(index))
        return index not in self.done and deps <= self.done

    def ready_starts(self) -> list[tuple[int, str]]:
        """Start steps whose dependencies have happened: (step, operation)."""
        return [
            (i, step.operation)
            for i, step in enumerate(self.plan.steps)
            if step.kind is OperationStepKind.START and self._ready(i)
        ]

    def started(self, index: int) -> None:
        self.done.add(index)

    def completed(self, operation: str, variant: str | None) -> Completion:
        for i, step in enumerate(self.plan.steps):
            if i in self.done or step.operation != operation:
                continue
            if step.kind is OperationStepKind.START:
                return Completion.UNPLANNED
            self.done.add(i)
            if step.variant is not None and step.variant != variant:
                return Completion.OTHER_VARIANT
            return Completion.AS_PLANNED
        return Completion.UNPLANNED

    def needs(self, operation: str) -> bool:
        """The plan still has a step of this operation."""
        return any(
            s.operation == operation for i, s in enumerate(self.plan.steps) if i not in self.done
        )

    @property
    def finished(self) -> bool:
        return len(self.done) == len(self.plan.steps)
