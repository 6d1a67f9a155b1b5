"""Planning problems, plans and what makes a plan valid (SEMANTICS §9).

Every planner (SAT, NuSMV, the brute-force oracle in tests) answers a `PlanningProblem` with
a `PlanResult`; `replay` is the one judge of a plan: each step enabled where it is taken,
automatic transitions first (urgency), the specifications in every state, no frozen variable
changed, and at the end a stable goal and every required completion.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from enum import Enum

from seqplan.domains import Value
from seqplan.expr import TRUE, Expr
from seqplan.model import TransitionKind
from seqplan.system import State, System, compile_expr, reads_of


class Mode(Enum):
    """How a plan is searched for."""

    FAST = "fast"
    """Parallel steps, fewest rounds first, linearized, unneeded steps dropped; not proven
    shortest. What the runtime uses."""
    OPTIMAL = "optimal"
    """The fewest transitions, proven by sequential deepening."""


class PlanStatus(Enum):
    FOUND = "found"
    """A plan that replays to the goal."""
    NO_PLAN = "no_plan"
    """Proven: no plan within the bound (or none at all, by a pre-check)."""
    UNKNOWN = "unknown"
    """The time budget ran out (or the search was cancelled) before an answer."""


@dataclass(frozen=True)
class PlanningProblem:
    """Reach a stable `goal` and fire every transition in `completions`, from `initial`."""

    initial: Mapping[str, Value]
    goal: Expr = TRUE
    completions: frozenset[str] = frozenset()
    """Transitions (operations' automatic transitions) that must fire at some step."""
    completion_choices: tuple[frozenset[str], ...] = ()
    """Groups of transitions of which at least one must fire at some step: a variant
    operation completes with any one of its variants (SEMANTICS §7)."""
    disabled: frozenset[str] = frozenset()
    """Transitions switched off: failed effects, unavailable resources' controlled ones."""
    frozen: frozenset[str] = frozenset()
    """Variables no step may change (monotonicity of decision variables)."""
    max_steps: int = 30
    """Bound: transitions (optimal mode) or rounds (fast mode)."""
    budget: float = 2.0
    """Seconds the planner may take before answering `unknown`."""
    mode: Mode = Mode.FAST


@dataclass(frozen=True)
class PlanStep:
    transition: str
    state: Mapping[str, Value]
    """The state after the transition."""


@dataclass(frozen=True)
class PlanStats:
    mode: Mode
    horizon: int
    """Rounds (fast) or transitions (optimal) of the encoding that answered; a plan of
    fast mode's greedy search counts its steps."""
    seconds: float
    proven_shortest: bool
    backend: str = "sat"
    detail: str = ""
    """How the plan was found, where the mode does not say (fast mode's greedy search)."""


@dataclass(frozen=True)
class Plan:
    initial: Mapping[str, Value]
    steps: tuple[PlanStep, ...]
    depends_on: tuple[frozenset[int], ...] = ()
    """For each step, the earlier steps that must have happened before it (SEMANTICS §9)."""

    @property
    def transitions(self) -> tuple[str, ...]:
        return tuple(step.transition for step in self.steps)

    def states(self) -> list[Mapping[str, Value]]:
        return [self.initial, *(step.state for step in self.steps)]


@dataclass(frozen=True)
class PlanResult:
    status: PlanStatus
    stats: PlanStats
    plan: Plan | None = None
    reason: str = ""
    """Why there is no plan or no answer, in words."""


@dataclass(frozen=True)
class Replay:
    """The verdict of replaying a plan: `ok`, or the first step that fails and why."""

    ok: bool
    failed_step: int | None = None
    reason: str = ""


def replay(
    system: System, problem: PlanningProblem, steps: Sequence[PlanStep], *, trusted: int = 0
) -> Replay:
    """Judge a plan under the runner's one-transition-at-a-time semantics.

    The first `trusted` steps are taken as already judged (a plan shortened after them).
    """
    state: State = problem.initial
    if not trusted and not system.specs_hold(state):
        names = ", ".join(s.name for s in system.violated_specs(state))
        return Replay(False, None, f"the initial state violates {names}")
    fired: set[str] = set()
    for index, step in enumerate(steps):
        failure = "" if index < trusted else _step_failure(system, problem, state, step)
        if failure:
            return Replay(False, index, failure)
        fired.add(step.transition)
        state = step.state
    goal = compile_expr(problem.goal)
    if not goal(state):
        return Replay(False, None, "the goal does not hold at the end")
    falsifiers = system.falsifiers(goal, state, problem.disabled)
    if falsifiers:
        names = ", ".join(t.name for t in falsifiers)
        return Replay(False, None, f"the goal is not stable at the end: {names} would falsify it")
    missing = sorted(problem.completions - fired)
    if missing:
        return Replay(False, None, f"never fired: {', '.join(missing)}")
    for choice in problem.completion_choices:
        if not choice & fired:
            return Replay(False, None, f"never fired any of: {', '.join(sorted(choice))}")
    return Replay(True)


def _step_failure(system: System, problem: PlanningProblem, state: State, step: PlanStep) -> str:
    transition = system.by_name.get(step.transition)
    if transition is None:
        return f"{step.transition} is not a transition the planner may take"
    if transition.name in problem.disabled:
        return f"{transition.name} is switched off"
    if transition.kind is not TransitionKind.AUTOMATIC:
        urgent = system.enabled_automatic(state, problem.disabled)
        if urgent:
            return f"{urgent[0].name} is enabled and must fire before {transition.name}"
    after = dict(step.state)
    if after not in list(system.successors(transition, state)):
        return f"{transition.name} cannot lead to the recorded state from here"
    changed = [name for name in problem.frozen if after[name] != state[name]]
    if changed:
        return f"{transition.name} changes the frozen variable {changed[0]}"
    # the state before satisfied every specification: only those the step touches can break
    for spec, check in system.specs_touching(transition.transition.writes):
        if not check(after):
            return f"{transition.name} leads into a state that violates {spec.name}"
    return ""


def dependencies(system: System, transitions: Sequence[str]) -> tuple[frozenset[int], ...]:
    """The partial order of SEMANTICS §9: step j waits for an earlier step i when i writes
    what j reads or writes, or reads what j writes; reads include the variables of every
    specification the step's writes touch, those of every automatic transition that reads
    what the step writes (taking two such steps in the other order could enable an
    automatic transition the plan never meets: it fires at once), and on a guarded model
    those of the forbidden set's parts the step writes into (`System.reads`)."""
    spec_vars = system.spec_variables
    automatic_reads = [reads_of(a.transition) for a in system.automatic]
    reads: list[frozenset[str]] = []
    writes: list[frozenset[str]] = []
    for name in transitions:
        t = system.by_name[name].transition
        written = t.writes
        touched = [v for v in spec_vars if v & written]
        touched += [v for v in automatic_reads if v & written]
        reads.append(system.reads(t).union(*touched))
        writes.append(written)
    result = []
    for j in range(len(transitions)):
        result.append(
            frozenset(
                i for i in range(j) if writes[i] & (reads[j] | writes[j]) or reads[i] & writes[j]
            )
        )
    return tuple(result)


def rounds(depends_on: Sequence[frozenset[int]]) -> int:
    """The length of the longest chain of dependent steps: how many rounds a plan takes
    when every step runs as soon as the steps it waits for have."""
    depth: list[int] = []
    for waits in depends_on:
        depth.append(1 + max((depth[i] for i in waits), default=0))
    return max(depth, default=0)
