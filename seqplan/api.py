"""Build a model in Python: the same `Model` the YAML loader builds, checked the same way.

Expressions are the strings of the model format; every mistake is reported when `build()`
is called, all at once, located at the line of the Python call that introduced it.

    model = ModelBuilder("conveyor")
    conveyor = model.resource("conveyor")
    conveyor.measured("s1", bool, True)
    conveyor.controlled("start", "!motor / motor := true")
    ...
    model.build()
"""

from __future__ import annotations

import sys
from collections.abc import Mapping, Sequence
from pathlib import Path

from seqplan.compile import compile_model
from seqplan.domains import BoolDomain, Domain, EnumDomain, RangeDomain, Value, range_problem
from seqplan.draft import (
    DraftIntention,
    DraftLostValue,
    DraftModel,
    DraftOperation,
    DraftOperationSpec,
    DraftProperty,
    DraftResource,
    DraftSpec,
    DraftTransition,
    DraftVariable,
    DraftVariant,
    Named,
    Src,
)
from seqplan.errors import Location, ModelError, ModelErrors
from seqplan.model import Defaults, Model, PropertyKind, TransitionKind, VarKind
from seqplan.parser import ExprSyntaxError, parse_declaration

DomainLike = Domain | str | Sequence[str] | range | type[bool]
"""`bool`, `"bool"`, `["a", "b"]`, `"{a, b}"`, `range(0, 25)`, `"0..24"` or a domain object."""


class _Default:
    """The effect timeout of the model's defaults."""


DEFAULT = _Default()
_THIS_FILE = str(Path(__file__))


def _call_site() -> Location:
    """The first caller outside this module: where the user's model code is."""
    frame = sys._getframe(1)
    while frame is not None and frame.f_code.co_filename == _THIS_FILE:
        frame = frame.f_back  # type: ignore[assignment]
    if frame is None:
        return Location("<python>")
    return Location(frame.f_code.co_filename, frame.f_lineno)


def _src(text: str, where: Location) -> Src:
    return Src(text, Location(where.file, where.line, None, text, 1))


class _Builder:
    def __init__(self, errors: list[ModelError]) -> None:
        self._errors = errors

    def _domain(self, domain: DomainLike, where: Location) -> Domain | None:
        if isinstance(domain, range) and domain.step == 1 and domain.stop > domain.start:
            domain = RangeDomain(domain.start, domain.stop - 1)
        if isinstance(domain, RangeDomain):
            problem = range_problem(domain.low, domain.high)
            if problem is not None:
                self._errors.append(ModelError(problem, where))
                return None
        if isinstance(domain, BoolDomain | EnumDomain | RangeDomain):
            return domain
        if domain is bool:
            return BoolDomain()
        if isinstance(domain, range):
            if domain.step != 1 or not domain:
                self._errors.append(ModelError("a range domain needs step 1 and a value", where))
                return None
            return RangeDomain(domain.start, domain.stop - 1)
        if isinstance(domain, str):
            try:
                declaration = parse_declaration(domain)
            except ExprSyntaxError as error:
                snippet = Location(where.file, where.line, None, domain, error.offset + 1)
                self._errors.append(ModelError(f"{error.message} in the domain", snippet))
                return None
            return declaration.domain
        if isinstance(domain, Sequence) and all(isinstance(n, str) for n in domain):
            return EnumDomain(tuple(str(n) for n in domain))
        self._errors.append(ModelError(f"not a domain: {domain!r}", where))
        return None

    def _variable(
        self, name: str, kind: VarKind, domain: DomainLike, initial: Value, doc: str, path: str
    ) -> DraftVariable | None:
        where = _call_site()
        resolved = self._domain(domain, where)
        if resolved is None:
            return None
        return DraftVariable(Named(name, where), kind, resolved, initial, where, path, doc)

    def _transition(
        self,
        name: str,
        kind: TransitionKind,
        body: str,
        path: str,
        doc: str,
        timeout: float | _Default | None = DEFAULT,
    ) -> DraftTransition:
        where = _call_site()
        draft = DraftTransition(Named(name, where), kind, _src(body, where), path, doc=doc)
        if not isinstance(timeout, _Default):
            draft.timeout, draft.timeout_given, draft.timeout_location = timeout, True, where
        return draft


class ResourceBuilder(_Builder):
    """Declares one resource's variables, transitions and specifications."""

    def __init__(self, draft: DraftResource, errors: list[ModelError]) -> None:
        super().__init__(errors)
        self._draft = draft

    @property
    def name(self) -> str:
        return self._draft.name.name

    def _add_variable(
        self, section: str, kind: VarKind, name: str, domain: DomainLike, initial: Value, doc: str
    ) -> ResourceBuilder:
        path = f"{self._draft.path}.{section}.{name}"
        variable = self._variable(name, kind, domain, initial, doc, path)
        if variable is not None:
            self._draft.variables.append(variable)
        return self

    def measured(
        self, name: str, domain: DomainLike, initial: Value, doc: str = ""
    ) -> ResourceBuilder:
        return self._add_variable("measured", VarKind.MEASURED, name, domain, initial, doc)

    def goal(self, name: str, domain: DomainLike, initial: Value, doc: str = "") -> ResourceBuilder:
        return self._add_variable("goal", VarKind.GOAL, name, domain, initial, doc)

    def estimated(
        self, name: str, domain: DomainLike, initial: Value, doc: str = ""
    ) -> ResourceBuilder:
        return self._add_variable("estimated", VarKind.ESTIMATED, name, domain, initial, doc)

    def _add_transition(
        self,
        kind: TransitionKind,
        section: str,
        name: str,
        body: str,
        doc: str,
        timeout: float | _Default | None = DEFAULT,
    ) -> ResourceBuilder:
        path = f"{self._draft.path}.{section}.{name}"
        self._draft.transitions.append(self._transition(name, kind, body, path, doc, timeout))
        return self

    def controlled(self, name: str, body: str, doc: str = "") -> ResourceBuilder:
        return self._add_transition(TransitionKind.CONTROLLED, "controlled", name, body, doc)

    def automatic(self, name: str, body: str, doc: str = "") -> ResourceBuilder:
        return self._add_transition(TransitionKind.AUTOMATIC, "automatic", name, body, doc)

    def effect(
        self, name: str, body: str, timeout: float | _Default | None = DEFAULT, doc: str = ""
    ) -> ResourceBuilder:
        """An effect; `timeout` in seconds, None for never timed, default the model's."""
        return self._add_transition(TransitionKind.EFFECT, "effects", name, body, doc, timeout)

    def maintenance(self, name: str, body: str, doc: str = "") -> ResourceBuilder:
        return self._add_transition(TransitionKind.MAINTENANCE, "maintenance", name, body, doc)

    def spec(self, name: str, predicate: str, doc: str = "") -> ResourceBuilder:
        where = _call_site()
        path = f"{self._draft.path}.specs.{name}"
        self._draft.specs.append(DraftSpec(Named(name, where), _src(predicate, where), path, doc))
        return self


class ModelBuilder(_Builder):
    """Declares a whole model; `build()` checks it and returns the immutable `Model`."""

    def __init__(self, name: str, defaults: Defaults | None = None) -> None:
        super().__init__([])
        self._draft = DraftModel(name=name, defaults=defaults or Defaults())
        self._resources: dict[str, ResourceBuilder] = {}

    def resource(
        self,
        name: str,
        doc: str = "",
        *,
        operator: bool | None = None,
        controller_lost: Mapping[str, Value] | None = None,
    ) -> ResourceBuilder:
        """The resource of that name, declared on first use.

        `operator=True` marks a person (`operator: true`); `controller_lost` maps goal
        variables to the values the device takes by itself without a controller. Either, when
        given on a later call, replaces what an earlier call set.
        """
        where = _call_site()
        if name not in self._resources:
            draft = DraftResource(Named(name, where), f"resources.{name}", doc=doc)
            self._draft.resources.append(draft)
            self._resources[name] = ResourceBuilder(draft, self._errors)
        draft = self._resources[name]._draft
        if operator is not None:
            if isinstance(operator, bool):
                draft.operator = operator
            else:
                self._errors.append(
                    ModelError(
                        f"operator is True or False, not {operator!r}",
                        where,
                        f"{draft.path}.operator",
                    )
                )
        if controller_lost is not None:
            draft.controller_lost = [
                DraftLostValue(
                    Named(variable, where), value, where, f"{draft.path}.controller_lost.{variable}"
                )
                for variable, value in controller_lost.items()
            ]
        return self._resources[name]

    def decision(
        self, name: str, domain: DomainLike, initial: Value, doc: str = ""
    ) -> ModelBuilder:
        variable = self._variable(name, VarKind.DECISION, domain, initial, doc, f"decisions.{name}")
        if variable is not None:
            self._draft.decisions.append(variable)
        return self

    def _model_transition(
        self,
        kind: TransitionKind,
        section: str,
        name: str,
        body: str,
        doc: str,
        timeout: float | _Default | None = DEFAULT,
    ) -> ModelBuilder:
        path = f"{section}.{name}"
        self._draft.transitions.append(self._transition(name, kind, body, path, doc, timeout))
        return self

    def controlled(self, name: str, body: str, doc: str = "") -> ModelBuilder:
        return self._model_transition(TransitionKind.CONTROLLED, "controlled", name, body, doc)

    def automatic(self, name: str, body: str, doc: str = "") -> ModelBuilder:
        return self._model_transition(TransitionKind.AUTOMATIC, "automatic", name, body, doc)

    def effect(
        self, name: str, body: str, timeout: float | _Default | None = DEFAULT, doc: str = ""
    ) -> ModelBuilder:
        return self._model_transition(TransitionKind.EFFECT, "effects", name, body, doc, timeout)

    def maintenance(self, name: str, body: str, doc: str = "") -> ModelBuilder:
        return self._model_transition(TransitionKind.MAINTENANCE, "maintenance", name, body, doc)

    def spec(self, name: str, predicate: str, doc: str = "") -> ModelBuilder:
        where = _call_site()
        self._draft.specs.append(
            DraftSpec(Named(name, where), _src(predicate, where), f"specs.{name}", doc)
        )
        return self

    def operation(
        self,
        name: str,
        *,
        pre: str | None = None,
        goal: str | None = None,
        actions: str | None = None,
        effects: str | None = None,
        variants: Mapping[str, Mapping[str, str]] | None = None,
        doc: str = "",
    ) -> ModelBuilder:
        """An operation; `variants` maps a variant's name to its `goal`, `actions`, `effects`."""
        where = _call_site()
        path = f"operations.{name}"
        pre_src = None if pre is None else _src(pre, where)
        if variants is None:
            drafted = [
                self._variant(
                    None, {"goal": goal, "actions": actions, "effects": effects}, path, where
                )
            ]
        else:
            if goal is not None or actions is not None or effects is not None:
                self._errors.append(
                    ModelError(
                        "with variants, goal/actions/effects belong to each variant", where, path
                    )
                )
            drafted = [
                self._variant(v, parts, f"{path}.variants.{v}", where)
                for v, parts in variants.items()
            ]
        self._draft.operations.append(
            DraftOperation(Named(name, where), path, pre_src, drafted, doc)
        )
        return self

    def _variant(
        self, name: str | None, parts: Mapping[str, str | None], path: str, where: Location
    ) -> DraftVariant:
        for key in parts:
            if key not in ("goal", "actions", "effects"):
                self._errors.append(ModelError(f"unknown key '{key}' in a variant", where, path))

        def src(key: str) -> Src | None:
            text = parts.get(key)
            return None if text is None else _src(text, where)

        named = None if name is None else Named(name, where)
        return DraftVariant(named, src("goal"), path, src("actions"), src("effects"))

    def intention(
        self,
        name: str,
        goal: str,
        *,
        pre: str | None = None,
        start: bool = False,
        reset: Sequence[str] = (),
        doc: str = "",
    ) -> ModelBuilder:
        where = _call_site()
        self._draft.intentions.append(
            DraftIntention(
                Named(name, where),
                f"intentions.{name}",
                _src(goal, where),
                None if pre is None else _src(pre, where),
                start,
                [Named(r, where) for r in reset],
                doc,
            )
        )
        return self

    def operation_invariant(self, name: str, predicate: str) -> ModelBuilder:
        where = _call_site()
        self._draft.operation_specs.append(
            DraftOperationSpec(
                Named(name, where), f"operation_specs.{name}", predicate=_src(predicate, where)
            )
        )
        return self

    def precedence(self, name: str, *operations: str) -> ModelBuilder:
        """`before: [a, b, ...]`: each operation completes before the next may start."""
        where = _call_site()
        self._draft.operation_specs.append(
            DraftOperationSpec(
                Named(name, where),
                f"operation_specs.{name}",
                before=[Named(op, where) for op in operations],
                before_location=where,
            )
        )
        return self

    def verify(
        self,
        name: str,
        *,
        ctl: str | None = None,
        ltl: str | None = None,
        invar: str | None = None,
        from_any: bool = False,
        doc: str = "",
    ) -> ModelBuilder:
        """A verification property: exactly one of `ctl`, `ltl`, `invar`."""
        where = _call_site()
        given = [(k, t) for k, t in (("ctl", ctl), ("ltl", ltl), ("invar", invar)) if t is not None]
        if len(given) != 1:
            self._errors.append(
                ModelError("a property has exactly one of ctl, ltl, invar", where, f"verify.{name}")
            )
            return self
        kind, text = given[0]
        self._draft.properties.append(
            DraftProperty(
                Named(name, where),
                f"verify.{name}",
                PropertyKind(kind),
                _src(text, where),
                from_any,
                doc,
            )
        )
        return self

    def fairness(self, predicate: str) -> ModelBuilder:
        where = _call_site()
        self._draft.fairness.append(
            (_src(predicate, where), f"fairness[{len(self._draft.fairness)}]")
        )
        return self

    def build(self) -> Model:
        """The checked model; raises `ModelErrors` with every mistake found."""
        try:
            model = compile_model(self._draft)
        except ModelErrors as errors:
            raise ModelErrors([*self._errors, *errors]) from None
        if self._errors:
            raise ModelErrors(self._errors)
        return model
