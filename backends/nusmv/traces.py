"""NuSMV's paths (from pynusmv's trace objects or a NuSMV executable) in the model's terms.

A path arrives as steps of (inputs, state) in SMV identifiers and NuSMV's value syntax; it
leaves as a `Plan`: the model's variable names and values, and for each step the transition
whose input was true (or `NO_TRANSITION` where the state stays because nothing can happen).
Traces only name what changed in a step, so each state is completed from the one before.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from seqplan.backends.smv.generate import NO_TRANSITION, SmvModel
from seqplan.domains import Value
from seqplan.expr import Expr
from seqplan.lassos import holds_on_lasso
from seqplan.planning import Plan, PlanStep
from seqplan.system import State, System, compile_expr
from seqplan.temporal import Formula

RawStep = tuple[Mapping[str, str], Mapping[str, str]]


@dataclass(frozen=True)
class Lasso:
    """A path; with `loop_start`, an infinite one: its last state is state `loop_start`
    again, and the steps from there on repeat for ever (LTL and EG counterexamples)."""

    plan: Plan
    loop_start: int | None = None


def to_lasso(smv: SmvModel, steps: Sequence[RawStep], *, loops: bool = True) -> Lasso:
    """The path; with `loops`, a last state seen before closes a loop (NuSMV's BDD paths
    mark a lasso that way)."""
    variables = dict(smv.variables)
    transitions = {ident: name for name, ident in smv.transitions}
    state: dict[str, Value] = {}
    states: list[dict[str, Value]] = []
    taken: list[str] = []
    for index, (inputs, values) in enumerate(steps):
        for name, ident in variables.items():
            if ident in values:
                state[name] = smv.value_of(name, values[ident])
        missing = [name for name in variables if name not in state]
        if missing:
            raise ValueError(f"the trace gives no value for {', '.join(missing)}")
        states.append(dict(state))
        if index:
            fired = [transitions[i] for i, v in inputs.items() if i in transitions and v == "TRUE"]
            taken.append(fired[0] if fired else NO_TRANSITION)
    loop_start = None
    if loops and states[-1] in states[:-1]:
        loop_start = states.index(states[-1])
    plan = Plan(states[0], tuple(PlanStep(t, s) for t, s in zip(taken, states[1:], strict=True)))
    return Lasso(plan, loop_start)


def close_loop(system: System, lasso: Lasso, loop: int | None) -> Lasso:
    """A BMC lasso ends in the state whose successor is state `loop`: add that step, with
    the transition that takes it (NuSMV's BMC traces do not say)."""
    if loop is None:
        return lasso
    states = lasso.plan.states()
    last, target = states[-1], dict(states[loop])
    if last == target:
        return Lasso(lasso.plan, loop)
    steps = (*lasso.plan.steps, PlanStep(_transition_between(system, last, target), target))
    return Lasso(Plan(lasso.plan.initial, steps), loop)


def _transition_between(system: System, before: State, after: Mapping[str, Value]) -> str:
    wanted = dict(after)
    return next((t.name for t, found in system.moves(before) if found == wanted), NO_TRANSITION)


def shortest_lasso(lasso: Lasso, formula: Formula, fairness: Sequence[Expr]) -> Lasso:
    """The shortest lasso inside an LTL counterexample that still is one.

    NuSMV's BDD lassos are read without its tableau variables, so their loops often go
    round more than once (and BMC's are shortest only in length, not in loop). Any state
    the path visits twice closes a shorter lasso with the same steps; it is kept if the
    formula still fails on it and its loop still meets every fairness assumption."""
    if lasso.loop_start is None:
        return lasso
    states = lasso.plan.states()
    fair = [compile_expr(f) for f in fairness]
    for end in range(1, len(states)):
        for start in range(end):
            if states[start] != states[end] or (start, end) == (lasso.loop_start, len(states) - 1):
                continue
            loop = states[start:end]
            if not all(any(f(s) for s in loop) for f in fair):
                continue
            if not holds_on_lasso(formula, states[: end + 1], start):
                plan = Plan(lasso.plan.initial, lasso.plan.steps[:end])
                return Lasso(plan, start)
    return lasso
