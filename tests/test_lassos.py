"""LTL on lassos (`seqplan.lassos`) against the LTL tableau of the explicit-state oracle, and
counterexamples made shorter (`shortest_lasso`) that still are counterexamples."""

from __future__ import annotations

from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from temporal_oracle import Kripke, formulas, ltl_check

from seqplan import load_model
from seqplan.backends.nusmv.checker import NusmvChecker
from seqplan.backends.nusmv.traces import Lasso, shortest_lasso
from seqplan.domains import Value
from seqplan.expr import Binary, Const, Expr, Var
from seqplan.lassos import holds_on_lasso
from seqplan.planning import Plan, PlanStep
from seqplan.temporal import Formula

ROOT = Path(__file__).resolve().parent.parent
ATOMS: list[Expr] = [Var("p"), Var("q"), Binary("<=", Var("i"), Const(1))]


@st.composite
def lassos(draw: st.DrawFn) -> tuple[list[dict[str, Value]], int]:
    """States 0..n-1 (`i` is the position), then state `loop` again."""
    n = draw(st.integers(1, 7))
    states: list[dict[str, Value]] = [
        {"i": i, "p": draw(st.booleans()), "q": draw(st.booleans())} for i in range(n)
    ]
    loop = draw(st.integers(0, n - 1))
    return [*states, states[loop]], loop


@settings(
    max_examples=300, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck)
)
@given(lassos(), formulas(ATOMS, "ltl", 4))
def test_ltl_on_a_lasso_agrees_with_the_tableau(
    lasso: tuple[list[dict[str, Value]], int], formula: Formula
) -> None:
    states, loop = lasso
    n = len(states) - 1
    structure = Kripke(
        ("i", "p", "q"),
        tuple((s["i"], s["p"], s["q"]) for s in states[:n]),
        tuple((i + 1,) if i + 1 < n else (loop,) for i in range(n)),
        frozenset({0}),
    )
    assert holds_on_lasso(formula, states, loop) == ltl_check(structure, formula)


def test_a_loop_that_goes_round_twice_is_cut_to_once() -> None:
    model = load_model(ROOT / "docs" / "examples" / "liveness.yaml")
    arrives = next(p for p in model.properties if p.name == "arrives")
    assert arrives.formula is not None
    start = model.initial_state()
    on = {**start, "conveyor.motor": True}
    snap = {**on, "camera.snap": True}
    names = ["conveyor.start", "camera.trigger", "camera.release"]
    names += ["camera.trigger", "camera.release"]  # round the loop a second time
    after = [on, snap, on, snap, on]
    steps = tuple(PlanStep(t, s) for t, s in zip(names, after, strict=True))
    twice = Lasso(Plan(start, steps), 1)
    once = shortest_lasso(twice, arrives.formula, model.fairness)
    assert once.loop_start == 1
    assert once.plan.transitions == ("conveyor.start", "camera.trigger", "camera.release")
    # a shorter loop must still meet every fairness assumption: one the loop meets ...
    met = (Binary("||", Var("camera.snap"), Var("conveyor.s2")),)
    assert shortest_lasso(twice, arrives.formula, met).plan.transitions == tuple(names[:3])
    # ... but not one that only the first state of the path meets (no shorter lasso is fair)
    first_only = (Binary("==", Var("conveyor.motor"), Const(False)),)
    assert shortest_lasso(twice, arrives.formula, first_only) == twice


def test_nusmv_counterexamples_come_out_shortest() -> None:
    model = load_model(ROOT / "docs" / "examples" / "liveness.yaml")
    checker = NusmvChecker(model)
    try:
        for engine in ("bdd", "bmc"):
            result = checker.check(model.properties[0], engine=engine, bound=8)
            assert result.trace is not None and result.loop_start == 1, engine
            assert result.trace.transitions == (
                "conveyor.start",
                "camera.trigger",
                "camera.release",
            ), engine
    finally:
        checker.process.stop()
