"""seqplan over MQTT, against a real Mosquitto (TLS, passwords, the project's ACL): whole
runs of the assembly cell, the broker killed and restarted mid-run, silent devices,
duplicated and reordered messages, writers the ACL refuses, operators' commands."""

from __future__ import annotations

import asyncio
import json
from collections.abc import Mapping, Sequence

import aiomqtt
from mosquitto import PASSWORD, Broker
from network_runs import Cell, endpoint, run_over_mqtt, states_of

from seqplan.loader import load_model
from seqplan.runtime import events as ev
from seqplan.runtime.network.wire import Topics

ASSEMBLY = "examples/assembly_cell.yaml"
ROBOT_CELL = "examples/conveyor_robot.yaml"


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
    """The broker dies (SIGKILL: nothing saved) and comes back while the frame is lifted;
    its start is waited for off the loop, which goes on meanwhile."""
    cell.broker.kill()
    cell.background(asyncio.to_thread(cell.broker.start))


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
    errors = [
        (e.operation, e.reason)
        for e in run.of(ev.OperationChanged)
        if isinstance(e, ev.OperationChanged) and e.after == "error"
    ]
    assert not errors, (errors, [e for e in run.of(ev.EffectFailed)])
    assert run.summary.completed_operations["send_away"] == 1


def test_a_silent_device_blocks_its_operations_and_the_run_goes_on_when_it_is_back(
    broker: Broker,
) -> None:
    """The camera stops its heartbeat while its connection stays up: scan is blocked (not
    in error); when it is back the product is delivered."""
    faults = """
delays: {effects: {conveyor.arrive: 12s}}
faults:
  - {at: 0s, freeze: camera, for: 16s}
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
        cell.background(_publish(cell.broker, "plant", stale))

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
        cell.background(_publish(cell.broker, "robot", forged))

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
        cell.background(_publish(cell.broker, "plant", bad))

    run = run_over_mqtt(load_model(ROBOT_CELL), broker, actions=[(0.5, inject)])
    assert any("conveyor/measured/motor" in r for r in run.driver.refused)
    assert run.summary.ok and not run.violations


async def _operator(
    broker: Broker,
    user: str,
    commands: Sequence[tuple[str, Mapping[str, object]]],
    answers: list[dict[str, object]],
) -> None:
    """An operator's client: sends each (topic, command) and collects the answers on its
    own answer topic until there is one per command sent on it."""
    e = endpoint(broker, user)
    topics = Topics("cell")
    expected = sum(1 for topic, _ in commands if topic == topics.command(user))
    async with aiomqtt.Client(
        e.host,
        e.port,
        username=user,
        password=PASSWORD,
        tls_params=aiomqtt.TLSParameters(ca_certs=e.ca),
        protocol=aiomqtt.ProtocolVersion.V5,
    ) as client:
        await client.subscribe(topics.answer(user), qos=1)
        for topic, command in commands:
            await client.publish(topic, json.dumps(command).encode(), qos=1)
        async for message in client.messages:
            answers.append(json.loads(bytes(message.payload)))
            if len(answers) >= expected:
                return


def test_operators_command_the_cell_over_mqtt_once_each_and_only_with_rights(
    broker: Broker,
) -> None:
    """anna holds pick (the command arrives twice: it is carried out once and answered
    twice), bob has no command rights, and anna cannot write bob's command topic (the ACL);
    anna releases pick later and the run finishes."""
    topics = Topics("cell")
    hold = {"id": "1", "command": "hold", "target": "pick", "why": "inspect the gripper"}
    release = {"id": "2", "command": "release", "target": "pick"}
    anna: list[dict[str, object]] = []
    bob: list[dict[str, object]] = []

    def commands(cell: Cell) -> None:
        cell.background(
            _operator(
                cell.broker,
                "anna",
                [
                    (topics.command("anna"), hold),
                    (topics.command("anna"), hold),
                    (topics.command("bob"), {"id": "9", "command": "pause", "target": "cell"}),
                ],
                anna,
            )
        )
        cell.background(_operator(cell.broker, "bob", [(topics.command("bob"), hold)], bob))

    def release_later(cell: Cell) -> None:
        cell.background(_operator(cell.broker, "anna", [(topics.command("anna"), release)], []))

    since = len(broker.log)
    run = run_over_mqtt(
        load_model(ROBOT_CELL), broker, actions=[(0.5, commands), (8.0, release_later)]
    )
    answered = [
        (e.command, e.by, e.accepted)
        for e in run.of(ev.CommandAnswered)
        if isinstance(e, ev.CommandAnswered)
    ]
    assert answered.count(("hold", "anna", True)) == 1
    assert ("hold", "bob", False) in answered and ("release", "anna", True) in answered
    assert not any(c == "pause" for c, _, _ in answered)
    assert [a["id"] for a in anna] == ["1", "1"] and all(a["accepted"] for a in anna)
    assert bob and not bob[0]["accepted"] and "no command rights" in str(bob[0]["refusal"])
    assert "seqplan/cell/commands/bob" in broker.wait_for("Denied PUBLISH", 5.0, since=since)
    picked = [
        e.at
        for e in run.of(ev.OperationChanged)
        if isinstance(e, ev.OperationChanged) and e.operation == "pick" and e.after == "executing"
    ]
    assert picked and picked[0] >= 8.0  # held until anna released it (it is ready at 5 s)
    assert run.summary.ok and not run.violations


def test_a_slow_consumer_of_the_engines_events_does_not_slow_the_cell(broker: Broker) -> None:
    """An operator's client subscribes to the engine's state and events and then stops
    reading (SIGSTOP): the broker queues for it, then drops; the cell runs as before."""
    import signal
    import subprocess

    reader = subprocess.Popen(
        broker.subscriber("anna", "seqplan/cell/engine/#", "-q", "1"),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        broker.wait_for("New client connected", 10.0)
        reader.send_signal(signal.SIGSTOP)
        run = run_over_mqtt(load_model(ASSEMBLY), broker)
        assert run.summary.ok and not run.violations
        assert run.summary.completed_operations["send_away"] == 1
        assert run.gateway.session.pending == 0  # every event the broker acknowledged
    finally:
        reader.send_signal(signal.SIGCONT)
        reader.kill()
        reader.wait(10)
