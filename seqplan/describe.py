"""A model as plain data (dicts, lists, strings, numbers): what `seqplan show --json` prints.

Expressions appear as text in the model format with full names, domains both as text and as
structure, so scripts need no parser of their own.
"""

from __future__ import annotations

from typing import Any

from seqplan.domains import BoolDomain, Domain, EnumDomain, format_value
from seqplan.expr import format_actions, format_expr
from seqplan.model import (
    Intention,
    Model,
    Operation,
    OperationInvariant,
    OperationSpec,
    Property,
    Spec,
    Transition,
    Variable,
)


def describe_domain(domain: Domain) -> dict[str, Any]:
    if isinstance(domain, BoolDomain):
        return {"type": "bool", "text": "bool", "size": 2}
    if isinstance(domain, EnumDomain):
        return {
            "type": "enum",
            "text": str(domain),
            "values": list(domain.names),
            "size": domain.size(),
        }
    return {
        "type": "range",
        "text": str(domain),
        "low": domain.low,
        "high": domain.high,
        "size": domain.size(),
    }


def describe_variable(variable: Variable) -> dict[str, Any]:
    return {
        "name": variable.name,
        "kind": variable.kind.value,
        "resource": variable.resource,
        "domain": describe_domain(variable.domain),
        "initial": variable.initial,
        "initial_text": format_value(variable.initial),
        "doc": variable.doc,
    }


def describe_transition(transition: Transition) -> dict[str, Any]:
    return {
        "name": transition.name,
        "kind": transition.kind.value,
        "resource": transition.resource,
        "guard": format_expr(transition.guard),
        "actions": format_actions(transition.actions),
        "timeout": transition.timeout,
        "doc": transition.doc,
    }


def describe_spec(spec: Spec) -> dict[str, Any]:
    return {
        "name": spec.name,
        "resource": spec.resource,
        "invariant": format_expr(spec.predicate),
        "doc": spec.doc,
    }


def describe_operation(operation: Operation) -> dict[str, Any]:
    return {
        "name": operation.name,
        "pre": format_expr(operation.pre),
        "variants": [
            {
                "name": v.name,
                "goal": format_expr(v.goal),
                "actions": format_actions(v.actions),
                "effects": format_actions(v.effects),
            }
            for v in operation.variants
        ],
        "doc": operation.doc,
    }


def describe_intention(intention: Intention) -> dict[str, Any]:
    return {
        "name": intention.name,
        "goal": format_expr(intention.goal),
        "pre": None if intention.pre is None else format_expr(intention.pre),
        "start": intention.start,
        "reset": list(intention.reset),
        "doc": intention.doc,
    }


def describe_operation_spec(spec: OperationSpec) -> dict[str, Any]:
    if isinstance(spec, OperationInvariant):
        return {"name": spec.name, "type": "invariant", "invariant": format_expr(spec.predicate)}
    return {"name": spec.name, "type": "before", "before": list(spec.order)}


def describe_property(prop: Property) -> dict[str, Any]:
    return {
        "name": prop.name,
        "kind": prop.kind.value,
        "formula": prop.text,
        "from": "any" if prop.from_any else "initial",
        "doc": prop.doc,
    }


def describe_model(model: Model) -> dict[str, Any]:
    """Everything `seqplan show` reports, as JSON-ready data."""
    return {
        "model": model.name,
        "file": model.source,
        "state_space": model.state_space_size(),
        "resources": [
            {
                "name": r.name,
                "variables": [describe_variable(v) for v in r.variables],
                "transitions": [describe_transition(t) for t in r.transitions],
                "specs": [describe_spec(s) for s in r.specs],
                "operator": r.operator,
                "controller_lost": dict(r.controller_lost),
                "doc": r.doc,
            }
            for r in model.resources
        ],
        "decisions": [describe_variable(v) for v in model.decisions],
        "transitions": [describe_transition(t) for t in model.transitions],
        "specs": [describe_spec(s) for s in model.specs],
        "operations": [describe_operation(op) for op in model.operations],
        "intentions": [describe_intention(i) for i in model.intentions],
        "operation_specs": [describe_operation_spec(s) for s in model.operation_specs],
        "verify": [describe_property(p) for p in model.properties],
        "fairness": [format_expr(f) for f in model.fairness],
        "defaults": {
            "effect_timeout": model.defaults.effect_timeout,
            "max_steps": model.defaults.max_steps,
            "tick_period": model.defaults.tick_period,
            "recheck_period": model.defaults.recheck_period,
            "availability_timeout": model.defaults.availability_timeout,
            "livelock_bound": model.defaults.livelock_bound,
            "plan_budget": model.defaults.plan_budget,
        },
    }
