"""Running a whole cell over a real broker, for the network tests.

The controller (engine, MQTT driver, gateway) and the devices (a discrete plant served by
`MqttDevices`) share one process and one sped-up loop, but talk only through Mosquitto.
Every state the controller passes through is checked against every resource specification
(as `scenarios.run_scenario` does in virtual time). Real time, sped up: a run takes a few
seconds; what it waits for, it waits for as events, never by sleeping.
"""

from __future__ import annotations

import asyncio
from collections.abc import Callable, Coroutine, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from mosquitto import PASSWORD, Broker

from seqplan.backends.guards import guarded
from seqplan.domains import Value
from seqplan.model import Model
from seqplan.runtime import events as ev
from seqplan.runtime.clock import scaled_event_loop
from seqplan.runtime.discrete_plant import DiscretePlant
from seqplan.runtime.engine import Engine, Summary
from seqplan.runtime.faults import load_faults_text
from seqplan.runtime.network.mqtt_devices import MqttDevices
from seqplan.runtime.network.mqtt_driver import MqttDriver
from seqplan.runtime.network.mqtt_gateway import MqttGateway
from seqplan.runtime.network.mqtt_session import MqttEndpoint, parse_endpoint
from seqplan.system import System
from seqplan.tui.network import NetworkPlan, build_network_engine, gateway

SPEED = 5.0
"""Engine seconds per wall-clock second in these runs."""


def endpoint(broker: Broker, user: str, cell: str = "cell") -> MqttEndpoint:
    return replace(parse_endpoint(broker.url(user, cell), "test"), password=PASSWORD)


@dataclass
class Run:
    """A run over the network: its engine, plant and summary, every event, and every
    specification violated in a state it passed through (time, name)."""

    engine: Engine
    plant: DiscretePlant
    summary: Summary
    events: list[ev.Event]
    violations: list[tuple[float, str]]

    def of(self, kind: type[ev.Event]) -> list[ev.Event]:
        return [e for e in self.events if isinstance(e, kind)]


@dataclass
class NetworkRun(Run):
    driver: MqttDriver
    gateway: MqttGateway
    devices: MqttDevices

    def operation_changes(self, operation: str) -> list[tuple[str, str]]:
        return [
            (e.before, e.after)
            for e in self.of(ev.OperationChanged)
            if isinstance(e, ev.OperationChanged) and e.operation == operation
        ]


Action = Callable[["Cell"], object]


def record(
    engine: Engine,
    when: Sequence[tuple[Callable[[ev.Event], bool], Callable[[Any], object]]],
    cell: object,
) -> tuple[list[ev.Event], list[tuple[float, str]]]:
    """Every event of the run, and every (time, specification) violated in a state it
    passed through; each `when` action called once, at the first event it accepts."""
    recorded: list[ev.Event] = []
    violations: list[tuple[float, str]] = []
    system = System(engine.model)
    current: dict[str, Value] = dict(engine.runner.state)
    pending = list(when)

    def listener(event: ev.Event) -> None:
        recorded.append(event)
        if isinstance(event, ev.StateChanged):
            current.update(event.changes)
            for spec in system.violated_specs(current):
                violations.append((event.at, spec.name))
        for entry in list(pending):
            if entry[0](event):
                pending.remove(entry)
                entry[1](cell)

    engine.bus.listen(listener)
    return recorded, violations


@dataclass
class Cell:
    """What a test's action may touch while the run goes on."""

    engine: Engine
    devices: MqttDevices
    plant: DiscretePlant
    broker: Broker
    tasks: list[asyncio.Task[None]] = field(default_factory=list)

    def background(self, work: Coroutine[object, object, None]) -> None:
        """Run `work` beside the engine (a test's client), kept until the run ends."""
        self.tasks.append(asyncio.get_running_loop().create_task(work))


def run_over_mqtt(
    model: Model,
    broker: Broker,
    *,
    faults: str = "",
    intents: Sequence[str] = (),
    actions: Sequence[tuple[float, Action]] = (),
    when: Sequence[tuple[Callable[[ev.Event], bool], Action]] = (),
    operators: Sequence[str] = ("anna",),
    until: float = 300.0,
    seed: int = 0,
) -> NetworkRun:
    """Run `model` (guards extracted here) over `broker`; `actions` at engine times, and
    each `when` action once, at the first event its predicate accepts (synchronously, in
    the engine's listener: keep them quick, or schedule)."""
    model = guarded(model)
    script = load_faults_text(faults, model, "<faults>") if faults else None
    plant = DiscretePlant(model, script, seed=seed)
    devices = MqttDevices(model, [plant], endpoint(broker, "plant"))
    devices.listen(plant.follow(devices.memory))
    controller = endpoint(broker, "controller")
    plan = NetworkPlan(controller, controller)
    engine, driver = build_network_engine(model, (), plan)
    on_broker = gateway(engine, plan, operators)
    assert isinstance(driver, MqttDriver) and on_broker is not None
    cell = Cell(engine, devices, plant, broker)
    recorded, violations = record(engine, when, cell)
    for name in intents:
        engine.start_intention(name)

    async def main() -> Summary:
        loop = asyncio.get_running_loop()
        await devices.start()
        on_broker.start()
        for at, action in actions:
            loop.call_later(at, action, cell)
        try:
            return await engine.run(until=until)
        finally:
            await on_broker.stop()
            await devices.stop()

    loop = scaled_event_loop(SPEED)
    with asyncio.Runner(loop_factory=lambda: loop) as runner:
        summary = runner.run(main())
    return NetworkRun(engine, plant, summary, recorded, violations, driver, on_broker, devices)


def states_of(run: NetworkRun) -> list[Mapping[str, Value]]:
    """Every state the controller passed through, in order."""
    current: dict[str, Value] = dict(run.engine.model.initial_state())
    states: list[Mapping[str, Value]] = [dict(current)]
    for event in run.of(ev.StateChanged):
        assert isinstance(event, ev.StateChanged)
        current.update(event.changes)
        states.append(dict(current))
    return states
