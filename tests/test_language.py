"""The loader and the Python API on every construct of the model format."""

from __future__ import annotations

import inspect
from pathlib import Path

import pytest

from seqplan import Defaults, Model, ModelBuilder, ModelErrors, load_model, load_model_text
from seqplan.api import DomainLike
from seqplan.domains import BoolDomain, EnumDomain, RangeDomain
from seqplan.expr import TRUE, Action, Binary, Const, Not, Var
from seqplan.model import (
    OperationInvariant,
    Precedence,
    PropertyKind,
    TransitionKind,
    VarKind,
)

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


@pytest.fixture(scope="module")
def sink() -> Model:
    return load_model(HERE / "models" / "kitchen_sink.yaml")


def test_variables_kinds_domains_and_initials(sink: Model) -> None:
    v = sink.variables
    assert v["press.down"].kind is VarKind.MEASURED and v["press.down"].domain == BoolDomain()
    assert v["press.pressure"].domain == RangeDomain(0, 5) and v["press.pressure"].initial == 0
    # YAML 1.2: on and off are names, not booleans
    assert v["press.mode"].domain == EnumDomain(("on", "off")) and v["press.mode"].initial == "off"
    assert v["press.mode"].doc == "YAML 1.2: on/off are names"
    assert v["press.cmd"].kind is VarKind.GOAL and v["press.cmd"].initial == "idle"
    assert v["press.count"].kind is VarKind.ESTIMATED and v["press.count"].domain == RangeDomain(
        0, 3
    )
    assert v["part"].kind is VarKind.DECISION and v["part"].resource is None
    assert v["batch"].domain == RangeDomain(-2, 2) and v["batch"].initial == -1
    assert sink.state_space_size() == 2 * 6 * 2 * 3 * 4 * 3 * 2 * 5


def test_transitions_resolve_bare_names_and_enum_literals(sink: Model) -> None:
    go = sink.transition("press.go")
    assert go.kind is TransitionKind.CONTROLLED and go.doc == "start a stroke"
    assert go.guard == Binary(
        "&&", Binary("==", Var("press.cmd"), Const("idle")), Not(Var("press.down"))
    )
    assert go.actions == (Action("press.cmd", Const("press")),)
    assert sink.transition("press.pick_any").guard == TRUE
    assert sink.transition("press.pick_any").actions[0].is_free
    tally = sink.transition("press.tally")
    assert tally.kind is TransitionKind.AUTOMATIC
    assert tally.actions[0] == Action("press.count", Binary("+", Var("press.count"), Const(1)))
    assert sink.transition("press.clear").kind is TransitionKind.MAINTENANCE


def test_effect_timeouts_explicit_none_and_default(sink: Model) -> None:
    assert sink.transition("press.descend").timeout == 0.25
    assert sink.transition("press.ascend").timeout is None
    assert sink.transition("press.drift").timeout == 90.0  # the model's default, 1.5min
    assert sink.transition("press.go").timeout is None  # only effects are timed


def test_model_level_transitions_and_specs(sink: Model) -> None:
    assert [t.name for t in sink.transitions] == ["mark", "reset_count"]  # controlled first
    assert sink.transition("reset_count").guard == Binary(
        "&&", Binary("==", Var("press.count"), Const(3)), Var("done")
    )
    assert [s.name for s in sink.all_specs] == [
        "press.no_lift_pressed",
        "press.documented",
        "mode_known",
    ]
    assert sink.all_specs[1].doc == "at most three strokes"


def test_operations_variants_and_their_automatic_transitions(sink: Model) -> None:
    stamp = sink.operation("stamp")
    assert not stamp.has_variants
    assert stamp.variants[0].actions == (Action("press.cmd", Const("lift")),)
    assert stamp.variants[0].effects == (Action("part", Const("pressed")),)
    unload = sink.operation("unload")
    assert [v.name for v in unload.variants] == ["left", "right"]
    transitions = unload.transitions()
    assert [t.name for t in transitions] == ["op.unload.left", "op.unload.right"]
    right = transitions[1]
    assert right.kind is TransitionKind.AUTOMATIC
    assert right.guard == Binary("&&", unload.pre, unload.variants[1].goal)
    assert right.actions == (Action("press.cmd", Const("idle")), Action("part", Const("out")))


def test_intentions_operation_specs_properties_fairness_defaults(sink: Model) -> None:
    produce, idle = sink.intentions
    assert produce.start and produce.reset == ("part", "done")
    assert produce.pre == Binary(">=", Var("batch"), Const(-1))
    assert not idle.start and idle.pre is None and idle.goal == Not(Var("done"))
    order, one, quiet = sink.operation_specs
    assert isinstance(quiet, OperationInvariant) and isinstance(quiet.predicate, Binary)
    assert isinstance(quiet.predicate.left, Binary)
    assert quiet.predicate.left.left == Var("intention.idle_cell")
    assert sink.properties[0].doc == "never lift under pressure"
    assert isinstance(order, Precedence) and order.order == ("stamp", "unload")
    assert isinstance(one, OperationInvariant)
    assert isinstance(one.predicate, Not) and isinstance(one.predicate.operand, Binary)
    assert isinstance(one.predicate.operand.left, Binary)
    assert one.predicate.operand.left.left == Var("op.stamp")
    kinds = [(p.name, p.kind, p.from_any) for p in sink.properties]
    assert kinds == [
        ("safe", PropertyKind.CTL, False),
        ("eventually", PropertyKind.LTL, True),
        ("bounded", PropertyKind.INVAR, False),
    ]
    assert sink.properties[0].text == "AG !(press.cmd == lift && press.pressure == 5)"
    assert sink.properties[2].predicate == Binary("<=", Var("press.count"), Const(3))
    assert sink.fairness == (Not(Var("press.down")), Binary("==", Var("press.cmd"), Const("idle")))
    assert sink.defaults == Defaults(90.0, 12, 0.05, 1.0, 3.0, 20, 0.5)


def kitchen_sink_in_python() -> ModelBuilder:
    b = ModelBuilder(
        "kitchen_sink",
        Defaults(
            effect_timeout=90.0,
            max_steps=12,
            tick_period=0.05,
            recheck_period=1.0,
            availability_timeout=3.0,
            livelock_bound=20,
            plan_budget=0.5,
        ),
    )
    press = b.resource("press", doc="a hydraulic press")
    press.measured("down", bool, False)
    press.measured("pressure", range(0, 6), 0)
    press.measured("mode", ["on", "off"], "off", doc="YAML 1.2: on/off are names")
    press.goal("cmd", "{idle, press, lift}", "idle")
    press.estimated("count", "0..3", 0)
    press.controlled("go", "cmd == idle && !down / cmd := press", doc="start a stroke")
    press.controlled("back", "cmd == press && down / cmd := lift")
    press.controlled("pick_any", "/ cmd := ?")
    press.automatic("tally", "cmd == lift && !down && count < 3 / count := count + 1, cmd := idle")
    press.effect("descend", "cmd == press && !down / down := true, pressure := 5", timeout=0.25)
    press.effect("ascend", "cmd == lift && down / down := false, pressure := 0", timeout=None)
    press.effect("drift", "pressure > 0 && !down / pressure := pressure - 1")
    press.maintenance("clear", "true / down := false, cmd := idle, mode := off")
    press.spec("no_lift_pressed", "!(cmd == lift && pressure == 5 && !down)")
    press.spec("documented", "count <= 3", doc="at most three strokes")
    b.automatic("reset_count", "press.count == 3 && done / press.count := 0")
    b.controlled("mark", "!done / done := true")
    b.spec("mode_known", "press.mode == on || press.mode == off")
    b.decision("part", ["raw", "pressed", "out"], "raw")
    b.decision("done", bool, False)
    b.decision("batch", "-2..2", -1)
    b.operation(
        "stamp",
        pre="part == raw",
        goal="press.down && press.pressure == 5",
        actions="press.cmd := lift",
        effects="part := pressed",
    )
    b.operation(
        "unload",
        pre="part == pressed",
        variants={
            "left": {"goal": "press.mode == on", "effects": "part := out, done := true"},
            "right": {
                "goal": "press.mode == off",
                "actions": "press.cmd := idle",
                "effects": "part := out",
            },
        },
    )
    b.intention("produce", "part == out", pre="batch >= -1", start=True, reset=["part", "done"])
    b.intention("idle_cell", "!done")
    b.precedence("order", "stamp", "unload")
    b.operation_invariant("one", "!(op.stamp == executing && op.unload == executing)")
    b.operation_invariant("quiet", "intention.idle_cell == executing -> op.stamp != executing")
    b.verify(
        "safe",
        ctl="AG !(press.cmd == lift && press.pressure == 5)",
        doc="never lift under pressure",
    )
    b.verify("eventually", ltl="G F !press.down", from_any=True)
    b.verify("bounded", invar="press.count <= 3")
    b.fairness("!press.down")
    b.fairness("press.cmd == idle")
    return b


def test_python_api_builds_the_same_model_as_the_yaml(sink: Model) -> None:
    assert kitchen_sink_in_python().build() == sink


def test_python_api_errors_point_at_the_calling_line() -> None:
    b = ModelBuilder("m")
    b.resource("r").goal("x", bool, False)
    line = inspect.currentframe().f_lineno + 1  # type: ignore[union-attr]
    b.resource("r").controlled("t", "!x && y / x := true")
    with pytest.raises(ModelErrors) as raised:
        b.build()
    (error,) = raised.value.errors
    assert error.location is not None
    assert error.location.file == __file__ and error.location.line == line
    assert error.path == "resources.r.controlled.t"
    assert "unknown variable 'y'" in error.message
    # the snippet is the expression, the carets under the unknown name
    assert error.render().splitlines()[1:] == ["    !x && y / x := true", "          ^"]


def test_the_python_api_domain_forms_agree() -> None:
    forms: list[DomainLike] = [bool, "bool", BoolDomain()]
    built = [ModelBuilder("m").decision("x", f, True).build() for f in forms]
    assert built[0] == built[1] == built[2]
    ranges: list[DomainLike] = [range(0, 4), "0..3", RangeDomain(0, 3)]
    built = [ModelBuilder("m").decision("x", f, 2).build() for f in ranges]
    assert built[0] == built[1] == built[2]


def test_equal_models_ignore_where_things_were_written() -> None:
    a = load_model_text("model: m\ndecisions: {x: bool = true}\n", "a.yaml")
    b = load_model_text("model: m\n\n\ndecisions:\n  x:   'bool = true'\n", "b.yaml")
    assert a == b
    assert a.decisions[0].location != b.decisions[0].location


def test_model_name_defaults_to_the_file_name(tmp_path: Path) -> None:
    path = tmp_path / "press_line.yaml"
    path.write_text("decisions: {x: bool = true}\n")
    assert load_model(path).name == "press_line"


def test_errors_in_block_scalars_point_at_their_own_line() -> None:
    text = "model: m\ndecisions: {x: bool = true}\nspecs:\n  s: >\n    x &&\n    y\n"
    with pytest.raises(ModelErrors) as raised:
        load_model_text(text, "m.yaml")
    (error,) = raised.value.errors
    assert error.location is not None and (error.location.line, error.location.column) == (6, 5)
    assert "unknown variable 'y'" in error.message
    assert error.render().splitlines()[1:] == ["        y", "        ^"]


def test_the_design_pages_example_reports_exactly_what_it_leaves_out() -> None:
    with pytest.raises(ModelErrors) as raised:
        load_model(HERE / "models" / "model_format_example.yaml")
    found = [(e.location.line, e.location.column, e.path, e.message) for e in raised.value]  # type: ignore[union-attr]
    assert found == [
        (
            49,
            22,
            "operations.scan.variants.red.goal",
            "unknown variable 'camera.color' in the goal",
        ),
        (49, 56, "operations.scan.variants.red.effects", "unknown variable 'color' in the effects"),
        (
            50,
            22,
            "operations.scan.variants.green.goal",
            "unknown variable 'camera.color' in the goal",
        ),
        (
            50,
            56,
            "operations.scan.variants.green.effects",
            "unknown variable 'color' in the effects",
        ),
    ]


def test_one_and_true_are_different_constants() -> None:
    """Python says 1 == True; a model must not (an integer written 1 is no boolean)."""
    assert Const(1) != Const(True) and Const(0) != Const(False)
    assert Const(True) == Const(True, (0, 4))  # positions take no part in equality
    assert len({Const(1), Const(True), Const(0), Const(False)}) == 4


OPERATOR_CELL = """\
model: cell
resources:
  worker:
    operator: true
    goal: {task: "{none, bolt} = none"}
    measured: {done: bool = false}
    controlled:
      ask: "task == none && !done / task := bolt"
    effects:
      work: "task == bolt && !done / done := true"
  agv:
    goal: {drive: bool = false, speed: "0..3 = 0"}
    measured: {moving: bool = false}
    controller_lost: {speed: 0, drive: false}
"""


def operator_cell_in_python() -> ModelBuilder:
    b = ModelBuilder("cell")
    worker = b.resource("worker", operator=True)
    worker.goal("task", ["none", "bolt"], "none")
    worker.measured("done", bool, False)
    worker.controlled("ask", "task == none && !done / task := bolt")
    worker.effect("work", "task == bolt && !done / done := true")
    agv = b.resource("agv", controller_lost={"drive": False, "speed": 0})
    agv.goal("drive", bool, False)
    agv.goal("speed", "0..3", 0)
    agv.measured("moving", bool, False)
    return b


def test_operator_resources_and_controller_lost_values_load() -> None:
    worker, agv = load_model_text(OPERATOR_CELL, "cell.yaml").resources
    assert worker.operator and not agv.operator
    assert worker.controller_lost == ()
    # full names, in the order the variables are declared, whatever order the file used
    assert agv.controller_lost == (("agv.drive", False), ("agv.speed", 0))


def test_operator_and_controller_lost_from_python_equal_the_yaml() -> None:
    assert operator_cell_in_python().build() == load_model_text(OPERATOR_CELL, "cell.yaml")
    plain = operator_cell_in_python()
    plain.resource("worker", operator=False)
    assert plain.build() != load_model_text(OPERATOR_CELL, "cell.yaml")
    stopped = operator_cell_in_python()
    stopped.resource("agv", controller_lost={"drive": False, "speed": 1})
    assert stopped.build() != load_model_text(OPERATOR_CELL, "cell.yaml")


def test_controller_lost_reads_quoted_values_and_own_full_names() -> None:
    text = OPERATOR_CELL.replace("{speed: 0, drive: false}", '{agv.speed: "2", drive: "true"}')
    agv = load_model_text(text, "cell.yaml").resources[1]
    assert agv.controller_lost == (("agv.drive", True), ("agv.speed", 2))


def test_python_api_operator_must_be_a_bool() -> None:
    b = ModelBuilder("m")
    line = inspect.currentframe().f_lineno + 1  # type: ignore[union-attr]
    b.resource("r", operator="yes")  # type: ignore[arg-type]
    with pytest.raises(ModelErrors) as raised:
        b.build()
    (error,) = raised.value.errors
    assert error.path == "resources.r.operator" and error.location is not None
    assert error.location.line == line and "True or False" in error.message


def test_python_api_controller_lost_errors_point_at_the_call() -> None:
    b = ModelBuilder("m")
    line = inspect.currentframe().f_lineno + 1  # type: ignore[union-attr]
    r = b.resource("r", controller_lost={"run": 3, "seen": True})
    r.goal("run", bool, False)
    r.measured("seen", bool, False)
    with pytest.raises(ModelErrors) as raised:
        b.build()
    errors = raised.value.errors
    paths = ["resources.r.controller_lost.run", "resources.r.controller_lost.seen"]
    assert [e.path for e in errors] == paths
    assert all(e.location is not None and e.location.line == line for e in errors)
    assert "value '3' is not in the domain bool of r.run" in errors[0].message
    assert "r.seen is a measured variable" in errors[1].message


def test_a_very_long_expression_hashes_without_recursion_and_consistently_with_equality() -> None:
    """Guards extracted from many specifications are long chains; the encoders key their
    caches by whole expressions."""
    from seqplan.expr import Binary, Not, Var

    chain: Binary | Var = Var("x")
    for i in range(20_000):
        chain = Binary("||", chain, Not(Var(f"y{i % 3}")))
    assert hash(chain) == hash(chain)
    left = Binary("&&", Var("x"), Not(Var("y")))
    right = Binary("&&", Var("x", (0, 1)), Not(Var("y", (5, 6))))
    assert left == right and hash(left) == hash(right)
    assert hash(Binary("&&", Var("x"), Var("y"))) != hash(Binary("||", Var("x"), Var("y")))
