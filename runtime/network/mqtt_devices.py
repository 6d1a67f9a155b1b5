"""The devices' side of a cell on MQTT: a plant in this process served on a broker, so that
a controller elsewhere drives it over the real protocol (`seqplan serve-plant`).

The plant's drivers are started as the engine would start them, with this bridge as their
`ControllerLink`: what they report goes out as retained, stamped measured values, their
heartbeats as heartbeat messages. Goal values that arrive (newer than the last applied, for
a goal variable of the resource the topic names) go to the driver serving that resource;
the controller's heartbeat to every driver. A plant that follows the controller's memory
and events (the discrete plant's effect guards read estimated variables; plant2d's people
read work instructions) gets both from the engine's state and event topics (`listen`,
`memory`). When the controller's status says it stopped
or was lost, each driver that can takes its controller-lost values at once
(`controller_gone`) instead of waiting for the heartbeat to time out. At every (re)connect
all current readings are published again, so a broker that lost its retained messages has
them back.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import structlog

from seqplan.domains import Value
from seqplan.model import Model, VarKind
from seqplan.runtime import events as ev
from seqplan.runtime.drivers import Driver
from seqplan.runtime.network.mqtt_session import MqttEndpoint, MqttSession
from seqplan.runtime.network.refusals import Refusals
from seqplan.runtime.network.wire import (
    LOST,
    STOPPED,
    Inbox,
    Stamper,
    Topics,
    json_object,
    variable_topics,
)

log = structlog.get_logger("seqplan.mqtt")


class MqttDevices:
    """See the module docstring."""

    def __init__(
        self,
        model: Model,
        drivers: Sequence[Driver],
        endpoint: MqttEndpoint,
        *,
        identifier: str = "",
    ) -> None:
        self.model = model
        self.drivers = tuple(drivers)
        self.topics = Topics(endpoint.cell)
        self.controller_status = ""
        """The controller's last status: online, stopped, lost, or "" before any."""
        self.refused = Refusals("seqplan.mqtt", "mqtt_message_refused")
        self.on_status: Callable[[str], None] | None = None
        """Told each new controller status."""
        self._stamper = Stamper()
        self._inbox = Inbox(
            model, variable_topics(model, self.topics, VarKind.GOAL), self.refused, "goal"
        )
        self.sequencer = self._inbox.sequencer
        self._driver_of = {r: d for d in self.drivers for r in d.resources}
        self._readings: dict[str, Value] = {}
        self._listeners: list[Callable[[object], None]] = []
        self._memory: dict[str, Value] = {
            n: v.initial
            for n, v in model.variables.items()
            if v.kind in (VarKind.ESTIMATED, VarKind.DECISION)
        }
        root = self.topics.root
        self.session = MqttSession(
            endpoint,
            identifier=identifier or f"seqplan-plant-{endpoint.cell}",
            subscriptions=(
                f"{root}/+/goal/#",
                self.topics.controller_heartbeat,
                self.topics.controller_status,
                self.topics.state,
                self.topics.events,
            ),
            on_message=self._message,
            on_connect=self._connected,
        )

    def listen(self, listener: Callable[[object], None]) -> None:
        """Hand every event the engine publishes to `listener` (a plant's `follow`)."""
        self._listeners.append(listener)

    def memory(self) -> Mapping[str, Value]:
        """The controller's estimated and decision variables, as it last published them."""
        return self._memory

    async def start(self) -> None:
        """Start the drivers (their first readings are queued) and connect."""
        for driver in self.drivers:
            await driver.start(self)
        self.session.start()

    async def stop(self) -> None:
        for driver in self.drivers:
            await driver.stop(controller_leaving=False)
        await self.session.close()

    # the drivers' ControllerLink ---------------------------------------------------------

    def report(self, values: Mapping[str, Value]) -> None:
        for name, value in values.items():
            self._readings[name] = value
            self._publish_reading(name, value)

    def alive(self, resource: str) -> None:
        self.session.send_now(self.topics.heartbeat(resource), self._stamper.payload(True))

    # the wire ----------------------------------------------------------------------------

    def _publish_reading(self, name: str, value: Value) -> None:
        variable = self.model.variables[name]
        if variable.resource is None:
            return
        topic = self.topics.measured(variable.resource, variable.local_name)
        self.session.publish(topic, self._stamper.payload(value), retain=True)

    def _connected(self) -> None:
        for name, value in self._readings.items():
            self._publish_reading(name, value)

    def _message(self, topic: str, payload: bytes) -> None:
        if topic == self.topics.controller_heartbeat:
            for driver in self.drivers:
                driver.heartbeat()
            return
        if topic == self.topics.controller_status:
            self._status(payload)
            return
        if topic in (self.topics.state, self.topics.events):
            self._engine(topic, payload)
            return
        taken = self._inbox.take(topic, payload)
        if taken is None:
            return
        target, value, newer = taken
        serving = self._driver_of.get(target.resource)
        if serving is not None and newer:
            serving.send_goals({target.variable: value})

    def _engine(self, topic: str, payload: bytes) -> None:
        """The engine's state (its memory) or one of its events (memory first, then the
        plant's listeners)."""
        data = json_object(payload)
        if data is None:
            return
        if topic == self.topics.state:
            self._remember(data.get("values"))
            return
        event = ev.from_data(data)
        if event is None:
            return
        if isinstance(event, ev.StateChanged):
            self._remember(event.changes)
        for listener in self._listeners:
            listener(event)

    def _remember(self, values: object) -> None:
        if isinstance(values, Mapping):
            for name, value in values.items():
                if name in self._memory and self.model.variables[name].domain.contains(value):
                    self._memory[name] = value

    def _status(self, payload: bytes) -> None:
        data = json_object(payload)
        if data is None:
            self.refused.add(self.topics.controller_status, "not a status message")
            return
        status = str(data.get("status", ""))
        changed = status != self.controller_status
        self.controller_status = status
        log.info("mqtt_controller_status", status=status)
        if changed and self.on_status is not None:
            self.on_status(status)
        if status in (STOPPED, LOST):
            for driver in self.drivers:
                gone = getattr(driver, "controller_gone", None)
                if gone is not None:
                    gone()
