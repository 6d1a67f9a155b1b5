"""seqplan over MQTT, against a real Mosquitto (TLS, passwords, the project's ACL): whole
runs of the assembly cell, the broker killed and restarted mid-run, silent devices,
duplicated and reordered messages, writers the ACL refuses, operators' commands."""

from __future__ import annotations

import asyncio
import json
from collections.abc import Iterator
from pathlib import Path

import aiomqtt
import pytest
from mosquitto import PASSWORD, Broker
from network_runs import Cell, endpoint, run_over_mqtt, states_of

from seqplan.loader import load_model
from seqplan.runtime import events as ev
from seqplan.runtime.network.wire import Topics

ASSEMBLY = "examples/assembly_cell.yaml"
ROBOT_CELL = "examples/conveyor_robot.yaml"


@pytest.fixture
def broker(tmp_path: Path) -> Iterator[Broker]:
    found = Broker(tmp_path / "mosquitto")
    found.start()
    yield found
    found.stop()


def test_the_assembly_cell_runs_end_to_end_over_mqtt_with_tls_and_acls(broker: Broker) -> None:
    run = run_over_mqtt(load_model(ASSEMBLY), broker)
    assert run.summary.ok, run.summary
    assert run.summary.completed_operations["send_away"] == 1
    assert not run.violations
    assert run.driver.session.connections == 1 and not run.driver.refused
    assert run.devices.controller_status == "stopped"
    # the plant saw exactly the goals the engine sent, in order: its world is the engine's
    measured = {n for n, v in run.engine.model.variables.items() if v.kind.value == "measured"}
    final = states_of(run)[-1]
    assert {n: run.plant.state[n] for n in measured} == {n: final[n] for n in measured}


def _restart_when_lifting(cell: Cell) -> None:
    """The broker dies (SIGKILL: nothing saved) and comes back while the frame is lifted."""
    cell.broker.kill()
    cell.broker.start()


def test_a_broker_killed_and_restarted_mid_assembly_is_survived(broker: Broker) -> None:
    def lifting(e: ev.Event) -> bool:
        return (
            isinstance(e, ev.OperationChanged)
            and e.operation == "lift_frame"
            and e.after == "executing"
        )

    run = run_over_mqtt(load_model(ASSEMBLY), broker, when=[(lifting, _restart_when_lifting)])
    assert run.summary.ok, run.summary
    assert run.driver.session.connections >= 2 and run.devices.session.connections >= 2
    assert not run.violations
    assert all(
        after != "error"
        for op in run.engine.operation_states
        for _, after in run.operation_changes(op)
    )
    assert run.summary.completed_operations["send_away"] == 1


def test_a_silent_device_blocks_its_operations_and_the_run_goes_on_when_it_is_back(
    broker: Broker,
) -> None:
    """The camera stops its heartbeat while its connection stays up: scan is blocked (not
    in error); when it is back the product is delivered."""
    faults = """
delays: {effects: {conveyor.arrive: 4s}}
faults:
  - {at: 0s, freeze: camera, for: 12s}
"""
    run = run_over_mqtt(load_model(ROBOT_CELL), broker, faults=faults)
    availability = [
        (e.resource, e.available)
        for e in run.of(ev.AvailabilityChanged)
        if isinstance(e, ev.AvailabilityChanged)
    ]
    assert availability == [("camera", False), ("camera", True)]
    blocked = [
        (e.operation, e.reason)
        for e in run.of(ev.OperationBlocked)
        if isinstance(e, ev.OperationBlocked)
    ]
    assert ("scan", "waiting for camera") in blocked
    assert ("executing", "error") not in run.operation_changes("scan")
    assert run.summary.ok and run.engine.runner.state["product"] == "bin"
    assert not run.violations
    assert run.driver.session.connections == 1


def test_a_value_changed_while_the_device_was_away_is_an_unexpected_event(broker: Broker) -> None:
    """While the camera is silent its reading changes in the world, before it was asked to
    look (no effect explains it); when it is back, the controller reads the new value as the
    world surprising it."""
    faults = """
delays: {effects: {conveyor.arrive: 8s}}
faults:
  - {at: 0s, freeze: camera, for: 7s}
  - {at: 1s, set: {camera.color: red}}
"""
    run = run_over_mqtt(load_model(ROBOT_CELL), broker, faults=faults)
    surprises = [e for e in run.of(ev.Unexpected) if isinstance(e, ev.Unexpected)]
    back = [
        e.at
        for e in run.of(ev.AvailabilityChanged)
        if isinstance(e, ev.AvailabilityChanged) and e.available
    ]
    seen = [e.at for e in surprises if e.variable == "camera.color"]
    assert back and seen and back[0] <= seen[0] < back[0] + 1.0, (surprises, back)
    assert run.summary.ok and not run.violations


async def _publish(broker: Broker, user: str, messages: list[tuple[str, bytes]]) -> None:
    e = endpoint(broker, user)
    tls = aiomqtt.TLSParameters(ca_certs=e.ca)
    async with aiomqtt.Client(
        e.host,
        e.port,
        username=user,
        password=PASSWORD,
        tls_params=tls,
        protocol=aiomqtt.ProtocolVersion.V5,
    ) as client:
        for topic, payload in messages:
            await client.publish(topic, payload, qos=1)


def test_duplicated_and_reordered_readings_are_applied_once_and_in_order(broker: Broker) -> None:
    """Old and repeated readings of conveyor.s2 (stamped before what the plant sent) arrive
    mid-run: the controller drops them; the run is as if they never came."""
    topic = Topics("cell").measured("conveyor", "s2")
    stale = [
        (topic, json.dumps({"value": v, "session": 1, "seq": n}).encode())
        for n, v in ((5, True), (5, True), (3, False), (4, True))
    ]

    def inject(cell: Cell) -> None:
        asyncio.get_running_loop().create_task(_publish(cell.broker, "plant", stale))

    run = run_over_mqtt(load_model(ROBOT_CELL), broker, actions=[(1.0, inject)])
    assert run.driver.sequencer.dropped >= len(stale)
    changes = [e.changes for e in run.of(ev.StateChanged) if isinstance(e, ev.StateChanged)]
    s2 = [c["conveyor.s2"] for c in changes if "conveyor.s2" in c]
    assert s2 == [True, False][: len(s2)] and run.summary.ok
    assert not run.violations


def test_a_device_writing_another_resources_reading_is_refused_by_the_broker(
    broker: Broker,
) -> None:
    """The robot's device publishes a reading of the conveyor: the ACL denies it (logged by
    the broker) and the controller never sees it."""
    topic = Topics("cell").measured("conveyor", "s2")
    forged = [(topic, json.dumps({"value": True, "session": 2**62, "seq": 1}).encode())]

    def inject(cell: Cell) -> None:
        asyncio.get_running_loop().create_task(_publish(cell.broker, "robot", forged))

    since = len(broker.log)
    run = run_over_mqtt(load_model(ROBOT_CELL), broker, actions=[(0.5, inject)])
    denied = broker.wait_for("Denied PUBLISH", 5.0, since=since)
    assert "seqplan/cell/conveyor/measured/s2" in denied
    assert run.summary.ok and not run.violations


def test_a_reading_on_a_topic_that_is_not_a_measured_variable_is_refused_and_logged(
    broker: Broker,
) -> None:
    topic = Topics("cell").measured("conveyor", "motor")  # a goal variable, not measured
    bad = [(topic, json.dumps({"value": True, "session": 2**62, "seq": 1}).encode())]

    def inject(cell: Cell) -> None:
        asyncio.get_running_loop().create_task(_publish(cell.broker, "plant", bad))

    run = run_over_mqtt(load_model(ROBOT_CELL), broker, actions=[(0.5, inject)])
    assert any("conveyor/measured/motor" in r for r in run.driver.refused)
    assert run.summary.ok and not run.violations
