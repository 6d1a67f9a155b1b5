"""seqplan over OPC UA, against a real asyncua server on loopback: whole runs of the
assembly cell (Basic256Sha256, sign and encrypt, user and password), the server restarted
mid-run, writes the server refuses, logins it refuses, bindings."""

from __future__ import annotations

from pathlib import Path

import pytest
from opcua_runs import Cell, endpoints, run_over_opcua

from seqplan.errors import ModelErrors
from seqplan.loader import load_model
from seqplan.runtime import events as ev
from seqplan.runtime.network.opcua_nodes import (
    Bindings,
    NodeMap,
    load_bindings,
    parse_opcua_endpoint,
)

ASSEMBLY = "examples/assembly_cell.yaml"
DELAYS = Path("examples/faults/assembly_cell_delays.yaml").read_text()
"""The robot's motion longer than the frame's lift-off: a plant alone infers `moving`."""
ROBOT_CELL = "examples/conveyor_robot.yaml"


def test_the_assembly_cell_runs_end_to_end_over_a_secure_opcua_session(tmp_path: Path) -> None:
    run = run_over_opcua(load_model(ASSEMBLY), endpoints(tmp_path), faults=DELAYS)
    assert run.summary.ok, run.summary
    assert run.summary.completed_operations["send_away"] == 1
    assert not run.violations and not run.driver.refused
    assert run.driver.connections == 1
    # the controller-lost values went to the devices' fallback nodes at the start
    lost = {n: v for r in run.engine.model.resources for n, v in r.controller_lost}
    assert lost and run.devices.fallbacks == lost
    assert run.devices.controller_status == "stopped"


def test_an_opcua_server_restarted_mid_assembly_is_survived(tmp_path: Path) -> None:
    def lifting(e: ev.Event) -> bool:
        return (
            isinstance(e, ev.OperationChanged)
            and e.operation == "lift_frame"
            and e.after == "executing"
        )

    def restart(cell: Cell) -> None:
        cell.background(cell.devices.restart_server())

    run = run_over_opcua(
        load_model(ASSEMBLY), endpoints(tmp_path), faults=DELAYS, when=[(lifting, restart)]
    )
    assert run.summary.ok, run.summary
    assert not run.violations
    assert run.summary.completed_operations["send_away"] == 1


def test_a_silent_device_over_opcua_blocks_its_operations_until_it_is_back(
    tmp_path: Path,
) -> None:
    faults = """
delays: {effects: {conveyor.arrive: 12s}}
faults:
  - {at: 0s, freeze: camera, for: 16s}
"""
    run = run_over_opcua(load_model(ROBOT_CELL), endpoints(tmp_path, secure=False), faults=faults)
    availability = [
        (e.resource, e.available)
        for e in run.of(ev.AvailabilityChanged)
        if isinstance(e, ev.AvailabilityChanged)
    ]
    assert availability == [("camera", False), ("camera", True)]
    changes = [
        (e.before, e.after)
        for e in run.of(ev.OperationChanged)
        if isinstance(e, ev.OperationChanged) and e.operation == "scan"
    ]
    assert ("executing", "error") not in changes
    assert run.summary.ok and not run.violations


def test_the_server_refuses_a_client_writing_a_measured_value_and_a_wrong_password(
    tmp_path: Path,
) -> None:
    """A client that writes conveyor.s2 (a reading: read-only) is refused by the server; a
    client with the wrong password does not get a session."""
    from asyncua import ua
    from asyncua.client.client import Client
    from asyncua.ua.uaerrors import UaError

    from seqplan.runtime.network.opcua_driver import secure

    where = endpoints(tmp_path)
    outcomes: dict[str, str] = {}

    async def intruders(cell: Cell) -> None:
        client = Client(where.client.url)
        await secure(client, where.client, "urn:seqplan:controller")
        await client.connect()
        try:
            await client.get_node("ns=2;s=conveyor.s2").write_value(
                ua.Variant(True, ua.VariantType.Boolean)
            )
            outcomes["write"] = "written"
        except UaError as error:
            outcomes["write"] = type(error).__name__
        finally:
            await client.disconnect()
        wrong = Client(where.client.url)
        await secure(wrong, where.client, "urn:seqplan:controller")
        wrong.set_password("not the password")
        try:
            await wrong.connect()
            outcomes["login"] = "logged in"
            await wrong.disconnect()
        except UaError as error:
            outcomes["login"] = type(error).__name__

    run = run_over_opcua(
        load_model(ROBOT_CELL),
        where,
        actions=[(0.5, lambda cell: cell.background(intruders(cell)))],
    )
    assert outcomes == {"write": "BadUserAccessDenied", "login": "BadUserAccessDenied"}
    assert run.summary.ok and not run.violations
    assert run.engine.runner.state["product"] == "bin"


def test_a_cell_whose_nodes_are_named_by_a_bindings_file_runs(tmp_path: Path) -> None:
    model = load_model(ROBOT_CELL)
    path = tmp_path / "bindings.yaml"
    path.write_text(
        "variables:\n"
        '  conveyor.s1: "ns=3;s=PLC1.DB10.Sensor1"\n'
        '  conveyor.motor: "ns=3;i=1042"\n'
        "heartbeats:\n"
        '  camera: "ns=3;s=Camera.Alive"\n'
    )
    bindings = load_bindings(path, model)
    nodes = NodeMap(model, bindings)
    assert nodes.variables["conveyor.s1"] == "ns=3;s=PLC1.DB10.Sensor1"
    assert nodes.variables["conveyor.s2"] == "ns=2;s=conveyor.s2"
    assert nodes.heartbeats["camera"] == "ns=3;s=Camera.Alive"
    run = run_over_opcua(model, endpoints(tmp_path, secure=False), bindings=bindings)
    assert run.summary.ok and not run.violations


@pytest.mark.parametrize(
    ("text", "line", "problem"),
    [
        (
            'variables:\n  conveyor.nope: "ns=3;s=X"\n',
            2,
            "no measured or goal variable 'conveyor.nope'",
        ),
        ("variables:\n  conveyor.s1: 42\n", 2, "42 is not a node id"),
        (
            'variables:\n  conveyor.s1: "ns=3;s=X"\n  conveyor.s2: "ns=3;s=X"\n',
            3,
            "bound to conveyor.s1 already",
        ),
        ("nodes: {}\n", 1, "unknown key 'nodes'"),
        ('heartbeats:\n  belt: "ns=3;s=X"\n', 2, "no resource 'belt'"),
    ],
)
def test_a_bad_bindings_file_is_located(tmp_path: Path, text: str, line: int, problem: str) -> None:
    path = tmp_path / "bindings.yaml"
    path.write_text(text)
    with pytest.raises(ModelErrors) as caught:
        load_bindings(path, load_model(ROBOT_CELL))
    errors = list(caught.value)
    assert any(problem in e.message for e in errors), errors
    assert errors[0].location is not None and errors[0].location.line == line


@pytest.mark.parametrize(
    ("address", "problem"),
    [
        ("opc.tcp://127.0.0.1:4840", "a secure endpoint needs this side's certificate"),
        ("opc.tcp://127.0.0.1:4840?security=none&cert=x", "certificates are for a secure"),
        ("opc.tcp://127.0.0.1:4840?security=fast", "security is Basic256Sha256_SignAndEncrypt"),
        ("opc.tcp://127.0.0.1:99999?security=none", "the port is not a number"),
        ("http://127.0.0.1:4840", "is not an OPC UA address"),
    ],
)
def test_a_bad_opcua_address_is_bad_input(address: str, problem: str) -> None:
    with pytest.raises(ModelErrors) as caught:
        parse_opcua_endpoint(address, "--plant")
    (error,) = list(caught.value)
    assert problem in error.message and error.location is not None
    assert error.location.file == "--plant"


def test_a_plain_opcua_endpoint_only_when_asked_for() -> None:
    plain = parse_opcua_endpoint("opc.tcp://ctl@127.0.0.1:4840/x?security=none", "--plant")
    assert (
        not plain.secure and plain.username == "ctl" and plain.url == "opc.tcp://127.0.0.1:4840/x"
    )
    assert Bindings() == Bindings({}, {})


def test_a_server_with_a_trust_folder_refuses_a_client_certificate_it_does_not_hold(
    tmp_path: Path,
) -> None:
    """`trust=FOLDER`: only the client certificates in it connect; the controller with
    another certificate gets no session, and the engine sees every resource away."""
    from dataclasses import replace

    from certificates import opcua_pair

    where = endpoints(tmp_path)
    trusted = tmp_path / "trusted"
    trusted.mkdir()
    other = opcua_pair(tmp_path / "other", "someone", "urn:seqplan:someone", server=False)
    (trusted / "someone.der").write_bytes(other.cert.read_bytes())
    strict = replace(where, server=replace(where.server, trust=str(trusted)))
    run = run_over_opcua(load_model(ROBOT_CELL), strict, until=12.0)
    assert run.driver.connections == 0
    assert not run.summary.ok
    away = {
        e.resource
        for e in run.of(ev.AvailabilityChanged)
        if isinstance(e, ev.AvailabilityChanged) and not e.available
    }
    assert away == {r.name for r in run.engine.model.resources}, away
    # the controller's own certificate in the folder: it connects and the cell runs
    assert where.client.cert is not None
    (trusted / "controller.der").write_bytes(Path(where.client.cert).read_bytes())
    run = run_over_opcua(load_model(ROBOT_CELL), strict)
    assert run.driver.connections == 1 and run.summary.ok and not run.violations
