"""CTL, LTL and invariants with NuSMV, in its worker process.

The model is checked open-loop (SEMANTICS §5) with its fairness assumptions as `JUSTICE`:
`seqplan.backends.smv.generate.check_model` writes it once per start (the initial state, or
any state) with every property as a named spec. Engines: `bdd` decides every kind
(CTL by fixpoints with NuSMV's explanations, LTL by NuSMV's tableau, invariants as `AG`);
`bmc` looks for LTL counterexamples (lassos included) up to a bound, so it can refute but
never prove.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import replace

from seqplan.backends.nusmv.messages import explain_error
from seqplan.backends.nusmv.process import NusmvProcess, NusmvUserError
from seqplan.backends.nusmv.traces import Lasso, close_loop, shortest_lasso, to_lasso
from seqplan.backends.smv.generate import SmvModel, check_model
from seqplan.model import Model, Property, PropertyKind
from seqplan.protocols import Cancelled, CheckResult, Verdict
from seqplan.system import System
from seqplan.temporal import FNot, Formula, Unary, Until

DEADLOCK = "_no_deadlock"


class NusmvChecker:
    name = "nusmv"

    def __init__(self, model: Model, process: NusmvProcess | None = None) -> None:
        self.model = model
        self.system = System(model, spontaneous=True)
        self.process = process or NusmvProcess()
        self._smv: dict[tuple[bool, bool, tuple[Property, ...]], SmvModel] = {}

    def cancel(self) -> None:
        self.process.cancel()

    def smv(self, properties: Sequence[Property], from_any: bool, fair: bool) -> SmvModel:
        key = (from_any, fair, tuple(properties))
        found = self._smv.get(key)
        if found is None:
            found = check_model(self.model, properties, from_any=from_any, fair=fair)
            self._smv[key] = found
        return found

    def check(
        self,
        prop: Property,
        *,
        engine: str = "bdd",
        bound: int = 30,
        budget: float = 10.0,
        together: Sequence[Property] = (),
    ) -> CheckResult:
        """Check one property; `together`: the properties written into the same module (so
        the worker loads it once for all of them)."""
        started = time.monotonic()
        from_any, fair = _group(prop)
        group = [p for p in together if _group(p) == (from_any, fair)] or [prop]
        if prop not in group:
            group.append(prop)
        smv = self.smv(group, from_any, fair)
        ident = dict(smv.specs)[prop.name]
        deadline = started + budget
        proven = [-1]

        def report(k: int) -> None:
            proven[0] = k

        try:
            if engine == "bmc" and prop.kind is PropertyKind.LTL:
                length, steps, loop = self.process.request(
                    "ltl_bmc",
                    ident,
                    bound,
                    True,
                    deadline=deadline,
                    progress=report,
                    model=smv.text,
                )
                if steps is None:
                    return CheckResult(
                        Verdict.UNKNOWN, time.monotonic() - started, length, method="bmc"
                    )
                lasso = close_loop(self.system, to_lasso(smv, steps, loops=False), loop)
                return self._result(Verdict.VIOLATED, started, self._shorter(prop, lasso), "bmc")
            op = "ltl" if prop.kind is PropertyKind.LTL else "ctl"
            args = (ident,) if op == "ltl" else (ident, _existential(prop))
            holds, steps = self.process.request(*(op, *args), deadline=deadline, model=smv.text)
        except NusmvUserError as error:
            raise NusmvUserError(
                error.kind, explain_error(smv, self.model, error.message)
            ) from None
        except Cancelled:
            seconds = time.monotonic() - started
            return CheckResult(Verdict.UNKNOWN, seconds, max(proven[0], 0), method=engine)
        verdict = Verdict.HOLDS if holds else Verdict.VIOLATED
        if steps is None:
            return CheckResult(verdict, time.monotonic() - started, 0, method="bdd")
        lasso = to_lasso(smv, steps)
        if not holds:
            lasso = self._shorter(prop, lasso)
        return replace(self._result(verdict, started, lasso, "bdd"), witness=holds)

    def deadlocks(self, *, from_any: bool = False, budget: float = 10.0) -> CheckResult:
        """Whether some reachable state lets nothing happen; a path to one if so."""
        started = time.monotonic()
        smv = check_model(self.model, (), from_any=from_any, fair=False, deadlock_spec=DEADLOCK)
        try:
            holds, steps = self.process.request(
                "ctl", DEADLOCK, False, deadline=started + budget, model=smv.text
            )
        except NusmvUserError as error:
            raise NusmvUserError(
                error.kind, explain_error(smv, self.model, error.message)
            ) from None
        except Cancelled:
            return CheckResult(Verdict.UNKNOWN, time.monotonic() - started, 0, method="bdd")
        if holds:
            return CheckResult(Verdict.HOLDS, time.monotonic() - started, 0, method="bdd")
        return self._result(Verdict.VIOLATED, started, to_lasso(smv, steps, loops=False), "bdd")

    def _shorter(self, prop: Property, lasso: Lasso) -> Lasso:
        if prop.kind is not PropertyKind.LTL or prop.formula is None:
            return lasso
        return shortest_lasso(lasso, prop.formula, self.model.fairness)

    def _result(self, verdict: Verdict, started: float, lasso: Lasso, method: str) -> CheckResult:
        return CheckResult(
            verdict,
            time.monotonic() - started,
            len(lasso.plan.steps),
            lasso.plan,
            method,
            lasso.loop_start,
        )


def _group(prop: Property) -> tuple[bool, bool]:
    """Properties checked on one module: the same start, and fairness or not."""
    return prop.from_any, prop.kind is not PropertyKind.INVAR


def _existential(prop: Property) -> bool:
    """Whether a holding CTL property has a witness to show (its top is an E operator)."""
    formula: Formula | None = prop.formula
    while isinstance(formula, FNot) and isinstance(formula.operand, FNot):
        formula = formula.operand.operand
    if isinstance(formula, Unary):
        return formula.op.startswith("E")
    return isinstance(formula, Until) and formula.quantifier == "E"
