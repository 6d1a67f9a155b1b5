"""Every plant2d fault (issue 11) reaches what the engine promises, in virtual time: an
effect the physics cannot bring about fails and its operation goes to error (with the
maintenance that would bring it back suggested where the model has some), a fault that ends
in time is recovered from and the cell finishes, a resource without heartbeat is unavailable
and its operations wait for it."""

from __future__ import annotations

from plant2d_runs import ASSEMBLY, ROBOT, Run, run_cell

from seqplan.runtime import events as ev


def faults(*lines: str) -> str:
    return "faults:\n" + "".join(f"  - {line}\n" for line in lines)


def failed(run: Run) -> list[str]:
    return [e.effect for e in run.of(ev.EffectFailed)]


def completed_at(run: Run, operation: str) -> float:
    (done,) = [
        e.at
        for e in run.of(ev.OperationChanged)
        if e.operation == operation and e.before == "executing" and e.after == "idle"
    ]
    return float(done)


def availability(run: Run, resource: str) -> list[tuple[float, bool]]:
    return [(e.at, e.available) for e in run.of(ev.AvailabilityChanged) if e.resource == resource]


def test_a_product_lifted_off_the_belt_never_arrives_and_move_goes_to_error() -> None:
    run = run_cell(ROBOT, faults=faults('{when: "conveyor.between", lift: p1}'), until=60.0)
    assert "p1" not in run.plant.world.products
    assert failed(run) == ["conveyor.arrive"]
    assert "error" in run.operation_states("move")
    assert not run.summary.ok
    assert run.final["conveyor.s2"] is False and run.final["product"] == "s1"


def test_a_jammed_belt_fails_depart_and_the_cell_recovers_when_it_runs_again() -> None:
    run = run_cell(ROBOT, faults=faults("{at: 100ms, jam: belt, for: 5s}"))
    assert failed(run) == ["conveyor.depart"]
    assert run.operation_states("move")[:2] == ["executing", "error"]
    assert run.summary.ok  # the product departed once the belt ran: move left error
    assert completed_at(run, "move") > 5.1 + 3.0  # it only rode the belt after the jam
    assert not run.plant.world.belts["belt"].jammed


def test_a_stuck_end_eye_hides_the_arrival_until_it_works_again() -> None:
    run = run_cell(ROBOT, faults=faults("{at: 0s, stick: {conveyor.s2: false}, for: 8s}"))
    assert run.summary.ok and not failed(run)
    assert 8.0 <= completed_at(run, "move") < 8.2  # arrived at about 3.2 s, seen at 8
    stuck = run_cell(ROBOT, faults=faults("{at: 0s, stick: {conveyor.s2: false}}"), until=40.0)
    assert "conveyor.arrive" in failed(stuck) and not stuck.summary.ok


def test_a_frozen_robot_stops_its_heartbeat_and_pick_waits_for_it() -> None:
    run = run_cell(ROBOT, faults=faults('{when: "camera.color != none", freeze: robot, for: 8s}'))
    (gone, back) = availability(run, "robot")
    assert gone[1] is False and back[1] is True
    assert back[0] - gone[0] > 2.0
    assert any(
        e.operation == "pick" and e.reason.startswith("waiting for robot")
        for e in run.of(ev.OperationBlocked)
    )
    assert run.summary.ok
    assert completed_at(run, "pick") > back[0]  # the arm stood still while frozen


def test_a_disconnected_agv_stops_by_itself_and_goes_on_once_reconnected() -> None:
    run = run_cell(ASSEMBLY, faults=faults("{at: 1s, disconnect: agv, for: 9s}"), until=25.0)
    (gone, back) = availability(run, "agv")
    assert not gone[1] and back[1] and 9.9 < back[0] < 10.2
    drivers = {d.resource: d for d in run.plant.drivers}
    assert drivers["agv"].lost_count == 2  # no heartbeat heard: drive := false; then the end
    assert drivers["camera"].lost_count == 1  # only at the end of the run
    assert completed_at(run, "bring_engine") > 10.0  # nominally 6.6 s: it stood meanwhile


def test_a_gripper_knocked_off_its_stand_is_suggested_back_and_hung_up_by_hand() -> None:
    knocked = faults("{at: 0.5s, drop_tool: gripper}")
    alone = run_cell(ASSEMBLY, faults=knocked, until=40.0)
    assert "error" in alone.operation_states("lift_frame") and not alone.summary.ok
    (suggestion,) = {e.steps for e in alone.of(ev.Suggested) if e.operation == "lift_frame"}
    assert "robot.hang_up_gripper" in suggestion
    assert alone.final["gripper.docked"] is False
    confirmed = (
        "commands:\n"
        "  - {at: 8s, confirm: camera.recalibrate, by: anna}\n"
        "  - {at: 9s, confirm: robot.hang_up_gripper, by: anna}\n"
    )
    run = run_cell(ASSEMBLY, faults=knocked, commands=confirmed)
    assert run.summary.ok, run.summary
    done = [e.transition for e in run.of(ev.MaintenanceDone)]
    assert "robot.hang_up_gripper" in done  # seen: the person hung it back physically


def test_an_operator_in_the_robots_way_halts_it_and_it_goes_on_when_they_leave() -> None:
    short = run_cell(ASSEMBLY, faults=faults('{when: "robot.moving", block: robot, for: 6s}'))
    assert short.summary.ok and not failed(short)
    assert short.plant.world.robots["robot"].halted > 1.0
    long = run_cell(
        ASSEMBLY, faults=faults('{when: "robot.moving", block: robot, for: 40s}'), until=30.0
    )
    assert failed(long) == ["robot.arrive"]
    assert "error" in long.operation_states("lift_frame")
    assert long.plant.world.robots["robot"].halted > 10.0


def test_work_done_out_of_sequence_completes_its_operations_by_hand() -> None:
    run = run_cell(ASSEMBLY, faults=faults('{when: "engine.bolts_in", work: bolts_right}'))
    assert run.summary.ok, run.summary
    surprises = {e.transition or e.variable for e in run.of(ev.Unexpected)}
    # no effect of the model explains it (the task on the screen is another), so the bolt
    # is taken as it is and its operation completes by hand, out of the planned order
    assert {"engine.b4", "op.tighten_b4.by_hand", "operator.at"} <= surprises
    assert all(run.final[f"engine.b{k}"] == "hand" for k in (4, 5, 6))


def test_a_frozen_operator_is_waited_for_and_the_cell_still_finishes() -> None:
    """Which bolts the robot takes meanwhile is the planner's choice (the nutrunner's
    physics is tested on the world alone, in test_plant2d_runs.py)."""
    frozen = faults('{when: "engine.bolts_in", freeze: operator, for: 12s}')
    run = run_cell(ASSEMBLY, faults=frozen, until=None)
    assert run.summary.ok, run.summary
    (gone, back) = availability(run, "operator")
    assert not gone[1] and back[1] and back[0] - gone[0] > 6.0
    assert all(run.final[f"engine.b{k}"] in ("robot", "hand") for k in range(1, 7))
    person = run.plant.world.people["operator"]
    assert person.at == "away" and not person.guiding


def test_a_tool_dropped_away_from_its_stand_falls_and_the_world_violates_specifications() -> None:
    """The tool changer lets go of the gripper over the rack while `lock` is still
    commanded: the controller sees specifications violated by the world (and the assembly
    cell has no maintenance that plans back from there: with the discrete plant neither)."""
    dropped = faults('{when: "robot.tool == gripper && robot.act == rack", drop_tool: robot}')
    run = run_cell(ASSEMBLY, faults=dropped, until=30.0)
    world = run.plant.world
    gripper = world.tools["gripper"]
    assert gripper.shape not in world.stands["gstand"][2].inside
    assert gripper.body.position.x < 2.0  # it fell at the rack, far from its stand at 5 m
    assert run.final["robot.tool"] == "none" and run.final["gripper.docked"] is False
    violated = {e.message for e in run.of(ev.EngineError)}
    assert "the specification robot.lock_only_at_a_stand is violated (by the world)" in violated
    assert not run.summary.ok
