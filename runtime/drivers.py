"""The driver protocol: the engine's only link to where its resources live (SEMANTICS §4).

A driver serves one or more resources: it receives goal values from the engine and reports
measured values and heartbeats back through the `ControllerLink` the engine gives it. It
knows nothing of plans, so a plant in this process, a PLC over OPC UA or an MQTT device can
stand behind the same engine. Heartbeats go both ways: the engine's `heartbeat()` tells a
resource its controller is alive; a resource that hears none for the availability timeout
takes the goal values its model declares for a lost controller (`controller_lost`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Protocol

from seqplan.domains import Value


class ControllerLink(Protocol):
    """What a driver may tell the engine; safe to call from the engine's event loop only."""

    def report(self, values: Mapping[str, Value]) -> None:
        """Measured values (full variable names) as the resource now sees them."""
        ...

    def alive(self, resource: str) -> None:
        """The resource is there (its heartbeat)."""
        ...


class Driver(Protocol):
    resources: tuple[str, ...]
    """The resources this driver serves."""

    async def start(self, link: ControllerLink) -> None:
        """Connect and begin reporting; the first report should carry every measured value."""
        ...

    def send_goals(self, values: Mapping[str, Value]) -> None:
        """New goal values (full names) for the resources served; must not block."""
        ...

    def heartbeat(self) -> None:
        """The controller is alive."""
        ...

    async def stop(self, *, controller_leaving: bool) -> None:
        """Disconnect; with `controller_leaving` the resources are told the controller goes
        (they may take their controller-lost values at once)."""
        ...
