"""Give drafts their meaning: one checked, immutable `Model`, or every error at once.

Both loaders end here, so the rules of SEMANTICS §1–§7 are written once: unique names, values
inside their domains, resolved and type-checked expressions, who may write what (§3), and an
initial state that satisfies the resource specifications (§5).
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Callable, Iterable, Sequence
from typing import TypeVar

from seqplan.domains import BoolDomain, Domain, EnumDomain, RangeDomain, Value, format_value
from seqplan.draft import (
    DraftIntention,
    DraftLostValue,
    DraftModel,
    DraftOperation,
    DraftOperationSpec,
    DraftProperty,
    DraftSpec,
    DraftTransition,
    DraftVariable,
    Named,
    Src,
)
from seqplan.errors import ErrorSink, Location
from seqplan.expr import TRUE, Action, Expr, variables_of
from seqplan.model import (
    Intention,
    Model,
    Operation,
    OperationInvariant,
    OperationSpec,
    Precedence,
    Property,
    PropertyKind,
    Resource,
    Spec,
    Transition,
    TransitionKind,
    Variable,
    Variant,
    VarKind,
)
from seqplan.parser import (
    ExprSyntaxError,
    parse_actions,
    parse_predicate,
    parse_temporal,
    parse_transition,
)
from seqplan.resolve import Resolver, Scope
from seqplan.semantics import evaluate
from seqplan.temporal import Formula, logic_errors, map_predicates

NAME_PATTERN = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
RESERVED_NAMES = frozenset({"true", "false", "null", "bool", "op", "intention"})

_RESOURCE_KINDS = frozenset({VarKind.MEASURED, VarKind.GOAL, VarKind.ESTIMATED})
_DECISION_ONLY = frozenset({VarKind.DECISION})

WRITABLE: dict[TransitionKind, frozenset[VarKind]] = {
    TransitionKind.CONTROLLED: frozenset({VarKind.GOAL, VarKind.ESTIMATED, VarKind.DECISION}),
    TransitionKind.AUTOMATIC: frozenset({VarKind.GOAL, VarKind.ESTIMATED, VarKind.DECISION}),
    TransitionKind.EFFECT: frozenset({VarKind.MEASURED, VarKind.ESTIMATED, VarKind.DECISION}),
    TransitionKind.MAINTENANCE: frozenset(VarKind),
}
_ARTICLE = {
    TransitionKind.CONTROLLED: "a controlled transition",
    TransitionKind.AUTOMATIC: "an automatic transition",
    TransitionKind.EFFECT: "an effect",
    TransitionKind.MAINTENANCE: "a maintenance transition",
}

T = TypeVar("T")


def compile_model(draft: DraftModel) -> Model:
    """Check a drafted model and build it; raises `ModelErrors` listing every mistake."""
    return _Compiler(draft).run()


class _Compiler:
    def __init__(self, draft: DraftModel) -> None:
        self.draft = draft
        self.sink = ErrorSink()
        self.names: dict[str, dict[str, Location]] = {}
        self.broken = set(draft.broken_variables)

    def run(self) -> Model:
        draft = self.draft
        resources_vars = [
            (r, [self.variable(v, r.name.name) for v in r.variables]) for r in draft.resources
        ]
        for r in draft.resources:
            if self.valid_name(r.name, r.path, "resource"):
                self.unique("resource", r.name.name, r.name.location, r.path)
        decisions = _present(self.variable(v, None) for v in draft.decisions)
        variables = {v.name: v for _, vs in resources_vars for v in vs if v is not None}
        variables.update({v.name: v for v in decisions})
        operations = frozenset(op.name.name for op in draft.operations)
        self.resolver = Resolver(self.sink, variables, operations, self.broken)
        self.variables = variables

        resources = tuple(
            Resource(
                name=r.name.name,
                variables=_by_kind(_present(vs), list(VarKind)),
                transitions=_by_kind(
                    _present(self.transition(t, r.name.name) for t in r.transitions),
                    list(TransitionKind),
                ),
                specs=_present(self.spec(s, r.name.name) for s in r.specs),
                doc=r.doc,
                operator=r.operator,
                controller_lost=self.controller_lost(r.name.name, _present(vs), r.controller_lost),
            )
            for r, vs in resources_vars
        )
        model = Model(
            name=draft.name,
            resources=resources,
            decisions=decisions,
            transitions=_by_kind(
                _present(self.transition(t, None) for t in draft.transitions),
                list(TransitionKind),
            ),
            specs=_present(self.spec(s, None) for s in draft.specs),
            operations=_present(self.operation(op) for op in draft.operations),
            intentions=_present(self.intention(i) for i in draft.intentions),
            operation_specs=_present(self.operation_spec(s) for s in draft.operation_specs),
            properties=_present(self.property(p) for p in draft.properties),
            fairness=_present(
                self.predicate(src, path, Scope(), "the fairness assumption")
                for src, path in draft.fairness
            ),
            defaults=draft.defaults,
            source=draft.source,
        )
        self.sink.raise_if_any()
        self.initial_state_allowed(model)
        self.sink.raise_if_any()
        return model

    # names -------------------------------------------------------------------------------

    def valid_name(self, named: Named, path: str, what: str) -> bool:
        if not NAME_PATTERN.match(named.name):
            self.sink.add(
                f"'{named.name}' is not a valid {what} name: use letters, digits and _,"
                " starting with a letter or _",
                named.location,
                path,
            )
            return False
        if named.name in RESERVED_NAMES:
            self.sink.add(
                f"'{named.name}' is reserved and cannot name a {what}", named.location, path
            )
            return False
        return True

    def unique(self, what: str, full_name: str, location: Location, path: str) -> bool:
        seen = self.names.setdefault(what, {})
        first = seen.get(full_name)
        if first is not None:
            where = f" (first declared at line {first.line})" if first.line else ""
            self.sink.add(f"duplicate {what} '{full_name}'{where}", location, path)
            return False
        seen[full_name] = location
        return True

    # variables ---------------------------------------------------------------------------

    def variable(self, draft: DraftVariable, resource: str | None) -> Variable | None:
        built = self.checked_variable(draft, resource)
        if built is None:
            self.broken.add(f"{resource}.{draft.name.name}" if resource else draft.name.name)
        return built

    def checked_variable(self, draft: DraftVariable, resource: str | None) -> Variable | None:
        if not self.valid_name(draft.name, draft.path, "variable"):
            return None
        full = f"{resource}.{draft.name.name}" if resource else draft.name.name
        if not self.unique("variable", full, draft.name.location, draft.path):
            return None
        domain = draft.domain
        if isinstance(domain, EnumDomain):
            repeated = sorted({n for n in domain.names if domain.names.count(n) > 1})
            if repeated:
                self.sink.add(
                    f"the domain {domain} lists {', '.join(repeated)} more than once",
                    draft.initial_location,
                    draft.path,
                )
                return None
        if isinstance(domain, RangeDomain) and domain.low > domain.high:
            self.sink.add(
                f"the range {domain} is empty: write LOW..HIGH with LOW <= HIGH",
                draft.initial_location,
                draft.path,
            )
            return None
        if not domain.contains(draft.initial):
            self.sink.add(
                f"value '{format_value(draft.initial)}' is not in the domain {domain}",
                draft.initial_location,
                draft.path,
            )
            return None
        return Variable(
            name=full,
            domain=domain,
            kind=draft.kind,
            initial=draft.initial,
            resource=resource,
            doc=draft.doc,
            location=draft.name.location,
        )

    def controller_lost(
        self, resource: str, own: Sequence[Variable], drafts: list[DraftLostValue]
    ) -> tuple[tuple[str, Value], ...]:
        """`controller_lost:` checked: the resource's own goal variables (`own`: all its
        variables), values in domain."""
        goals = [v.local_name for v in own if v.kind is VarKind.GOAL]
        listed = f" ({', '.join(goals)})" if goals else ", and it has none"
        found: dict[str, Value] = {}
        for draft in drafts:
            written = draft.name.name
            full = written if "." in written else f"{resource}.{written}"
            if full in self.broken:
                continue
            variable = self.variables.get(full)
            owner = written.split(".", 1)[0] if "." in written else resource
            if variable is None or variable.resource is None:
                close = difflib.get_close_matches(written, goals, n=1)
                hint = f"; did you mean '{close[0]}'?" if close else ""
                self.sink.add(
                    f"unknown variable '{written}': controller_lost lists goal variables of"
                    f" {resource}{listed}{hint}",
                    draft.name.location,
                    draft.path,
                )
            elif owner != resource:
                self.sink.add(
                    f"{full} belongs to the resource {owner}: controller_lost lists the goal"
                    f" variables of {resource}{listed}; write {owner}'s under {owner}",
                    draft.name.location,
                    draft.path,
                )
            elif variable.kind is not VarKind.GOAL:
                self.sink.add(
                    f"{full} is {_article(variable.kind.value)} variable: controller_lost"
                    f" lists goal variables of {resource}{listed}, the commands the device"
                    " falls back to",
                    draft.name.location,
                    draft.path,
                )
            elif full in found:
                self.sink.add(
                    f"{full} is written twice in controller_lost", draft.name.location, draft.path
                )
            else:
                value = _coerce(draft.value, variable.domain)
                if variable.domain.contains(value):
                    found[full] = value
                else:
                    self.sink.add(
                        f"value '{format_value(value)}' is not in the domain"
                        f" {variable.domain} of {full}",
                        draft.value_location,
                        draft.path,
                    )
        order = [v.name for v in own]
        return tuple(sorted(found.items(), key=lambda item: order.index(item[0])))

    # expressions -------------------------------------------------------------------------

    def syntax(self, src: Src, path: str, parse: Callable[[str], T]) -> T | None:
        try:
            return parse(src.text)
        except ExprSyntaxError as error:
            span = (error.offset, error.offset + error.width)
            self.sink.add(error.message, src.locate(span), path)
            return None

    def predicate(self, src: Src, path: str, scope: Scope, what: str) -> Expr | None:
        parsed = self.syntax(src, path, parse_predicate)
        if parsed is None:
            return None
        return self.resolver.predicate(parsed, src, path, scope, what)

    def actions(
        self,
        src: Src,
        path: str,
        scope: Scope,
        what: str,
        writable: frozenset[VarKind],
        writer: str,
        parsed: tuple[Action, ...] | None = None,
    ) -> tuple[Action, ...] | None:
        if parsed is None:
            parsed = self.syntax(src, path, parse_actions)
            if parsed is None:
                return None
        resolved = self.resolver.actions(parsed, src, path, scope, what)
        if resolved is None:
            return None
        ok = True
        for action in resolved:
            kind = self.variables[action.target].kind
            if kind not in writable:
                self.sink.add(
                    f"{writer} may not write the {kind.value} variable {action.target}"
                    + _write_hint(kind),
                    src.locate(action.target_span),
                    path,
                )
                ok = False
        return resolved if ok else None

    # transitions and specifications ------------------------------------------------------

    def transition(self, draft: DraftTransition, resource: str | None) -> Transition | None:
        if not self.valid_name(draft.name, draft.path, "transition"):
            return None
        full = f"{resource}.{draft.name.name}" if resource else draft.name.name
        if not self.unique("transition", full, draft.name.location, draft.path):
            return None
        kind = draft.kind
        if draft.timeout_given and kind is not TransitionKind.EFFECT:
            self.sink.add(
                f"only effects have a timeout, {full} is {_ARTICLE[kind]}",
                draft.timeout_location or draft.name.location,
                draft.path,
            )
        parsed = self.syntax(draft.body, draft.path, parse_transition)
        if parsed is None:
            return None
        scope = Scope(resource=resource)
        guard = self.resolver.predicate(parsed.guard, draft.body, draft.path, scope, "the guard")
        actions = self.actions(
            draft.body,
            draft.path,
            scope,
            "the actions",
            WRITABLE[kind],
            _ARTICLE[kind],
            parsed.actions,
        )
        if guard is None or actions is None:
            return None
        if kind is TransitionKind.EFFECT and not any(
            self.variables[a.target].kind is VarKind.MEASURED for a in actions
        ):
            self.sink.add(
                "an effect must write at least one measured variable (what the world does is"
                " seen through measurements; controller memory alone is an automatic"
                " transition's job)",
                draft.name.location,
                draft.path,
            )
            return None
        timeout = None
        if kind is TransitionKind.EFFECT:
            timeout = draft.timeout if draft.timeout_given else self.draft.defaults.effect_timeout
        return Transition(
            name=full,
            kind=kind,
            guard=guard,
            actions=actions,
            timeout=timeout,
            resource=resource,
            doc=draft.doc,
            location=draft.name.location,
        )

    def spec(self, draft: DraftSpec, resource: str | None) -> Spec | None:
        if not self.valid_name(draft.name, draft.path, "specification"):
            return None
        full = f"{resource}.{draft.name.name}" if resource else draft.name.name
        if not self.unique("specification", full, draft.name.location, draft.path):
            return None
        predicate = self.predicate(
            draft.predicate, draft.path, Scope(resource=resource), "the specification"
        )
        if predicate is None:
            return None
        return Spec(full, predicate, resource, draft.doc, draft.name.location)

    # operations and intentions -----------------------------------------------------------

    def operation(self, draft: DraftOperation) -> Operation | None:
        ok = self.valid_name(draft.name, draft.path, "operation")
        ok = ok and self.unique("operation", draft.name.name, draft.name.location, draft.path)
        decisions = Scope(
            readable=_DECISION_ONLY,
            readable_hint="an operation's precondition reads decision variables only",
        )
        pre: Expr | None = None
        if draft.pre is not None:
            pre = self.predicate(draft.pre, draft.path + ".pre", decisions, "the precondition")
            ok = ok and pre is not None
        else:
            pre = TRUE
        variants: list[Variant] = []
        seen_variants: set[str] = set()
        for v in draft.variants:
            if v.name is not None:
                if not self.valid_name(v.name, v.path, "variant"):
                    ok = False
                    continue
                if v.name.name in seen_variants:
                    self.sink.add(f"duplicate variant '{v.name.name}'", v.name.location, v.path)
                    ok = False
                seen_variants.add(v.name.name)
            variant = self.variant(v.name, v.goal, v.actions, v.effects, v.path, draft)
            if variant is None:
                ok = False
            else:
                variants.append(variant)
        if not ok or pre is None:
            return None
        return Operation(draft.name.name, pre, tuple(variants), draft.doc, draft.name.location)

    def variant(
        self,
        name: Named | None,
        goal_src: Src | None,
        actions_src: Src | None,
        effects_src: Src | None,
        path: str,
        op: DraftOperation,
    ) -> Variant | None:
        if goal_src is None:
            self.sink.add("missing 'goal'", (name or op.name).location, path)
            return None
        goal = self.predicate(
            goal_src,
            path + ".goal",
            Scope(
                readable=_RESOURCE_KINDS,
                readable_hint="an operation's goal reads resource variables only",
            ),
            "the goal",
        )
        actions: tuple[Action, ...] | None = ()
        if actions_src is not None:
            actions = self.actions(
                actions_src,
                path + ".actions",
                Scope(),
                "the actions",
                frozenset({VarKind.GOAL, VarKind.ESTIMATED}),
                "an operation's actions",
            )
        effects: tuple[Action, ...] | None = ()
        if effects_src is not None:
            effects = self.actions(
                effects_src,
                path + ".effects",
                Scope(),
                "the effects",
                _DECISION_ONLY,
                "an operation's effects",
            )
        if goal is None or actions is None or effects is None:
            return None
        return Variant(name.name if name else None, goal, actions, effects)

    def intention(self, draft: DraftIntention) -> Intention | None:
        ok = self.valid_name(draft.name, draft.path, "intention")
        ok = ok and self.unique("intention", draft.name.name, draft.name.location, draft.path)
        scope = Scope(
            readable=_DECISION_ONLY, readable_hint="intentions read decision variables only"
        )
        if draft.goal is None:
            self.sink.add("missing 'goal'", draft.name.location, draft.path)
            return None
        goal = self.predicate(draft.goal, draft.path + ".goal", scope, "the goal")
        pre = None
        if draft.pre is not None:
            pre = self.predicate(draft.pre, draft.path + ".pre", scope, "the precondition")
            ok = ok and pre is not None
        for named in draft.reset:
            variable = self.variables.get(named.name)
            if variable is None or variable.kind is not VarKind.DECISION:
                self.sink.add(
                    f"'{named.name}' is not a decision variable: reset lists decision variables",
                    named.location,
                    draft.path + ".reset",
                )
                ok = False
        if not ok or goal is None:
            return None
        return Intention(
            name=draft.name.name,
            goal=goal,
            pre=pre,
            start=draft.start,
            reset=tuple(n.name for n in draft.reset),
            doc=draft.doc,
            location=draft.name.location,
        )

    def operation_spec(self, draft: DraftOperationSpec) -> OperationSpec | None:
        ok = self.valid_name(draft.name, draft.path, "operation specification")
        ok = ok and self.unique(
            "operation specification", draft.name.name, draft.name.location, draft.path
        )
        if draft.predicate is not None:
            scope = Scope(
                readable=_DECISION_ONLY,
                operations=self.resolver.operations,
                intentions=frozenset(i.name.name for i in self.draft.intentions),
                readable_hint="operation specifications read decision variables and"
                " the states of operations and intentions only",
            )
            predicate = self.predicate(draft.predicate, draft.path, scope, "the specification")
            if not ok or predicate is None:
                return None
            return OperationInvariant(draft.name.name, predicate, draft.name.location)
        order = draft.before or []
        if len(order) < 2:
            self.sink.add(
                "'before' needs at least two operations: before: [first, second]",
                draft.before_location or draft.name.location,
                draft.path,
            )
            return None
        for named in order:
            if named.name not in self.resolver.operations:
                self.sink.add(f"unknown operation '{named.name}'", named.location, draft.path)
                ok = False
        names = [n.name for n in order]
        if len(set(names)) != len(names):
            self.sink.add(
                "an operation appears twice in 'before'",
                draft.before_location or draft.name.location,
                draft.path,
            )
            ok = False
        if not ok:
            return None
        return Precedence(draft.name.name, tuple(names), draft.name.location)

    def property(self, draft: DraftProperty) -> Property | None:
        ok = self.valid_name(draft.name, draft.path, "property")
        ok = ok and self.unique("property", draft.name.name, draft.name.location, draft.path)
        predicate = None
        formula = None
        if draft.kind is PropertyKind.INVAR:
            predicate = self.predicate(draft.text, draft.path, Scope(), "the invariant")
            ok = ok and predicate is not None
        elif not draft.text.text.strip():
            self.sink.add(
                f"empty {draft.kind.value.upper()} formula", draft.text.location, draft.path
            )
            ok = False
        else:
            formula = self.temporal(draft)
            ok = ok and formula is not None
        if not ok:
            return None
        return Property(
            name=draft.name.name,
            kind=draft.kind,
            text=draft.text.text.strip(),
            predicate=predicate,
            formula=formula,
            from_any=draft.from_any,
            doc=draft.doc,
            location=draft.name.location,
        )

    def temporal(self, draft: DraftProperty) -> Formula | None:
        """A CTL or LTL formula: parsed, only its logic's operators, predicates resolved."""
        parsed = self.syntax(draft.text, draft.path, parse_temporal)
        if parsed is None:
            return None
        wrong = logic_errors(parsed, draft.kind.value)
        for message, span in wrong:
            self.sink.add(message, draft.text.locate(span), draft.path)
        failed = False

        def resolve(predicate: Expr) -> Expr:
            nonlocal failed
            what = f"the {draft.kind.value.upper()} formula"
            resolved = self.resolver.predicate(predicate, draft.text, draft.path, Scope(), what)
            failed = failed or resolved is None
            return predicate if resolved is None else resolved

        formula = map_predicates(parsed, resolve)
        return None if failed or wrong else formula

    # the whole model ---------------------------------------------------------------------

    def initial_state_allowed(self, model: Model) -> None:
        state = model.initial_state()
        for spec in model.all_specs:
            if not evaluate(spec.predicate, state):
                values = ", ".join(
                    f"{name} = {format_value(state[name])}"
                    for name in sorted(variables_of(spec.predicate))
                )
                local = spec.name.rsplit(".", 1)[-1]
                base = "specs" if spec.resource is None else f"resources.{spec.resource}.specs"
                self.sink.add(
                    f"the initial state violates the specification {spec.name} ({values})",
                    spec.location,
                    f"{base}.{local}",
                )


K = TypeVar("K", VarKind, TransitionKind)
V = TypeVar("V", Variable, Transition)


def _by_kind(items: tuple[V, ...], order: list[K]) -> tuple[V, ...]:
    """Declarations grouped by kind, as the file format writes them; otherwise as declared."""
    rank = {kind: i for i, kind in enumerate(order)}
    return tuple(sorted(items, key=lambda item: rank[item.kind]))  # type: ignore[index]


def _article(word: str) -> str:
    return f"{'an' if word[0] in 'aeiou' else 'a'} {word}"


def _coerce(value: Value, domain: Domain) -> Value:
    """A quoted `"true"` or `"3"` read as the domain's value, as initial values are."""
    if isinstance(value, str) and isinstance(domain, BoolDomain) and value in ("true", "false"):
        return value == "true"
    if isinstance(value, str) and isinstance(domain, RangeDomain):
        try:
            return int(value)
        except ValueError:
            return value
    return value


def _present(items: Iterable[T | None]) -> tuple[T, ...]:
    return tuple(item for item in items if item is not None)


def _write_hint(kind: VarKind) -> str:
    if kind is VarKind.MEASURED:
        return " (only the world changes measurements: model that as an effect)"
    if kind is VarKind.DECISION:
        return " (decision variables are changed by operations' effects)"
    return ""
