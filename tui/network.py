"""What `seqplan run` needs to drive devices on the network and to be seen from elsewhere:
the plant's address (an MQTT broker or an OPC UA server), the broker the engine publishes
its state and events on and takes operators' commands from, and the engine wired to them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from seqplan.backends.sat import SatPlanner
from seqplan.backends.sat.operations import SatOperationPlanner
from seqplan.errors import Location, ModelErrors
from seqplan.model import Model
from seqplan.runtime.drivers import Driver
from seqplan.runtime.engine import Engine
from seqplan.runtime.journal import Journal, Memory
from seqplan.runtime.network.mqtt_driver import MqttDriver
from seqplan.runtime.network.mqtt_gateway import MqttGateway
from seqplan.runtime.network.mqtt_session import MqttEndpoint, parse_endpoint

if TYPE_CHECKING:  # asyncua takes 0.35 s to import: only a run on OPC UA pays for it
    from seqplan.runtime.network.opcua_nodes import Bindings, OpcuaEndpoint


MIN_TICK_GAP = 0.005
"""Seconds between two ticks of an engine on network devices, at least (`Engine`): under a
flood of readings, at most 200 ticks a second, each taking every reading that arrived
meanwhile; a reading that comes alone waits at most that long after the last tick."""


def plant_endpoint(plant: str, where: str = "--plant") -> MqttEndpoint | OpcuaEndpoint | None:
    """The devices' address `--plant` names: `mqtt://…`, `mqtts://…`, `opc.tcp://…` (each
    may also follow `mqtt:` or `opcua:`); None for a plant in this process."""
    address = plant
    for prefix in ("mqtt:", "opcua:"):
        if plant.startswith(prefix) and "://" in plant[len(prefix) :]:
            address = plant[len(prefix) :]
    if address.startswith(("mqtt://", "mqtts://")):
        return parse_endpoint(address, where)
    if address.startswith("opc.tcp://"):
        from seqplan.runtime.network.opcua_nodes import parse_opcua_endpoint

        return parse_opcua_endpoint(address, where)
    return None


@dataclass(frozen=True)
class NetworkPlan:
    """How a run is wired to the network (all of it checked before anything runs)."""

    plant: MqttEndpoint | OpcuaEndpoint | None = None
    publish: MqttEndpoint | None = None
    """The broker for the engine's state, events and commands: `--publish`, or the plant's
    own broker."""
    bindings: Bindings | None = None


def network_plan(
    model: Model,
    plant: str,
    publish: str | None,
    bindings: str | None,
    operators: Sequence[str],
) -> NetworkPlan:
    """The run's network wiring; bad input is `ModelErrors` located at the option."""
    endpoint = plant_endpoint(plant)
    broker = None if publish is None else parse_endpoint(publish, "--publish")
    if broker is None and isinstance(endpoint, MqttEndpoint):
        broker = endpoint
    if operators and broker is None:
        raise ModelErrors.single(
            "--operators names who may command the cell over MQTT: it needs a broker, "
            "--plant mqtt://HOST/CELL or --publish mqtt://HOST/CELL",
            Location("--operators"),
        )
    found = None
    if bindings is not None:
        if endpoint is None or isinstance(endpoint, MqttEndpoint):
            raise ModelErrors.single(
                "--bindings names OPC UA nodes: it needs --plant opc.tcp://… (MQTT topics "
                "follow the model's names)",
                Location("--bindings"),
            )
        from seqplan.runtime.network.opcua_nodes import load_bindings

        found = load_bindings(bindings, model)
    return NetworkPlan(endpoint, broker, found)


def network_driver(model: Model, plan: NetworkPlan) -> Driver:
    assert plan.plant is not None
    if isinstance(plan.plant, MqttEndpoint):
        return MqttDriver(model, plan.plant)
    from seqplan.runtime.network.opcua_driver import OpcuaDriver

    return OpcuaDriver(model, plan.plant, plan.bindings)


def build_network_engine(
    model: Model,
    names: Sequence[str],
    plan: NetworkPlan,
    *,
    journal: Journal | None = None,
    memory: Memory | None = None,
) -> tuple[Engine, Driver]:
    """An engine on the SAT planners driving the devices `plan.plant` names, waiting for
    any that is away to come back (not ending the run as stuck); resumed from `memory`
    (the devices are where they are), then the intentions `names` started."""
    driver = network_driver(model, plan)
    engine = Engine(
        model,
        transition_planner=SatPlanner,
        operation_planner=SatOperationPlanner,
        drivers=[driver],
        journal=journal,
        wait_for_resources=True,
        min_tick_gap=MIN_TICK_GAP,
    )
    if memory is not None:
        engine.restore(memory)
    for name in names:
        engine.start_intention(name)
    return engine, driver


def gateway(engine: Engine, plan: NetworkPlan, operators: Sequence[str]) -> MqttGateway | None:
    """The engine on `plan.publish`, if the run has a broker (listening from now on: make it
    before the intentions start to publish their first events)."""
    if plan.publish is None:
        return None
    return MqttGateway(engine, plan.publish, operators=operators)
