"""The NuSMV checker against the explicit-state CTL/LTL oracle of `tests/temporal_oracle.py`.

Random small models (`planning_models.planning_cases()`, and a few of
`long_planning_models.long_planning_cases()` for longer paths) with 0–2 random fairness
predicates, checked from the initial state or from any state, and random formulas
(`temporal_oracle.formulas`) over atoms built from the model's variables:

- CTL and LTL by BDDs: NuSMV's verdict is the oracle's (fair CTL as `ctl_holds` computes it,
  `ltl_holds`); two properties are written into one module (`together`), as the CLI does;
- every path NuSMV gives (a counterexample, or a witness of a holding existential CTL
  formula) is a path of the open-loop system: from a start state, each step a move of the
  oracle's Kripke structure taken by the transition the trace names (urgency and the
  specifications respected), `NO_TRANSITION` only at a deadlock, and a lasso's last state is
  state `loop_start`. A CTL trace starts in a fair start state where the formula fails (holds,
  for a witness); an LTL counterexample is a fair lasso on which the formula is false;
- LTL by BMC: a counterexample only where the oracle says the formula fails;
- `deadlocks()` and invariants are about reachable states, fairness or not: violated exactly
  when the Kripke structure has a deadlock (a state where the invariant fails), with a path
  into one;
- a few cases through the NuSMV executable (`ExecutableChecker`) get the same verdicts.

The last tests are the minimal reproductions of what the random ones found.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterator, Sequence
from dataclasses import replace
from itertools import pairwise

import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from long_planning_models import long_planning_cases
from planning_models import planning_cases
from temporal_oracle import FairCtl, Kripke, formulas, kripke, ltl_holds, model_atoms

from seqplan import Model, load_model_text
from seqplan.backends.nusmv.checker import NusmvChecker
from seqplan.backends.nusmv.executable import ExecutableChecker, NusmvExecutable, find_executable
from seqplan.backends.nusmv.process import NusmvProcess, nusmv_available
from seqplan.backends.smv.generate import NO_TRANSITION
from seqplan.domains import Value
from seqplan.expr import Binary, Not, format_expr
from seqplan.model import Property, PropertyKind, TransitionKind
from seqplan.planning import Plan
from seqplan.protocols import CheckResult, Verdict
from seqplan.system import System, compile_expr
from seqplan.temporal import FBinary, FNot, Formula, Unary, Until, format_formula

pytestmark = pytest.mark.skipif(not nusmv_available(), reason="pynusmv is not installed")

BUDGET = 30.0
BMC_BOUND = 8
RANDOM = settings(
    deadline=None, derandomize=True, database=None, suppress_health_check=list(HealthCheck)
)
Case = tuple[Model, list[Property]]


@pytest.fixture(scope="module")
def process() -> Iterator[NusmvProcess]:
    """One NuSMV worker for every case of the module."""
    shared = NusmvProcess()
    yield shared
    shared.stop()


# cases ---------------------------------------------------------------------------------------


@st.composite
def temporal_cases(
    draw: st.DrawFn, logic: str, count: int = 2, depth: int = 3, long: bool = False
) -> Case:
    """A model with 0–2 fairness predicates and `count` properties of one start (initial
    or any state); `long`: a model of `long_planning_cases` (longer paths)."""
    model, _ = draw(long_planning_cases() if long else planning_cases())
    atoms = model_atoms(model)
    fairness = tuple(draw(st.lists(st.sampled_from(atoms), max_size=2)))
    model = replace(model, fairness=fairness)
    from_any = draw(st.booleans())
    kind = PropertyKind.CTL if logic == "ctl" else PropertyKind.LTL
    props = []
    for index in range(count):
        formula = draw(formulas(atoms, logic, depth))
        text = format_formula(formula)
        props.append(Property(f"p{index}", kind, text, formula=formula, from_any=from_any))
    return model, props


def describe(model: Model, prop: Property) -> str:
    fair = " && ".join(format_formula(f) for f in model.fairness) or "none"
    start = "any state" if prop.from_any else "the initial state"
    return f"{prop.kind.value} {prop.text!r} from {start}, fairness {fair}"


# traces --------------------------------------------------------------------------------------


def _key(k: Kripke, state: dict[str, Value]) -> tuple[Value, ...]:
    return tuple(state[name] for name in k.variables)


def check_path(model: Model, k: Kripke, trace: Plan, loop_start: int | None) -> list[int]:
    """The trace is a path of the open-loop system from a start state; its Kripke states."""
    system = System(model, spontaneous=True)
    states = [dict(s) for s in trace.states()]
    for state in states:
        assert set(state) == set(k.variables), state
    indices = [k.index.get(_key(k, s), -1) for s in states]
    assert -1 not in indices, f"a trace state is not reachable: {states[indices.index(-1)]}"
    assert indices[0] in k.starts, f"the trace starts outside the start states: {states[0]}"
    for step, (a, b) in zip(trace.steps, pairwise(indices), strict=True):
        before, after = k.state(a), dict(step.state)
        assert b in k.successors[a], f"no move {before} -> {after}"
        if step.transition == NO_TRANSITION:
            assert a in k.deadlocks and a == b, f"stays at {before}, which is no deadlock"
            continue
        t = system.by_name[step.transition]
        assert after in list(system.successors(t, before)), f"{t.name} cannot do {after}"
        if system.enabled_automatic(before):
            assert t.kind is TransitionKind.AUTOMATIC, f"{t.name} taken while one is urgent"
        assert system.specs_hold(after)
    if loop_start is not None:
        assert 0 <= loop_start < len(states) - 1, loop_start
        assert states[-1] == states[loop_start], "the lasso does not close"
    return indices


def _connective(op: str, a: bool, b: bool) -> bool:
    if op == "&&":
        return a and b
    if op == "||":
        return a or b
    if op == "->":
        return (not a) or b
    assert op == "<->", op
    return a == b


def lasso_values(formula: Formula, states: Sequence[dict[str, Value]], loop: int) -> list[bool]:
    """The truth of an LTL formula at each position of the lasso word
    states[0 .. n-1] (states[loop .. n-1])^ω, where states[n] == states[loop].

    Deliberately not `seqplan.lassos.holds_on_lasso`, which shortens the very counterexamples
    checked here: G and R by duality, so the two do not share a mistake."""
    n = len(states) - 1
    after = [*range(1, n), loop]

    def until(left: list[bool], right: list[bool]) -> list[bool]:
        found = [False] * n
        changed = True
        while changed:  # least fixpoint
            changed = False
            for i in reversed(range(n)):
                value = right[i] or (left[i] and found[after[i]])
                if value != found[i]:
                    found[i], changed = value, True
        return found

    def ev(f: Formula) -> list[bool]:
        if isinstance(f, FNot):
            return [not v for v in ev(f.operand)]
        if isinstance(f, FBinary):
            left, right = ev(f.left), ev(f.right)
            return [_connective(f.op, a, b) for a, b in zip(left, right, strict=True)]
        if isinstance(f, Unary):
            inner = ev(f.operand)
            if f.op == "X":
                return [inner[after[i]] for i in range(n)]
            if f.op == "F":
                return until([True] * n, inner)
            assert f.op == "G", f.op
            return [not v for v in until([True] * n, [not v for v in inner])]
        if isinstance(f, Until):
            left, right = ev(f.left), ev(f.right)
            if f.op == "U":
                return until(left, right)
            return [not v for v in until([not v for v in left], [not v for v in right])]
        holds = compile_expr(f)
        return [bool(holds(s)) for s in states[:n]]

    return ev(formula)


def check_ltl_counterexample(model: Model, k: Kripke, prop: Property, result: CheckResult) -> None:
    assert result.trace is not None
    check_path(model, k, result.trace, result.loop_start)
    if result.loop_start is None:
        return  # a finite prefix (BMC without a loop)
    states = [dict(s) for s in result.trace.states()]
    assert prop.formula is not None
    assert not lasso_values(prop.formula, states, result.loop_start)[0], "it satisfies the formula"
    loop = states[result.loop_start : -1]
    for predicate in model.fairness:
        holds = compile_expr(predicate)
        assert any(holds(s) for s in loop), f"an unfair lasso: {format_formula(predicate)} never"


# CTL and LTL by BDDs -------------------------------------------------------------------------

VERDICT_CASES = {
    ("ctl", False): settings(RANDOM, max_examples=40),
    ("ctl", True): settings(RANDOM, max_examples=12),
    ("ltl", False): settings(RANDOM, max_examples=40),
    ("ltl", True): settings(RANDOM, max_examples=12),
}
"""(logic, long models): how many cases each verdict test draws."""


@VERDICT_CASES["ctl", False]
@given(temporal_cases("ctl"))
def test_ctl_verdicts_agree_with_the_oracle(process: NusmvProcess, case: Case) -> None:
    ctl_agrees(process, case)


@VERDICT_CASES["ctl", True]
@given(temporal_cases("ctl", long=True))
def test_ctl_verdicts_agree_on_long_models(process: NusmvProcess, case: Case) -> None:
    ctl_agrees(process, case)


def ctl_agrees(process: NusmvProcess, case: Case) -> None:
    model, props = case
    k = kripke(model, from_any=props[0].from_any)
    fair_ctl = FairCtl(k, model.fairness)
    checker = NusmvChecker(model, process)
    for prop in props:
        assert prop.formula is not None
        where = fair_ctl.states(prop.formula)
        expected = k.starts & fair_ctl.fair <= where
        result = checker.check(prop, budget=BUDGET, together=props)
        assert result.verdict is (Verdict.HOLDS if expected else Verdict.VIOLATED), describe(
            model, prop
        )
        if result.trace is None:
            assert expected, "a violated property without a counterexample"
            continue
        first = check_path(model, k, result.trace, result.loop_start)[0]
        assert first in fair_ctl.fair
        assert (first in where) is result.witness, "the trace starts where the verdict is not"


@VERDICT_CASES["ltl", False]
@given(temporal_cases("ltl"))
def test_ltl_verdicts_agree_with_the_oracle(process: NusmvProcess, case: Case) -> None:
    ltl_agrees(process, case)


@VERDICT_CASES["ltl", True]
@given(temporal_cases("ltl", long=True))
def test_ltl_verdicts_agree_on_long_models(process: NusmvProcess, case: Case) -> None:
    ltl_agrees(process, case)


def ltl_agrees(process: NusmvProcess, case: Case) -> None:
    model, props = case
    k = kripke(model, from_any=props[0].from_any)
    checker = NusmvChecker(model, process)
    for prop in props:
        assert prop.formula is not None
        expected = ltl_holds(model, prop.formula, from_any=prop.from_any)
        result = checker.check(prop, budget=BUDGET, together=props)
        assert result.verdict is (Verdict.HOLDS if expected else Verdict.VIOLATED), describe(
            model, prop
        )
        if expected:
            assert result.trace is None
            continue
        assert result.trace is not None and result.loop_start is not None
        check_ltl_counterexample(model, k, prop, result)


@settings(RANDOM, max_examples=35)
@given(temporal_cases("ltl", count=1))
def test_ltl_bmc_refutes_only_what_fails(process: NusmvProcess, case: Case) -> None:
    model, (prop,) = case
    assert prop.formula is not None
    expected = ltl_holds(model, prop.formula, from_any=prop.from_any)
    result = NusmvChecker(model, process).check(prop, engine="bmc", bound=BMC_BOUND, budget=BUDGET)
    assert result.verdict is not Verdict.HOLDS, "BMC never proves"
    if expected:
        assert result.verdict is Verdict.UNKNOWN, describe(model, prop)
    if result.verdict is Verdict.VIOLATED:
        assert not expected, describe(model, prop)
        check_ltl_counterexample(model, kripke(model, from_any=prop.from_any), prop, result)


@settings(RANDOM, max_examples=40)
@given(planning_cases(), st.data())
def test_deadlocks_and_invariants_agree_with_the_oracle(
    process: NusmvProcess, case: tuple[Model, object], data: st.DataObject
) -> None:
    """Both are about reachable states, whatever the fairness assumptions say."""
    model, _ = case
    atoms = model_atoms(model)
    model = replace(model, fairness=tuple(data.draw(st.lists(st.sampled_from(atoms), max_size=2))))
    from_any = data.draw(st.booleans())
    k = kripke(model, from_any=from_any)
    checker = NusmvChecker(model, process)
    fair = " && ".join(format_formula(f) for f in model.fairness) or "none"
    start = "any state" if from_any else "the initial state"

    result = checker.deadlocks(from_any=from_any, budget=BUDGET)
    deadlocks = [k.state(i) for i in sorted(k.deadlocks)]
    assert result.verdict is (Verdict.VIOLATED if deadlocks else Verdict.HOLDS), (
        f"from {start}, fairness {fair}: deadlocks {deadlocks}"
    )
    if result.verdict is Verdict.VIOLATED:
        assert result.trace is not None
        assert check_path(model, k, result.trace, None)[-1] in k.deadlocks

    parts = data.draw(st.lists(st.sampled_from(atoms), min_size=1, max_size=2))
    predicate = Not(parts[0]) if data.draw(st.booleans()) else parts[0]
    if len(parts) > 1:
        predicate = Binary(data.draw(st.sampled_from(["||", "&&", "->"])), predicate, parts[1])
    prop = Property("inv", PropertyKind.INVAR, format_expr(predicate), predicate, from_any=from_any)
    result = checker.check(prop, budget=BUDGET)
    failing = k.all - k.label(predicate)
    assert result.verdict is (Verdict.VIOLATED if failing else Verdict.HOLDS), (
        f"invariant {prop.text} from {start}, fairness {fair}: fails in "
        f"{[k.state(i) for i in sorted(failing)]}"
    )
    if result.verdict is Verdict.VIOLATED:
        assert result.trace is not None
        assert check_path(model, k, result.trace, None)[-1] in failing


# the executable ------------------------------------------------------------------------------


@pytest.mark.skipif(find_executable() is None, reason="no NuSMV executable")
@settings(RANDOM, max_examples=8)
@given(st.sampled_from(["ctl", "ltl"]).flatmap(lambda logic: temporal_cases(logic, count=1)))
def test_the_executable_gives_the_same_verdicts(process: NusmvProcess, case: Case) -> None:
    model, (prop,) = case
    library = NusmvChecker(model, process)
    executable = ExecutableChecker(model, NusmvExecutable())
    expected = library.check(prop, budget=BUDGET).verdict
    assert executable.check(prop, budget=BUDGET).verdict is expected, describe(model, prop)
    if prop.kind is PropertyKind.LTL:
        bmc = executable.check(prop, engine="bmc", bound=BMC_BOUND, budget=BUDGET)
        same = library.check(prop, engine="bmc", bound=BMC_BOUND, budget=BUDGET)
        assert bmc.verdict is same.verdict, describe(model, prop)
    deadlock = library.deadlocks(from_any=prop.from_any, budget=BUDGET).verdict
    assert executable.deadlocks(from_any=prop.from_any, budget=BUDGET).verdict is deadlock


def test_the_cases_mean_something() -> None:
    """Printed with -s: on as many cases as the verdict tests draw, from the same strategies
    with the same settings, how many properties hold and how many traces the verdict tests
    get to check: a counterexample for every violated property (a lasso for LTL), a witness
    for a holding existential CTL one. Measured here, by the oracle alone, so the test
    depends on no other test and no order."""
    seen: Counter[str] = Counter()

    def measure(case: Case) -> None:
        model, props = case
        k = kripke(model, from_any=props[0].from_any)
        fair_ctl = FairCtl(k, model.fairness)
        for prop in props:
            assert prop.formula is not None
            if prop.kind is PropertyKind.CTL:
                held = k.starts & fair_ctl.fair <= fair_ctl.states(prop.formula)
                witness = held and _has_witness(prop.formula)
            else:
                held = ltl_holds(model, prop.formula, from_any=prop.from_any)
                witness = False
            seen[prop.kind.value] += 1
            seen["held"] += held
            seen["traces"] += not held or witness
            seen["witnesses"] += witness
            seen["lassos"] += prop.kind is PropertyKind.LTL and not held

    for (logic, long), cases in VERDICT_CASES.items():
        settings(cases, phases=[Phase.generate])(given(temporal_cases(logic, long=long))(measure))()
    print("\nproperties checked:", dict(seen))
    total = seen["ctl"] + seen["ltl"]
    assert total >= 150
    assert total * 0.2 <= seen["held"] <= total * 0.8
    assert seen["traces"] >= total * 0.2 and seen["lassos"] >= 10 and seen["witnesses"] >= 2


def _has_witness(formula: Formula) -> bool:
    """Whether NuSMV shows a trace when the CTL formula holds: its top operator, under any
    double negation, is existential."""
    while isinstance(formula, FNot) and isinstance(formula.operand, FNot):
        formula = formula.operand.operand
    if isinstance(formula, Unary):
        return formula.op.startswith("E")
    return isinstance(formula, Until) and formula.quantifier == "E"


# minimal reproductions of what the random tests found --------------------------------------

SET_ONE = """
model: set_one
resources:
  m:
    goal: {a: "0..2 = 0"}
    controlled:
      set: "m.a == 0 / m.a := 1"
verify:
  ends: {ctl: "AF m.a == 1"}
"""


def test_a_check_of_an_integer_written_as_one(process: NusmvProcess) -> None:
    """`Const(1) == Const(True)` in Python: the deadlock condition of every check module wrote
    "`set` changes `m.a`" as `!m__a`, a type error NuSMV rejects."""
    model = load_model_text(SET_ONE)
    checker = NusmvChecker(model, process)
    assert checker.check(model.properties[0], budget=BUDGET).verdict is Verdict.HOLDS
    assert checker.deadlocks(budget=BUDGET).verdict is Verdict.VIOLATED


UNFAIR_DEADLOCK = """
model: unfair_deadlock
resources:
  m:
    goal: {x: bool = false, y: bool = false}
    controlled:
      go: "!m.x / m.x := true"
      flip: "!m.x / m.y := !m.y"
fairness:
  - "!m.x"
verify:
  never_x: {invar: "!m.x"}
"""


def test_fairness_hides_no_deadlock_and_no_invariant_violation(process: NusmvProcess) -> None:
    """`go` leads to a deadlock where `m.x` holds; the fair paths are those that flip `y` for
    ever, so the deadlock's stay-in-place path is unfair. Deadlocks and invariants speak of
    reachable states (the executable's `check_invar` and the explicit checker say violated);
    fair `AG` under `JUSTICE` does not see the state."""
    model = load_model_text(UNFAIR_DEADLOCK)
    assert kripke(model).deadlocks
    checker = NusmvChecker(model, process)
    assert checker.deadlocks(budget=BUDGET).verdict is Verdict.VIOLATED
    assert checker.check(model.properties[0], budget=BUDGET).verdict is Verdict.VIOLATED


ONE_WAY = """
model: one_way
resources:
  m:
    goal: {b: bool = false}
    controlled:
      on: "!m.b / m.b := true"
verify:
  never_b: {ltl: "G !m.b"}
  constant_false: {ltl: "false"}
  constant_true: {ltl: "true"}
"""


@pytest.mark.skipif(find_executable() is None, reason="no NuSMV executable")
def test_the_executable_reads_a_trace_with_several_loop_backs() -> None:
    """The counterexample ends in a deadlock that stays as it is: NuSMV's XML trace says
    `<loops> 2 ,3 </loops>`, comma separated."""
    model = load_model_text(ONE_WAY)
    result = ExecutableChecker(model, NusmvExecutable()).check(model.properties[0], budget=BUDGET)
    assert result.verdict is Verdict.VIOLATED and result.trace is not None
    check_path(model, kripke(model), result.trace, result.loop_start)


@pytest.mark.parametrize(
    ("name", "verdict"), [("constant_false", "violated"), ("constant_true", "unknown")]
)
def test_ltl_bmc_on_a_constant_formula(process: NusmvProcess, name: str, verdict: str) -> None:
    """pynusmv's BMC problem generation stops NuSMV with an internal error on a formula that
    is a constant (`w2w_wff_mk_nnf: unexpected TOKEN`); the executable answers."""
    model = load_model_text(ONE_WAY)
    prop = next(p for p in model.properties if p.name == name)
    result = NusmvChecker(model, process).check(prop, engine="bmc", bound=5, budget=BUDGET)
    assert result.verdict.value == verdict
