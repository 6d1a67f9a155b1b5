"""Invariant checking: BMC counterexamples, k-induction proofs, explicit search, and agreement."""

from __future__ import annotations

from pathlib import Path

from hypothesis import HealthCheck, given, settings
from oracle import reachable_states
from planning_models import planning_cases

from seqplan import Model, ModelBuilder, load_model, load_model_text
from seqplan.backends.explicit import ExplicitChecker
from seqplan.backends.sat.invariants import SatChecker
from seqplan.expr import Not
from seqplan.model import TransitionKind
from seqplan.planning import PlanningProblem
from seqplan.protocols import Verdict
from seqplan.query import resolve_predicate
from seqplan.system import System, compile_expr

ROOT = Path(__file__).resolve().parent.parent


def counter(top: int):  # type: ignore[no-untyped-def]
    b = ModelBuilder("counter")
    r = b.resource("r")
    r.goal("n", f"0..{top}", 0)
    r.goal("lock", bool, False)
    r.controlled("up", "!lock / n := n + 1")
    r.controlled("close", "n >= 2 / lock := true")
    r.automatic("reset", "lock && n > 0 / n := 0")
    return b.build()


def assert_trace_is_a_run(model, trace, invariant) -> None:  # type: ignore[no-untyped-def]
    """Every step is a successor under urgency and the specifications; the end violates."""
    system = System(model)
    state = trace.initial
    for step in trace.steps:
        t = system.by_name[step.transition]
        if system.enabled_automatic(state):
            assert t.kind is TransitionKind.AUTOMATIC
        assert dict(step.state) in list(system.successors(t, state))
        assert system.specs_hold(step.state)
        state = step.state
    assert not compile_expr(invariant)(state)


def test_bmc_finds_the_shortest_counterexample() -> None:
    model = counter(5)
    invariant = resolve_predicate(model, "r.n < 4")
    sat = SatChecker(model).check_invariant(invariant, max_depth=10)
    assert sat.verdict is Verdict.VIOLATED and sat.method == "bmc"
    assert sat.trace is not None
    assert [s.transition for s in sat.trace.steps] == ["r.up"] * 4
    assert_trace_is_a_run(model, sat.trace, invariant)
    explicit = ExplicitChecker(model).check_invariant(invariant)
    assert explicit.verdict is Verdict.VIOLATED and explicit.trace is not None
    assert len(explicit.trace.steps) == len(sat.trace.steps)


def test_urgency_is_part_of_the_checked_model() -> None:
    b = ModelBuilder("urgent")
    r = b.resource("r")
    r.goal("a", bool, False)
    r.goal("b", bool, False)
    r.controlled("set_a", "!a && !b / a := true")
    r.controlled("set_b", "!b / b := true")
    r.automatic("clear", "a / a := false")
    model = b.build()
    # set_a then set_b would reach a && b, but clear fires first, before any controlled step
    invariant = resolve_predicate(model, "!(r.a && r.b)")
    sat = SatChecker(model).check_invariant(invariant, max_depth=5)
    assert sat.verdict is Verdict.HOLDS and sat.method == "k-induction"
    assert ExplicitChecker(model).check_invariant(invariant).verdict is Verdict.HOLDS
    # and a state that only lasts until the automatic transition fires is still reached
    passing = resolve_predicate(model, "!r.a")
    result = SatChecker(model).check_invariant(passing, max_depth=5)
    assert result.verdict is Verdict.VIOLATED and result.trace is not None
    assert [s.transition for s in result.trace.steps] == ["r.set_a"]


def test_k_induction_proves_an_inductive_invariant() -> None:
    model = counter(5)
    invariant = resolve_predicate(model, "r.lock -> r.n <= 5")
    result = SatChecker(model).check_invariant(invariant, max_depth=10)
    assert result.verdict is Verdict.HOLDS and result.method == "k-induction"


def test_a_non_inductive_invariant_is_unknown_for_sat_and_decided_explicitly() -> None:
    model = load_model(ROOT / "examples" / "conveyor_robot.yaml")
    never_both = next(p for p in model.properties if p.name == "never_both")
    assert never_both.predicate is not None
    sat = SatChecker(model).check_invariant(never_both.predicate, max_depth=6)
    assert sat.verdict is Verdict.UNKNOWN and sat.bound == 6
    explicit = ExplicitChecker(model).check_invariant(never_both.predicate)
    # as many states as the brute-force oracle reaches
    reachable = reachable_states(System(model, spontaneous=True), model.initial_state())
    assert explicit.verdict is Verdict.HOLDS and explicit.bound == len(reachable)


def test_from_any_checks_every_state_that_satisfies_the_specifications() -> None:
    model = counter(3)
    invariant = resolve_predicate(model, "r.n < 3")
    result = SatChecker(model).check_invariant(invariant, from_any=True, max_depth=3)
    assert result.verdict is Verdict.VIOLATED and result.trace is not None
    assert result.trace.steps == ()  # a start state where it fails already
    explicit = ExplicitChecker(model).check_invariant(invariant, from_any=True)
    assert explicit.verdict is Verdict.VIOLATED and explicit.trace is not None
    assert explicit.trace.steps == ()


def test_explicit_search_gives_up_honestly_on_large_models() -> None:
    model = counter(5)
    invariant = resolve_predicate(model, "r.n <= 5")
    result = ExplicitChecker(model, max_states=3).check_invariant(invariant)
    assert result.verdict is Verdict.UNKNOWN


@settings(
    max_examples=150, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(planning_cases())
def test_sat_and_explicit_checkers_agree(case: tuple[Model, PlanningProblem]) -> None:
    """The invariant "the goal never holds" on random models: BMC finds a counterexample
    exactly as long as breadth-first search does; a proof is never contradicted."""
    model, problem = case
    invariant = Not(problem.goal)
    explicit = ExplicitChecker(model).check_invariant(invariant)
    sat = SatChecker(model).check_invariant(invariant, max_depth=8, budget=30.0)
    assert explicit.verdict is not Verdict.UNKNOWN
    if explicit.verdict is Verdict.HOLDS:
        assert sat.verdict is not Verdict.VIOLATED
    else:
        assert explicit.trace is not None
        assert_trace_is_a_run(model, explicit.trace, invariant)
        if len(explicit.trace.steps) <= 8:
            assert sat.verdict is Verdict.VIOLATED and sat.trace is not None
            assert len(sat.trace.steps) == len(explicit.trace.steps)
            assert_trace_is_a_run(model, sat.trace, invariant)
    if sat.verdict is Verdict.HOLDS:
        assert explicit.verdict is Verdict.HOLDS


DEAD_END = """
model: dead_end
resources:
  m:
    estimated: {x: "0..3 = 0", y: "0..5 = 0"}
    controlled:
      x_up: "x < 3 / x := x + 1"
      y_up: "y < 5 && x == 0 / y := y + 1"
"""


def test_a_check_after_a_deeper_one_finds_the_shortest_counterexample_into_a_dead_end() -> None:
    """The unrolling keeps the layers a deeper check encoded; a path that ends where nothing
    can happen any more (x = 3) must still be found at its own length."""
    model = load_model_text(DEAD_END, "dead_end.yaml")
    checker = SatChecker(model)
    deep = checker.check_invariant(resolve_predicate(model, "m.y != 5"), max_depth=10)
    assert deep.verdict is Verdict.VIOLATED and deep.trace is not None
    assert len(deep.trace.steps) == 5
    short = checker.check_invariant(resolve_predicate(model, "m.x != 3"), max_depth=10)
    assert short.verdict is Verdict.VIOLATED and short.trace is not None
    assert [s.transition for s in short.trace.steps] == ["m.x_up"] * 3
