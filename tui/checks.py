"""`seqplan check`: each property's verdict in a table, counterexamples as step tables."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

from rich.console import Console
from rich.table import Table

from seqplan.backends.explicit import ExplicitChecker
from seqplan.backends.protocol import CheckResult, Verdict
from seqplan.backends.sat.invariants import SatChecker
from seqplan.errors import ModelError, ModelErrors
from seqplan.model import Model, Property, PropertyKind
from seqplan.tui.show import console
from seqplan.tui.tables import plan_json, step_table

NEEDS_NUSMV = "CTL and LTL need the NuSMV backend, which is not available yet"
UNSUPPORTED = f"not checked: {NEEDS_NUSMV}"


@dataclass(frozen=True)
class Outcome:
    prop: Property
    verdict: str
    """holds, violated, unknown, or skipped."""
    seconds: float
    backend: str
    detail: str
    trace: Any = None

    def as_json(self) -> dict[str, Any]:
        return {
            "property": self.prop.name,
            "kind": self.prop.kind.value,
            "verdict": self.verdict,
            "seconds": round(self.seconds, 6),
            "backend": self.backend,
            "detail": self.detail,
            "trace": None if self.trace is None else plan_json(self.trace),
        }


def select_properties(model: Model, names: Sequence[str]) -> list[Property]:
    if not names:
        return list(model.properties)
    known = {p.name: p for p in model.properties}
    errors = []
    chosen = []
    for name in names:
        prop = known.get(name)
        if prop is None:
            listed = ", ".join(known) or "none"
            errors.append(f"unknown property '{name}' (the model's properties: {listed})")
        elif prop.kind is not PropertyKind.INVAR:
            errors.append(f"property '{name}' is {prop.kind.value.upper()}: {NEEDS_NUSMV}")
        else:
            chosen.append(prop)
    if errors:
        raise ModelErrors([ModelError(m, None, "--property") for m in errors])
    return chosen


def check_properties(
    model: Model, properties: Sequence[Property], depth: int, budget: float
) -> list[Outcome]:
    checker: SatChecker | None = None
    outcomes = []
    for prop in properties:
        if prop.kind is not PropertyKind.INVAR or prop.predicate is None:
            outcomes.append(Outcome(prop, "skipped", 0.0, "-", UNSUPPORTED))
            continue
        checker = checker or SatChecker(model)
        result = checker.check_invariant(
            prop.predicate, from_any=prop.from_any, max_depth=depth, budget=budget
        )
        backend = "sat"
        if result.verdict is Verdict.UNKNOWN:
            # not inductive: where the reachable states are few, visiting them all decides
            explicit = ExplicitChecker(model).check_invariant(
                prop.predicate, from_any=prop.from_any, budget=max(0.0, budget - result.seconds)
            )
            spent = explicit.seconds + result.seconds
            if explicit.verdict is not Verdict.UNKNOWN:
                result, backend = replace(explicit, seconds=spent), "explicit"
            else:
                result = replace(result, seconds=spent)
        outcomes.append(
            Outcome(
                prop, result.verdict.value, result.seconds, backend, _detail(result), result.trace
            )
        )
    return outcomes


def _detail(result: CheckResult) -> str:
    if result.verdict is Verdict.VIOLATED:
        return f"counterexample of {result.bound} steps"
    if result.verdict is Verdict.UNKNOWN:
        return f"no counterexample up to depth {result.bound}, no proof"
    if result.method == "explicit":
        return f"proven by visiting all {result.bound} reachable states"
    return f"proven by k-induction at depth {result.bound}"


def render_checks(outcomes: Sequence[Outcome], out: Console | None = None) -> None:
    out = out or console()
    table = Table(show_edge=False, pad_edge=False)
    for column in ("property", "kind", "verdict", "time", "backend", "detail"):
        table.add_column(column)
    for o in outcomes:
        millis = f"{o.seconds * 1000:.1f} ms" if o.verdict != "skipped" else "-"
        table.add_row(o.prop.name, o.prop.kind.value, o.verdict, millis, o.backend, o.detail)
    out.print(table)
    if not any(o.verdict != "skipped" for o in outcomes):
        out.print("Nothing was checked: the model has no invariant (`invar`) property.")
    for o in outcomes:
        if o.trace is not None:
            out.print()
            out.print(f"{o.prop.name} is violated: {o.prop.text} fails in the last state")
            out.print(step_table(o.trace))
