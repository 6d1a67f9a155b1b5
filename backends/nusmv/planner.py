"""Planning with NuSMV's bounded model checker: a plan is a counterexample to "never final".

The problem is written as an SMV module (`seqplan.backends.smv.generate.plan_model`) with the
specification `G !_final`; NuSMV's BMC looks for a counterexample of 0, 1, 2, ... steps, so
the first one found is a shortest plan (the same answer as the SAT planner's optimal mode).
The path is read from pynusmv's trace object, mapped back to the model's names and replayed
before it is returned. A cancelled `CancelToken` kills the worker; the next call starts
another.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

from seqplan import no_plan
from seqplan.backends.nusmv.messages import explain_error
from seqplan.backends.nusmv.process import NusmvProcess, NusmvUserError
from seqplan.backends.nusmv.traces import RawStep, to_lasso
from seqplan.backends.smv.generate import SmvModel, plan_model
from seqplan.model import Model
from seqplan.planning import (
    Plan,
    PlanningProblem,
    PlanResult,
    PlanStats,
    PlanStatus,
    dependencies,
    replay,
)
from seqplan.protocols import Cancelled, CancelToken
from seqplan.system import System


class NusmvPlanner:
    """Plans for one model in a NuSMV worker process (started on first use, then reused)."""

    name = "nusmv"

    def __init__(self, model: Model, process: NusmvProcess | None = None) -> None:
        """`process`: a worker to share with other planners and checkers; its owner stops
        it. Without one the planner starts its own, and `close` stops it."""
        self.model = model
        self.system = System(model)
        self._owns_process = process is None
        self.process = process or NusmvProcess()

    def prepare(self) -> None:
        """Start the worker now; the module it loads depends on the goal, so it is loaded
        with the first problem."""
        self.process.start()

    def close(self) -> None:
        if self._owns_process:
            self.process.close()

    def plan(self, problem: PlanningProblem, cancel: CancelToken | None = None) -> PlanResult:
        started = time.monotonic()
        if cancel is not None and cancel.cancelled:
            return bmc_result(PlanStatus.UNKNOWN, problem, 0, started, self.name, "cancelled")
        impossible = no_plan.impossible(self.system, problem)  # found without NuSMV
        if impossible:
            return bmc_result(PlanStatus.NO_PLAN, problem, 0, started, self.name, impossible)
        smv = plan_model(self.model, problem)
        proven = [-1]

        def report(k: int) -> None:
            proven[0] = k

        try:
            length, steps, _ = self.process.request(
                "ltl_bmc",
                smv.specs[0][1],
                problem.max_steps,
                False,
                smv.plan_formula,
                deadline=started + problem.budget,
                progress=report,
                model=smv.module,
                cancel=cancel,
            )
        except NusmvUserError as error:
            raise NusmvUserError(
                error.kind, explain_error(smv, self.model, error.message)
            ) from None
        except Cancelled as stop:
            reason = stop.reason
            if proven[0] >= 0:
                reason += f" (no plan of up to {proven[0]} steps)"
            horizon = max(proven[0], 0)
            return bmc_result(PlanStatus.UNKNOWN, problem, horizon, started, self.name, reason)
        if steps is None:
            refuted = f"no plan of at most {problem.max_steps} steps"
            reason = no_plan.beyond_the_bound(
                self.system, problem, refuted, started + problem.budget
            )
            return bmc_result(PlanStatus.NO_PLAN, problem, length, started, self.name, reason)
        plan = judged_plan(self.system, problem, smv, steps, "NuSMV")
        return bmc_result(PlanStatus.FOUND, problem, length, started, self.name, plan=plan)


def judged_plan(
    system: System, problem: PlanningProblem, smv: SmvModel, steps: Sequence[RawStep], who: str
) -> Plan:
    """A counterexample as a plan, replayed (a plan that does not replay is our bug)."""
    lasso = to_lasso(smv, steps, loops=False)
    judged = replay(system, problem, lasso.plan.steps)
    if not judged.ok:
        raise AssertionError(f"{who}'s plan does not replay: {judged.reason}")
    transitions = lasso.plan.transitions
    return Plan(lasso.plan.initial, lasso.plan.steps, dependencies(system, transitions))


def bmc_result(
    status: PlanStatus,
    problem: PlanningProblem,
    horizon: int,
    started: float,
    backend: str,
    reason: str = "",
    plan: Plan | None = None,
) -> PlanResult:
    """A BMC answer: found or no plan are proven (shortest, or none within the bound)."""
    stats = PlanStats(
        problem.mode,
        horizon,
        time.monotonic() - started,
        proven_shortest=status is not PlanStatus.UNKNOWN,
        backend=backend,
        detail=f"{backend} BMC, one transition per step",
    )
    return PlanResult(status, stats, plan, reason)
