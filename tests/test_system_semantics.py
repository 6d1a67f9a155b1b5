"""`System` compiles the meaning `seqplan.semantics` defines; on random models they agree.

Random models (`model_strategies.models()`, every kind of variable, transition and action,
free choices and operations included) and random states, each a value from every variable's
domain, whether reachable or not: every transition has the same successors in `System` as in
`semantics.successors`, and every compiled guard, right-hand side and specification has the
value `semantics.evaluate` gives. On a guarded model `System` also keeps every successor of
a controlled transition out of the forbidden set.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Mapping

from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from model_strategies import GeneratedModel, models

from seqplan import Model, ModelBuilder, ModelErrors
from seqplan.backends.guards import guarded
from seqplan.domains import Value
from seqplan.expr import Expr
from seqplan.model import TransitionKind
from seqplan.semantics import evaluate, holds, successors
from seqplan.system import CompiledTransition, System, compile_expr

RANDOM = settings(
    max_examples=100,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
Frozen = frozenset[tuple[str, str, Value]]


def frozen(states: Iterable[Mapping[str, Value]]) -> set[Frozen]:
    """States as comparable values; the type is kept, so `1` and `true` stay apart."""
    return {frozenset((k, type(v).__name__, v) for k, v in s.items()) for s in states}


def random_states(model: Model) -> st.SearchStrategy[list[dict[str, Value]]]:
    state = st.fixed_dictionaries(
        {name: st.sampled_from(v.domain.values()) for name, v in model.variables.items()}
    )
    return st.lists(state, min_size=1, max_size=8)


def every_system(model: Model) -> System:
    """Every transition: maintenance ones and untimed effects included."""
    return System(model, maintenance=True, spontaneous=True)


def expressions(model: Model) -> list[Expr]:
    """Every guard, right-hand side and specification of the model."""
    found: list[Expr] = [s.predicate for s in model.all_specs]
    for t in every_system(model).transitions:
        found.append(t.transition.guard)
        found += [a.value for a in t.transition.actions if a.value is not None]
    return found


def same_value(compiled: Value, expected: Value) -> bool:
    return type(compiled) is type(expected) and compiled == expected


@RANDOM
@given(models(), st.data())
def test_system_successors_are_those_of_semantics(
    generated: GeneratedModel, data: st.DataObject
) -> None:
    model = generated.model
    system = every_system(model)
    assert system.forbidden is None
    for state in data.draw(random_states(model)):
        for t in system.transitions:
            expected = successors(t.transition, state, system.domains)
            assert frozen(system.successors(t, state)) == frozen(expected), (t.name, state)


@RANDOM
@given(models(), st.data())
def test_compiled_expressions_evaluate_as_semantics(
    generated: GeneratedModel, data: st.DataObject
) -> None:
    model = generated.model
    exprs = expressions(model)
    compiled = [compile_expr(e) for e in exprs]
    for state in data.draw(random_states(model)):
        for expr, function in zip(exprs, compiled, strict=True):
            assert same_value(function(state), evaluate(expr, state)), (expr, state)


def guarded_successors(
    model: Model, t: CompiledTransition, state: Mapping[str, Value]
) -> list[dict[str, Value]]:
    """What a guarded model's transition may do, by `semantics`: its own successors, for a
    controlled transition only those that do not end in the forbidden set (SEMANTICS §6)."""
    assert model.forbidden is not None
    transition = t.transition
    checked = transition.kind is TransitionKind.CONTROLLED
    domains = {name: v.domain for name, v in model.variables.items()}
    return [
        after
        for after in successors(transition, state, domains)
        if not (checked and holds(model.forbidden, after))
    ]


@settings(RANDOM, max_examples=60)
@given(models(), st.data())
def test_a_guarded_system_adds_the_extracted_guards_and_the_forbidden_set(
    generated: GeneratedModel, data: st.DataObject
) -> None:
    try:
        model = guarded(generated.model)
    except ModelErrors:  # the world alone can break a specification: no guarded model
        assume(False)
        raise
    system = every_system(model)
    for state in data.draw(random_states(model)):
        for t in system.transitions:
            expected = guarded_successors(model, t, state)
            assert frozen(system.successors(t, state)) == frozen(expected), (t.name, state)


def chosen_place() -> Model:
    """SEMANTICS §6's belt and robot, with the robot's next place a free choice: guard
    extraction extends `start`'s guard and forbids choosing the belt while it runs."""
    b = ModelBuilder("chosen_place")
    conveyor = b.resource("conveyor")
    conveyor.goal("motor", bool, False)
    conveyor.controlled("start", "!motor / motor := true")
    conveyor.controlled("stop", "motor / motor := false")
    robot = b.resource("robot")
    robot.goal("ref", "{home, conveyor, bin}", "home")
    robot.measured("act", "{home, conveyor, bin}", "home")
    robot.controlled("choose", "act == ref / ref := ?")
    robot.effect("reach", "act != ref / act := ref")
    b.spec("no_motor_near_robot", "!(conveyor.motor && robot.act == conveyor)")
    return guarded(b.build())


def test_a_guarded_system_on_every_state_of_a_small_cell() -> None:
    model = chosen_place()
    system = every_system(model)
    domains = system.domains
    cut: set[str] = set()
    for values in itertools.product(*(d.values() for d in domains.values())):
        state = dict(zip(domains, values, strict=True))
        for t in system.transitions:
            expected = guarded_successors(model, t, state)
            assert frozen(system.successors(t, state)) == frozen(expected), (t.name, state)
            if len(list(successors(t.transition, state, domains))) > len(expected):
                cut.add(t.name)
    # a deterministic step and a free choice were both kept out, somewhere
    assert cut == {"conveyor.start", "robot.choose"}
