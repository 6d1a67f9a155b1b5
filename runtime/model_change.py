"""Changing the model of a running engine (SEMANTICS §11): what a new model keeps of the
running state, and why a change is refused.

A change is checked whole before anything changes. The new model comes guarded (guard
extraction is a backend's: the caller runs it, and its diagnostics are the caller's to
report); the running state is carried over (every variable the new model still has, of the same
kind and with its value in its domain; new variables start at their initial value), and the
change is refused, with located errors, where that state would violate a new specification
or be forbidden by the new guards (the world alone could go on to violate one), or where it
would drop what is running (an intention with an unfinished instance, an executing
operation, a variable whose value the new domain lacks, a variable of another kind).
"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from dataclasses import dataclass

from seqplan.domains import Value, format_value
from seqplan.errors import Location, ModelError, ModelErrors
from seqplan.model import Model
from seqplan.system import compile_expr


@dataclass(frozen=True)
class Change:
    model: Model
    """The new model (guarded)."""
    state: dict[str, Value]
    """The running state as the new model has it."""
    added: tuple[str, ...]
    removed: tuple[str, ...]
    """What the change adds and removes, in words: `resource belt`, `specification s`."""


def _names(model: Model) -> dict[str, set[str]]:
    return {
        "resource": {r.name for r in model.resources},
        "variable": set(model.variables),
        "transition": {t.name for t in model.all_transitions},
        "specification": {s.name for s in model.all_specs},
        "operation": {o.name for o in model.operations},
        "intention": {i.name for i in model.intentions},
    }


def prepare_change(
    old: Model,
    new: Model,
    state: Mapping[str, Value],
    *,
    unfinished: Collection[str] = (),
    executing: Collection[str] = (),
) -> Change:
    """The change from `old` (running, in `state`) to `new` (guarded); raises `ModelErrors`
    when it is refused. `unfinished`: the intentions with an unfinished
    instance; `executing`: the operations executing or in error."""
    where = Location(new.source or f"model {new.name}")
    errors: list[ModelError] = []
    carried: dict[str, Value] = {}
    for name, variable in new.variables.items():
        before = old.variables.get(name)
        if before is None:
            carried[name] = variable.initial
        elif before.kind is not variable.kind:
            errors.append(
                ModelError(
                    f"{name} is {before.kind.value} now and would be {variable.kind.value}: "
                    "remove it and add it under a new name",
                    variable.location or where,
                )
            )
        elif not variable.domain.contains(state[name]):
            errors.append(
                ModelError(
                    f"{name} is {format_value(state[name])} now, which its new domain "
                    f"({variable.domain}) does not have",
                    variable.location or where,
                )
            )
        else:
            carried[name] = state[name]
    new_ops = {o.name for o in new.operations}
    for op in sorted(set(executing) - new_ops):
        errors.append(ModelError(f"the operation {op} is executing: it cannot be removed", where))
    new_intentions = {i.name for i in new.intentions}
    for name in sorted(set(unfinished) - new_intentions):
        errors.append(
            ModelError(
                f"the intention {name} has an unfinished instance: cancel it before removing it",
                where,
            )
        )
    if errors:
        raise ModelErrors(errors)
    for spec in new.all_specs:
        if not compile_expr(spec.predicate)(carried):
            errors.append(
                ModelError(
                    f"the running state violates the specification {spec.name}",
                    spec.location or where,
                )
            )
    if errors:
        raise ModelErrors(errors)
    if new.forbidden is not None and compile_expr(new.forbidden)(carried):
        raise ModelErrors.single(
            "in the running state the world alone could go on to violate a specification of "
            "the new model (guard extraction forbids it): bring the cell to a safer state first",
            where,
        )
    had, has = _names(old), _names(new)
    added = tuple(f"{kind} {n}" for kind in has for n in sorted(has[kind] - had[kind]))
    removed = tuple(f"{kind} {n}" for kind in has for n in sorted(had[kind] - has[kind]))
    return Change(new, carried, added, removed)
