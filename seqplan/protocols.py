"""What the runtime and the CLI ask of a backend: one small protocol per capability.

The protocols and their result types live here, in the language layer, because both
`seqplan.backends` (which implements them) and `seqplan.runtime` (which calls them) may import
the language but not each other. A planner answers a `PlanningProblem` with a `PlanResult`
(found, no plan, unknown); a checker proves or refutes properties. Backends are chosen by the
caller and handed in, so the runtime never imports a solver itself.

Cancellation belongs to one call, not to a planner: the caller passes a `CancelToken` with
each request, so a late cancel of one request can never stop the next one, and a cancel that
arrives before the call starts still counts.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum
from typing import TYPE_CHECKING, Protocol

from seqplan.errors import SeqplanError
from seqplan.expr import Expr
from seqplan.model import Property
from seqplan.planning import Plan, PlanningProblem, PlanResult

if TYPE_CHECKING:  # a `plan` command does not load the operation planner's types
    from seqplan.operation_planning import OperationProblem, OperationResult


class BackendError(SeqplanError):
    """The backend could not answer: a solver crashed, is missing, or rejected the model."""


class Cancelled(SeqplanError):
    """A request was cancelled or ran out of time before it had an answer."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


class CancelToken:
    """The cancellation of one request, safe to use from any thread.

    `cancel()` may come before, during or after the call it belongs to; a backend asks
    `cancelled` between steps and registers `on_cancel` callbacks (interrupt a solver, kill a
    process) for the time it is inside a blocking call.
    """

    def __init__(self) -> None:
        self._event = threading.Event()
        self._lock = threading.Lock()
        self._callbacks: list[Callable[[], None]] = []

    def cancel(self) -> None:
        with self._lock:
            if self._event.is_set():
                return
            self._event.set()
            callbacks, self._callbacks = self._callbacks, []
        for callback in callbacks:
            callback()

    @property
    def cancelled(self) -> bool:
        return self._event.is_set()

    def on_cancel(self, callback: Callable[[], None]) -> Callable[[], None]:
        """Call `callback` when the token is cancelled (at once if it already is); returns a
        function that unregisters it, to call when the blocking part is over."""
        with self._lock:
            if not self._event.is_set():
                self._callbacks.append(callback)
                return lambda: self._forget(callback)
        callback()
        return lambda: None

    def _forget(self, callback: Callable[[], None]) -> None:
        with self._lock:
            if callback in self._callbacks:
                self._callbacks.remove(callback)


class Planner(Protocol):
    """Finds transition plans for one model; built once per model version and reused.

    One planner serves one request at a time; the engine gives each planning role (the
    current plan, each operation alone, the background recheck) a planner of its own.
    """

    name: str

    def plan(self, problem: PlanningProblem, cancel: CancelToken | None = None) -> PlanResult:
        """Blocking: run it in an executor thread. Answers within `problem.budget`, and with
        `unknown` soon after `cancel` is cancelled (at once if it already is)."""
        ...

    def prepare(self) -> None:
        """Build the encodings now (at engine start-up), not on the first request."""
        ...

    def close(self) -> None:
        """Release solvers and processes; the planner is not used again."""
        ...


class OperationPlanner(Protocol):
    """Finds operation plans (SEMANTICS §9, the operation level) for one model."""

    name: str

    def plan(
        self, problem: OperationProblem, cancel: CancelToken | None = None
    ) -> OperationResult: ...

    def prepare(self) -> None: ...

    def close(self) -> None: ...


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
