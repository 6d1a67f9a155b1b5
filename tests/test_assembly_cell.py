"""The thesis-size example `examples/assembly_cell.yaml`: big enough, guarded, and workable.

The runtime engine will run this model, so besides its size these tests check what the engine
needs: the guards extract quickly from an allowed initial state, the intention is reachable
at the operation level, and every operation, in the intended order, has a transition plan.
"""

from __future__ import annotations

from collections import deque
from functools import cache
from pathlib import Path

from seqplan import Model, dump_model, load_model, load_model_text
from seqplan.backends.guards import Supervisor, extract_guards
from seqplan.backends.sat.planner import SatPlanner
from seqplan.domains import Value
from seqplan.expr import TRUE
from seqplan.model import Precedence, TransitionKind
from seqplan.planning import PlanningProblem, PlanStatus
from seqplan.semantics import evaluate

CELL = Path(__file__).resolve().parent.parent / "examples" / "assembly_cell.yaml"
INTENDED = (
    "bring_engine",
    "locate_nutrunner",
    "lift_frame",
    "place_bolts",
    "tighten_b1",
    "tighten_b3",
    "tighten_b2",
    "tighten_b4",
    "tighten_b6",
    "tighten_b5",
    "mount_filters",
    "send_away",
)


@cache
def cell() -> Model:
    return load_model(CELL)


@cache
def supervisor() -> Supervisor:
    return extract_guards(cell())


def test_the_cell_has_the_thesis_size() -> None:
    model = cell()
    assert len(model.resources) >= 6
    assert len(model.all_transitions) >= 80
    assert len(model.all_specs) >= 50
    bolts = [op for op in model.operations if op.name.startswith("tighten_")]
    assert len(bolts) >= 6
    assert all({v.name for v in op.variants} == {"robot", "by_hand"} for op in bolts)


def test_operator_and_controller_lost_values() -> None:
    resources = {r.name: r for r in cell().resources}
    assert [r.name for r in cell().resources if r.operator] == ["operator"]
    assert resources["agv"].controller_lost == (("agv.drive", False),)
    assert resources["nutrunner"].controller_lost == (("nutrunner.run", False),)


def test_guards_extract_fast_from_an_allowed_initial_state() -> None:
    found = supervisor()  # raises ModelErrors if the initial state were forbidden
    assert found.seconds < 5.0  # about 0.6 s on a quiet machine; generous for shared CI
    assert not evaluate(found.forbidden, cell().initial_state())
    guarded = {g.transition for g in found.guards if g.extra != TRUE}
    assert {"agv.go", "robot.to_b1", "nutrunner.start", "operator.ask_lift"} <= guarded


def test_no_timed_out_world_event_is_left_unplanned() -> None:
    """Every effect has a timeout: the plans wait for all of them."""
    effects = [t for t in cell().all_transitions if t.kind is TransitionKind.EFFECT]
    assert effects and all(t.timeout is not None for t in effects)


def test_the_intention_is_reachable_at_the_operation_level() -> None:
    """Breadth-first over decision values and completed operations, under `before`."""
    model = cell()
    (assemble,) = model.intentions
    after: dict[str, set[str]] = {op.name: set() for op in model.operations}
    for spec in model.operation_specs:
        if isinstance(spec, Precedence):
            for i, name in enumerate(spec.order):
                after[name].update(spec.order[:i])
    start = {v.name: v.initial for v in model.decisions}
    key = (tuple(sorted(start.items())), frozenset[str]())
    seen = {key}
    queue = deque([(start, frozenset[str]())])
    while queue:
        decisions, done = queue.popleft()
        if evaluate(assemble.goal, decisions):
            return
        for op in model.operations:
            if not after[op.name] <= done or not evaluate(op.pre, decisions):
                continue
            for variant in op.variants:
                new: dict[str, Value] = dict(decisions)
                for action in variant.effects:
                    assert action.value is not None
                    new[action.target] = evaluate(action.value, decisions)
                state = (new, done | {op.name})
                if (k := (tuple(sorted(new.items())), state[1])) not in seen:
                    seen.add(k)
                    queue.append(state)
    raise AssertionError("no order of operations reaches the intention's goal")


def test_every_operation_has_a_fast_plan_in_the_intended_order() -> None:
    """As the engine plans: the operation's completion is the goal, other decisions frozen."""
    model = supervisor().guarded()
    planner = SatPlanner(model)
    decisions = {v.name for v in model.decisions}
    state: dict[str, Value] = model.initial_state()
    for name in INTENDED:
        op = model.operation(name)
        assert evaluate(op.pre, state), name
        writes = {a.target for v in op.variants for a in v.effects}
        problem = PlanningProblem(
            initial=state,
            completion_choices=(frozenset(t.name for t in op.transitions()),),
            frozen=frozenset(decisions - writes),
            budget=10.0,
        )
        result = planner.plan(problem)
        assert result.status is PlanStatus.FOUND and result.plan is not None, name
        assert result.stats.seconds < 2.0, (name, result.stats.seconds)
        state = dict(result.plan.steps[-1].state)
    assert state["engine_at"] == "gone"


def test_the_cell_survives_a_round_trip() -> None:
    loaded = load_model_text(dump_model(cell()), "assembly_cell.yaml")
    assert loaded == cell()
