"""A model (and a planning problem or properties) as an SMV module for NuSMV and nuXmv.

The same transition system as the SAT encoding and `seqplan.system` (SEMANTICS §2, §3, §9):
- one `IVAR` per transition, exactly one taken per step; a step changes the state, keeps
  every variable it does not write (explicit frame conditions) and lands in the variables'
  domains;
- automatic transitions are urgent: while one is enabled, nothing else may happen;
- the resource specifications are `INVAR`s, so no step enters a state that violates one;
- a controlled step may not enter a forbidden state (guard extraction).

For checking (`check_model`), every transition of the open loop is in it, spontaneous effects
included, and a state where nothing can happen stays as it is (an explicit "no transition"
step), so every path is infinite and `AF`, `G F` mean what a person expects at a deadlock.
For planning (`plan_model`), the problem's start state, switched-off and frozen parts, and a
`_final` define (goal, stable, completions) with the specification "never final": a
counterexample is a plan.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from functools import cache
from importlib import resources

import jinja2

from seqplan.backends.smv.names import NameMap
from seqplan.backends.smv.text import expr_text, formula_text, substitute, value_text
from seqplan.domains import BoolDomain, EnumDomain, RangeDomain, Value
from seqplan.expr import Binary, Const, Expr, Not, Var
from seqplan.model import Model, Property, PropertyKind, TransitionKind
from seqplan.planning import PlanningProblem
from seqplan.system import CompiledTransition, System

NO_TRANSITION = "(nothing can happen)"
"""The name a trace gives a deadlock's stay-in-place step."""


@dataclass(frozen=True)
class SmvModel:
    text: str
    names: NameMap
    transitions: tuple[tuple[str, str], ...]
    """(transition name, its IVAR) in the order of the module."""
    variables: tuple[tuple[str, str], ...]
    """(variable name, its VAR) of the model's variables (not the helper variables)."""
    specs: tuple[tuple[str, str], ...]
    """(property name, SMV spec name) in the order of the module."""
    module: str = ""
    """For planning: the module without its start state and specification, the same for
    every problem of one goal (what the worker loads, and keeps between replans)."""
    plan_formula: str = ""
    """For planning: the LTL formula whose counterexamples are the plans, start included."""

    def value_of(self, variable: str, text: str) -> Value:
        """A value as NuSMV prints it, in the model's terms."""
        if text in ("TRUE", "FALSE"):
            return text == "TRUE"
        if text.lstrip("-").isdigit():
            return int(text)
        found = self.names.lookup(text)
        return found[1] if found is not None else text


@dataclass(frozen=True)
class _After:
    """One way a transition can leave a state: the value of each written variable."""

    values: dict[str, Expr]


class _Builder:
    def __init__(self, system: System, *, stutter: bool) -> None:
        self.system = system
        self.model = system.model
        self.names = NameMap()
        self.stutter = stutter
        self.defines: list[dict[str, str]] = []
        self.deadlock_ident = "FALSE"
        self._invariants: list[str] | None = None
        self.extra_variables: list[dict[str, str]] = []
        """Helper state variables (a completion's "has fired")."""
        for domain in system.domains.values():
            if isinstance(domain, EnumDomain):
                for value in domain.values():
                    self.names.add("literal", str(value))
        for name in system.domains:
            self.names.add("variable", name)
        for t in system.transitions:
            self.names.add("transition", t.name)

    # text ------------------------------------------------------------------------------

    def var(self, name: str) -> str:
        return self.names.smv("variable", name)

    def text(self, expr: Expr) -> str:
        return expr_text(self.names, expr)

    def define(self, name: str, text: str, comment: str = "") -> str:
        ident = self.names.add("define", name, name if name.startswith("_") else None)
        self.defines.append({"ident": ident, "text": text, "comment": comment})
        return ident

    def type_of(self, name: str) -> str:
        domain = self.system.domains[name]
        if isinstance(domain, BoolDomain):
            return "boolean"
        if isinstance(domain, RangeDomain):
            return f"{domain.low}..{domain.high}"
        return "{" + ", ".join(self.names.smv("literal", str(v)) for v in domain.values()) + "}"

    def state_text(self, state: Mapping[str, Value]) -> str:
        parts = [f"{self.var(n)} = {value_text(self.names, state[n])}" for n in self.system.domains]
        return " & ".join(parts) or "TRUE"

    # what a transition does -------------------------------------------------------------

    def afters(self, t: CompiledTransition) -> Iterator[_After]:
        """Every way of applying the actions: free choices spelled out value by value."""
        transition = t.transition
        fixed = {a.target: a.value for a in transition.actions if a.value is not None}
        free = [a.target for a in transition.actions if a.value is None]
        choices = [self.system.domains[name].values() for name in free]
        for picked in itertools.product(*choices):
            values = dict(fixed)
            values.update((name, Const(v)) for name, v in zip(free, picked, strict=True))
            yield _After(values)

    def in_domains(self, after: _After) -> list[Expr]:
        found: list[Expr] = []
        for name, value in after.values.items():
            domain = self.system.domains[name]
            if isinstance(domain, RangeDomain) and not (
                isinstance(value, Const) and domain.contains(value.value)
            ):
                found.append(Binary(">=", value, Const(domain.low)))
                found.append(Binary("<=", value, Const(domain.high)))
        return found

    def changes(self, after: _After) -> Expr:
        return _disjunction([_differs(Var(name), value) for name, value in after.values.items()])

    def possible(self, t: CompiledTransition, after: _After, *, checked: bool) -> Expr:
        """`t` can lead to `after` from here; `checked`: also no specification broken and,
        for a controlled transition, no forbidden state entered."""
        parts = [*self.in_domains(after), self.changes(after)]
        if checked:
            for spec, _ in self.system.specs_touching(t.transition.writes):
                parts.append(substitute(spec.predicate, after.values))
            forbidden = self.model.forbidden
            if forbidden is not None and t.kind is TransitionKind.CONTROLLED:
                parts.append(Not(substitute(forbidden, after.values)))
        return _conjunction(parts)

    def enabled(self, t: CompiledTransition, *, checked: bool) -> Expr:
        options = [self.possible(t, after, checked=checked) for after in self.afters(t)]
        return _conjunction([t.transition.guard, _disjunction(options)])

    # the module -------------------------------------------------------------------------

    def urgency(self, transitions: Sequence[CompiledTransition]) -> str | None:
        automatic = [t for t in transitions if t.kind is TransitionKind.AUTOMATIC]
        if not automatic or len(automatic) == len(transitions):
            return None
        text = " | ".join(f"({self.text(self.enabled(t, checked=False))})" for t in automatic)
        return self.define("_urgent", text, "an automatic transition is enabled: it goes first")

    def step(self, t: CompiledTransition, urgent: str | None, forbidden: str | None) -> str:
        transition = t.transition
        writes = transition.writes
        parts = [self.text(transition.guard)]
        if urgent is not None and t.kind is not TransitionKind.AUTOMATIC:
            parts.append(f"!{urgent}")
        for action in transition.actions:
            if action.value is not None:
                parts.append(f"next({self.var(action.target)}) = {self.text(action.value)}")
        parts.append(
            "!(" + " & ".join(f"next({self.var(w)}) = {self.var(w)}" for w in sorted(writes)) + ")"
        )
        if forbidden is not None and t.kind is TransitionKind.CONTROLLED:
            parts.append(f"!next({forbidden})")
        parts += [
            f"next({self.var(n)}) = {self.var(n)}" for n in self.system.domains if n not in writes
        ]
        return f"{self.names.smv('transition', t.name)} -> (" + " & ".join(parts) + ")"

    def steps(
        self, transitions: Sequence[CompiledTransition], frozen: Iterable[str] = ()
    ) -> list[dict[str, str]]:
        urgent = self.urgency(transitions)
        forbidden = None
        if self.model.forbidden is not None and any(
            t.kind is TransitionKind.CONTROLLED for t in transitions
        ):
            forbidden = self.define(
                "_forbidden", self.text(self.model.forbidden), "guard extraction's forbidden set"
            )
        found = [
            {"comment": f"{t.kind.value} {t.name}", "text": self.step(t, urgent, forbidden)}
            for t in transitions
        ]
        ivars = [self.names.smv("transition", t.name) for t in transitions]
        if len(ivars) > 1:
            # at most one transition per step, as a chain: linear, not quadratic, in size
            before, exclusions = ivars[0], []
            for index in range(1, len(ivars)):
                exclusions.append(f"({ivars[index]} -> !{before})")
                if index + 1 < len(ivars):
                    before = self.define(f"_taken_{index}", f"{before} | {ivars[index]}")
            found.append(
                {"comment": "at most one transition per step", "text": " &\n  ".join(exclusions)}
            )
        any_taken = " | ".join(ivars) if ivars else "FALSE"
        if self.stutter:
            deadlock = self.deadlock(transitions, urgent)
            frame = " & ".join(f"next({self.var(n)}) = {self.var(n)}" for n in self.system.domains)
            found.append(
                {
                    "comment": "where nothing can happen, the state stays as it is",
                    "text": f"!({any_taken}) -> ({deadlock} & {frame or 'TRUE'})",
                }
            )
        else:
            found.append({"comment": "one transition per step", "text": any_taken})
        names = [self.var(n) for n in frozen]
        if names:
            found.append(
                {
                    "comment": "frozen variables",
                    "text": " & ".join(f"next({n}) = {n}" for n in names),
                }
            )
        return found

    def deadlock(self, transitions: Sequence[CompiledTransition], urgent: str | None) -> str:
        parts = []
        for t in transitions:
            enabled = self.text(self.enabled(t, checked=True))
            if urgent is not None and t.kind is not TransitionKind.AUTOMATIC:
                enabled = f"(!{urgent} & {enabled})"
            parts.append(f"!{enabled}")
        self.deadlock_ident = self.define(
            "_deadlock", " & ".join(parts) or "TRUE", "no transition can be taken here"
        )
        return self.deadlock_ident

    def render(
        self,
        *,
        title: str,
        init: str,
        steps: list[dict[str, str]],
        transitions: Sequence[CompiledTransition],
        specs: list[dict[str, str]],
        justice: list[str],
        semantics: str,
        usage: Sequence[str] = (),
    ) -> str:
        variables = [
            {"ident": self.var(n), "type": self.type_of(n), "comment": ""}
            for n in self.system.domains
        ]
        variables += self.extra_variables
        if self._invariants is None:
            self._invariants = [
                self.define(f"spec.{s.name}", self.text(s.predicate), f"specification {s.name}")
                for s in self.system.specs
            ]
        invariants = self._invariants
        renamed = [
            (name, ident)
            for kind in ("variable", "transition", "literal")
            for name, ident in self.names.items(kind)
            if name != ident
        ]
        return _template().render(
            title=title,
            source=self.model.source or self.model.name,
            renamed=renamed,
            semantics=semantics,
            usage=usage,
            variables=variables,
            transitions=[
                {
                    "ident": self.names.smv("transition", t.name),
                    "name": t.name,
                    "kind": t.kind.value,
                }
                for t in transitions
            ],
            defines=self.defines,
            init=init,
            invariants=invariants,
            steps=steps,
            justice=justice,
            specs=specs,
        )

    def result(
        self,
        text: str,
        transitions: Sequence[CompiledTransition],
        specs: list[dict[str, str]],
        props: Sequence[str],
        module: str = "",
        plan_formula: str = "",
    ) -> SmvModel:
        return SmvModel(
            text=text,
            names=self.names,
            transitions=tuple((t.name, self.names.smv("transition", t.name)) for t in transitions),
            variables=tuple((n, self.var(n)) for n in self.system.domains),
            specs=tuple(zip(props, (s["ident"] for s in specs), strict=True)),
            module=module,
            plan_formula=plan_formula,
        )


def check_model(
    model: Model,
    properties: Sequence[Property] = (),
    *,
    from_any: bool = False,
    fair: bool = True,
    deadlock_spec: str | None = None,
) -> SmvModel:
    """The open-loop system (SEMANTICS §5) with these properties, and with `fair` the
    model's fairness assumptions (which concern CTL and LTL: an invariant is about every
    reachable state, fair or not)."""
    system = System(model, spontaneous=True)
    b = _Builder(system, stutter=True)
    transitions = system.transitions
    steps = b.steps(transitions)
    justice = [
        b.define(f"_fair_{i + 1}", b.text(f), "fairness assumption")
        for i, f in enumerate(model.fairness if fair else ())
    ]
    specs = []
    for prop in properties:
        keyword, text = _spec_text(b, prop)
        ident = b.names.add("property", prop.name)
        specs.append({"keyword": keyword, "ident": ident, "text": text, "comment": prop.text})
    names = [p.name for p in properties]
    if deadlock_spec is not None:
        ident = b.names.add("property", deadlock_spec, deadlock_spec)
        specs.append(
            {
                "keyword": "INVARSPEC",
                "ident": ident,
                "text": f"!{b.deadlock_ident}",
                "comment": "no reachable state where nothing can happen",
            }
        )
        names.append(deadlock_spec)
    init = "TRUE" if from_any else b.state_text(model.initial_state())
    text = b.render(
        title=f"model {model.name}: the open loop, for checking",
        init=init,
        steps=steps,
        transitions=transitions,
        specs=specs,
        justice=justice,
        semantics="Every transition may be taken in any order; automatic ones first.",
    )
    return b.result(text, transitions, specs, names)


def _spec_text(b: _Builder, prop: Property) -> tuple[str, str]:
    if prop.kind is PropertyKind.INVAR:
        assert prop.predicate is not None
        return "INVARSPEC", b.text(prop.predicate)
    assert prop.formula is not None
    keyword = "CTLSPEC" if prop.kind is PropertyKind.CTL else "LTLSPEC"
    text = formula_text(b.names, prop.formula)
    if isinstance(prop.formula, Const) and prop.kind is PropertyKind.LTL:
        # NuSMV 2.5.4's BMC aborts on a bare TRUE or FALSE; for a constant, G c is the same
        text = f"G {text}"
    return keyword, text


def plan_model(model: Model, problem: PlanningProblem) -> SmvModel:
    """The planning problem: a counterexample to `plan` ("never final") is a plan."""
    system = System(model)
    b = _Builder(system, stutter=False)
    transitions = [t for t in system.transitions if t.name not in problem.disabled]
    steps = b.steps(transitions, sorted(problem.frozen))
    flags: dict[str, str] = {}
    latched = set(problem.completions).union(*problem.completion_choices)
    for name in sorted(n for n in latched if n in system.by_name):
        flag = b.names.add("done", name, f"_done_{b.names.smv('transition', name)}")
        b.extra_variables.append({"ident": flag, "type": "boolean", "comment": f"{name} fired"})
        steps.append(
            {
                "comment": f"remember that {name} fired",
                "text": f"next({flag}) = ({flag} | {b.names.smv('transition', name)})",
            }
        )
        flags[name] = flag
    done = [flags.get(name, "FALSE") for name in sorted(problem.completions)]
    for choice in problem.completion_choices:
        members = [flags[n] for n in sorted(choice) if n in flags]
        done.append("(" + " | ".join(members) + ")" if members else "FALSE")
    goal = b.define("_goal", b.text(problem.goal), "the goal")
    falsifiers = [
        f"!({b.text(_falsifies(b, t, problem.goal))})"
        for t in transitions
        if t.kind in (TransitionKind.AUTOMATIC, TransitionKind.EFFECT)
    ]
    stable = b.define("_stable", " & ".join(falsifiers) or "TRUE", "nothing due would undo it")
    final = b.define("_final", " & ".join([goal, stable, *done]), "where the plan ends")
    init = " & ".join([b.state_text(problem.initial), *(f"!{flag}" for flag in done)])
    ident = b.names.add("property", "plan")
    specs = [
        {
            "keyword": "LTLSPEC",
            "ident": ident,
            "text": f"G !{final}",
            "comment": "a counterexample is a plan",
        }
    ]
    semantics = "A counterexample to 'plan' is a plan: one transition per step."
    title = f"model {model.name}: planning problem"
    text = b.render(
        title=title,
        init=init,
        steps=steps,
        transitions=transitions,
        specs=specs,
        justice=[],
        semantics=semantics,
        usage=(
            f"A shortest plan of at most {problem.max_steps} steps: NuSMV -bmc -bmc_length"
            f" {problem.max_steps} FILE (BMC tries 0, 1, 2, ... steps and stops at the first).",
        ),
    )
    # the start state moves into the formula, so replans from elsewhere reuse the module
    module = b.render(
        title=title,
        init="TRUE",
        steps=steps,
        transitions=transitions,
        specs=[],
        justice=[],
        semantics=semantics,
    )
    formula = f"({init}) -> G !{final}"
    return b.result(text, transitions, specs, ["plan"], module, formula)


def _falsifies(b: _Builder, t: CompiledTransition, goal: Expr) -> Expr:
    options = [
        _conjunction([b.possible(t, after, checked=False), Not(substitute(goal, after.values))])
        for after in b.afters(t)
    ]
    return _conjunction([t.transition.guard, _disjunction(options)])


def _differs(variable: Var, value: Expr) -> Expr:
    if value == Const(True):
        return Not(variable)
    if value == Const(False):
        return variable
    return Binary("!=", variable, value)


def _conjunction(parts: Sequence[Expr]) -> Expr:
    return _join("&&", [p for p in parts if p != Const(True)], Const(True))


def _disjunction(parts: Sequence[Expr]) -> Expr:
    return _join("||", [p for p in parts if p != Const(False)], Const(False))


def _join(op: str, parts: list[Expr], empty: Expr) -> Expr:
    if not parts:
        return empty
    result = parts[0]
    for part in parts[1:]:
        result = Binary(op, result, part)
    return result


@cache
def _template() -> jinja2.Template:
    text = resources.files("seqplan.smv_templates").joinpath("model.smv.j2").read_text()
    env = jinja2.Environment(
        undefined=jinja2.StrictUndefined, keep_trailing_newline=True, autoescape=False
    )
    return env.from_string(text)
