"""Write a `Model` as a model file that loads back to an equal model.

Expressions are printed with full variable names, so they mean the same wherever they stand;
effects always carry their timeout, since the model holds the timeout each effect ends up with.
"""

from __future__ import annotations

import io
from typing import Any

from ruamel.yaml import YAML
from ruamel.yaml.comments import CommentedMap, CommentedSeq
from ruamel.yaml.scalarstring import DoubleQuotedScalarString

from seqplan.domains import Value, format_value
from seqplan.durations import format_duration
from seqplan.expr import Expr, format_actions, format_expr, format_transition
from seqplan.model import (
    SECTION_OF_KIND,
    Defaults,
    Intention,
    Model,
    Operation,
    OperationInvariant,
    Property,
    Resource,
    Transition,
    TransitionKind,
    Variable,
    Variant,
    VarKind,
)


def dump_model(model: Model) -> str:
    """The model as YAML text in the format of MODEL-FORMAT.md."""
    yaml = YAML(typ="rt")
    yaml.width = 4096
    stream = io.StringIO()
    yaml.dump(model_document(model), stream)
    return stream.getvalue()


def _q(text: str) -> DoubleQuotedScalarString:
    quoted: DoubleQuotedScalarString = DoubleQuotedScalarString(text)
    return quoted


def _flow(items: list[Any]) -> CommentedSeq:
    seq = CommentedSeq(items)
    seq.fa.set_flow_style()
    return seq


def model_document(model: Model) -> CommentedMap:
    doc = CommentedMap()
    doc["model"] = model.name
    defaults = _defaults(model.defaults)
    if defaults:
        doc["defaults"] = defaults
    if model.resources:
        doc["resources"] = CommentedMap((r.name, _resource(r)) for r in model.resources)
    if model.decisions:
        doc["decisions"] = CommentedMap((v.name, _variable(v)) for v in model.decisions)
    for kind, section in SECTION_OF_KIND.items():
        chosen = [t for t in model.transitions if t.kind is kind]
        if chosen:
            doc[section] = CommentedMap((t.local_name, _transition(t)) for t in chosen)
    if model.specs:
        doc["specs"] = CommentedMap((s.name, _spec(s.predicate, s.doc)) for s in model.specs)
    if model.operations:
        doc["operations"] = CommentedMap((op.name, _operation(op)) for op in model.operations)
    if model.intentions:
        doc["intentions"] = CommentedMap((i.name, _intention(i)) for i in model.intentions)
    if model.operation_specs:
        doc["operation_specs"] = CommentedMap(
            (
                s.name,
                _q(format_expr(s.predicate))
                if isinstance(s, OperationInvariant)
                else CommentedMap(before=_flow(list(s.order))),
            )
            for s in model.operation_specs
        )
    if model.properties:
        doc["verify"] = CommentedMap((p.name, _property(p)) for p in model.properties)
    if model.fairness:
        doc["fairness"] = [_q(format_expr(f)) for f in model.fairness]
    return doc


def _defaults(defaults: Defaults) -> CommentedMap:
    base = Defaults()
    out = CommentedMap()
    for key in (
        "effect_timeout",
        "tick_period",
        "recheck_period",
        "availability_timeout",
        "plan_budget",
    ):
        value = getattr(defaults, key)
        if value != getattr(base, key):
            out[key] = format_duration(value)
    for key in ("max_steps", "livelock_bound"):
        value = getattr(defaults, key)
        if value != getattr(base, key):
            out[key] = value
    return out


def _resource(resource: Resource) -> CommentedMap:
    out = CommentedMap()
    if resource.operator:
        out["operator"] = True
    for var_kind in (VarKind.MEASURED, VarKind.GOAL, VarKind.ESTIMATED):
        declared = [v for v in resource.variables if v.kind is var_kind]
        if declared:
            out[var_kind.value] = CommentedMap((v.local_name, _variable(v)) for v in declared)
    if resource.controller_lost:
        lost = CommentedMap(
            (name.rsplit(".", 1)[-1], _initial(value)) for name, value in resource.controller_lost
        )
        lost.fa.set_flow_style()
        out["controller_lost"] = lost
    for kind, section in SECTION_OF_KIND.items():
        chosen = [t for t in resource.transitions if t.kind is kind]
        if chosen:
            out[section] = CommentedMap((t.local_name, _transition(t)) for t in chosen)
    if resource.specs:
        out["specs"] = CommentedMap(
            (s.name.rsplit(".", 1)[-1], _spec(s.predicate, s.doc)) for s in resource.specs
        )
    if resource.doc:
        out["doc"] = resource.doc
    return out


def _spec(predicate: Expr, doc: str) -> Any:
    if not doc:
        return _q(format_expr(predicate))
    return CommentedMap(invariant=_q(format_expr(predicate)), doc=doc)


def _variable(variable: Variable) -> Any:
    declaration = f"{variable.domain} = {format_value(variable.initial)}"
    if not variable.doc:
        return _q(declaration)
    long = CommentedMap()
    long["domain"] = _q(str(variable.domain))
    long["initial"] = _initial(variable.initial)
    long["doc"] = variable.doc
    return long


def _initial(value: Value) -> Any:
    return value if isinstance(value, bool | int) else str(value)


def _transition(transition: Transition) -> Any:
    body = _q(format_transition(transition.guard, transition.actions))
    if transition.kind is not TransitionKind.EFFECT and not transition.doc:
        return body
    out = CommentedMap(do=body)
    if transition.kind is TransitionKind.EFFECT:
        out["timeout"] = format_duration(transition.timeout)
    if transition.doc:
        out["doc"] = transition.doc
    return out


def _operation(operation: Operation) -> CommentedMap:
    out = CommentedMap(pre=_q(format_expr(operation.pre)))
    parts = [(v, _variant(v)) for v in operation.variants]
    if operation.has_variants:
        out["variants"] = CommentedMap((v.name, body) for v, body in parts)
    else:
        out.update(parts[0][1])
    if operation.doc:
        out["doc"] = operation.doc
    return out


def _variant(variant: Variant) -> CommentedMap:
    out = CommentedMap(goal=_q(format_expr(variant.goal)))
    if variant.actions:
        out["actions"] = _q(format_actions(variant.actions))
    if variant.effects:
        out["effects"] = _q(format_actions(variant.effects))
    return out


def _intention(intention: Intention) -> CommentedMap:
    out = CommentedMap(goal=_q(format_expr(intention.goal)))
    if intention.pre is not None:
        out["pre"] = _q(format_expr(intention.pre))
    if intention.start:
        out["start"] = True
    if intention.reset:
        out["reset"] = _flow(list(intention.reset))
    if intention.doc:
        out["doc"] = intention.doc
    return out


def _property(prop: Property) -> CommentedMap:
    out = CommentedMap()
    out[prop.kind.value] = _q(prop.text)
    if prop.from_any:
        out["from"] = "any"
    if prop.doc:
        out["doc"] = prop.doc
    return out
