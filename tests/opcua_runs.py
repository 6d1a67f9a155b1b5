"""Running a whole cell over a real OPC UA session (asyncua on both sides, loopback), for
the network tests: the devices' server (`OpcuaDevices` over a discrete plant) and the
controller (engine and `OpcuaDriver`) share one sped-up loop and talk only over TCP,
Basic256Sha256 with sign-and-encrypt and a user name and password unless asked otherwise.
Every state the controller passes through is checked against every specification."""

from __future__ import annotations

import asyncio
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from certificates import opcua_pair
from mosquitto import PASSWORD, free_port
from network_runs import Run, record

from seqplan.backends.guards import guarded
from seqplan.model import Model
from seqplan.runtime import events as ev
from seqplan.runtime.clock import scaled_event_loop
from seqplan.runtime.discrete_plant import DiscretePlant
from seqplan.runtime.engine import Engine, Summary
from seqplan.runtime.faults import load_faults_text
from seqplan.runtime.network.opcua_devices import OpcuaDevices
from seqplan.runtime.network.opcua_driver import OpcuaDriver
from seqplan.runtime.network.opcua_nodes import Bindings, OpcuaEndpoint
from seqplan.tui.network import NetworkPlan, build_network_engine

SPEED = 5.0


@dataclass(frozen=True)
class Endpoints:
    server: OpcuaEndpoint
    client: OpcuaEndpoint


def endpoints(folder: Path, *, secure: bool = True, user: str = "controller") -> Endpoints:
    url = f"opc.tcp://127.0.0.1:{free_port()}/seqplan/"
    if not secure:
        plain = OpcuaEndpoint(url, secure=False)
        return Endpoints(plain, plain)
    server = opcua_pair(folder, "plant", "urn:seqplan:plant", server=True)
    client = opcua_pair(folder, "controller", "urn:seqplan:controller", server=False)
    return Endpoints(
        OpcuaEndpoint(url, "controller", PASSWORD, True, str(server.cert), str(server.key)),
        OpcuaEndpoint(
            url, user, PASSWORD, True, str(client.cert), str(client.key), str(server.cert)
        ),
    )


@dataclass
class OpcuaRun(Run):
    driver: OpcuaDriver
    devices: OpcuaDevices


@dataclass
class Cell:
    engine: Engine
    devices: OpcuaDevices
    plant: DiscretePlant
    tasks: list[asyncio.Task[None]] = field(default_factory=list)

    def background(self, work: object) -> None:
        self.tasks.append(asyncio.get_running_loop().create_task(work))  # type: ignore[arg-type]


Action = Callable[[Cell], object]


def run_over_opcua(
    model: Model,
    where: Endpoints,
    *,
    faults: str = "",
    bindings: Bindings | None = None,
    actions: Sequence[tuple[float, Action]] = (),
    when: Sequence[tuple[Callable[[ev.Event], bool], Action]] = (),
    until: float = 300.0,
) -> OpcuaRun:
    model = guarded(model)
    script = load_faults_text(faults, model, "<faults>") if faults else None
    plant = DiscretePlant(model, script)
    devices = OpcuaDevices(model, [plant], where.server, bindings)
    engine, driver = build_network_engine(model, (), NetworkPlan(where.client, None, bindings))
    assert isinstance(driver, OpcuaDriver)
    cell = Cell(engine, devices, plant)
    recorded, violations = record(engine, when, cell)

    async def main() -> Summary:
        loop = asyncio.get_running_loop()
        await devices.start()
        for at, action in actions:
            loop.call_later(at, action, cell)
        try:
            summary: Summary = await engine.run(until=until)
            return summary
        finally:
            await devices.stop()

    loop = scaled_event_loop(SPEED)
    with asyncio.Runner(loop_factory=lambda: loop) as runner:
        summary = runner.run(main())
    return OpcuaRun(engine, plant, summary, recorded, violations, driver, devices)
