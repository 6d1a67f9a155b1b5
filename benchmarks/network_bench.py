"""The controller over the network, measured: a measured change on the wire to the goal on
the wire, over loopback Mosquitto (TLS) and loopback OPC UA (Basic256Sha256); 100
resources at 10 updates per second each for a minute; the reconnect after a broker restart.

The controller is a `seqplan` engine in a process of its own (`echo_controller.py`) on a
model whose automatic transitions answer each reading at once (`motor := s`); this process
is the devices' side (`MqttDevices` or `OpcuaDevices` over a driver that reports readings
and notes when goals arrive), so each sample is device → broker or server → controller →
broker or server → device, timed with one clock. Run from the repository root:

    .venv/bin/python benchmarks/network_bench.py [--quick] [--json FILE]
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import json
import logging
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import AsyncIterator, Mapping
from dataclasses import replace
from pathlib import Path

import structlog

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from certificates import Pair, opcua_pair  # noqa: E402
from mosquitto import PASSWORD, Broker, free_port  # noqa: E402
from reporting import environment, ms  # noqa: E402

from seqplan.domains import Value  # noqa: E402
from seqplan.loader import load_model_text  # noqa: E402
from seqplan.model import Model  # noqa: E402
from seqplan.runtime.drivers import ControllerLink  # noqa: E402
from seqplan.runtime.network.mqtt_devices import MqttDevices  # noqa: E402
from seqplan.runtime.network.mqtt_session import parse_endpoint  # noqa: E402
from seqplan.runtime.network.opcua_devices import OpcuaDevices  # noqa: E402
from seqplan.runtime.network.opcua_nodes import OpcuaEndpoint  # noqa: E402

CONTROLLER = Path(__file__).with_name("echo_controller.py")


def echo_model(resources: int) -> str:
    lines = ["model: echo", "defaults: {availability_timeout: 5s}", "resources:"]
    for i in range(resources):
        lines += [
            f"  r{i}:",
            "    measured: {s: bool = false}",
            "    goal: {motor: bool = false}",
            "    automatic:",
            '      on: "s && !motor / motor := true"',
            '      off: "!s && motor / motor := false"',
            "    effects:",  # the world's: the reading changes by itself (not a surprise)
            '      rise: {do: "!s / s := true", timeout: none}',
            '      fall: {do: "s / s := false", timeout: none}',
        ]
    return "\n".join(lines) + "\n"


class Devices:
    """The `Driver` of every resource, on the devices' side: it reports readings when told
    and keeps when each goal arrived."""

    def __init__(self, model: Model) -> None:
        self.resources = tuple(r.name for r in model.resources)
        self.link: ControllerLink | None = None
        self.arrived: dict[str, asyncio.Event] = {}
        self.goals: dict[str, Value] = {}
        self.times: dict[str, float] = {}

    async def start(self, link: ControllerLink) -> None:
        self.link = link
        link.report({f"{r}.s": False for r in self.resources})
        for r in self.resources:
            link.alive(r)

    def send_goals(self, values: Mapping[str, Value]) -> None:
        now = time.perf_counter()
        for name, value in values.items():
            self.goals[name] = value
            self.times[name] = now
            event = self.arrived.get(name)
            if event is not None:
                event.set()

    def heartbeat(self) -> None:
        """Nothing to do: these devices never watch for the controller going away."""

    async def stop(self, *, controller_leaving: bool) -> None:
        self.link = None


def start_controller(
    model_file: Path, plant: str, seconds: float, env: dict[str, str]
) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, str(CONTROLLER), str(model_file), plant, str(seconds)],
        cwd=ROOT,
        env={**os.environ, **env},
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


async def wait_for(predicate: object, timeout: float) -> None:
    deadline = time.perf_counter() + timeout
    while not predicate():  # type: ignore[operator]
        if time.perf_counter() > deadline:
            raise TimeoutError("the controller did not answer")
        await asyncio.sleep(0.01)


@contextlib.asynccontextmanager
async def mqtt_cell(
    broker: Broker, folder: Path, resources: int
) -> AsyncIterator[tuple[Devices, MqttDevices]]:
    """The echo model's devices served on `broker`, and its controller in a process of its
    own, connected (the devices saw its status `online`)."""
    model_file = folder / f"echo{resources}.yaml"
    model_file.write_text(echo_model(resources))
    model = load_model_text(model_file.read_text(), str(model_file))
    devices = Devices(model)
    endpoint = replace(parse_endpoint(broker.url("plant"), "bench"), password=PASSWORD)
    bridge = MqttDevices(model, [devices], endpoint)
    await bridge.start()
    controller = start_controller(model_file, broker.url("controller"), 600, broker.credentials())
    try:
        await wait_for(lambda: bridge.controller_status == "online", 30)
        yield devices, bridge
    finally:
        controller.terminate()
        controller.wait(30)
        await bridge.stop()


async def latency(
    devices: Devices, bridge: MqttDevices | OpcuaDevices, samples: int
) -> list[float]:
    """Readings of r0.s toggled one at a time; each sample waits for its goal."""
    await wait_for(lambda: bridge.controller_status == "online", 30)
    await asyncio.sleep(0.5)  # the controller's start-up settles
    found = []
    event = devices.arrived.setdefault("r0.motor", asyncio.Event())
    assert devices.link is not None
    for i in range(samples):
        value = i % 2 == 0
        event.clear()
        sent = time.perf_counter()
        devices.link.report({"r0.s": value})
        await asyncio.wait_for(event.wait(), 5)
        while devices.goals.get("r0.motor") != value:
            event.clear()
            await asyncio.wait_for(event.wait(), 5)
        found.append(devices.times["r0.motor"] - sent)
        await asyncio.sleep(0.005)
    return found


def summary(seconds: list[float]) -> dict[str, float]:
    ordered = sorted(seconds)
    return {
        "samples": len(ordered),
        "median_ms": ms(statistics.median(ordered)),
        "p99_ms": ms(ordered[min(len(ordered) - 1, int(0.99 * len(ordered)))]),
        "max_ms": ms(ordered[-1]),
    }


async def mqtt_latency(broker: Broker, folder: Path, samples: int) -> dict[str, float]:
    async with mqtt_cell(broker, folder, 1) as (devices, bridge):
        return summary(await latency(devices, bridge, samples))


async def opcua_latency(folder: Path, samples: int, plant: Pair, ours: Pair) -> dict[str, float]:
    model_file = folder / "echo1.yaml"
    model_file.write_text(echo_model(1))
    model = load_model_text(model_file.read_text(), str(model_file))
    devices = Devices(model)
    url = f"opc.tcp://127.0.0.1:{free_port()}/seqplan/"
    server = OpcuaEndpoint(url, "controller", PASSWORD, True, str(plant.cert), str(plant.key))
    bridge = OpcuaDevices(model, [devices], server)
    await bridge.start()
    address = (
        f"opc.tcp://controller@{url.removeprefix('opc.tcp://')}"
        f"?cert={ours.cert}&key={ours.key}&server_cert={plant.cert}"
    )
    controller = start_controller(model_file, address, 600, {"SEQPLAN_OPCUA_PASSWORD": PASSWORD})
    try:
        return summary(await latency(devices, bridge, samples))
    finally:
        controller.terminate()
        controller.wait(30)
        await bridge.stop()


async def sustained(
    broker: Broker, folder: Path, resources: int, rate: float, seconds: float
) -> dict[str, object]:
    """Every resource's reading toggled `rate` times a second (spread evenly), for `seconds`:
    how many readings got an answer of their own, and how late, early and late in the run."""
    sent: dict[str, tuple[bool, float]] = {}
    lags: list[tuple[float, float]] = []
    late: list[float] = []
    async with mqtt_cell(broker, folder, resources) as (devices, _bridge):
        original = devices.send_goals

        def recording(values: Mapping[str, Value]) -> None:
            original(values)
            now = time.perf_counter()
            for name, value in values.items():
                reading = sent.get(name.replace(".motor", ".s"))
                if reading is not None and reading[0] == value:
                    lags.append((reading[1], now - reading[1]))

        devices.send_goals = recording  # type: ignore[method-assign]
        await asyncio.sleep(1.0)  # the controller's start-up settles
        start = time.perf_counter()
        interval = 1.0 / (rate * resources)
        count = 0
        assert devices.link is not None
        while (now := time.perf_counter()) - start < seconds:
            target = start + count * interval
            if target > now:
                await asyncio.sleep(target - now)
            name = f"r{count % resources}.s"
            value = (count // resources) % 2 == 0
            stamp = time.perf_counter()
            sent[name] = (value, stamp)
            late.append(stamp - target)
            devices.link.report({name: value})
            count += 1
        await asyncio.sleep(2.0)  # the last answers
    early = [lag for at, lag in lags if at - start < 10]
    last = [lag for at, lag in lags if at - start > seconds - 10]
    return {
        "resources": resources,
        "updates_per_second": rate * resources,
        "seconds": seconds,
        "readings_sent": count,
        "goals_answered": len(lags),
        "first_10s": summary(early),
        "last_10s": summary(last),
        "sender_behind_ms_p99": ms(sorted(late)[int(0.99 * len(late))]),
    }


async def reconnect(broker: Broker, folder: Path) -> dict[str, float]:
    """Kill the broker (nothing saved), down 1 s, and start it again: how long until a
    reading gets its goal again, from the broker's start."""
    async with mqtt_cell(broker, folder, 1) as (devices, _bridge):
        await asyncio.sleep(1.0)
        broker.kill()
        await asyncio.sleep(1.0)
        broker.start()
        back = time.perf_counter()
        assert devices.link is not None
        event = devices.arrived.setdefault("r0.motor", asyncio.Event())
        value = devices.goals.get("r0.motor") is not True
        event.clear()
        devices.link.report({"r0.s": value})
        while devices.goals.get("r0.motor") != value:
            event.clear()
            await asyncio.wait_for(event.wait(), 30)
        return {"goal_after_broker_start_ms": ms(devices.times["r0.motor"] - back)}


async def main(quick: bool, folder: Path, pairs: tuple[Pair, Pair]) -> dict[str, object]:
    broker = Broker(folder / "mosquitto", log_types=("error", "warning", "notice", "information"))
    broker.start()
    try:
        samples = 100 if quick else 500
        results: dict[str, object] = {
            "environment": environment(
                aiomqtt=_version("aiomqtt"), asyncua=_version("asyncua"), mosquitto=_mosquitto()
            ),
            "mqtt_tls_latency": await mqtt_latency(broker, folder, samples),
            "opcua_secure_latency": await opcua_latency(folder, samples, *pairs),
            "sustained_mqtt": await sustained(broker, folder, 100, 10.0, 15.0 if quick else 60.0),
            "reconnect_mqtt": await reconnect(broker, folder),
        }
        return results
    finally:
        broker.stop()


def _version(package: str) -> str:
    from reporting import version

    return version(package)


def _mosquitto() -> str:
    found = subprocess.run(["mosquitto", "-h"], capture_output=True, text=True, check=False)
    return (found.stdout or found.stderr).splitlines()[0] if (found.stdout or found.stderr) else "?"


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer samples, 15 s sustained")
    parser.add_argument("--json", help="write the results here as well")
    args = parser.parse_args()
    structlog.configure(wrapper_class=structlog.make_filtering_bound_logger(logging.ERROR))
    folder = Path(tempfile.mkdtemp(prefix="seqplan-network-bench-"))
    pairs = (
        opcua_pair(folder, "plant", "urn:seqplan:plant", server=True),
        opcua_pair(folder, "controller", "urn:seqplan:controller", server=False),
    )
    found = asyncio.run(main(args.quick, folder, pairs))
    text = json.dumps(found, indent=2)
    print(text)
    if args.json:
        Path(args.json).write_text(text + "\n")
