"""`seqplan serve-plant`: a simulated cell as the devices' side of a network, so a controller
elsewhere (`seqplan run MODEL --plant mqtt://…`) commissions it over the real protocol.

The plant (discrete or plant2d) runs on this process's clock and follows the engine through
the engine's own state and event topics, as it follows a local engine. It runs until
Ctrl-C (or SIGTERM, SIGHUP) or `--until`; one line per change of the controller's status.
"""

from __future__ import annotations

import asyncio
import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import IO

from seqplan.errors import Location, ModelErrors
from seqplan.model import Model
from seqplan.runtime.clock import scaled_event_loop
from seqplan.runtime.discrete_plant import DiscretePlant
from seqplan.runtime.drivers import Driver
from seqplan.runtime.faults import FaultScript, load_faults
from seqplan.runtime.network.mqtt_devices import MqttDevices
from seqplan.runtime.network.mqtt_session import MqttEndpoint, parse_endpoint
from seqplan.runtime.network.opcua_devices import OpcuaDevices
from seqplan.runtime.network.opcua_nodes import OpcuaEndpoint, load_bindings, parse_opcua_endpoint
from seqplan.tui.run import RunOptions, configure_logging, layout_path
from seqplan.tui.signals import STOP_SIGNALS, catchable

EXIT_INTERRUPTED = 130


@dataclass(frozen=True)
class ServeOptions:
    endpoint: MqttEndpoint | OpcuaEndpoint
    plant: str = "discrete"
    bindings: str | None = None
    layout: str | None = None
    faults: str | None = None
    seed: int = 0
    speed: float = 1.0
    until: float | None = None


def serve_endpoint(mqtt: str | None, opcua: str | None) -> MqttEndpoint | OpcuaEndpoint:
    """The address `--mqtt` or `--opcua` gives; bad input located at the option."""
    if mqtt is not None:
        return parse_endpoint(mqtt, "--mqtt")
    assert opcua is not None
    return parse_opcua_endpoint(opcua, "--opcua")


def build_devices(model: Model, options: ServeOptions) -> tuple[MqttDevices | OpcuaDevices, object]:
    """The plant and the bridge that serves its drivers on the broker; bad input (a fault
    script, a layout) is `ModelErrors` before anything connects."""
    drivers: list[Driver]
    plant: object
    if options.plant == "plant2d":
        from seqplan.plant2d.drivers import Plant2D
        from seqplan.plant2d.faults import PlantFaultScript, load_plant_faults
        from seqplan.plant2d.layout import load_layout

        layout = load_layout(layout_path(model, RunOptions(layout=options.layout)), model)
        script = (
            PlantFaultScript()
            if options.faults is None
            else load_plant_faults(options.faults, model, layout)
        )
        world = Plant2D(model, layout, script, seed=options.seed)
        drivers, plant = list(world.drivers), world
    else:
        faults = FaultScript() if options.faults is None else load_faults(options.faults, model)
        discrete = DiscretePlant(model, faults, seed=options.seed)
        drivers, plant = [discrete], discrete
    if isinstance(options.endpoint, OpcuaEndpoint):
        bindings = None if options.bindings is None else load_bindings(options.bindings, model)
        return OpcuaDevices(model, drivers, options.endpoint, bindings), plant
    devices = MqttDevices(model, drivers, options.endpoint)
    follow = getattr(plant, "follow", None)
    if follow is not None:  # the engine's memory and events, from its broker
        devices.listen(follow(devices.memory))
    return devices, plant


def serve_plant(model: Model, options: ServeOptions, out: IO[str] | None = None) -> int:
    """Serve until stopped; the exit code (0 at `--until`, 128 + the signal otherwise)."""
    stream = out or sys.stdout
    devices, _plant = build_devices(model, options)
    configure_logging(None)  # errors only, on standard error
    loop = scaled_event_loop(options.speed)
    received: list[int] = []
    stop = asyncio.Event()

    def on_signal(signum: int) -> Callable[[], None]:
        def handler() -> None:
            received.append(signum)
            stop.set()

        return handler

    async def serve() -> None:
        started = loop.time()

        def show_status(status: str) -> None:
            stream.write(f"{loop.time() - started:9.2f} s  controller {status}\n")
            stream.flush()

        devices.on_status = show_status
        try:
            await devices.start()
        except OSError as error:  # the port is taken, the address is not this machine's
            flag = "--opcua" if isinstance(options.endpoint, OpcuaEndpoint) else "--mqtt"
            raise ModelErrors.single(
                f"cannot serve on {options.endpoint}: {error.strerror or error}", Location(flag)
            ) from None
        resources = ", ".join(d for driver in devices.drivers for d in driver.resources)
        stream.write(f"serving {model.name} ({resources}) on {options.endpoint}\n")
        stream.flush()
        if options.until is not None:
            loop.call_later(options.until, stop.set)
        await stop.wait()
        await devices.stop()

    with asyncio.Runner(loop_factory=lambda: loop) as runner:
        for signum in STOP_SIGNALS:
            if catchable(signum):
                loop.add_signal_handler(signum, on_signal(signum))
        runner.run(serve())
    return 128 + received[0] if received else 0
