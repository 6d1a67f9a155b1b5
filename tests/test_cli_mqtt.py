"""`seqplan serve-plant` and `seqplan run --plant mqtts://…` as two processes, as a user
commissions a cell over the network, against a real Mosquitto with TLS and ACLs; and the
network options' bad input."""

from __future__ import annotations

import json
import os
import signal
import subprocess
from pathlib import Path
from typing import Any

import pytest
from console import ROOT, SEQPLAN, seqplan
from mosquitto import Broker

ASSEMBLY = "examples/assembly_cell.yaml"


def serve_plant(env: dict[str, str], *args: str) -> subprocess.Popen[str]:
    """`seqplan ARGS` (a serve-plant) as a process of its own, its output read by the test."""
    return subprocess.Popen(
        [str(SEQPLAN), *args],
        cwd=ROOT,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def test_serve_plant_and_run_assemble_the_cell_over_mqtt(broker: Broker, tmp_path: Path) -> None:
    """The plant in one process, the engine in another, TLS, passwords from the
    environment, the ACL's users; the engine's last state stays retained on the broker."""
    env = {**os.environ, **broker.credentials()}
    plant = serve_plant(env, "serve-plant", ASSEMBLY, "--mqtt", broker.url("plant"), "--speed", "5")
    try:
        assert plant.stdout is not None
        first = plant.stdout.readline()
        assert first.startswith("serving assembly_cell (") and "mqtts://plant@" in first
        result = seqplan(
            "run",
            ASSEMBLY,
            "--plant",
            broker.url("controller"),
            "--speed",
            "5",
            "--journal",
            str(tmp_path / "run.sqlite"),
            env=broker.credentials(),
            timeout=180,
        )
        assert result.returncode == 0, (result.stdout, result.stderr)
        assert "every intention finished" in result.stdout
        assert "send_away ×1" in result.stdout
        assert "Traceback" not in result.stderr
    finally:
        plant.send_signal(signal.SIGTERM)
        out, err = plant.communicate(timeout=30)
    assert plant.returncode == 128 + signal.SIGTERM, err
    assert "controller online" in out and "controller stopped" in out
    assert "mqtt_connected" not in out + err  # logging is for errors only
    final = _retained_state(broker)
    assert final["model"] == "assembly_cell"
    assert [i["state"] for i in final["intentions"]] == ["done"]


@pytest.mark.parametrize(
    ("address", "problem"),
    [
        ("mqtt://127.0.0.1:1883", "the cell must be one topic level"),
        ("mqtt://127.0.0.1:99999/cell", "the port is not a number"),
        ("mqtts://127.0.0.1/cell?ca=/no/such/ca.crt", "the ca file /no/such/ca.crt does not exist"),
        ("mqtt://127.0.0.1/cell?ca=x", "certificates are for mqtts:// addresses"),
        ("mqtts://127.0.0.1/cell?cafile=x", "unknown option 'cafile'"),
        ("tcp://127.0.0.1/cell", "unknown plant 'tcp://127.0.0.1/cell'"),
    ],
)
def test_a_bad_broker_address_is_bad_input_located_at_the_option(
    address: str, problem: str
) -> None:
    result = seqplan("run", ASSEMBLY, "--plant", address, "--no-journal")
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert "Traceback" not in result.stderr and result.stdout == ""
    assert "--plant" in result.stderr and problem in result.stderr, result.stderr


def test_options_for_a_plant_in_this_process_are_refused_with_a_network_plant() -> None:
    result = seqplan(
        "run", ASSEMBLY, "--plant", "mqtt://127.0.0.1:1/cell", "--virtual", "--no-journal"
    )
    assert result.returncode == 2 and "--virtual is for a plant in this process" in result.stderr
    result = seqplan("run", ASSEMBLY, "--operators", "anna", "--virtual", "--no-journal")
    assert result.returncode == 2 and "--operators names who may command" in result.stderr


def test_serve_plant_refuses_a_bad_address() -> None:
    result = seqplan("serve-plant", ASSEMBLY, "--mqtt", "mqtt://127.0.0.1/")
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "--mqtt" in result.stderr and "the cell must be one topic level" in result.stderr


def test_serve_plant_and_run_assemble_the_cell_over_opcua_seen_on_a_broker(
    broker: Broker, tmp_path: Path
) -> None:
    """The plant as a secure OPC UA server in one process, the engine in another
    (Basic256Sha256, sign and encrypt, user and password), publishing its state on the
    broker, where an operator's client reads it."""
    from certificates import opcua_pair
    from mosquitto import free_port

    plant_pair = opcua_pair(tmp_path, "plant", "urn:seqplan:plant", server=True)
    ours = opcua_pair(tmp_path, "controller", "urn:seqplan:controller", server=False)
    address = f"opc.tcp://controller@127.0.0.1:{free_port()}/seqplan/"
    env = {**os.environ, "SEQPLAN_OPCUA_PASSWORD": "plc-password", **broker.credentials()}
    plant = serve_plant(
        env,
        "serve-plant",
        ASSEMBLY,
        "--opcua",
        f"{address}?cert={plant_pair.cert}&key={plant_pair.key}",
        "--faults",
        "examples/faults/assembly_cell_delays.yaml",
        "--speed",
        "5",
    )
    try:
        assert plant.stdout is not None
        first = plant.stdout.readline()
        assert first.startswith("serving assembly_cell (") and "opc.tcp://controller@" in first
        result = seqplan(
            "run",
            ASSEMBLY,
            "--plant",
            f"opcua:{address}?cert={ours.cert}&key={ours.key}&server_cert={plant_pair.cert}",
            "--publish",
            broker.url("controller"),
            "--speed",
            "5",
            "--no-journal",
            env={"SEQPLAN_OPCUA_PASSWORD": "plc-password", **broker.credentials()},
            timeout=180,
        )
        assert result.returncode == 0, (result.stdout, result.stderr)
        assert "every intention finished" in result.stdout and "send_away ×1" in result.stdout
    finally:
        plant.send_signal(signal.SIGTERM)
        out, err = plant.communicate(timeout=30)
    assert plant.returncode == 128 + signal.SIGTERM, err
    assert "controller online" in out and "controller stopped" in out
    final = _retained_state(broker)
    assert final["intentions"] == [
        {"name": "assemble", "instance": 1, "state": "done", "reason": "its goal holds"}
    ]
    assert final["values"]["engine_at"] == "gone"


def _retained_state(broker: Broker) -> dict[str, Any]:
    """The engine's retained state, as an operator (anna) reads it with mosquitto_sub."""
    state = subprocess.run(
        broker.subscriber("anna", "seqplan/cell/engine/state", "-C", "1", "-W", "10"),
        capture_output=True,
        text=True,
        check=True,
    )
    found: dict[str, Any] = json.loads(state.stdout)
    return found


def test_serve_plant_on_a_port_in_use_is_bad_input(tmp_path: Path) -> None:
    import socket

    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        result = seqplan(
            "serve-plant",
            ASSEMBLY,
            "--opcua",
            f"opc.tcp://127.0.0.1:{port}/x?security=none",
            "--until",
            "1s",
        )
    assert result.returncode == 2 and "Traceback" not in result.stderr, result.stderr
    assert "--opcua" in result.stderr and "cannot serve on" in result.stderr


def test_dashboard_connect_refuses_bad_input() -> None:
    result = seqplan("dashboard", "--connect", "mqtt://127.0.0.1/")
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "--connect" in result.stderr and "the cell must be one topic level" in result.stderr
    result = seqplan("dashboard", ASSEMBLY, "--connect", "mqtt://127.0.0.1/cell")
    assert result.returncode == 2 and "give no MODEL" in result.stderr
    result = seqplan("dashboard")
    assert result.returncode == 2 and "Missing argument 'MODEL'" in result.stderr


def test_a_controller_killed_is_reported_lost_by_its_will(broker: Broker) -> None:
    """`seqplan run` killed with SIGKILL: the broker publishes its will, the simulated
    devices read `lost` and take their controller-lost values at once."""
    env = {**os.environ, **broker.credentials()}
    plant = serve_plant(env, "serve-plant", ASSEMBLY, "--mqtt", broker.url("plant"), "--speed", "5")
    controller = None
    try:
        assert plant.stdout is not None
        assert plant.stdout.readline().startswith("serving assembly_cell")
        controller = subprocess.Popen(
            [str(SEQPLAN), "run", ASSEMBLY, "--plant", broker.url("controller"), "--no-journal"],
            cwd=ROOT,
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        assert plant.stdout.readline().endswith("controller online\n")
        controller.kill()
        controller.wait(10)
        lost = plant.stdout.readline()  # after the broker's keepalive: 1.5 × 5 s at most
        assert lost.endswith("controller lost\n"), lost
    finally:
        if controller is not None and controller.poll() is None:
            controller.kill()
        plant.send_signal(signal.SIGTERM)
        plant.communicate(timeout=30)


def test_serve_plant_serves_the_plant2d_cell_over_mqtt(broker: Broker) -> None:
    """The physics cell as the devices' side: its people read the engine's work
    instructions from the broker, as from a local engine."""
    env = {**os.environ, **broker.credentials()}
    plant = serve_plant(
        env,
        "serve-plant",
        "examples/conveyor_robot.yaml",
        "--plant",
        "plant2d",
        "--mqtt",
        broker.url("plant"),
        "--speed",
        "4",
    )
    try:
        assert plant.stdout is not None
        assert plant.stdout.readline().startswith("serving conveyor_robot")
        result = seqplan(
            "run",
            "examples/conveyor_robot.yaml",
            "--plant",
            broker.url("controller"),
            "--speed",
            "4",
            "--no-journal",
            env=broker.credentials(),
            timeout=180,
        )
        assert result.returncode == 0, (result.stdout, result.stderr)
        assert "every intention finished" in result.stdout
    finally:
        plant.send_signal(signal.SIGTERM)
        plant.communicate(timeout=30)
