"""The one meaning of evaluate, enabled and successors (SEMANTICS §2), on hand-written cases."""

from __future__ import annotations

from seqplan import Model, ModelBuilder
from seqplan.domains import Domain, Value
from seqplan.expr import Binary, Name, Not, format_expr
from seqplan.parser import parse_predicate
from seqplan.semantics import evaluate, holds, is_enabled, successors


def cell() -> tuple[Model, dict[str, Domain], dict[str, Value]]:
    b = ModelBuilder("cell")
    r = b.resource("r")
    r.goal("x", "0..2", 2)
    r.goal("y", "0..2", 0)
    r.goal("on", bool, True)
    r.goal("pos", "{a, b, c}", "a")
    r.controlled("inc", "/ x := x + 1")
    r.controlled("swap", "/ x := y, y := x")
    r.controlled("set_on", "/ on := true")
    r.controlled("choose", "on / pos := ?")
    r.controlled("both", "/ on := ?, x := 0")
    model = b.build()
    domains = {name: v.domain for name, v in model.variables.items()}
    return model, domains, model.initial_state()


def test_arithmetic_leaving_the_range_is_not_enabled() -> None:
    model, domains, state = cell()
    assert not is_enabled(model.transition("r.inc"), state, domains)  # x = 2 is the top
    lower = {**state, "r.x": 1}
    assert list(successors(model.transition("r.inc"), lower, domains)) == [{**lower, "r.x": 2}]


def test_actions_read_the_state_before_the_transition() -> None:
    model, domains, state = cell()
    (after,) = successors(model.transition("r.swap"), state, domains)
    assert (after["r.x"], after["r.y"]) == (0, 2)


def test_a_transition_that_changes_nothing_is_not_enabled() -> None:
    model, domains, state = cell()
    assert holds(model.transition("r.set_on").guard, state)
    assert not is_enabled(model.transition("r.set_on"), state, domains)


def test_free_choice_is_one_successor_per_value_that_changes_the_state() -> None:
    model, domains, state = cell()
    after = list(successors(model.transition("r.choose"), state, domains))
    assert sorted(s["r.pos"] for s in after) == ["b", "c"]  # pos := a would change nothing
    both = list(successors(model.transition("r.both"), state, domains))
    assert sorted((s["r.on"], s["r.x"]) for s in both) == [(False, 0), (True, 0)]
    assert not is_enabled(model.transition("r.choose"), {**state, "r.on": False}, domains)


def test_operators_evaluate_as_written() -> None:
    b = ModelBuilder("m").decision("x", "0..5", 3).decision("f", bool, False)
    m = b.verify("p", invar="x - 1 == 2 && (f -> x > 9) && !(f <-> true) && x + 2 >= 5").build()
    assert m.properties[0].predicate is not None
    assert evaluate(m.properties[0].predicate, m.initial_state()) is True


def test_precedence_loosest_to_tightest() -> None:
    assert parse_predicate("a || b && c") == Binary(
        "||", Name("a"), Binary("&&", Name("b"), Name("c"))
    )
    assert parse_predicate("a -> b -> c") == Binary(
        "->", Name("a"), Binary("->", Name("b"), Name("c"))
    )
    assert parse_predicate("a <-> b <-> c") == Binary(
        "<->", Binary("<->", Name("a"), Name("b")), Name("c")
    )
    assert parse_predicate("a -> b <-> c") == Binary(
        "->", Name("a"), Binary("<->", Name("b"), Name("c"))
    )
    # ! binds looser than a comparison: !a == b is !(a == b)
    assert parse_predicate("!a == b") == Not(Binary("==", Name("a"), Name("b")))
    assert format_expr(parse_predicate("!(a == b)")) == "!(a == b)"
    assert format_expr(parse_predicate("(a || b) && c")) == "(a || b) && c"
    assert format_expr(parse_predicate("x - (y - 1) < 2")) == "x - (y - 1) < 2"
