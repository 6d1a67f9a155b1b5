"""What the runtime and the CLI ask of a backend: one small protocol per capability.

A planner answers a `PlanningProblem` with a `PlanResult` (found, no plan, unknown) and can
be cancelled from another thread; a checker proves or refutes invariants. Backends are
chosen by the caller and handed in, so the runtime never imports a solver itself.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import Protocol

from seqplan.expr import Expr
from seqplan.model import Property
from seqplan.planning import Plan, PlanningProblem, PlanResult


class Planner(Protocol):
    """Finds plans for one model; built once per model version and reused."""

    name: str

    def plan(self, problem: PlanningProblem) -> PlanResult:
        """Blocking: run it in an executor thread. Answers within `problem.budget`."""
        ...

    def cancel(self) -> None:
        """From another thread: make a running `plan` return `unknown` soon."""
        ...


class Verdict(Enum):
    HOLDS = "holds"
    """Proven for every reachable state."""
    VIOLATED = "violated"
    """A counterexample exists; the result carries it."""
    UNKNOWN = "unknown"
    """Neither proven nor refuted up to the bound (or within the budget)."""


@dataclass(frozen=True)
class CheckResult:
    verdict: Verdict
    seconds: float
    bound: int
    """The depth up to which no counterexample exists (for `holds`: the induction depth)."""
    trace: Plan | None = None
    """For `violated`: a counterexample from a start state (for an invariant, into a state
    where it fails); for `holds`, possibly a witness (see `witness`)."""
    method: str = ""
    """How the verdict was reached: `bmc`, `k-induction`, `bdd`, ..."""
    loop_start: int | None = None
    """For an infinite counterexample (a lasso): the state the trace's last state repeats."""
    witness: bool = False
    """The trace shows why the property holds (an existential CTL formula), not a failure."""


class InvariantChecker(Protocol):
    name: str

    def check_invariant(
        self, invariant: Expr, *, from_any: bool, max_depth: int, budget: float
    ) -> CheckResult: ...


class PropertyChecker(Protocol):
    """Checks CTL, LTL and invariant properties of one model (SEMANTICS §5: open loop)."""

    name: str

    def check(
        self, prop: Property, *, engine: str = "bdd", bound: int = 30, budget: float = 10.0
    ) -> CheckResult:
        """`engine`: `bdd` decides; `bmc` searches counterexamples up to `bound` (LTL)."""
        ...

    def deadlocks(self, *, from_any: bool = False, budget: float = 10.0) -> CheckResult:
        """`holds` when no reachable state lets nothing happen; else a path to one."""
        ...
