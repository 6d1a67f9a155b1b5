"""One ad-hoc intention for a goal typed on the command line (`seqplan run --goal EXPR`).

A goal over decision variables is an intention as it stands. A goal that names resource
variables is an operation's goal (operations reach resource states; intentions reach
decision states), so it becomes an ad-hoc operation `reach_goal` with that goal, whose effect
sets a new decision variable `goal_reached`, and the intention `goal` waits for that.
"""

from __future__ import annotations

from dataclasses import replace

from seqplan.domains import BoolDomain
from seqplan.expr import Action, Const, Not, Var, variables_of
from seqplan.model import Intention, Model, Operation, Variable, Variant, VarKind
from seqplan.query import resolve_predicate


def _fresh(name: str, taken: set[str]) -> str:
    candidate, n = name, 2
    while candidate in taken:
        candidate, n = f"{name}_{n}", n + 1
    return candidate


def with_goal_intention(model: Model, text: str, source: str = "--goal") -> tuple[Model, str]:
    """The model with one more intention for `text`, and that intention's name; raises
    `ModelErrors` located in `text` for unknown names or type errors."""
    goal = resolve_predicate(model, text, source)
    names = {i.name for i in model.intentions}
    intention_name = _fresh("goal", names)
    kinds = {model.variables[n].kind for n in variables_of(goal) if n in model.variables}
    if kinds <= {VarKind.DECISION}:
        intention = Intention(intention_name, goal, start=False)
        return replace(model, intentions=(*model.intentions, intention)), intention_name
    taken = set(model.variables) | {op.name for op in model.operations}
    flag = _fresh("goal_reached", taken)
    op_name = _fresh("reach_goal", taken)
    decision = Variable(flag, BoolDomain(), VarKind.DECISION, False)
    operation = Operation(
        op_name,
        pre=Not(Var(flag)),
        variants=(Variant(None, goal, (), (Action(flag, Const(True)),)),),
    )
    intention = Intention(intention_name, Var(flag), start=False, reset=(flag,))
    extended = replace(
        model,
        decisions=(*model.decisions, decision),
        operations=(*model.operations, operation),
        intentions=(*model.intentions, intention),
        forbidden=None,
    )
    return extended, intention_name
