"""Hypothesis strategies for planning problems with long plans: (Model, PlanningProblem) pairs.

`planning_models.planning_cases()` mostly gives plans of one to three steps. Here a model is
put together from 1–3 *gadgets*, each a small mechanism that takes several steps to drive to
its target, so the goal (the conjunction of the targets) is typically 5–12 steps away:

- `counter`: `c := c + 1` while `c < n` (sometimes `c := c - 1` or a reset beside it);
- `tally`: a command `run` starts an effect that counts a measured `c` up; `run` must be
  switched off again before the count is stable;
- `chain`: booleans `s1 .. sn`, each step enabled by the one before (controlled, effect or
  automatic steps);
- `stage`: an enumeration walked value by value;
- `handshake`: command, acknowledging effect, release (sometimes with an urgent automatic
  bookkeeping step in between).

A later gadget's first step is often guarded by an earlier gadget's target, so the gadgets
must be driven one after the other. Random distractor transitions (some with a free choice
`x := ?`) add shortcuts and detours.

About a fifth of the problems get an obstacle on one gadget that usually leaves no plan: a
target value nothing can reach (not caught by the SAT planner's pre-check: the counter's
`c == n + 1`), a frozen variable the way needs, a transition on the way switched off, a
specification that forbids a state on the way, an urgent automatic transition that undoes
the target (sometimes switched off: then it counts neither for urgency nor for stability), an
effect on the way that has no timeout (spontaneous: planners never wait for
one), or a target beyond the bound of `MAX_STEPS`. Models with a specification are sometimes
guarded (guard extraction), so the forbidden set and extended guards are exercised too; some
problems start elsewhere (one variable changed, possibly into the forbidden set) and some
require an operation's completion.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import reduce

from hypothesis import strategies as st

from seqplan import Model, ModelBuilder
from seqplan.backends.guards import guarded
from seqplan.domains import BoolDomain, EnumDomain, RangeDomain, Value
from seqplan.errors import ModelErrors
from seqplan.expr import TRUE, Binary, Const, Expr, Not, Var, format_expr
from seqplan.model import VarKind
from seqplan.planning import PlanningProblem

MAX_STEPS = 15
"""The bound every problem gets: intended plans have at most 12 steps."""
LONGEST = 12
ENUM_VALUES = ("home", "bin", "red", "green", "blue")
OBSTACLES = ("unreachable", "frozen", "disabled", "spec", "undo", "untimed", "bound")


def _odds(k: int, draw: st.DrawFn) -> bool:
    """True with probability 2**-k (hypothesis leans towards early choices otherwise)."""
    return all(draw(st.booleans()) for _ in range(k))


def _and(parts: list[Expr]) -> Expr:
    return reduce(lambda a, b: Binary("&&", a, b), parts) if parts else TRUE


def _eq(name: str, value: Value) -> Expr:
    if isinstance(value, bool):
        return Var(name) if value else Not(Var(name))
    return Binary("==", Var(name), Const(value))


def _text(*parts: Expr | None) -> str:
    """A guard: the conjunction of the parts given."""
    return format_expr(_and([p for p in parts if p is not None]))


@dataclass
class _Gadget:
    """What one gadget put into the model, and the handles an obstacle needs."""

    cost: int
    """The number of steps the intended way to the target takes."""
    target: Expr
    needed: list[str] = field(default_factory=list)
    """Switchable transitions (controlled, effects) on the intended way."""
    moving: list[str] = field(default_factory=list)
    """Variables the intended way changes."""
    unreachable: Expr | None = None
    """A target no step reaches (not caught by the planner's pre-check)."""
    blocker: Expr | None = None
    """A specification, true at the start, that forbids a state on the intended way."""
    undo: tuple[str, str] | None = None
    """(guard, actions) of an automatic transition that falsifies the target at once."""
    timed: list[str] = field(default_factory=list)
    """Local names of effects on the intended way (an obstacle may make one untimed)."""


class _Gadgets:
    """Declares gadgets in one `ModelBuilder`, each in a resource of its own."""

    def __init__(self, draw: st.DrawFn) -> None:
        self.draw = draw
        self.builder = ModelBuilder("long")
        self.untimed: set[str] = set()
        """Full names of effects to declare without a timeout."""
        self.pending: list[tuple[str, str, str, str]] = []
        """(kind, resource, local name, body) of transitions, declared at `build`."""
        self.variables: dict[str, tuple[object, VarKind, Value]] = {}

    def var(self, resource: str, local: str, domain: object, kind: VarKind, init: Value) -> str:
        handle = self.builder.resource(resource)
        declare = {
            VarKind.GOAL: handle.goal,
            VarKind.MEASURED: handle.measured,
            VarKind.ESTIMATED: handle.estimated,
        }[kind]
        declare(local, domain, init)  # type: ignore[arg-type]
        name = f"{resource}.{local}"
        self.variables[name] = (domain, kind, init)
        return name

    def transition(self, kind: str, resource: str, local: str, guard: str, actions: str) -> str:
        self.pending.append((kind, resource, local, f"{guard} / {actions}"))
        return f"{resource}.{local}"

    def build(self) -> Model:
        for kind, resource, local, body in self.pending:
            handle = self.builder.resource(resource)
            name = f"{resource}.{local}"
            if kind == "effect":
                timeout = None if name in self.untimed else self.draw(st.sampled_from([10.0, 2.0]))
                handle.effect(local, body, timeout=timeout)
            elif kind == "automatic":
                handle.automatic(local, body)
            else:
                handle.controlled(local, body)
        return self.builder.build()

    # the gadgets ---------------------------------------------------------------------------

    def counter(self, r: str, enable: Expr | None, budget: int) -> _Gadget:
        draw = self.draw
        n = draw(st.sampled_from([x for x in (4, 3, 5, 6, 2, 7) if x <= budget] or [1]))
        c = self.var(r, "c", range(0, n + 2), VarKind.GOAL, 0)
        inc = self.transition(
            "controlled", r, "inc", _text(Binary("<", Var(c), Const(n)), enable), f"{c} := {c} + 1"
        )
        if _odds(2, draw):
            self.transition("controlled", r, "dec", f"{c} > 0", f"{c} := {c} - 1")
        if _odds(2, draw):
            self.transition("controlled", r, "reset", f"{c} == {n}", f"{c} := 0")
        k = draw(st.sampled_from(range(n, 0, -1)))
        target = _eq(c, k) if draw(st.booleans()) else Binary(">=", Var(c), Const(k))
        j = draw(st.sampled_from(range(1, k))) if k > 1 else None
        return _Gadget(
            cost=k,
            target=target,
            needed=[inc],
            moving=[c],
            unreachable=_eq(c, n + 1),
            blocker=None if j is None else Binary("!=", Var(c), Const(j)),
            undo=(f"{c} == {k}", f"{c} := 0"),
        )

    def tally(self, r: str, enable: Expr | None, budget: int) -> _Gadget:
        draw = self.draw
        n = draw(st.sampled_from([x for x in (3, 4, 2, 5, 1) if x + 2 <= budget] or [1]))
        run = self.var(r, "run", bool, VarKind.GOAL, False)
        c = self.var(r, "c", range(0, n + 2), VarKind.MEASURED, 0)
        start = self.transition(
            "controlled", r, "start", _text(Not(Var(run)), enable), f"{run} := true"
        )
        tick = self.transition("effect", r, "tick", f"{run} && {c} < {n}", f"{c} := {c} + 1")
        stop = self.transition("controlled", r, "stop", run, f"{run} := false")
        k = draw(st.sampled_from(range(n, 0, -1)))
        target = _eq(c, k) if draw(st.booleans()) else _and([_eq(c, k), Not(Var(run))])
        j = draw(st.sampled_from(range(1, k))) if k > 1 else None
        return _Gadget(
            cost=k + 1 + (k < n or target != _eq(c, k)),
            target=target,
            needed=[start, tick, stop],
            moving=[run, c],
            unreachable=_eq(c, n + 1),
            blocker=None if j is None else Binary("!=", Var(c), Const(j)),
            undo=(f"!{run} && {c} == {k}", f"{run} := true"),
            timed=[tick],
        )

    def chain(self, r: str, enable: Expr | None, budget: int) -> _Gadget:
        draw = self.draw
        n = draw(st.sampled_from([x for x in (4, 3, 5, 2) if x <= budget] or [1]))
        kinds = ["controlled"] + [
            draw(st.sampled_from(["controlled", "effect", "controlled", "automatic"]))
            for _ in range(n - 1)
        ]
        var_kind = {
            "controlled": VarKind.GOAL,
            "effect": VarKind.MEASURED,
            "automatic": VarKind.ESTIMATED,
        }
        names = [self.var(r, f"s{i + 1}", bool, var_kind[k], False) for i, k in enumerate(kinds)]
        needed, timed = [], []
        for i, (kind, name) in enumerate(zip(kinds, names, strict=True)):
            before = enable if i == 0 else Var(names[i - 1])
            t = self.transition(
                kind, r, f"step{i + 1}", _text(before, Not(Var(name))), f"{name} := true"
            )
            if kind != "automatic":
                needed.append(t)
            if kind == "effect":
                timed.append(t)
            if kind == "controlled" and _odds(2, draw):
                self.transition("controlled", r, f"undo{i + 1}", name, f"{name} := false")
        k = n if _odds(1, draw) else draw(st.sampled_from(range(n, 0, -1)))
        last = names[k - 1]
        j = draw(st.sampled_from(range(k)))
        undo = None
        if kinds[k - 1] != "effect":
            undo = (last, f"{last} := false")
        return _Gadget(
            cost=k,
            target=Var(last),
            needed=needed,
            moving=names[:k],
            blocker=Not(Var(names[j])),
            undo=undo,
            timed=timed,
        )

    def stage(self, r: str, enable: Expr | None, budget: int) -> _Gadget:
        draw = self.draw
        length = draw(st.sampled_from([x for x in (4, 3, 5) if x - 1 <= budget] or [2]))
        values = list(draw(st.permutations(ENUM_VALUES)))
        path = values[:length]
        s = self.var(r, "s", EnumDomain(tuple(values)), VarKind.GOAL, path[0])
        needed = []
        for i in range(1, length):
            guard = _text(_eq(s, path[i - 1]), enable if i == 1 else None)
            needed.append(
                self.transition("controlled", r, f"to_{path[i]}", guard, f"{s} := {path[i]}")
            )
        if _odds(1, draw):
            back = draw(st.sampled_from(path[1:]))
            self.transition("controlled", r, "back", f"{s} == {back}", f"{s} := {path[0]}")
        k = draw(st.sampled_from(range(length - 1, 0, -1)))
        j = draw(st.sampled_from(range(1, k))) if k > 1 else None
        return _Gadget(
            cost=k,
            target=_eq(s, path[k]),
            needed=needed[:k],
            moving=[s],
            unreachable=_eq(s, values[length]) if length < len(values) else None,
            blocker=None if j is None else Binary("!=", Var(s), Const(path[j])),
            undo=(f"{s} == {path[k]}", f"{s} := {path[0]}"),
        )

    def handshake(self, r: str, enable: Expr | None, budget: int) -> _Gadget:
        draw = self.draw
        cmd = self.var(r, "cmd", bool, VarKind.GOAL, False)
        done = self.var(r, "done", bool, VarKind.MEASURED, False)
        go = self.transition(
            "controlled", r, "go", _text(Not(Var(cmd)), Not(Var(done)), enable), f"{cmd} := true"
        )
        ack = self.transition("effect", r, "ack", f"{cmd} && !{done}", f"{done} := true")
        seen = None
        if budget >= 4 and _odds(1, draw):
            seen = self.var(r, "seen", bool, VarKind.ESTIMATED, False)
            self.transition("automatic", r, "note", f"{done} && !{seen}", f"{seen} := true")
        release = self.transition(
            "controlled",
            r,
            "release",
            _text(Var(cmd), Var(done), None if seen is None else Var(seen)),
            f"{cmd} := false",
        )
        parts: list[Expr] = [Var(done), Not(Var(cmd))]
        target = _and(parts + ([Var(seen)] if seen else []))
        return _Gadget(
            cost=3 + (seen is not None),
            target=target,
            needed=[go, ack, release],
            moving=[cmd, done],
            unreachable=None if seen is None else _and([Var(seen), Not(Var(done))]),
            blocker=Not(_and([Var(cmd), Var(done)])),
            undo=(f"{done} && !{cmd}", f"{cmd} := true"),
            timed=[ack],
        )


Make = Callable[[_Gadgets, str, Expr | None, int], _Gadget]
_MAKERS: dict[str, Make] = {
    "counter": _Gadgets.counter,
    "tally": _Gadgets.tally,
    "chain": _Gadgets.chain,
    "stage": _Gadgets.stage,
    "handshake": _Gadgets.handshake,
}
_SMALLEST = {"counter": 1, "tally": 3, "chain": 1, "stage": 1, "handshake": 3}


@st.composite
def _distractor(draw: st.DrawFn, gadgets: _Gadgets, index: int) -> None:
    """A controlled transition between random values: a shortcut, a detour or nothing."""
    names = sorted(gadgets.variables)
    writable = [n for n in names if gadgets.variables[n][1] is not VarKind.MEASURED]
    if not writable:
        return
    target = draw(st.sampled_from(writable))
    cond = draw(st.sampled_from(names))

    def value(name: str) -> Value:
        domain = gadgets.variables[name][0]
        if domain is bool:
            return draw(st.booleans())
        if isinstance(domain, range):
            return draw(st.sampled_from(list(domain)))
        assert isinstance(domain, EnumDomain)
        return draw(st.sampled_from(domain.values()))

    guard = _text(_eq(cond, value(cond)))
    written = value(target)
    shown = ("true" if written else "false") if isinstance(written, bool) else str(written)
    if _odds(2, draw):
        shown = "?"  # a free choice: the planner picks the value
    gadgets.transition(
        "controlled", target.split(".")[0], f"x{index}", guard, f"{target} := {shown}"
    )


@st.composite
def long_planning_cases(draw: st.DrawFn) -> tuple[Model, PlanningProblem]:
    """A model of 1–3 gadgets and a problem whose plan is typically 5–12 steps long (or,
    with an obstacle, usually none); `max_steps` is `MAX_STEPS`."""
    gadgets = _Gadgets(draw)
    wanted = draw(st.sampled_from([8, 10, 6, 12, 5, 9, 3, 7, 11, 4]))
    made: list[_Gadget] = []
    used = 0
    while used < wanted and len(made) < 3:
        left = min(wanted, LONGEST) - used
        fitting = [k for k in _MAKERS if _SMALLEST[k] <= left]
        if not fitting:
            break
        kind = draw(st.permutations(fitting))[0]
        enable = made[-1].target if made and not _odds(2, draw) else None
        gadget = _MAKERS[kind](gadgets, f"g{len(made)}", enable, left)
        made.append(gadget)
        used += gadget.cost
    for index in range(draw(st.sampled_from([0, 1, 0, 2]))):
        draw(_distractor(gadgets, index))

    # about a third get an obstacle; hypothesis leans towards its first choices, so the
    # intended length (which varies a lot) spreads the choice over all of them
    obstacle = None
    if _odds(1, draw) and not _odds(2, draw):
        obstacle = OBSTACLES[(draw(st.sampled_from(range(len(OBSTACLES)))) + used) % len(OBSTACLES)]
    # a gadget the obstacle applies to
    victims = [g for g in made if _applies(obstacle, g)] or made
    victim = draw(st.sampled_from(victims))
    targets = [g.target for g in made]
    disabled: frozenset[str] = frozenset()
    frozen: frozenset[str] = frozenset()
    if obstacle == "unreachable" and victim.unreachable is not None:
        targets[made.index(victim)] = victim.unreachable
    elif obstacle == "frozen":
        frozen = frozenset({draw(st.sampled_from(victim.moving))})
    elif obstacle == "disabled" and victim.needed:
        disabled = frozenset({draw(st.sampled_from(victim.needed))})
    elif obstacle == "spec" and victim.blocker is not None:
        gadgets.builder.spec("block", format_expr(victim.blocker))
    elif obstacle == "undo" and victim.undo is not None:
        guard, actions = victim.undo
        resource = actions.split(".")[0]
        undo = gadgets.transition("automatic", resource, "undo", guard, actions)
        if _odds(2, draw):  # switched off, it counts neither for urgency nor for stability
            disabled = frozenset({undo})
    elif obstacle == "untimed" and victim.timed:
        gadgets.untimed.add(draw(st.sampled_from(victim.timed)))
    elif obstacle == "bound":
        far = 16
        c = gadgets.var("far", "c", range(0, far + 2), VarKind.GOAL, 0)
        gadgets.transition("controlled", "far", "inc", f"{c} < {far}", f"{c} := {c} + 1")
        targets.append(_eq(c, far))
    elif draw(st.booleans()):
        # a harmless specification: what it forbids is off the way (or not: the oracle says)
        names = sorted(gadgets.variables)
        a, b = draw(st.sampled_from(names)), draw(st.sampled_from(names))
        domain, _, start = gadgets.variables[b]
        other = [v for v in _values(domain) if v != start]
        if other and a != b:
            spec = Not(
                _and([_eq(a, gadgets.variables[a][2]), _eq(b, draw(st.sampled_from(other)))])
            )
            gadgets.builder.spec("aside", format_expr(spec))

    completions: frozenset[str] = frozenset()
    if _odds(2, draw):
        # an operation whose automatic transition must fire once a gadget's target holds
        gadgets.builder.decision("done", "bool", False)
        work = format_expr(draw(st.sampled_from(made)).target)
        gadgets.builder.operation("work", pre="!done", goal=work, effects="done := true")
        completions = frozenset({"op.work"})
        if draw(st.booleans()):
            targets = []  # completing it is the whole problem

    model = gadgets.build()
    if model.all_specs and _odds(1, draw):
        with contextlib.suppress(ModelErrors):
            model = guarded(model)
    initial = model.initial_state()
    if _odds(3, draw):
        # start somewhere else: one variable at a random value
        name = draw(st.sampled_from(sorted(gadgets.variables)))
        initial[name] = draw(st.sampled_from(_values(gadgets.variables[name][0])))
    if len(targets) > 1 and _odds(2, draw):
        targets = targets[1:]  # the later gadgets' targets only
    problem = PlanningProblem(
        initial=initial,
        goal=_and(targets),
        completions=completions,
        disabled=disabled,
        frozen=frozen,
        max_steps=MAX_STEPS,
    )
    return model, problem


def _applies(obstacle: str | None, gadget: _Gadget) -> bool:
    return {
        "unreachable": gadget.unreachable is not None,
        "disabled": bool(gadget.needed),
        "spec": gadget.blocker is not None,
        "undo": gadget.undo is not None,
        "untimed": bool(gadget.timed),
    }.get(obstacle or "", True)


def _values(domain: object) -> list[Value]:
    if domain is bool:
        return [False, True]
    if isinstance(domain, range):
        return list(domain)
    assert isinstance(domain, EnumDomain | BoolDomain | RangeDomain)
    return list(domain.values())
