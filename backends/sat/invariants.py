"""Invariant checking on the SAT encoding: counterexamples by BMC, proofs by k-induction.

The model is checked open-loop (SEMANTICS §5): every transition may be taken in any order,
controlled ones included (maintenance excluded), automatic transitions first, and states
that violate a resource specification are never entered. For each depth k, first a path of
k transitions from the start into a state where the invariant fails is looked for; then the
induction step: a loop-free path of k + 1 states, the invariant holding on all but the last.
If no such path exists the invariant holds in every reachable state.
"""

from __future__ import annotations

import itertools
import threading
import time

from seqplan.backends.sat.encoding import Unrolling
from seqplan.domains import BoolDomain
from seqplan.expr import Expr
from seqplan.model import Model
from seqplan.planning import Plan, PlanStep
from seqplan.protocols import CheckResult, Verdict
from seqplan.system import System


class SatChecker:
    """Checks invariants of one model; the encoding is kept between properties."""

    name = "sat"

    def __init__(self, model: Model, *, solver: str = "glucose4") -> None:
        self.model = model
        self.system = System(model, spontaneous=True)  # the world may do anything
        self._solver = solver
        self._unrollings: dict[bool, Unrolling] = {}
        self._distinct: dict[tuple[bool, int, int], int] = {}

    def unrolling(self, from_any: bool) -> Unrolling:
        """From any state, forbidden ones included: the recovery encoding (SEMANTICS §6)."""
        found = self._unrollings.get(from_any)
        if found is None:
            found = Unrolling(self.system, parallel=False, solver=self._solver, recovery=from_any)
            self._unrollings[from_any] = found
        return found

    def check_invariant(
        self, invariant: Expr, *, from_any: bool = False, max_depth: int = 30, budget: float = 10.0
    ) -> CheckResult:
        started = time.monotonic()
        deadline = started + budget
        u = self.unrolling(from_any)
        u.solver.clear_interrupt()
        timer = threading.Timer(budget, u.solver.interrupt)
        timer.start()
        u.ensure(0)
        start = [] if from_any else u.initial(self.model.initial_state())
        switches = u.switches(frozenset())
        try:
            for k in range(max_depth + 1):
                u.ensure(k)
                bad = -u.pred(invariant, k)
                answer = u.solve_until([*start, *switches, *u.taken(k), bad], deadline)
                if answer is None:
                    return CheckResult(
                        Verdict.UNKNOWN, time.monotonic() - started, k - 1, None, "bmc"
                    )
                if answer:
                    trace = self._trace(u, k)
                    return CheckResult(
                        Verdict.VIOLATED, time.monotonic() - started, k, trace, "bmc"
                    )
                step = [*switches, *u.taken(k), bad, *self._loop_free(u, k)]
                step += [u.pred(invariant, i) for i in range(k)]
                answer = u.solve_until(step, deadline)
                if answer is None:
                    return CheckResult(Verdict.UNKNOWN, time.monotonic() - started, k, None, "bmc")
                if answer is False:
                    return CheckResult(
                        Verdict.HOLDS, time.monotonic() - started, k, None, "k-induction"
                    )
            return CheckResult(Verdict.UNKNOWN, time.monotonic() - started, max_depth, None, "bmc")
        finally:
            timer.cancel()
            u.solver.clear_interrupt()

    def _loop_free(self, u: Unrolling, k: int) -> list[int]:
        """Assumptions that states 0..k are pairwise different."""
        return [self._different(u, i, j) for i, j in itertools.combinations(range(k + 1), 2)]

    def _different(self, u: Unrolling, i: int, j: int) -> int:
        key = (u.recovery, i, j)
        found = self._distinct.get(key)
        if found is not None:
            return found
        differs = []
        for name, domain in self.system.domains.items():
            if isinstance(domain, BoolDomain):
                differs.append(-u._iff(u.lit(name, True, i), u.lit(name, True, j)))
            else:
                differs += [
                    u._and([u.lit(name, v, i), -u.lit(name, v, j)]) for v in domain.values()
                ]
        found = self._distinct[key] = u._or(differs)
        return found

    def _trace(self, u: Unrolling, k: int) -> Plan:
        true = set(u.solver.get_model())
        steps = []
        for i in range(k):
            (name,) = u.decode_step(true, i)
            steps.append(PlanStep(name, u.decode_state(true, i + 1)))
        return Plan(u.decode_state(true, 0), tuple(steps))
