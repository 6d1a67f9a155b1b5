"""`seqplan check`: each property's verdict in a table, counterexamples as step tables.

Which backend answers: `sat` checks invariants (BMC and k-induction, then explicit-state
search when k-induction cannot decide), `nusmv` (pynusmv in a worker process) and `nuxmv` (a
NuSMV or nuXmv executable) check everything; `auto` takes SAT for invariants and NuSMV for
CTL and LTL. Built-in checks: `--operations` asks of every operation "from wherever it may
start, can it always still be completed?" (AG (pre -> EF goal)), `--deadlock` looks for
reachable states where nothing can happen.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import reduce
from typing import Any

from rich.console import Console
from rich.markup import escape
from rich.table import Table

from seqplan.backends.explicit import ExplicitChecker
from seqplan.backends.nusmv.checker import NusmvChecker
from seqplan.backends.nusmv.executable import ExecutableChecker, find_executable
from seqplan.backends.nusmv.process import nusmv_available
from seqplan.backends.sat.invariants import SatChecker
from seqplan.errors import ModelError, ModelErrors
from seqplan.expr import Binary, Expr
from seqplan.model import Model, Property, PropertyKind
from seqplan.planning import Plan
from seqplan.protocols import BackendError, CheckResult, PropertyChecker, Verdict
from seqplan.temporal import FBinary, Unary, format_formula
from seqplan.tui.show import console
from seqplan.tui.tables import plan_json, step_table

DEADLOCK = Property(
    "deadlock",
    PropertyKind.INVAR,
    "no reachable state where nothing can happen",
    doc="built-in: --deadlock",
)


@dataclass(frozen=True)
class Outcome:
    prop: Property
    verdict: str
    """holds, violated, unknown, or skipped."""
    seconds: float
    backend: str
    detail: str
    trace: Plan | None = None
    loop_start: int | None = None
    witness: bool = False
    budget: float | None = None
    """For an unknown: the budget it ran out of (None: it stopped for another reason, the
    depth)."""

    def as_json(self) -> dict[str, Any]:
        return {
            "property": self.prop.name,
            "kind": self.prop.kind.value,
            "formula": self.prop.text,
            "verdict": self.verdict,
            "seconds": round(self.seconds, 6),
            "backend": self.backend,
            "detail": self.detail,
            "trace": None if self.trace is None else plan_json(self.trace),
            "trace_is": None
            if self.trace is None
            else ("witness" if self.witness else "counterexample"),
            "loop_start": self.loop_start,
            "out_of_budget": self.budget is not None,
        }


SPENT = 0.9
"""The share of the budget after which an unknown counts as having run out of it."""


def operation_properties(model: Model) -> list[Property]:
    """For each operation: AG (pre -> EF (some variant's goal)), the thesis' sanity check."""
    found = []
    for op in model.operations:
        goal: Expr = reduce(lambda a, b: Binary("||", a, b), [v.goal for v in op.variants])
        formula = Unary("AG", FBinary("->", op.pre, Unary("EF", goal)))
        found.append(
            Property(
                f"op.{op.name}",
                PropertyKind.CTL,
                format_formula(formula),
                formula=formula,
                doc=f"built-in: operation {op.name} can always still be completed",
            )
        )
    return found


def select_properties(
    model: Model, names: Sequence[str], *, operations: bool, deadlock: bool
) -> list[Property]:
    """The properties named (all of the model's when none are and no built-in is asked
    for), then the built-in ones."""
    known = {p.name: p for p in model.properties}
    errors = []
    chosen = []
    for name in names:
        prop = known.get(name)
        if prop is None:
            listed = ", ".join(known) or "none"
            errors.append(f"unknown property '{name}' (the model's properties: {listed})")
        else:
            chosen.append(prop)
    if errors:
        raise ModelErrors([ModelError(m, None, "--property") for m in errors])
    if not names and not operations and not deadlock:
        chosen = list(model.properties)
    if operations:
        chosen += operation_properties(model)
    if deadlock:
        chosen.append(DEADLOCK)
    return chosen


class Checks:
    """Runs each property on the backend chosen for it; solvers are built once, on use."""

    def __init__(
        self,
        model: Model,
        *,
        backend: str,
        engine: str,
        depth: int,
        budget: float,
        named: frozenset[str] = frozenset(),
    ) -> None:
        self.model = model
        self.named = named
        """Properties asked for by name or as a built-in check: not checkable there is an
        error, where the model's other CTL and LTL properties are only skipped."""
        self.backend = backend
        self.engine = engine
        self.depth = depth
        self.budget = budget
        self._sat: SatChecker | None = None
        self._nusmv: NusmvChecker | None = None
        self._exe: ExecutableChecker | None = None

    def backend_for(self, prop: Property) -> str:
        if self.backend != "auto":
            return self.backend
        if prop.kind is PropertyKind.INVAR and prop is not DEADLOCK:
            return "sat"
        if nusmv_available():
            return "nusmv"
        return "nuxmv" if find_executable() else "none"

    def run(self, properties: Sequence[Property]) -> list[Outcome]:
        return [self._budgeted(self.one(p, properties)) for p in properties]

    def _budgeted(self, outcome: Outcome) -> Outcome:
        """An unknown that took (nearly) the whole budget ran out of it: more might decide."""
        if outcome.verdict == "unknown" and outcome.seconds >= SPENT * self.budget:
            return replace(outcome, budget=self.budget)
        return outcome

    def one(self, prop: Property, together: Sequence[Property]) -> Outcome:
        backend = self.backend_for(prop)
        if backend == "none":
            reason = "no NuSMV backend: run `make setup` (it builds pynusmv)"
            return Outcome(prop, "skipped", 0.0, "-", reason)
        if backend == "sat":
            return self.sat(prop)
        checker: PropertyChecker = (
            self.nusmv_checker() if backend == "nusmv" else self.exe_checker()
        )
        if prop is DEADLOCK:
            result = checker.deadlocks(budget=self.budget)
        elif isinstance(checker, NusmvChecker):
            shared = [p for p in together if p is not DEADLOCK and self.backend_for(p) == backend]
            result = checker.check(
                prop, engine=self.engine, bound=self.depth, budget=self.budget, together=shared
            )
        else:
            result = checker.check(prop, engine=self.engine, bound=self.depth, budget=self.budget)
        return _outcome(prop, result, f"{checker.name} {result.method}")

    def nusmv_checker(self) -> NusmvChecker:
        if self._nusmv is None:
            if not nusmv_available():
                raise BackendError("pynusmv is not installed: run `make setup`")
            self._nusmv = NusmvChecker(self.model)
        return self._nusmv

    def exe_checker(self) -> ExecutableChecker:
        if self._exe is None:
            self._exe = ExecutableChecker(self.model)
        return self._exe

    def sat(self, prop: Property) -> Outcome:
        if prop is DEADLOCK:
            raise BackendError("--deadlock needs NuSMV: use --backend auto, nusmv or nuxmv")
        if prop.kind is not PropertyKind.INVAR or prop.predicate is None:
            why = f"the SAT backend checks invariants only, and {prop.name} is"
            why += f" {prop.kind.value.upper()}: use --backend nusmv (or auto)"
            if prop.name in self.named:
                raise BackendError(why)
            return Outcome(prop, "skipped", 0.0, "sat", "CTL/LTL: use --backend nusmv or auto")
        self._sat = self._sat or SatChecker(self.model)
        result = self._sat.check_invariant(
            prop.predicate, from_any=prop.from_any, max_depth=self.depth, budget=self.budget
        )
        backend = "sat"
        if result.verdict is Verdict.UNKNOWN:
            # not inductive: where the reachable states are few, visiting them all decides
            explicit = ExplicitChecker(self.model).check_invariant(
                prop.predicate,
                from_any=prop.from_any,
                budget=max(0.0, self.budget - result.seconds),
            )
            spent = explicit.seconds + result.seconds
            if explicit.verdict is not Verdict.UNKNOWN:
                result, backend = replace(explicit, seconds=spent), "explicit"
            else:
                result = replace(result, seconds=spent)
        return _outcome(prop, result, backend)

    def close(self) -> None:
        if self._nusmv is not None:
            self._nusmv.process.close()


def _outcome(prop: Property, result: CheckResult, backend: str) -> Outcome:
    return Outcome(
        prop,
        result.verdict.value,
        result.seconds,
        backend,
        _detail(result, backend),
        result.trace,
        result.loop_start,
        result.witness,
    )


def _detail(result: CheckResult, backend: str) -> str:
    if result.verdict is Verdict.VIOLATED:
        if result.trace is None:
            return "violated (no trace: the initial state already fails it)"
        kind = "a lasso" if result.loop_start is not None else "a path"
        return f"counterexample: {kind} of {len(result.trace.steps)} steps"
    if result.verdict is Verdict.UNKNOWN:
        if result.method == "bmc" and backend != "sat":
            return f"no counterexample up to {result.bound} steps (BMC cannot prove)"
        if result.method in ("bdd", "explicit"):
            return "out of time"
        return f"no counterexample up to depth {result.bound}, no proof"
    if result.method == "explicit":
        return f"proven by visiting all {result.bound} reachable states"
    if result.method == "bdd":
        return "proven (BDD)" + ("; a witness below" if result.witness else "")
    return f"proven by k-induction at depth {result.bound}"


def render_checks(outcomes: Sequence[Outcome], out: Console | None = None) -> None:
    out = out or console()
    table = Table(show_edge=False, pad_edge=False)
    for column in ("property", "kind", "verdict", "time", "backend", "detail"):
        table.add_column(column)
    for o in outcomes:
        millis = f"{o.seconds * 1000:.1f} ms" if o.verdict != "skipped" else "-"
        table.add_row(
            o.prop.name, o.prop.kind.value, o.verdict, millis, o.backend, escape(o.detail)
        )
    out.print(table)
    if not outcomes:
        out.print("Nothing to check: the model has no `verify` property.")
    short = [o for o in outcomes if o.budget is not None]
    if short:
        names = ", ".join(o.prop.name for o in short)
        budget = max(o.budget or 0.0 for o in short)
        out.print(
            f"{names}: no answer within the budget of {budget:g} s a property; give more"
            f" with --budget (e.g. --budget {budget * 10:g})."
        )
    for o in outcomes:
        if o.trace is None:
            continue
        out.print()
        out.print(_trace_title(o))
        out.print(step_table(o.trace, loop_start=o.loop_start))
        if o.loop_start is not None:
            out.print(
                f"↺ the last state is state {o.loop_start} again: from there the steps"
                " repeat for ever"
            )


def _trace_title(o: Outcome) -> str:
    text = escape(o.prop.text)
    if o.witness:
        return f"{o.prop.name} holds: {text}; a path that shows it"
    if o.prop is DEADLOCK:
        return "deadlock: in the last state nothing can happen"
    if o.prop.kind is PropertyKind.INVAR:
        return f"{o.prop.name} is violated: {text} fails in the last state"
    return f"{o.prop.name} is violated: {text}; a counterexample"
