"""Both example cells run to done on the plant2d physics (issue 11), in virtual time: the
world did the work (the product lies in the bin, the engine left with its frame and its
bolts tight), no resource specification was ever violated, and the same seed gives the same
run, event for event."""

from __future__ import annotations

import pytest
from plant2d_runs import ASSEMBLY, ROBOT, cell, run_cell

from seqplan.plant2d.layout import load_layout_text
from seqplan.plant2d.world import World
from seqplan.runtime import events as ev


def test_the_conveyor_robot_cell_delivers_its_product_into_the_bin() -> None:
    run = run_cell(ROBOT)
    assert run.summary.ok, run.summary
    assert run.summary.completed_operations == {"move": 1, "scan": 1, "pick": 1, "place": 1}
    world = run.plant.world
    assert run.final["product"] == "bin"
    assert run.final["color"] == world.products["p1"].color != "none"  # what the camera saw
    product = world.products["p1"].body.position
    assert 2.25 < product.x < 2.75 and product.y < 0.5, product  # inside the bin, physically
    assert world.bins["bin"].sees()
    assert world.robots["robot"].gripped is None
    assert not run.violations
    assert not run.of(ev.EffectFailed)
    # the plan picks a colour (optimistically); a product of the other colour is the world
    # taking the other variant, nothing else surprises the controller
    surprises = {e.transition for e in run.of(ev.Unexpected)}
    assert surprises <= {"camera.see_green", "op.scan.green", "camera.see_red", "op.scan.red"}
    # the belt carried it: about 1.65 m at 0.5 m/s before `move` completed
    (moved,) = [
        e for e in run.of(ev.OperationChanged) if e.operation == "move" and e.after == "idle"
    ]
    assert 3.0 < moved.at < 4.0


def test_the_assembly_cell_assembles_the_engine_and_sends_it_away() -> None:
    run = run_cell(ASSEMBLY)
    assert run.summary.ok, run.summary
    done = run.summary.completed_operations
    assert set(done) == {
        "bring_engine",
        "locate_nutrunner",
        "lift_frame",
        "place_bolts",
        *(f"tighten_b{k}" for k in range(1, 7)),
        "mount_filters",
        "send_away",
    }
    assert run.final["engine_at"] == "gone" and run.final["agv.at"] == "outside"
    assert all(run.final[f"engine.b{k}"] != "loose" for k in range(1, 7))
    world = run.plant.world
    agv = world.agvs["agv"]
    assert abs(agv.body.position.x - agv.outside) < 1e-6
    engine = agv.engine
    assert engine is not None and not engine.bolts_in  # the next engine, not yet assembled
    assert "frame" not in world.frames  # the frame left on the assembled engine
    robot = world.robots["robot"]
    assert robot.tool_name == run.final["robot.tool"]  # what it reported is what it carries
    assert world.read()["nutrunner.at"] == run.final["nutrunner.at"]
    if robot.tool is not None:
        assert robot.tool.body is world.tools[robot.tool_name].body
    assert not run.violations
    assert not run.of(ev.EffectFailed)
    assert world.people["operator"].at == "away"


def test_the_same_seed_gives_the_same_run_and_another_seed_another() -> None:
    first, second = run_cell(ASSEMBLY, until=30.0), run_cell(ASSEMBLY, until=30.0)
    assert first.trace() == second.trace()
    assert len(first.trace()) > 50
    a, b = first.plant.world, second.plant.world
    assert a.steps == b.steps > 0
    assert a.robots["robot"].body.position == b.robots["robot"].body.position
    assert a.people["operator"].body.position == b.people["operator"].body.position
    other = run_cell(ASSEMBLY, until=30.0, seed=1)  # the operator's pace comes from the seed
    assert other.trace() != first.trace()


def test_the_world_replays_exactly_and_the_seed_is_what_varies_it() -> None:
    """Without the engine: the same commands give bit-identical bodies."""
    _, layout = cell(ROBOT)

    def drive() -> tuple[float, float]:
        world = World(layout, seed=3)
        world.command("belt.motor", True)
        world.step(400)
        position = world.products["p1"].body.position
        return (position.x, position.y)

    assert drive() == drive()
    assert drive()[0] > 1.7  # it rode the belt to the end stop


def test_the_scene_shows_every_body_sensor_and_zone_with_its_state() -> None:
    _, layout = cell(ASSEMBLY)
    world = World(layout)
    scene = world.scene()
    kinds = {item.kind for item in scene.items}
    assert {
        "agv",
        "engine",
        "frame",
        "rack",
        "stand",
        "tool",
        "arm",
        "camera",
        "operator",
        "zone",
    } <= kinds
    assert scene.named("frame").label == "rack"
    assert not scene.named("robot").active  # nothing on the tool changer
    assert not scene.named("station").active  # nobody in the safety zone yet
    world.command("agv.dest", "station")
    world.command("agv.drive", True)
    world.command("operator.task", "lift")  # the person walks to the left of the engine
    world.step(480)
    moved = world.scene()
    assert moved.named("station").active and moved.named("operator").label == "lift"
    assert moved.named("agv").active
    assert moved.named("agv").shape != scene.named("agv").shape
    _, robot_layout = cell(ROBOT)
    cell_scene = World(robot_layout).scene()
    assert cell_scene.named("eye_start").active and not cell_scene.named("eye_end").active
    product = cell_scene.named("p1")
    assert product.kind == "product" and product.label in ("red", "green")
    assert cell_scene.bounds == robot_layout.bounds


def test_a_random_colour_comes_from_the_seed() -> None:
    model, _ = cell(ROBOT)
    text = ROBOT.with_name("conveyor_robot.plant2d.yaml").read_text(encoding="utf-8")
    assert "color: random" in text
    layout = load_layout_text(text, model)
    colours = [World(layout, seed=seed).products["p1"].color for seed in range(12)]
    assert colours == [World(layout, seed=seed).products["p1"].color for seed in range(12)]
    assert set(colours) == {"red", "green"}  # the camera's colours, both drawn


def test_a_bug_in_the_world_stops_the_run_instead_of_silencing_every_resource(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    def broken(self: World, count: int = 1) -> None:
        if self.time > 1.0:
            raise RuntimeError("boom")
        self.steps += count
        self.time = self.steps * self.dt

    monkeypatch.setattr(World, "step", broken)
    run = run_cell(ROBOT, until=30.0)
    assert isinstance(run.plant.crashed, RuntimeError)
    assert run.summary.end_reason.startswith("internal error in plant2d: RuntimeError('boom')")
    assert run.summary.ended_at < 2.0


def test_the_robot_takes_the_nutrunner_the_camera_found_and_torques_a_bolt() -> None:
    """The world alone, commanded as the controller would: the camera finds the nutrunner
    on stand A, the tool changer locks onto it, its tip goes onto bolt b4 of the docked
    engine and the spindle torques it in `tighten` seconds (2 s); off its stand it is no
    longer seen."""
    _, layout = cell(ASSEMBLY)
    world = World(layout)

    def until(signal: str, value: object, seconds: float = 15.0) -> float:
        for _ in range(int(seconds / world.dt)):
            world.step()
            if world.read()[signal] == value:
                return world.time
        raise AssertionError(f"{signal} never became {value} ({world.read()[signal]})")

    world.command("agv.dest", "station")
    world.command("agv.drive", True)
    until("agv.at", "station")
    world.command("agv.drive", False)
    world.command("camera.trigger", True)
    until("camera.found", "stand_a")
    world.command("camera.trigger", False)
    world.command("robot.target", "stand_a")
    until("robot.pose", "stand_a")
    world.command("robot.lock", True)
    until("robot.tool", "nutrunner", 1.0)
    assert world.read()["nutrunner.at"] == "robot"
    engine = world.agvs["agv"].engine
    assert engine is not None
    engine.bolts_in = True  # the person placed them (their work is timed state)
    world.command("robot.target", "b4")
    until("robot.pose", "b4")
    tip = world.tools["nutrunner"].tip
    bolt = engine.body.local_to_world(engine.bolts["b4"])
    assert tip.get_distance(bolt) < 0.03
    world.command("nutrunner.run", True)
    started = until("nutrunner.running", True, 1.0)
    tightened = until("engine.b4", "robot", 5.0)
    assert 1.9 < tightened - started < 2.2
    assert world.read()["engine.b5"] == "loose"


def test_a_tool_hangs_on_the_arm_and_falls_when_let_go_away_from_its_stand() -> None:
    _, layout = cell(ASSEMBLY)
    world = World(layout)

    def run(seconds: float) -> None:
        world.step(int(seconds / world.dt))

    world.command("robot.target", "gstand")
    run(3.0)
    world.command("robot.lock", True)
    run(0.5)
    assert world.read()["robot.tool"] == "gripper" and not world.read()["gripper.docked"]
    world.command("robot.target", "home")
    run(3.0)
    gripper = world.tools["gripper"].body
    flange = world.robots["robot"].flange
    assert world.read()["robot.pose"] == "home"
    assert abs(gripper.position.x - flange.x) < 0.01  # it hangs under the flange
    assert abs(flange.y - gripper.position.y - 0.075) < 0.01
    world.command("robot.lock", False)  # let go over the AGV's track, not on a stand
    run(2.0)
    values = world.read()
    assert values["robot.tool"] == "none" and values["robot.locked"] is False
    assert values["gripper.docked"] is False
    assert gripper.position.y < 1.0  # it fell (from 2.2 m)
    assert world.drop_tool("robot") == ""  # nothing left to drop
