"""Hypothesis strategies for small random planning problems: (Model, PlanningProblem) pairs.

Models are built through `seqplan.ModelBuilder` from expression strings and kept small enough
for the brute-force oracle in `tests/oracle.py`: 2–5 resource variables (bool, enumerations
of 2–3 names, ranges of 3–5 integers), 3–10 controlled, automatic and effect transitions,
sometimes a resource specification (true initially), a free action `x := ?`, counters
`x := x + 1`, and sometimes an operation whose completion is required.

They are shaped so that plans are often several steps long: actions are drawn first, then
guards compare variables with values that can actually occur (the initial value or one some
action writes), in the style `!motor / motor := true`, so transitions enable one another in
chains; most goals describe a state a few transitions away. Some problems have no plan: a
random goal nothing makes true, a frozen variable, a disabled transition, the specification,
urgency, or the bound of 8 steps.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from functools import reduce

from hypothesis import reject
from hypothesis import strategies as st

from seqplan import Model, ModelBuilder, ModelErrors
from seqplan.backends.guards import guarded
from seqplan.domains import BoolDomain, Domain, EnumDomain, RangeDomain, Value, format_value
from seqplan.expr import TRUE, Binary, Const, Expr, Not, Var, format_expr, variables_of
from seqplan.model import TransitionKind, VarKind
from seqplan.planning import PlanningProblem
from seqplan.semantics import holds
from seqplan.system import System

ENUM_VALUES = ("home", "bin", "red", "green", "blue")
MAX_STEPS = 8

_WRITES = {
    "controlled": (VarKind.GOAL, VarKind.ESTIMATED),
    "automatic": (VarKind.GOAL, VarKind.ESTIMATED),
    "effect": (VarKind.MEASURED, VarKind.ESTIMATED),
}
"""What each kind of transition may write (SEMANTICS §3)."""


@dataclass(frozen=True)
class _Var:
    name: str
    """Full name, `resource.local`."""
    domain: Domain
    kind: VarKind
    initial: Value

    @property
    def resource(self) -> str:
        return self.name.split(".", 1)[0]

    @property
    def local(self) -> str:
        return self.name.split(".", 1)[1]


@dataclass(frozen=True)
class _Write:
    target: _Var
    text: str
    """The right-hand side as written: `true`, `red`, `m.a + 1`, `?`, `m.b`, `!m.c`."""
    value: Value | None
    """The constant written, or None where the value depends on the state."""


Known = dict[str, set[Value]]
"""Per variable, the values it can plausibly take: its initial value and what actions write."""


def _odds(k: int, draw: st.DrawFn) -> bool:
    """True with probability 2**-k: k fair coins all heads. (`st.integers` and
    `st.sampled_from` lean strongly towards their first choices; booleans stay near fair.)"""
    return all(draw(st.booleans()) for _ in range(k))


# variables -----------------------------------------------------------------------------------


@st.composite
def _domain(draw: st.DrawFn) -> Domain:
    choice = draw(st.sampled_from(["bool", "range", "enum", "bool"]))
    if choice == "bool":
        return BoolDomain()
    if choice == "enum":
        size = draw(st.sampled_from(range(2, 4)))
        return EnumDomain(tuple(draw(st.permutations(ENUM_VALUES))[:size]))
    low = draw(st.sampled_from([0, 0, -1]))
    return RangeDomain(low, low + draw(st.sampled_from(range(2, 5))))


@st.composite
def _variables(draw: st.DrawFn) -> list[_Var]:
    """2–5 variables in one or two resources; at least one goal and one measured variable."""
    count = draw(st.sampled_from(range(2, 6)))
    resources = ["m", "n"] if draw(st.booleans()) else ["m"]
    kinds = [VarKind.GOAL, VarKind.MEASURED] + [
        draw(st.sampled_from([VarKind.MEASURED, VarKind.GOAL, VarKind.ESTIMATED]))
        for _ in range(count - 2)
    ]
    found = []
    for index, kind in enumerate(draw(st.permutations(kinds))):
        domain = draw(_domain())
        initial = draw(st.sampled_from(domain.values()))
        name = f"{draw(st.sampled_from(resources))}.{'abcde'[index]}"
        found.append(_Var(name, domain, kind, initial))
    return found


def _declare(variables: list[_Var]) -> ModelBuilder:
    builder = ModelBuilder("plan")
    for v in variables:
        handle = builder.resource(v.resource)
        declare = {
            VarKind.MEASURED: handle.measured,
            VarKind.GOAL: handle.goal,
            VarKind.ESTIMATED: handle.estimated,
        }[v.kind]
        declare(v.local, v.domain, v.initial)
    return builder


def _fresh_first(var: _Var, values: Iterable[Value]) -> list[Value]:
    """`values` with the variable's initial value last. Hypothesis prefers early choices, so
    writes then mostly change a variable and guards mostly wait for such a change: chains."""
    return sorted(values, key=lambda value: (value == var.initial, str(value)))


# predicates ----------------------------------------------------------------------------------


def _and(parts: list[Expr]) -> Expr:
    return reduce(lambda a, b: Binary("&&", a, b), parts) if parts else TRUE


def _is(var: _Var, value: Value, op: str = "==") -> Expr:
    """`var == value` (for a bool: `var` or `!var`), or another comparison."""
    if isinstance(var.domain, BoolDomain):
        positive = bool(value) if op == "==" else not value
        return Var(var.name) if positive else Not(Var(var.name))
    return Binary(op, Var(var.name), Const(value))


@st.composite
def _literal(draw: st.DrawFn, variables: list[_Var], known: Known | None = None) -> Expr:
    """An atomic condition on one variable, over a value it can take where `known` says."""
    var = draw(st.sampled_from(variables))
    values = _fresh_first(var, known[var.name] if known else var.domain.values())
    value = draw(st.sampled_from(values))
    if isinstance(var.domain, RangeDomain):
        op = draw(st.sampled_from(["==", "==", "!=", "<", "<=", ">", ">="]))
    else:
        op = draw(st.sampled_from(["==", "==", "!="]))
    return _is(var, value, op)


@st.composite
def _wanted(draw: st.DrawFn, variables: list[_Var], start: dict[str, Value]) -> Expr:
    """A literal for a goal: usually one that is false at the start."""
    literal = draw(_literal(variables))
    for _ in range(3):
        if not holds(literal, start):
            break
        literal = draw(_literal(variables))
    return literal


@st.composite
def _conjunction(
    draw: st.DrawFn, variables: list[_Var], start: dict[str, Value], low: int, high: int
) -> Expr:
    return _and(draw(st.lists(_wanted(variables, start), min_size=low, max_size=high)))


@st.composite
def _random_goal(draw: st.DrawFn, variables: list[_Var], start: dict[str, Value]) -> Expr:
    shape = draw(st.sampled_from(["and", "and", "and", "or", "not", "implies"]))
    if shape == "and":
        return draw(_conjunction(variables, start, 1, 3))
    a = draw(_conjunction(variables, start, 1, 2))
    b = draw(_conjunction(variables, start, 1, 2))
    if shape == "or":
        return Binary("||", a, b)
    if shape == "not":
        return Binary("&&", Not(draw(_literal(variables))), a)
    return Binary("->", draw(_literal(variables)), b)


def _levels(system: System, start: dict[str, Value], depth: int) -> list[list[dict[str, Value]]]:
    """States first met after 1, 2, ... `depth` steps that respect urgency and the
    specifications (a rough guide for choosing goals, not an oracle)."""
    seen = {tuple(start[n] for n in system.variables)}
    levels: list[list[dict[str, Value]]] = []
    current = [start] if system.specs_hold(start) else []
    for _ in range(depth):
        found = []
        for state in current:
            urgent = system.enabled_automatic(state)
            for t in urgent or system.transitions:
                for after in system.successors(t, state):
                    key = tuple(after[n] for n in system.variables)
                    if key not in seen and system.specs_hold(after):
                        seen.add(key)
                        found.append(after)
        if not found:
            break
        levels.append(found)
        current = found
    return levels


def _quiet(system: System, state: dict[str, Value]) -> bool:
    """No automatic transition or effect enabled: any goal true here is stable."""
    return not any(
        t.kind is not TransitionKind.CONTROLLED and system.enabled(t, state)
        for t in system.transitions
    )


@st.composite
def _goal_of_walk(
    draw: st.DrawFn, variables: list[_Var], system: System, start: dict[str, Value]
) -> Expr:
    """A goal describing a state some transitions away: all of it, or what changed in it."""
    levels = _levels(system, start, MAX_STEPS)
    if not levels:
        return draw(_random_goal(variables, start))
    # deepest first (hypothesis prefers early choices): states that take some steps to reach
    # mostly a quiet state, where every goal is stable
    quiet = [[state for state in level if _quiet(system, state)] for level in levels]
    quiet = [level for level in quiet if level]
    deep = quiet if quiet and not _odds(2, draw) else levels
    level = draw(st.sampled_from(deep[::-1][:3]))
    target = draw(st.sampled_from(level))
    changed = [v for v in variables if target[v.name] != start[v.name]]
    if not changed:  # only the operation's decision variable changed
        return draw(_random_goal(variables, start))
    shape = draw(st.sampled_from(["state", "changed", "some"]))
    if shape == "state":
        chosen = variables
    elif shape == "changed":
        chosen = changed
    else:
        chosen = draw(st.lists(st.sampled_from(changed), min_size=1, max_size=3, unique=True))
    parts = []
    for v in chosen:
        value, before = target[v.name], start[v.name]
        if isinstance(v.domain, RangeDomain) and value != before and draw(st.booleans()):
            assert isinstance(value, int) and isinstance(before, int)
            parts.append(_is(v, value, ">=" if value > before else "<="))
        else:
            parts.append(_is(v, value))
    return _and(parts)


@st.composite
def _spec(draw: st.DrawFn, variables: list[_Var], known: Known, start: dict[str, Value]) -> Expr:
    """`!(l1 && l2)`, turned into `!(l1 && !l2)` where it would not hold at `start`."""
    first, second = draw(_literal(variables, known)), draw(_literal(variables, known))
    spec = Not(Binary("&&", first, second))
    return spec if holds(spec, start) else Not(Binary("&&", first, Not(second)))


# transitions ---------------------------------------------------------------------------------


@st.composite
def _write(draw: st.DrawFn, target: _Var, variables: list[_Var]) -> _Write:
    domain = target.domain
    if _odds(3, draw):
        return _Write(target, "?", None)
    if isinstance(domain, BoolDomain):
        others = [v for v in variables if isinstance(v.domain, BoolDomain) and v != target]
        choice = draw(st.sampled_from(["const", "const", "const", "toggle", "copy"]))
        if choice == "toggle":
            return _Write(target, f"!{target.name}", None)
        if choice == "copy" and others:
            return _Write(target, draw(st.sampled_from(others)).name, None)
        value = draw(st.sampled_from(_fresh_first(target, domain.values())))
        return _Write(target, format_value(value), value)
    if isinstance(domain, EnumDomain):
        same = [
            v
            for v in variables
            if isinstance(v.domain, EnumDomain) and v.domain.same_values(domain) and v != target
        ]
        if same and _odds(2, draw):
            return _Write(target, draw(st.sampled_from(same)).name, None)
        value = draw(st.sampled_from(_fresh_first(target, domain.values())))
        return _Write(target, format_value(value), value)
    choice = draw(st.sampled_from(["inc", "inc", "dec", "const"]))
    if choice == "inc":
        return _Write(target, f"{target.name} + 1", None)
    if choice == "dec":
        return _Write(target, f"{target.name} - 1", None)
    value = draw(st.sampled_from(_fresh_first(target, domain.values())))
    return _Write(target, format_value(value), value)


@st.composite
def _writes(draw: st.DrawFn, kind: str, variables: list[_Var]) -> list[_Write]:
    """One or two writes; an effect's first one is to a measured variable."""
    writable = [v for v in variables if v.kind in _WRITES[kind]]
    measured = [v for v in writable if v.kind is VarKind.MEASURED]
    primary = draw(st.sampled_from(measured if kind == "effect" else writable))
    targets = [primary]
    second = [v for v in writable if v != primary]
    if second and _odds(2, draw):
        targets.append(draw(st.sampled_from(second)))
    return [draw(_write(t, variables)) for t in targets]


@st.composite
def _own_bound(draw: st.DrawFn, var: _Var, text: str, known: Known) -> Expr:
    """A condition on a variable that a state-dependent write changes: for a counter a
    bound true at the start (`x < 3` for `x := x + 1`), otherwise any value it can have."""
    domain = var.domain
    if isinstance(domain, RangeDomain) and isinstance(var.initial, int):
        if text.endswith("+ 1") and var.initial < domain.high:
            bound = draw(st.sampled_from(range(domain.high, var.initial, -1)))
            return Binary("<", Var(var.name), Const(bound))
        if text.endswith("- 1") and var.initial > domain.low:
            bound = draw(st.sampled_from(range(domain.low, var.initial)))
            return Binary(">", Var(var.name), Const(bound))
    return draw(_literal([var], known))


@st.composite
def _guard(
    draw: st.DrawFn, kind: str, writes: list[_Write], variables: list[_Var], known: Known
) -> Expr:
    """Usually a condition on the first target's own value, then 0–2 on other variables."""
    first = writes[0]
    parts: list[Expr] = []
    if kind != "controlled" or not _odds(2, draw):
        own = first.target
        if first.value is not None:
            # from another value it can have, or just "not already there"
            before = sorted(known[own.name] - {first.value}, key=str)
            if len(before) > 0 and draw(st.booleans()):
                parts.append(_is(own, draw(st.sampled_from(before))))
            else:
                parts.append(_is(own, first.value, "!="))
        else:
            parts.append(draw(_own_bound(own, first.text, known)))
    others = [v for v in variables if v != first.target]
    low, high = {"controlled": (0, 1), "effect": (1, 1), "automatic": (1, 2)}[kind]
    parts += draw(st.lists(_literal(others, known), min_size=low, max_size=high))
    return _and(parts)


# the cases -----------------------------------------------------------------------------------


@st.composite
def planning_cases(draw: st.DrawFn) -> tuple[Model, PlanningProblem]:
    """A small random model and a transition-planning problem on it (`max_steps` 8)."""
    variables = draw(_variables())
    initial: dict[str, Value] = {v.name: v.initial for v in variables}
    builder = _declare(variables)
    resources = sorted({v.resource for v in variables})

    kinds = ["controlled"] * draw(st.sampled_from(range(2, 6)))
    kinds += ["effect"] * draw(st.sampled_from(range(1, 4)))
    kinds += ["automatic"] * draw(st.sampled_from([0, 0, 1, 1, 2]))
    kinds = draw(st.permutations(kinds))
    all_writes = [draw(_writes(kind, variables)) for kind in kinds]
    known: Known = {v.name: {v.initial} for v in variables}
    for w in (w for ws in all_writes for w in ws):
        known[w.target.name] |= set(w.target.domain.values()) if w.value is None else {w.value}

    switchable: list[str] = []
    for index, (kind, writes) in enumerate(zip(kinds, all_writes, strict=True)):
        guard = format_expr(draw(_guard(kind, writes, variables, known)))
        actions = ", ".join(f"{w.target.name} := {w.text}" for w in writes)
        resource = draw(st.sampled_from(resources))
        handle = builder.resource(resource)
        local = f"t{index}"
        body = f"{guard} / {actions}"
        if kind == "effect":
            handle.effect(local, body, timeout=draw(st.sampled_from([2.0, 10.0])))
        elif kind == "automatic":
            handle.automatic(local, body)
        else:
            handle.controlled(local, body)
        if kind != "automatic":
            switchable.append(f"{resource}.{local}")

    if _odds(1, draw):
        spec = draw(_spec(variables, known, initial))
        builder.resource(resources[0]).spec("safe", format_expr(spec))

    completions: frozenset[str] = frozenset()
    with_operation = _odds(2, draw)
    if with_operation:
        # an operation to complete: its automatic transition must fire (SEMANTICS §7, §9)
        builder.decision("done", "bool", False)
        target = format_expr(
            _and(draw(st.lists(_literal(variables, known), min_size=1, max_size=2)))
        )
        builder.operation("work", pre="!done", goal=target, effects="done := true")
        completions = frozenset({"op.work"})
        initial["done"] = False
    model = builder.build()

    if _odds(3, draw):
        # a random start, sometimes one that violates the specification
        for v in variables:
            initial[v.name] = draw(st.sampled_from(v.domain.values()))

    goal: Expr
    if with_operation and draw(st.booleans()):
        goal = TRUE
    elif _odds(2, draw):
        goal = draw(_random_goal(variables, initial))
    else:
        goal = draw(_goal_of_walk(variables, System(model), initial))

    disabled: frozenset[str] = frozenset()
    if _odds(3, draw):
        disabled = frozenset({draw(st.sampled_from(switchable))})
    frozen: frozenset[str] = frozenset()
    if _odds(3, draw):
        # a variable the goal does not name, where there is one: it constrains the way there
        aside = [v for v in variables if v.name not in variables_of(goal)]
        frozen = frozenset({draw(st.sampled_from(aside or variables)).name})

    problem = PlanningProblem(
        initial=initial,
        goal=goal,
        completions=completions,
        disabled=disabled,
        frozen=frozen,
        max_steps=MAX_STEPS,
    )
    return model, problem


@st.composite
def guarded_planning_cases(draw: st.DrawFn) -> tuple[Model, PlanningProblem]:
    """`planning_cases` on the model with its extracted guards; a model guard extraction
    refuses (its initial state forbidden, say) is drawn again."""
    model, problem = draw(planning_cases())
    try:
        return guarded(model), problem
    except ModelErrors:
        reject()
