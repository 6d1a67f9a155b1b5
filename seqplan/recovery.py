"""The model a recovery is planned on (SEMANTICS §10): maintenance transitions, what an
operator can do by hand, become steps a plan may take, so that the plan says which of them
would bring back what is in error. The runner never takes those steps: they are suggestions
that wait for an operator's confirmation."""

from __future__ import annotations

from dataclasses import replace

from seqplan.model import Model, Transition, TransitionKind


def maintenance_names(model: Model) -> frozenset[str]:
    return frozenset(t.name for t in model.all_transitions if t.kind is TransitionKind.MAINTENANCE)


def recovery_model(model: Model) -> Model:
    """`model` with its maintenance transitions planned like controlled ones (the planners
    plan only controllable steps; SEMANTICS §3 counts maintenance among them in recovery)."""

    def controllable(t: Transition) -> Transition:
        if t.kind is not TransitionKind.MAINTENANCE:
            return t
        return replace(t, kind=TransitionKind.CONTROLLED)

    return replace(
        model,
        resources=tuple(
            replace(r, transitions=tuple(controllable(t) for t in r.transitions))
            for r in model.resources
        ),
        transitions=tuple(controllable(t) for t in model.transitions),
    )


def relaxed_model(model: Model, violated: frozenset[str]) -> Model:
    """The recovery model without the specifications `violated` (SEMANTICS §10: the way
    back from a state that violates them relaxes only those, on the way); guard
    extraction's forbidden states are kept."""
    kept = recovery_model(model)
    return replace(
        kept,
        resources=tuple(
            replace(r, specs=tuple(s for s in r.specs if s.name not in violated))
            for r in kept.resources
        ),
        specs=tuple(s for s in kept.specs if s.name not in violated),
    )
