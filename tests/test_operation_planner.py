"""The SAT operation planner (SEMANTICS §9): conveyor_robot by hand, a brute-force oracle on
random models, the partial order, budgets and cancellation.

The oracle below is a breadth-first search written from SEMANTICS §9 and the rules in
`seqplan.operation_planning`'s docstring; it borrows only the language's meaning of an
expression (`seqplan.semantics.evaluate`), not the planner's encoding nor `replay_operations`.
"""

from __future__ import annotations

import itertools
import threading
import time
from collections import Counter, deque
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import replace
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from model_strategies import Var_, assigned_values, predicates

from seqplan import Model, ModelBuilder, load_model
from seqplan.backends.sat.operations import SatOperationPlanner
from seqplan.domains import BoolDomain, Domain, EnumDomain, RangeDomain, Value
from seqplan.expr import Action, Binary, Const, Expr, Var, format_actions, format_expr
from seqplan.model import OperationInvariant, Precedence, VarKind
from seqplan.operation_planning import (
    OperationProblem,
    OperationStep,
    OperationStepKind,
    operation_dependencies,
    replay_operations,
)
from seqplan.planning import PlanStatus
from seqplan.protocols import CancelToken
from seqplan.query import resolve_predicate
from seqplan.semantics import evaluate

ROOT = Path(__file__).resolve().parent.parent
START, COMPLETE = OperationStepKind.START, OperationStepKind.COMPLETE


def problem_for(model: Model, goals: Mapping[str, str], **changes: object) -> OperationProblem:
    """The model's initial decisions, the goals resolved at model level, then `changes`."""
    problem = OperationProblem(
        {v.name: v.initial for v in model.decisions},
        goals={name: resolve_predicate(model, text) for name, text in goals.items()},
    )
    return replace(problem, **changes)  # type: ignore[arg-type]


def shape(steps: Sequence[OperationStep]) -> list[tuple[str, str, str | None]]:
    return [(s.kind.value, s.operation, s.variant) for s in steps]


# the oracle ---------------------------------------------------------------------------------

Node = tuple[tuple[Value, ...], tuple[str, ...], tuple[frozenset[str], ...]]
"""Decision values, operation states (model order), completed sets (goal order)."""


def oracle_length(model: Model, problem: OperationProblem) -> int | None:
    """The length of a shortest plan within `problem.max_steps`, or None."""
    names = [v.name for v in model.decisions]
    domains = {v.name: v.domain for v in model.decisions}
    ops = list(model.operations)
    intentions = list(problem.goals)
    before: dict[str, set[str]] = {op.name: set() for op in ops}
    for spec in model.operation_specs:
        if isinstance(spec, Precedence):
            for i, later in enumerate(spec.order):
                before[later].update(spec.order[:i])
    invariants = [s.predicate for s in model.operation_specs if isinstance(s, OperationInvariant)]
    fixed_intentions: dict[str, Value] = {}
    for intention in model.intentions:
        default = "executing" if intention.name in problem.goals else "waiting"
        fixed_intentions[f"intention.{intention.name}"] = problem.intention_states.get(
            intention.name, default
        )

    def view(node: Node) -> dict[str, Value]:
        values, states, _ = node
        seen: dict[str, Value] = dict(zip(names, values, strict=True))
        seen.update({f"op.{op.name}": s for op, s in zip(ops, states, strict=True)})
        seen.update(fixed_intentions)
        return seen

    def fine(node: Node) -> bool:
        return all(evaluate(p, view(node)) for p in invariants)

    def reached(node: Node) -> bool:
        return all(evaluate(g, view(node)) for g in problem.goals.values())

    def successors(node: Node) -> Iterator[Node]:
        values, states, done = node
        state = dict(zip(names, values, strict=True))
        for k, op in enumerate(ops):
            if not evaluate(op.pre, state):
                continue
            if states[k] == "idle" and all(a in d for a in before[op.name] for d in done):
                yield values, (*states[:k], "executing", *states[k + 1 :]), done
            if states[k] != "executing":
                continue
            after_states = (*states[:k], "idle", *states[k + 1 :])
            after_done = tuple(d | {op.name} for d in done)
            for variant in op.variants:
                fixed: dict[str, Value] = {}
                free: list[str] = []
                for action in variant.effects:
                    if action.value is None:
                        free.append(action.target)
                    else:
                        fixed[action.target] = evaluate(action.value, state)
                if not all(domains[x].contains(v) for x, v in fixed.items()):
                    continue
                for picked in itertools.product(*(domains[x].values() for x in free)):
                    after = {**state, **fixed, **dict(zip(free, picked, strict=True))}
                    yield tuple(after[n] for n in names), after_states, after_done

    start: Node = (
        tuple(problem.decisions[n] for n in names),
        tuple(problem.operation_states.get(op.name, "idle") for op in ops),
        tuple(frozenset(problem.completed.get(i, frozenset())) for i in intentions),
    )
    if not fine(start):
        return None
    depth = {start: 0}
    queue = deque([start])
    while queue:
        node = queue.popleft()
        if reached(node):
            return depth[node]
        if depth[node] == problem.max_steps:
            continue
        for after in successors(node):
            if after not in depth and fine(after):
                depth[after] = depth[node] + 1
                queue.append(after)
    return None


# linearizations of a partial order ----------------------------------------------------------


def linearizations(depends_on: Sequence[frozenset[int]], limit: int) -> Iterator[list[int]]:
    """Topological orders of the steps, depth first, at most `limit` of them."""
    count = 0

    def extend(order: list[int]) -> Iterator[list[int]]:
        nonlocal count
        if len(order) == len(depends_on):
            count += 1
            yield list(order)
            return
        for j in range(len(depends_on)):
            if count >= limit:
                return
            if j not in order and depends_on[j] <= set(order):
                yield from extend([*order, j])

    yield from extend([])


def reordered(
    model: Model, problem: OperationProblem, steps: Sequence[OperationStep], order: list[int]
) -> list[OperationStep]:
    """The steps in another order, each step's decisions recomputed: the variables its own
    effects write keep the values it recorded, the others come from the step before."""
    decisions = dict(problem.decisions)
    result = []
    for j in order:
        step = steps[j]
        if step.kind is COMPLETE:
            op = model.operation(step.operation)
            variant = next(v for v in op.variants if v.name == step.variant)
            decisions.update({a.target: step.decisions[a.target] for a in variant.effects})
        result.append(replace(step, decisions=dict(decisions)))
    return result


def assert_partial_order_is_safe(
    model: Model, problem: OperationProblem, steps: Sequence[OperationStep], limit: int = 300
) -> int:
    """Every linearization (up to `limit`) replays; returns how many were tried."""
    tried = 0
    for order in linearizations(operation_dependencies(model, steps), limit):
        verdict = replay_operations(model, problem, reordered(model, problem, steps, order))
        assert verdict.ok, (order, verdict)
        tried += 1
    return tried


# conveyor_robot by hand ---------------------------------------------------------------------


@pytest.fixture(scope="module")
def robot() -> tuple[Model, SatOperationPlanner]:
    model = load_model(ROOT / "examples" / "conveyor_robot.yaml")
    planner = SatOperationPlanner(model)
    planner.prepare()
    return model, planner


DELIVER = {"deliver": "product == bin"}


def test_deliver_is_move_scan_pick_place(robot: tuple[Model, SatOperationPlanner]) -> None:
    model, planner = robot
    problem = problem_for(model, DELIVER)
    result = planner.plan(problem)
    assert result.status is PlanStatus.FOUND and result.plan is not None
    steps = result.plan.steps
    assert shape(steps)[:3] == [
        ("start", "move", None),
        ("complete", "move", None),
        ("start", "scan", None),
    ]
    assert steps[3].kind is COMPLETE and steps[3].variant in ("red", "green")
    assert shape(steps)[4:] == [
        ("start", "pick", None),
        ("complete", "pick", None),
        ("start", "place", None),
        ("complete", "place", None),
    ]
    products = ["s1", "s2", "s2", "s2", "s2", "robot", "robot", "bin"]
    assert [s.decisions["product"] for s in steps] == products
    assert steps[3].decisions["color"] == steps[3].variant
    assert result.plan.operations == ("move", "scan", "pick", "place")
    # every operation touches `product`: a chain
    assert result.plan.depends_on == tuple(frozenset(range(j)) for j in range(8))
    assert oracle_length(model, problem) == 8
    assert replay_operations(model, problem, steps).ok


def test_pick_waits_for_move_and_scan_in_the_intention(
    robot: tuple[Model, SatOperationPlanner],
) -> None:
    model, planner = robot
    # the product is at s2, but move has not completed in deliver: pick may never start
    at_s2 = problem_for(model, DELIVER, decisions={"product": "s2", "color": "unknown"})
    result = planner.plan(at_s2)
    assert result.status is PlanStatus.NO_PLAN
    assert result.reason == "no plan within 30 steps"
    assert oracle_length(model, at_s2) is None
    # once move counts as completed (say, by hand) the rest of the sequence follows
    moved = replace(at_s2, completed={"deliver": frozenset({"move"})})
    result = planner.plan(moved)
    assert result.plan is not None
    assert [(s.kind.value, s.operation) for s in result.plan.steps] == [
        ("start", "scan"),
        ("complete", "scan"),
        ("start", "pick"),
        ("complete", "pick"),
        ("start", "place"),
        ("complete", "place"),
    ]
    # starting pick before scan has completed is refused by the judge
    early = [
        OperationStep(START, "pick", None, {"product": "s2", "color": "unknown"}),
    ]
    verdict = replay_operations(model, moved, early)
    assert not verdict.ok and verdict.failed_step == 0
    assert "scan has not completed in deliver" in verdict.reason


def test_a_variant_operation_may_take_either_outcome(
    robot: tuple[Model, SatOperationPlanner],
) -> None:
    model, planner = robot
    start = {"product": "s2", "color": "unknown"}
    for color in ("red", "green"):
        problem = problem_for(model, {"deliver": f"color == {color}"}, decisions=start)
        result = planner.plan(problem)
        assert result.plan is not None
        assert shape(result.plan.steps) == [("start", "scan", None), ("complete", "scan", color)]
        assert result.plan.steps[-1].decisions == {"product": "s2", "color": color}
    # a completion naming a variant the operation does not have does not replay
    problem = problem_for(model, {"deliver": "color == red"}, decisions=start)
    wrong = [
        OperationStep(START, "scan", None, start),
        OperationStep(COMPLETE, "scan", "blue", {"product": "s2", "color": "red"}),
    ]
    assert replay_operations(model, problem, wrong).failed_step == 1


def test_one_at_a_time_holds_in_every_state(robot: tuple[Model, SatOperationPlanner]) -> None:
    model, planner = robot
    holding = {"product": "robot", "color": "red"}
    free = problem_for(model, DELIVER, decisions=holding)
    result = planner.plan(free)
    assert result.plan is not None
    assert shape(result.plan.steps) == [("start", "place", None), ("complete", "place", None)]
    # pick is still executing (its precondition no longer holds, so it cannot complete):
    # place may not start beside it
    stuck = replace(free, operation_states={"pick": "executing"})
    result = planner.plan(stuck)
    assert result.status is PlanStatus.NO_PLAN
    assert oracle_length(model, stuck) is None
    verdict = replay_operations(model, stuck, place_steps(holding))
    assert not verdict.ok and verdict.failed_step == 0
    assert "violates one_at_a_time" in verdict.reason


def place_steps(decisions: Mapping[str, Value]) -> list[OperationStep]:
    return [
        OperationStep(START, "place", None, decisions),
        OperationStep(COMPLETE, "place", None, {**decisions, "product": "bin"}),
    ]


def test_a_start_state_that_violates_an_invariant_has_no_plan(
    robot: tuple[Model, SatOperationPlanner],
) -> None:
    model, planner = robot
    both = problem_for(
        model,
        DELIVER,
        decisions={"product": "robot", "color": "red"},
        operation_states={"pick": "executing", "place": "executing"},
    )
    result = planner.plan(both)
    assert result.status is PlanStatus.NO_PLAN
    assert result.reason == "the start state violates one_at_a_time"
    assert replay_operations(model, both, []).reason == "the start state violates one_at_a_time"


def test_held_and_failed_operations_take_no_step(robot: tuple[Model, SatOperationPlanner]) -> None:
    model, planner = robot
    for state in ("held", "error"):
        problem = problem_for(model, DELIVER, operation_states={"scan": state})
        result = planner.plan(problem)
        assert result.status is PlanStatus.NO_PLAN, state  # pick needs scan completed
        assert oracle_length(model, problem) is None
    # place held: the goal literal product == bin has no writer left, answered without search
    problem = problem_for(model, DELIVER, operation_states={"place": "held"})
    result = planner.plan(problem)
    assert result.status is PlanStatus.NO_PLAN
    assert result.reason == "no operation can make product == bin"


def test_goals_that_hold_already_need_no_plan(robot: tuple[Model, SatOperationPlanner]) -> None:
    model, planner = robot
    done = problem_for(model, DELIVER, decisions={"product": "bin", "color": "green"})
    result = planner.plan(done)
    assert result.status is PlanStatus.FOUND and result.plan is not None
    assert result.plan.steps == ()


def test_max_steps_bounds_the_plan(robot: tuple[Model, SatOperationPlanner]) -> None:
    model, planner = robot
    short = problem_for(model, DELIVER, max_steps=7)
    result = planner.plan(short)
    assert result.status is PlanStatus.NO_PLAN and result.reason == "no plan within 7 steps"
    assert planner.plan(replace(short, max_steps=8)).status is PlanStatus.FOUND


def test_a_replan_adds_no_clauses() -> None:
    model = load_model(ROOT / "examples" / "conveyor_robot.yaml")
    planner = SatOperationPlanner(model)
    problem = problem_for(model, DELIVER)
    assert planner.plan(problem).status is PlanStatus.FOUND  # unrolls 8 steps
    unrolling = planner.unrolling()
    clauses, top = unrolling.clauses, unrolling.top
    replans = [
        ({"product": "s2", "color": "unknown"}, {"move"}, PlanStatus.FOUND),
        ({"product": "robot", "color": "green"}, {"move", "scan"}, PlanStatus.FOUND),
        ({"product": "s2", "color": "red"}, {"move"}, PlanStatus.NO_PLAN),  # scan never ran
    ]
    for start, completed, status in replans:
        again = replace(
            problem, decisions=start, completed={"deliver": frozenset(completed)}, max_steps=8
        )
        assert planner.plan(again).status is status
    assert planner.plan(problem).status is PlanStatus.FOUND
    assert (unrolling.clauses, unrolling.top) == (clauses, top)
    planner.close()


def test_a_free_or_unknown_effect_is_an_optimistic_choice() -> None:
    b = ModelBuilder("camera")
    camera = b.resource("camera")
    camera.measured("red", bool, False)
    camera.goal("snap", bool, False)
    b.decision("seen", bool, False)
    b.decision("count", "0..2", 0)
    # `seen := camera.red` reads a resource variable: not known at this level
    b.operation("look", goal="camera.snap", effects="seen := camera.red")
    b.operation("tally", pre="seen", goal="camera.snap", effects="count := ?")
    model = b.build()
    planner = SatOperationPlanner(model)
    problem = problem_for(model, {"i": "seen && count == 2"})
    result = planner.plan(problem)
    assert result.plan is not None
    assert shape(result.plan.steps) == [
        ("start", "look", None),
        ("complete", "look", None),
        ("start", "tally", None),
        ("complete", "tally", None),
    ]
    assert result.plan.steps[-1].decisions == {"seen": True, "count": 2}
    planner.close()


def test_completion_counts_per_intention() -> None:
    b = ModelBuilder("two")
    b.resource("cell").measured("ready", bool, False)
    b.decision("n", "0..5", 0)
    b.decision("m", bool, False)
    b.operation("first", goal="cell.ready", effects="n := n + 1")
    b.operation("second", goal="cell.ready", effects="m := true")
    b.precedence("order", "first", "second")
    b.intention("i1", "m")
    b.intention("i2", "m")
    model = b.build()
    planner = SatOperationPlanner(model)
    goals = {"i1": "m", "i2": "m"}
    one = problem_for(model, goals, completed={"i1": frozenset({"first"})})
    result = planner.plan(one)
    assert result.plan is not None
    assert [s.operation for s in result.plan.steps] == ["first", "first", "second", "second"]
    both = replace(one, completed={"i1": frozenset({"first"}), "i2": frozenset({"first"})})
    result = planner.plan(both)
    assert result.plan is not None
    assert [s.operation for s in result.plan.steps] == ["second", "second"]
    # n := n + 1 leaves 0..5 at 5: first cannot complete there
    full = replace(one, decisions={"n": 5, "m": False})
    assert planner.plan(full).status is PlanStatus.NO_PLAN
    assert oracle_length(model, full) is None


def two_stations(invariant: str | None = None, before: tuple[str, ...] = ()) -> Model:
    b = ModelBuilder("stations")
    cell = b.resource("cell")
    cell.measured("x", bool, False)
    cell.measured("y", bool, False)
    b.decision("a", bool, False)
    b.decision("b", bool, False)
    b.operation("fa", pre="!a", goal="cell.x", effects="a := true")
    b.operation("fb", pre="!b", goal="cell.y", effects="b := true")
    if invariant is not None:
        b.operation_invariant("apart", invariant)
    if before:
        b.precedence("order", *before)
    return b.build()


def test_operations_that_share_nothing_may_run_at_once() -> None:
    model = two_stations()
    problem = problem_for(model, {"i": "a && b"})
    result = SatOperationPlanner(model).plan(problem)
    assert result.plan is not None
    # adjacent independent steps come in model order; the partial order lets fb run anyway
    assert shape(result.plan.steps) == [
        ("start", "fa", None),
        ("complete", "fa", None),
        ("start", "fb", None),
        ("complete", "fb", None),
    ]
    assert result.plan.depends_on == (frozenset(), frozenset({0}), frozenset(), frozenset({2}))
    assert assert_partial_order_is_safe(model, problem, result.plan.steps) == 6
    # an invariant naming both orders them
    one_at_a_time = two_stations("!(op.fa == executing && op.fb == executing)")
    steps = SatOperationPlanner(one_at_a_time).plan(problem).plan.steps  # type: ignore[union-attr]
    assert operation_dependencies(one_at_a_time, steps) == tuple(
        frozenset(range(j)) for j in range(4)
    )
    # so does one over a decision variable the other writes
    guarded = two_stations("op.fa == executing -> !b")
    steps = SatOperationPlanner(guarded).plan(problem).plan.steps  # type: ignore[union-attr]
    assert operation_dependencies(guarded, steps)[2] == {0, 1}


def test_model_order_gives_way_to_before_and_invariants() -> None:
    """Adjacent steps of unrelated operations come in model order; where a `before` or an
    invariant relates them, the plan may take the later operation first."""
    fb_first = [
        ("start", "fb", None),
        ("complete", "fb", None),
        ("start", "fa", None),
        ("complete", "fa", None),
    ]
    for model in (two_stations(before=("fb", "fa")), two_stations("op.fa == executing -> b")):
        problem = problem_for(model, {"i": "a && b"})
        result = SatOperationPlanner(model).plan(problem)
        assert result.plan is not None
        assert shape(result.plan.steps) == fb_first
        assert result.plan.depends_on[2] == {0, 1}


# budgets and cancellation -------------------------------------------------------------------


def pigeons(holes: int) -> tuple[Model, OperationProblem]:
    """holes + 1 products, one operation each that puts it in some hole, one per hole: no
    plan, and proving it is hard for resolution."""
    b = ModelBuilder("pigeons")
    b.resource("cell").measured("ready", bool, False)
    places = ["none", *(f"h{j}" for j in range(holes))]
    for i in range(holes + 1):
        b.decision(f"p{i}", places, "none")
        b.operation(f"put{i}", pre=f"p{i} == none", goal="cell.ready", effects=f"p{i} := ?")
    for j in range(holes):
        for i, k in itertools.combinations(range(holes + 1), 2):
            b.operation_invariant(f"one{i}_{k}_{j}", f"!(p{i} == h{j} && p{k} == h{j})")
    model = b.build()
    goal = " && ".join(f"p{i} != none" for i in range(holes + 1))
    return model, problem_for(model, {"all": goal}, max_steps=2 * holes + 2, budget=60.0)


def test_the_budget_gives_an_honest_unknown() -> None:
    model, problem = pigeons(9)
    started = time.monotonic()
    result = SatOperationPlanner(model).plan(replace(problem, budget=0.3))
    assert result.status is PlanStatus.UNKNOWN
    assert result.reason == "no answer within the budget of 0.3 s"
    assert time.monotonic() - started < 2.0


def test_a_cancel_before_the_call_answers_at_once() -> None:
    model, problem = pigeons(9)
    planner = SatOperationPlanner(model)
    token = CancelToken()
    token.cancel()
    result = planner.plan(problem, token)
    assert result.status is PlanStatus.UNKNOWN and result.reason == "cancelled"
    assert result.seconds == 0.0


def test_a_running_search_can_be_cancelled_and_a_late_cancel_harms_nothing() -> None:
    model, problem = pigeons(9)
    planner = SatOperationPlanner(model)
    planner.prepare()
    token = CancelToken()
    results = []
    worker = threading.Thread(target=lambda: results.append(planner.plan(problem, token)))
    worker.start()
    time.sleep(0.3)
    cancelled_at = time.monotonic()
    token.cancel()
    worker.join(10.0)
    assert not worker.is_alive()
    (result,) = results
    assert result.status is PlanStatus.UNKNOWN and result.reason == "cancelled"
    assert time.monotonic() - cancelled_at < 2.0
    # the same planner answers the next request, whatever the old token and the solver saw
    token.cancel()
    planner.unrolling().solver.interrupt()  # as a cancel racing the end of a call would
    easy = replace(problem, goals={"one": resolve_predicate(model, "p0 != none")})
    result = planner.plan(easy, CancelToken())
    assert result.status is PlanStatus.FOUND and result.plan is not None
    assert len(result.plan.steps) == 2
    # an interrupt that reaches the solver during a later call is not that call's cancel:
    # the search goes on until its own budget
    stray = threading.Timer(0.2, planner.unrolling().solver.interrupt)
    stray.start()
    result = planner.plan(replace(problem, budget=1.0), CancelToken())
    stray.join()
    assert result.reason == "no answer within the budget of 1 s"
    assert result.seconds >= 0.9


def test_a_token_of_a_finished_call_cancels_nothing_later(
    robot: tuple[Model, SatOperationPlanner],
) -> None:
    model, planner = robot
    problem = problem_for(model, DELIVER)
    old = CancelToken()
    assert planner.plan(problem, old).status is PlanStatus.FOUND
    old.cancel()
    result = planner.plan(problem, CancelToken())
    assert result.status is PlanStatus.FOUND
    assert planner.plan(problem).status is PlanStatus.FOUND


# random models against the oracle -----------------------------------------------------------

MAX_STEPS = 8
LENGTHS: Counter[str] = Counter()
OP_NAMES = ["o0", "o1", "o2", "o3"]
STATES = ["idle", "executing", "error", "held"]


@st.composite
def decision_variables(draw: st.DrawFn) -> list[Var_]:
    """One to four decision variables of two to four values each."""
    found = []
    names = ["p", "q", "r", "t"][: 4 - draw(st.integers(0, 3))]
    for name in names:
        kind = draw(st.sampled_from(["bool", "enum", "range"]))
        domain: Domain
        if kind == "bool":
            domain = BoolDomain()
        elif kind == "enum":
            domain = EnumDomain(("home", "bin", "red", "green")[: draw(st.integers(2, 4))])
        else:
            low = draw(st.integers(-1, 1))
            domain = RangeDomain(low, low + draw(st.integers(1, 3)))
        found.append(Var_(name, domain, VarKind.DECISION, draw(st.sampled_from(domain.values()))))
    return found


@st.composite
def effects(draw: st.DrawFn, decisions: list[Var_], first: Var_) -> list[Action]:
    """`first` and maybe another variable written; mostly constants, other than the initial
    value first; sometimes a free choice, a step of a range or a copy."""
    targets = [first]
    if draw(st.integers(0, 2)) == 2:
        targets.append(draw(st.sampled_from(decisions)))
    targets = list(dict.fromkeys(targets))
    found = []
    for var in targets:
        how = draw(st.sampled_from(["const"] * 5 + ["free", "step", "other"]))
        others = [v for v in var.domain.values() if v != var.initial]
        value: Expr | None = Const(draw(st.sampled_from([*others, var.initial])))
        if how == "free":
            value = None
        elif how == "step" and isinstance(var.domain, RangeDomain):
            value = Binary(draw(st.sampled_from(["+", "-"])), Var(var.name), Const(1))
        elif how == "other":
            value = draw(assigned_values(var, decisions))
        found.append(Action(var.name, value))
    return found


def literal(name: str, value: Value) -> str:
    if isinstance(value, bool):
        return name if value else f"!{name}"
    return f"{name} == {value}"


@st.composite
def conditions(draw: st.DrawFn, decisions: list[Var_], writes: list[Action]) -> str:
    """A conjunction of literals over up to three variables, mostly ones that `writes` make
    true and the initial state does not; now and then any predicate of the language."""
    if draw(st.integers(0, 7)) == 7:
        return format_expr(draw(predicates(decisions, 2)))
    initial = {v.name: v.initial for v in decisions}
    constants = [
        (a.target, a.value.value)
        for a in writes
        if isinstance(a.value, Const) and a.value.value != initial[a.target]
    ]
    size = 3 - draw(st.integers(0, 2))
    parts: dict[str, Value] = {}
    if constants and draw(st.integers(0, 3)) < 3:
        targets = len({name for name, _ in constants})
        chosen = st.lists(
            st.sampled_from(constants),
            min_size=min(size, targets),
            max_size=min(size, targets),
            unique_by=lambda c: c[0],
        )
        parts.update(draw(chosen))
    more = st.lists(
        st.sampled_from(decisions), min_size=0 if parts else 1, max_size=size - len(parts)
    )
    for var in draw(more):
        parts.setdefault(var.name, draw(st.sampled_from(var.domain.values())))
    return " && ".join(literal(name, value) for name, value in parts.items())


@st.composite
def operation_models(draw: st.DrawFn) -> Model:
    """Three shapes: random chains (each operation often enabled by what the one before
    wrote), a pipeline (operation k needs stage k and makes it k + 1: long plans), and
    stations (each operation alone reads and writes a variable of its own: plans whose order
    only `before` and the invariants constrain)."""
    shape = draw(st.sampled_from(["chains", "pipeline", "stations"]))
    builder = ModelBuilder("ops")
    cell = builder.resource("cell")
    cell.goal("cmd", bool, False)
    for name in OP_NAMES:
        cell.measured(f"at_{name}", bool, False)
    decisions = draw(decision_variables())
    for var in decisions:
        builder.decision(var.name, var.domain, var.initial)
    if shape == "stations":
        ops = OP_NAMES[: len(decisions)]
    else:
        ops = OP_NAMES[: 4 - draw(st.integers(0, 3))]  # the simplest draw: four operations
    if shape == "pipeline":
        builder.decision("s", f"0..{len(ops)}", 0)
    written: list[Action] = []
    last: list[Action] = []
    for k, name in enumerate(ops):
        own = decisions[k % len(decisions)]  # each operation its own variable first
        if shape == "stations":
            pre = literal(own.name, own.initial) if draw(st.booleans()) else None
            outcomes = [draw(effects([own], own))]
        else:
            pre = draw(conditions(decisions, last)) if draw(st.booleans()) and last else None
            outcomes = [
                draw(effects(decisions, own)) for _ in range(draw(st.sampled_from([1, 1, 1, 2])))
            ]
        if shape == "pipeline":
            pre = f"s == {k}" if pre is None or draw(st.booleans()) else f"s == {k} && {pre}"
        # mostly a resource variable of its own, so operations may be independent
        goal = draw(st.sampled_from([f"cell.at_{name}", f"!cell.at_{name}", "cell.cmd"]))
        last = [a for actions in outcomes for a in actions]
        written += last
        if shape == "pipeline":
            outcomes = [[Action("s", Const(k + 1)), *actions] for actions in outcomes]
        if len(outcomes) == 1 and draw(st.integers(0, 3)) < 3:
            builder.operation(name, pre=pre, goal=goal, effects=format_actions(tuple(outcomes[0])))
        else:
            variants = {
                f"v{i}": {"goal": goal, "effects": format_actions(tuple(actions))}
                for i, actions in enumerate(outcomes)
            }
            builder.operation(name, pre=pre, variants=variants)
    intentions = [f"i{k}" for k in range(draw(st.integers(1, 2)))]
    for name in intentions:
        goal = draw(
            conditions(decisions, last if shape == "chains" and draw(st.booleans()) else written)
        )
        if shape == "pipeline":
            stage = f"s == {len(ops) - draw(st.integers(0, len(ops) - 1))}"
            goal = stage if draw(st.booleans()) else f"{stage} && ({goal})"
        builder.intention(name, goal)
    if len(ops) >= 2:
        # one order all chains follow (the pipeline's, if any), so seldom a cycle
        rank = list(ops) if shape == "pipeline" else draw(st.permutations(ops))
        for k in range(2 - draw(st.integers(0, 2))):
            chain = draw(st.lists(st.sampled_from(ops), min_size=2, unique=True))
            if draw(st.integers(0, 5)) < 5:
                chain.sort(key=rank.index)
            builder.precedence(f"order{k}", *chain)
    for k in range(draw(st.sampled_from([1, 0, 2]))):
        a = draw(st.sampled_from(ops))
        b = draw(st.sampled_from([o for o in ops if o != a] or ops))
        decision = format_expr(draw(predicates(decisions, 1)))
        text = draw(
            st.sampled_from(
                [
                    f"!(op.{a} == executing && op.{b} == executing)",
                    f"op.{a} == executing -> ({decision})",
                    f"op.{a} != {draw(st.sampled_from(STATES))} || ({decision})",
                    f"intention.{intentions[0]} == waiting -> ({decision})",
                    f"intention.{intentions[0]} == executing -> ({decision})",
                ]
            )
        )
        builder.operation_invariant(f"inv{k}", text)
    return builder.build()


@st.composite
def operation_problems(draw: st.DrawFn, model: Model) -> OperationProblem:
    if draw(st.integers(0, 3)) < 3:
        decisions = {v.name: v.initial for v in model.decisions}
    else:
        decisions = {v.name: draw(st.sampled_from(v.domain.values())) for v in model.decisions}
    ops = [op.name for op in model.operations]
    weighted = ["idle"] * 12 + ["executing"] * 3 + ["error", "held"]
    operation_states = {name: draw(st.sampled_from(weighted)) for name in ops}
    names = [i.name for i in model.intentions]
    chosen = draw(st.lists(st.sampled_from(names), min_size=1, unique=True))
    goals = {name: model.intentions[names.index(name)].goal for name in chosen}
    completed = {
        name: frozenset(draw(st.lists(st.sampled_from(ops), unique=True))) for name in chosen
    }
    intention_states = {
        name: draw(st.sampled_from(["waiting", "executing", "done"]))
        for name in names
        if draw(st.integers(0, 3)) == 0
    }
    return OperationProblem(
        decisions,
        operation_states,
        intention_states,
        completed,
        goals,
        max_steps=draw(st.sampled_from([MAX_STEPS] * 4 + list(range(MAX_STEPS)))),
        budget=30.0,
    )


@settings(
    max_examples=400, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(st.data())
def test_the_planner_agrees_with_breadth_first_search(data: st.DataObject) -> None:
    model = data.draw(operation_models())
    planner = SatOperationPlanner(model)
    for _ in range(2):  # a second problem on the same planner: a replan on the same encoding
        problem = data.draw(operation_problems(model))
        best = oracle_length(model, problem)
        LENGTHS["none" if best is None else str(best)] += 1
        result = planner.plan(problem)
        if best is None:
            assert result.status is PlanStatus.NO_PLAN, result
            continue
        assert result.status is PlanStatus.FOUND, result
        assert result.plan is not None and len(result.plan.steps) == best
        assert replay_operations(model, problem, result.plan.steps).ok
        assert result.plan.depends_on == operation_dependencies(model, result.plan.steps)
        assert_partial_order_is_safe(model, problem, result.plan.steps)
    planner.close()


def test_the_generated_problems_mean_something() -> None:
    """Printed with -s: the plan lengths the agreement test saw."""
    if not LENGTHS:  # run alone: run the agreement test first, it counts the lengths
        test_the_planner_agrees_with_breadth_first_search()
    print("operation plan lengths:", dict(sorted(LENGTHS.items())))
    assert LENGTHS["none"] > 0 and sum(LENGTHS.values()) > LENGTHS["none"] + LENGTHS["0"]
    assert sum(n for k, n in LENGTHS.items() if k != "none" and int(k) >= 6) >= 10
