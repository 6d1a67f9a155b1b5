"""Random runs for the engine's property test: a planner model, an intention, delays, a seed.

The models are the planner's (`planning_models.planning_cases`), run from their initial state
with the problem's goal as an intention: an ad-hoc one (`seqplan.adhoc.with_goal_intention`,
so the engine plans the operation `reach_goal`), or, when the model has the operation `work`,
sometimes the model intention `finish: done`, started by the model (`start: true`). The plant
gets random effect delays (`delays: {default, jitter, effects}`) and a seed and, where asked,
faults: effects that fail (`drop`, `delay` past the timeout) or that the world does out of
the plan's order (`do`).

Also here, independent of the engine: whether the engine must bring a run to `done` (the
brute-force oracle finds a plan for the engine's first transition problem, and the world is
a deterministic reply to the controller), and the triggers of the engine bugs still known.
"""

from __future__ import annotations

import itertools
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass, field, replace

from hypothesis import reject
from hypothesis import strategies as st
from oracle import key_of, shortest_plan
from planning_models import planning_cases

from seqplan.adhoc import with_goal_intention
from seqplan.backends.guards import extract_guards, guarded
from seqplan.domains import Value
from seqplan.errors import ModelErrors
from seqplan.expr import TRUE, Var, format_expr
from seqplan.model import Intention, Model, TransitionKind
from seqplan.planning import PlanningProblem
from seqplan.runtime.stepping import settle
from seqplan.system import System

ATTEMPTS = 8
"""Models drawn for one case at most (each draw takes much of hypothesis' buffer)."""
MAX_REACHABLE = 4000
"""Above this many reachable states a model is not classified (it is then never in part 3)."""

State = dict[str, Value]


@dataclass(frozen=True)
class Delays:
    """The fault script's `delays:` (seconds)."""

    default: float
    jitter: float
    effects: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class EngineCase:
    model: Model
    """The model with its intention, before guard extraction (`run_scenario` extracts)."""
    intention: str
    intents: tuple[str, ...]
    """What `run_scenario` starts; empty when the model starts its intention itself."""
    operation: str
    """The operation the engine's first transition plan completes."""
    goal: str
    delays: Delays
    faults: tuple[str, ...]
    """Fault lines of the script, like `{at: 1s, drop: m.t3, for: 3s}`."""
    seed: int
    commands: tuple[str, ...] = ()
    """Operator command lines, like `{at: 1s, hold: work}`."""

    @property
    def command_script(self) -> str:
        """The command script's text, for `run_scenario(commands=...)` ("" for none)."""
        if not self.commands:
            return ""
        return "commands:\n" + "".join(f"  - {line}\n" for line in self.commands)

    @property
    def script(self) -> str:
        """The fault script's text, for `run_scenario(faults=...)`."""
        d = self.delays
        text = f"delays: {{default: {_millis(d.default)}, jitter: {d.jitter}"
        if d.effects:
            each = ", ".join(f"{e}: {_millis(s)}" for e, s in d.effects.items())
            text += f", effects: {{{each}}}"
        text += "}\n"
        if self.faults:
            text += "faults:\n" + "".join(f"  - {f}\n" for f in self.faults)
        return text

    def describe(self) -> str:
        """Enough to rerun the case by hand: the model in the project's YAML, the intention,
        the fault script and the seed."""
        from seqplan.writer import dump_model

        return (
            f"{dump_model(self.model)}\n# intention {self.intention} (goal {self.goal}, "
            f"operation {self.operation}); seed {self.seed}; faults:\n{self.script}"
            f"# commands:\n{self.command_script}"
        )


def _millis(seconds: float) -> str:
    return f"{round(seconds * 1000)}ms"


@st.composite
def delays(draw: st.DrawFn, effects: list[str]) -> Delays:
    """From 50 ms to far beyond the timeouts (the plant caps each delay at 0.8 × timeout)."""
    default = draw(st.sampled_from([0.05, 0.3, 0.9, 2.5, 7.0]))
    jitter = draw(st.sampled_from([0.0, 0.3, 0.6, 0.95]))
    each: dict[str, float] = {}
    some: bool = draw(st.booleans())
    if effects and some:
        chosen: list[str] = draw(
            st.lists(st.sampled_from(effects), min_size=1, max_size=2, unique=True)
        )
        for effect in chosen:
            each[effect] = draw(st.sampled_from([0.01, 0.5, 1.2, 9.0]))
    return Delays(default, jitter, each)


@st.composite
def failures(draw: st.DrawFn, effects: Mapping[str, str]) -> tuple[str, ...]:
    """Sometimes faults (`effects`: name → guard text): an effect dropped (for a while or
    for good) or delayed past its timeout, or done by the world out of the plan's order, the
    moment its guard holds (even while the plant starts) or at some time (what guard
    extraction must be ready for)."""
    if not effects or not draw(st.booleans()):
        return ()
    found = []
    for _ in range(draw(st.integers(1, 3))):
        effect = draw(st.sampled_from(sorted(effects)))
        at = _millis(draw(st.sampled_from([0.0, 0.2, 1.0, 4.0])))
        kind = draw(st.sampled_from(["drop", "delay", "do at once", "do at"]))
        if kind == "drop":
            lasting = draw(st.sampled_from(["", ", for: 3s", ", for: 15s"]))
            found.append(f"{{at: {at}, drop: {effect}{lasting}}}")
        elif kind == "delay":
            found.append(f"{{at: {at}, delay: {effect}, by: 12s}}")
        elif kind == "do at once":
            found.append(f'{{when: "{effects[effect]}", do: {effect}}}')
        else:
            found.append(f"{{at: {at}, do: {effect}}}")
    return tuple(found)


def _guarded(model: Model) -> Model | None:
    """The model with its extracted guards, or None where extraction fails (a forbidden
    initial state)."""
    try:
        return guarded(model)
    except ModelErrors:
        return None


def has_extracted_guards(model: Model) -> bool:
    """Whether guard extraction restricts some controlled transition of the model."""
    return any(g.extra != TRUE for g in extract_guards(model).guards)


@st.composite
def operator_commands(draw: st.DrawFn, model: Model, operation: str) -> tuple[str, ...]:
    """Sometimes an operator's commands at random times: holds and releases of the
    operation, a pause and a resume, a clear of an effect, a correction of a decision
    variable (what a person may do at any moment; none may break a specification)."""
    if not draw(st.booleans()):
        return ()
    effects = sorted(t.name for t in model.all_transitions if t.kind is TransitionKind.EFFECT)
    decisions = [d for d in model.decisions if d.name != "done"]
    kinds = ["hold", "release", "pause", "resume"]
    kinds += ["clear"] if effects else []
    kinds += ["correct"] if decisions else []
    found = []
    for _ in range(draw(st.integers(1, 4))):
        at = _millis(draw(st.sampled_from([0.1, 0.5, 1.0, 3.0, 8.0])))
        kind = draw(st.sampled_from(kinds))
        if kind in ("hold", "release"):
            found.append(f"{{at: {at}, {kind}: {operation}}}")
        elif kind in ("pause", "resume"):
            found.append(f"{{at: {at}, {kind}: cell}}")
        elif kind == "clear":
            found.append(f"{{at: {at}, clear: {draw(st.sampled_from(effects))}}}")
        else:
            variable = draw(st.sampled_from(decisions))
            value = draw(st.sampled_from(variable.domain.values()))
            shown = "true" if value is True else "false" if value is False else value
            found.append(f"{{at: {at}, correct: {{{variable.name}: {shown}}}}}")
    return tuple(found)


@st.composite
def engine_cases(
    draw: st.DrawFn, *, with_failures: bool = False, with_commands: bool = False
) -> EngineCase:
    """A planner model with an intention for its goal. Models whose guard extraction fails
    (a forbidden initial state) are drawn again, a few times, then rejected. Only half the
    planner's models have a resource specification, and in fewer still does guard extraction
    add a guard, so a third of the cases insist on a specification and a third on an
    extracted guard (drawing again, up to a point)."""
    want = draw(st.sampled_from(["anything", "a specification", "an extracted guard"]))
    for attempt in range(ATTEMPTS):
        last = attempt == ATTEMPTS - 1
        model, problem = draw(planning_cases())
        if want != "anything" and not model.all_specs and not last:
            continue
        case = _with_intention(draw, model, problem)
        ready = None if case is None else _guarded(case[0])
        if ready is None:
            continue
        if want == "an extracted guard" and not has_extracted_guards(ready) and not last:
            continue
        break
    else:
        reject()
    assert case is not None
    model, intention, intents, operation, goal = case
    effects = {
        t.name: format_expr(t.guard)
        for t in model.all_transitions
        if t.kind is TransitionKind.EFFECT
    }
    chosen = draw(delays(list(effects)))
    faults = draw(failures(effects)) if with_failures else ()
    seed = draw(st.integers(0, 2**16))
    commands = draw(operator_commands(model, operation)) if with_commands else ()
    return EngineCase(model, intention, intents, operation, goal, chosen, faults, seed, commands)


def _with_intention(
    draw: st.DrawFn, model: Model, problem: PlanningProblem
) -> tuple[Model, str, tuple[str, ...], str, str] | None:
    has_work = any(op.name == "work" for op in model.operations)
    if has_work and (problem.goal == TRUE or draw(st.booleans())):
        finish = Intention("finish", Var("done"), start=True)
        return replace(model, intentions=(finish,)), "finish", (), "work", "done"
    if problem.goal == TRUE:
        return None
    text = format_expr(problem.goal)
    extended, name = with_goal_intention(model, text)
    return extended, name, (name,), "reach_goal", text


# when the engine must reach done -------------------------------------------------------------


def first_problem(model: Model, operation: str) -> PlanningProblem:
    """The engine's first transition problem, written from SEMANTICS §9 (not taken from the
    engine): the operation completes, the decision variables that no executing operation
    writes are frozen, within the model's step bound. It starts where the runner is when the
    first plan is asked for: the model's initial state after the automatic transitions that
    are enabled there have fired, before any plan and so in the runner's order (`settle`,
    SEMANTICS §8 step 2; a plan cannot choose for them, it comes later)."""
    op = next(o for o in model.operations if o.name == operation)
    written = {a.target for v in op.variants for a in v.effects}
    system = System(model)
    start = settle(system, model.initial_state(), None, model.defaults.livelock_bound)
    return PlanningProblem(
        initial=start.state,
        goal=TRUE,
        completions=frozenset(t.name for t in op.transitions()),
        frozen=frozenset(d.name for d in model.decisions) - written,
        max_steps=model.defaults.max_steps,
    )


def oracle_finds_plan(model: Model, operation: str) -> bool:
    """Breadth-first search (`oracle.shortest_plan`) finds a plan within the model's bound,
    or none is needed: the operation's completion already fired while the runner started up
    (an operation's automatic transition fires whenever it is enabled, SEMANTICS §7), which
    shows in the decision variables it writes. `model` is guarded: the engine takes no
    controlled step its extracted guard forbids."""
    problem = first_problem(model, operation)
    op = next(o for o in model.operations if o.name == operation)
    initial = model.initial_state()
    written = {a.target for v in op.variants for a in v.effects}
    if any(problem.initial[d] != initial[d] for d in written):
        return True
    return shortest_plan(System(model), problem) is not None


def reachable(system: System, start: State) -> list[State] | None:
    """Every state the open loop reaches from `start` (`System.moves`: urgency, the
    specifications, the extracted guards), or None above `MAX_REACHABLE` states."""
    seen = {key_of(system, start)}
    found = [start]
    queue = deque([start])
    while queue:
        state = queue.popleft()
        for _, after in system.moves(state):
            key = key_of(system, after)
            if key not in seen:
                if len(seen) >= MAX_REACHABLE:
                    return None
                seen.add(key)
                found.append(after)
                queue.append(after)
    return found


def world_of(model: Model) -> tuple[System, list[State] | None]:
    """`model` (guarded) as the plant runs it, and its reachable states."""
    system = System(model, spontaneous=True)
    return system, reachable(system, model.initial_state())


def deterministic_world(system: System, states: list[State] | None) -> bool:
    """The world has no choice to make: no effect has a free action `x := ?`, and in every
    reachable state at most one effect is enabled. (The plant reads the controller's memory,
    so the controller's own choices are no choice of the world's.)"""
    if states is None:
        return False
    world = [t for t in system.transitions if t.kind is TransitionKind.EFFECT]
    if any(t.free for t in world):
        return False
    return all(sum(1 for t in world if system.enabled(t, s)) <= 1 for s in states)


# where the runner's choices matter (once the triggers of bugs 1 and 3) ------------------------


def automatic_race(system: System, states: list[State] | None) -> tuple[str, str] | None:
    """A reachable state where two automatic transitions are enabled and one disables the
    other: a plan may fire either first (SEMANTICS §9, urgency), and the runner must go by
    the plan's order, not by the model's (bug 1)."""
    for state in states or []:
        enabled = [t for t in system.automatic if system.enabled(t, state)]
        for a in enabled:
            for after in system.successors(a, state):
                for b in enabled:
                    if b is not a and not system.enabled(b, after):
                        return a.name, b.name
    return None


def automatic_free_choice(system: System, states: list[State] | None) -> str | None:
    """An automatic transition with a free action `x := ?` that is enabled in a reachable
    state: the runner chooses its value, as the plan recorded it or, where no plan step
    covers it, one that lets the automatic transitions rest (bug 3)."""
    for t in system.automatic:
        if t.free and any(system.enabled(t, state) for state in states or []):
            return t.name
    return None


MAX_STATES = 20_000
"""Above this many states (the product of the domains) `forbidden_states` gives up."""


def forbidden_states(model: Model) -> set[tuple[Value, ...]] | None:
    """SEMANTICS §6's Bad, by explicit search over every state (not the BDDs of guard
    extraction): the states that violate a resource specification, and, to a fixed point,
    those where some uncontrollable transition (automatic, effect, an operation's
    completion) can lead into Bad. Keys in `System.variables` order; None above
    `MAX_STATES` states."""
    if model.state_space_size() > MAX_STATES:
        return None
    system = System(model, spontaneous=True)
    if not system.specs:
        return set()
    names = system.variables
    domains = [system.domains[n].values() for n in names]
    states = [dict(zip(names, values, strict=True)) for values in itertools.product(*domains)]
    bad = {key_of(system, s) for s in states if system.violated_specs(s)}
    world = [t for t in system.transitions if t.kind is not TransitionKind.CONTROLLED]
    grown = True
    while grown:
        grown = False
        for state in states:
            key = key_of(system, state)
            if key in bad:
                continue
            if any(key_of(system, a) in bad for t in world for a in system.successors(t, state)):
                bad.add(key)
                grown = True
    return bad


def automatic_cycle(system: System, states: list[State] | None) -> bool:
    """Automatic transitions alone can go round in a circle from some reachable state: a
    livelock the runner must report (SEMANTICS §8 step 2), whichever order it fires them in."""
    succ: dict[tuple[Value, ...], list[tuple[Value, ...]]] = {}
    pending = [key_of(system, s) for s in states or []]
    while pending:
        key = pending.pop()
        if key in succ:
            continue
        state = dict(zip(system.variables, key, strict=True))
        succ[key] = [
            key_of(system, after) for t in system.automatic for after in system.successors(t, state)
        ]
        pending.extend(succ[key])
    white, grey, black = 0, 1, 2
    colour = dict.fromkeys(succ, white)
    for root in succ:
        if colour[root] != white:
            continue
        colour[root] = grey
        stack = [(root, iter(succ[root]))]
        while stack:
            node, children = stack[-1]
            child = next(children, None)
            if child is None:
                colour[node] = black
                stack.pop()
            elif colour[child] == grey:
                return True
            elif colour[child] == white:
                colour[child] = grey
                stack.append((child, iter(succ[child])))
    return False
