"""A model as a transition system: the transitions the planners and the runner consider.

The model's transitions (resources', model-level ones, and each operation variant as an
automatic transition, SEMANTICS §7), with expressions compiled to Python closures so the
runner's tick, plan replay and the explicit-state oracles in tests evaluate them quickly.
The meaning is exactly `seqplan.semantics`; this only makes it fast.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass
from functools import cached_property

from seqplan.domains import Domain, Value
from seqplan.expr import Binary, Const, Expr, Name, Not, Var, variables_of
from seqplan.model import Model, Spec, Transition, TransitionKind, VarKind

State = Mapping[str, Value]
Evaluator = Callable[[State], Value]

_PY_OPS = {"==": "==", "!=": "!=", "<": "<", "<=": "<=", ">": ">", ">=": ">=", "+": "+", "-": "-"}


def _python(expr: Expr) -> str:
    """The expression as Python source over a state mapping `s`."""
    if isinstance(expr, Const):
        return repr(expr.value)
    if isinstance(expr, Var):
        return f"s[{expr.name!r}]"
    if isinstance(expr, Not):
        return f"(not {_python(expr.operand)})"
    if isinstance(expr, Name):
        raise TypeError(f"unresolved name {expr.text!r}")
    if expr.op in ("&&", "||"):  # flattened: long sums of products must not nest deeply
        word = " and " if expr.op == "&&" else " or "
        return "(" + word.join(_python(e) for e in _chain(expr, expr.op)) + ")"
    left, right = _python(expr.left), _python(expr.right)
    # one pair of parentheses a level: Python's parser takes at most 200 nested ones
    if expr.op == "->":
        return f"(not {left} or {right})"
    if expr.op == "<->":  # both sides are booleans (the types were checked)
        return f"({left} == {right})"
    return f"({left} {_PY_OPS[expr.op]} {right})"


def _chain(expr: Expr, op: str) -> list[Expr]:
    """The operands of a run of one associative operator, left to right."""
    if isinstance(expr, Binary) and expr.op == op:
        return _chain(expr.left, op) + _chain(expr.right, op)
    return [expr]


def _any(parts: list[Expr]) -> Expr:
    """The disjunction as a balanced tree: thousands of parts must not nest thousands deep."""
    if not parts:
        return Const(False)
    if len(parts) == 1:
        return parts[0]
    half = len(parts) // 2
    return Binary("||", _any(parts[:half]), _any(parts[half:]))


def compile_expr(expr: Expr) -> Evaluator:
    """A function computing `seqplan.semantics.evaluate(expr, state)`.

    Generated as Python source from the (already type-checked) tree and compiled once: the
    tick, plan replay and the oracles evaluate guards many thousand times per plan.
    """
    function: Evaluator = eval(f"lambda s: {_python(expr)}", {"__builtins__": {"bool": bool}})
    return function


def compile_transition(transition: Transition) -> CompiledTransition:
    fixed = tuple(
        (a.target, compile_expr(a.value)) for a in transition.actions if a.value is not None
    )
    free = tuple(a.target for a in transition.actions if a.value is None)
    return CompiledTransition(transition, compile_expr(transition.guard), fixed, free)


def reads_of(transition: Transition) -> frozenset[str]:
    """Variables a transition's enabledness depends on: its guard, right-hand sides, targets
    (on a guarded model a controlled one's also depend on the forbidden set: `System.reads`)."""
    found = set(variables_of(transition.guard))
    for action in transition.actions:
        found.add(action.target)
        if action.value is not None:
            found |= variables_of(action.value)
    return frozenset(found)


@dataclass(frozen=True)
class CompiledTransition:
    transition: Transition
    guard: Evaluator
    fixed: tuple[tuple[str, Evaluator], ...]
    free: tuple[str, ...]

    @property
    def name(self) -> str:
        return self.transition.name

    @property
    def kind(self) -> TransitionKind:
        return self.transition.kind


class System:
    """The transitions of a model that planning and running consider, compiled.

    Maintenance transitions are included only for recovery planning. Effects without a
    timeout are spontaneous world events (an operator entering a zone): no plan waits for
    one, so planning leaves them out (`spontaneous=False`; the runner still recognises them
    when they happen), while model checking, which asks what may happen, keeps them.
    """

    def __init__(
        self, model: Model, *, maintenance: bool = False, spontaneous: bool = False
    ) -> None:
        self.model = model
        self.domains: dict[str, Domain] = {n: v.domain for n, v in model.variables.items()}
        chosen = [
            t
            for t in (*model.all_transitions, *_operation_transitions(model))
            if (maintenance or t.kind is not TransitionKind.MAINTENANCE)
            and (spontaneous or not (t.kind is TransitionKind.EFFECT and t.timeout is None))
        ]
        self.forbidden = None if model.forbidden is None else compile_expr(model.forbidden)
        """Where guard extraction ran: the states no controlled step may enter, checked on
        each successor (SEMANTICS §6's extra guard, "the state after it is not forbidden")."""
        self.transitions = tuple(compile_transition(t) for t in chosen)
        self.by_name = {t.name: t for t in self.transitions}
        self.automatic = tuple(t for t in self.transitions if t.kind is TransitionKind.AUTOMATIC)
        self.specs: tuple[Spec, ...] = model.all_specs
        self._spec_checks = tuple((s, compile_expr(s.predicate)) for s in self.specs)
        self._touching: dict[frozenset[str], tuple[tuple[Spec, Evaluator], ...]] = {}
        self._forbidden_touching: dict[frozenset[str], Evaluator | None] = {}

    @cached_property
    def watched_effects(self) -> tuple[CompiledTransition, ...]:
        """Every effect of the model in model order, the untimed ones (spontaneous world
        events, left out of planning) included: the runner must recognise them all."""
        return tuple(
            self.by_name.get(t.name) or compile_transition(t)
            for t in self.model.all_transitions
            if t.kind is TransitionKind.EFFECT
        )

    @cached_property
    def measured_writes(self) -> dict[str, frozenset[str]]:
        """Each watched effect's measured writes, by its name (what the runner matches
        readings against, at every tick)."""
        variables = self.model.variables
        return {
            e.name: frozenset(
                w for w in e.transition.writes if variables[w].kind is VarKind.MEASURED
            )
            for e in self.watched_effects
        }

    @cached_property
    def effects_writing(self) -> dict[str, tuple[int, ...]]:
        """Measured variable → the positions in `watched_effects` of the effects that write
        it (the only ones that can explain a change of it)."""
        found: dict[str, list[int]] = {}
        for order, effect in enumerate(self.watched_effects):
            for name in self.measured_writes[effect.name]:
                found.setdefault(name, []).append(order)
        return {name: tuple(orders) for name, orders in found.items()}

    @cached_property
    def spec_variables(self) -> tuple[frozenset[str], ...]:
        """The variables of each specification, in the order of `specs`."""
        return tuple(variables_of(s.predicate) for s in self.specs)

    @cached_property
    def variables(self) -> tuple[str, ...]:
        return tuple(self.domains)

    def reads(self, transition: Transition) -> frozenset[str]:
        """`reads_of`, and for a controlled transition of a guarded model the variables of
        each part of the forbidden set beyond the specifications that it writes into:
        whether it may be taken depends on them (a part it does not write into stays false,
        from an allowed state; the specifications' variables every user of this adds
        already, as those of the specifications a step touches)."""
        found = reads_of(transition)
        if transition.kind is not TransitionKind.CONTROLLED:
            return found
        near = [names for _, names in self._forbidden_parts if names & transition.writes]
        return found.union(*near)

    @cached_property
    def forbidden_beyond_specs(self) -> Expr | None:
        """The forbidden set less its parts "a specification is violated": the same set
        wherever every specification holds (what a SAT encoding states anyway)."""
        if self.model.forbidden is None:
            return None
        violated = {Not(s.predicate) for s in self.specs}
        return _any([p for p in _chain(self.model.forbidden, "||") if p not in violated])

    @cached_property
    def _forbidden_parts(self) -> tuple[tuple[Expr, frozenset[str]], ...]:
        """Each disjunct of the forbidden set beyond the specifications, with its variables."""
        if self.forbidden_beyond_specs is None:
            return ()
        parts = _chain(self.forbidden_beyond_specs, "||")
        return tuple((part, variables_of(part)) for part in parts)

    def forbidden_touching(self, written: frozenset[str]) -> Evaluator | None:
        """The parts of the forbidden set beyond the specifications that a step writing
        these variables can make true (None: none can). From a state that is not forbidden,
        a step's successor where every specification holds is forbidden exactly where
        this holds: the other parts keep their value, false."""
        if written not in self._forbidden_touching:
            parts = [part for part, names in self._forbidden_parts if names & written]
            self._forbidden_touching[written] = compile_expr(_any(parts)) if parts else None
        return self._forbidden_touching[written]

    def successors(
        self, transition: CompiledTransition, state: State, *, unforbidden: bool = True
    ) -> Iterator[dict[str, Value]]:
        """As `seqplan.semantics.successors`: empty where not enabled. A controlled step's
        successors in the forbidden set are left out, unless `unforbidden` is off (for a
        caller that checks them itself, later)."""
        if not transition.guard(state):
            return
        updates: dict[str, Value] = {}
        for target, value_of in transition.fixed:
            value = value_of(state)
            if not self.domains[target].contains(value):
                return
            updates[target] = value
        controlled = transition.kind is TransitionKind.CONTROLLED
        forbidden = self.forbidden if controlled and unforbidden else None
        if not transition.free:
            if any(state[k] != v for k, v in updates.items()):
                after = dict(state)
                after.update(updates)
                if forbidden is None or not forbidden(after):
                    yield after
            return
        choices = [self.domains[name].values() for name in transition.free]
        for picked in itertools.product(*choices):
            after = dict(state)
            after.update(updates)
            after.update(zip(transition.free, picked, strict=True))
            if after != state and not (forbidden is not None and forbidden(after)):
                yield after

    def enabled(self, transition: CompiledTransition, state: State) -> bool:
        return next(self.successors(transition, state), None) is not None

    def moves(self, state: State) -> Iterator[tuple[CompiledTransition, dict[str, Value]]]:
        """Every step the open loop may take from `state`: automatic transitions first (when
        one is enabled, only they move), into states that violate no specification."""
        urgent = bool(self.enabled_automatic(state))
        violated = {spec.name for spec in self.violated_specs(state)}
        for t in self.transitions:
            if urgent and t.kind is not TransitionKind.AUTOMATIC:
                continue
            touching = self.specs_touching(t.transition.writes)
            if violated and not violated <= {spec.name for spec, _ in touching}:
                continue  # a violation the step cannot change stays
            for after in self.successors(t, state):
                if all(check(after) for _, check in touching):
                    yield t, after

    def enabled_automatic(
        self, state: State, disabled: Iterable[str] = ()
    ) -> list[CompiledTransition]:
        off = set(disabled)
        return [t for t in self.automatic if t.name not in off and self.enabled(t, state)]

    def specs_touching(self, written: frozenset[str]) -> tuple[tuple[Spec, Evaluator], ...]:
        """The specifications whose truth a step writing these variables may change."""
        found = self._touching.get(written)
        if found is None:
            indices = sorted({i for name in written for i in self._specs_reading.get(name, ())})
            found = tuple(self._spec_checks[i] for i in indices)
            self._touching[written] = found
        return found

    @cached_property
    def _specs_reading(self) -> dict[str, list[int]]:
        """For each variable, the specifications (their indices) that read it."""
        found: dict[str, list[int]] = {}
        for index, names in enumerate(self.spec_variables):
            for name in names:
                found.setdefault(name, []).append(index)
        return found

    def violated_specs(self, state: State) -> list[Spec]:
        return [spec for spec, check in self._spec_checks if not check(state)]

    def specs_hold(self, state: State) -> bool:
        return all(check(state) for _, check in self._spec_checks)

    def falsifiers(
        self, goal: Evaluator, state: State, disabled: Iterable[str] = ()
    ) -> list[CompiledTransition]:
        """Enabled uncontrollable transitions with a timeout that could make `goal` false.

        A goal is *stable* in a state where it holds and this list is empty (SEMANTICS §9):
        automatic transitions fire at once, effects with a timeout are expected to happen.
        """
        off = set(disabled)
        found = []
        for t in self.transitions:
            if t.name in off or t.kind not in (TransitionKind.AUTOMATIC, TransitionKind.EFFECT):
                continue
            if any(not goal(after) for after in self.successors(t, state)):
                found.append(t)
        return found

    def stable(self, goal: Evaluator, state: State, disabled: Iterable[str] = ()) -> bool:
        return bool(goal(state)) and not self.falsifiers(goal, state, disabled)


def _operation_transitions(model: Model) -> list[Transition]:
    return [t for op in model.operations for t in op.transitions()]
