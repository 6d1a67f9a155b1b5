"""The controller's side of a cell on MQTT: one `Driver` for every resource of the model,
whose devices publish on a broker (`wire` has the topics).

Measured values arrive as retained messages, so a controller that starts or reconnects gets
every device's current reading at once; it waits (up to `START_WAIT`) for them before the
engine's first tick, by sending itself a message behind them. A reading is applied only if
its topic is a measured variable of the resource it names and its stamp is newer than the
last one applied; anything else is refused and logged (`refused`). Goal values go out
retained, stamped, and all of them again at every reconnect, so a device or a broker that
lost them gets them back. The will says `lost` on the status topic when the controller's
connection dies; a clean stop says `stopped`.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
from collections.abc import Mapping

import aiomqtt
import structlog

from seqplan.domains import Value
from seqplan.model import Model, VarKind
from seqplan.runtime.drivers import ControllerLink
from seqplan.runtime.network.mqtt_session import MqttEndpoint, MqttSession
from seqplan.runtime.network.refusals import Refusals
from seqplan.runtime.network.wire import (
    CONTROLLER,
    LOST,
    ONLINE,
    STOPPED,
    Inbox,
    Stamper,
    Topics,
    variable_topics,
)

log = structlog.get_logger("seqplan.mqtt")

START_WAIT = 5.0
"""Seconds the engine's start waits for the broker and the devices' retained readings."""


def status_payload(status: str) -> bytes:
    return json.dumps({"status": status}).encode()


class MqttDriver:
    """See the module docstring."""

    def __init__(self, model: Model, endpoint: MqttEndpoint, *, identifier: str = "") -> None:
        self.model = model
        self.endpoint = endpoint
        self.topics = Topics(endpoint.cell)
        self.resources = tuple(r.name for r in model.resources)
        self.refused = Refusals("seqplan.mqtt", "mqtt_message_refused")
        """The newest messages refused, and why (also logged)."""
        self._stamper = Stamper()
        self._inbox = Inbox(
            model, variable_topics(model, self.topics, VarKind.MEASURED), self.refused, "measured"
        )
        self.sequencer = self._inbox.sequencer
        self._heartbeats = {self.topics.heartbeat(r): r for r in self.resources}
        self._goals: dict[str, Value] = {}
        self._link: ControllerLink | None = None
        self._synced: asyncio.Event | None = None
        name = identifier or f"seqplan-controller-{endpoint.cell}"
        self._sync_topic = self.topics.sync(f"{name}-{self._stamper.session}")
        root = self.topics.root
        self._own = f"{root}/{CONTROLLER}/"
        self.session = MqttSession(
            endpoint,
            identifier=name,
            subscriptions=(f"{root}/+/measured/#", f"{root}/+/heartbeat", self._sync_topic),
            on_message=self._message,
            will=aiomqtt.Will(
                self.topics.controller_status, status_payload(LOST), qos=1, retain=True
            ),
            on_connect=self._connected,
        )

    # the driver protocol -----------------------------------------------------------------

    async def start(self, link: ControllerLink) -> None:
        self._link = link
        self._synced = asyncio.Event()
        self.session.start()
        with contextlib.suppress(TimeoutError):
            await asyncio.wait_for(self._synced.wait(), START_WAIT)
        if not self._synced.is_set():
            log.warning("mqtt_start_without_readings", broker=str(self.endpoint))

    def send_goals(self, values: Mapping[str, Value]) -> None:
        for name, value in values.items():
            self._goals[name] = value
            self._publish_goal(name, value)

    def heartbeat(self) -> None:
        self.session.send_now(self.topics.controller_heartbeat, self._stamper.payload(True))

    async def stop(self, *, controller_leaving: bool) -> None:
        status = STOPPED if controller_leaving else LOST
        await self.session.close(last=[(self.topics.controller_status, status_payload(status))])
        self._link = None

    # the wire ----------------------------------------------------------------------------

    def _publish_goal(self, name: str, value: Value) -> None:
        variable = self.model.variables[name]
        if variable.resource is None:
            return
        topic = self.topics.goal(variable.resource, variable.local_name)
        self.session.publish(topic, self._stamper.payload(value), retain=True)

    def _connected(self) -> None:
        self.session.publish(self.topics.controller_status, status_payload(ONLINE), retain=True)
        for name, value in self._goals.items():
            self._publish_goal(name, value)
        self.session.publish(self._sync_topic, b"{}")

    def _message(self, topic: str, payload: bytes) -> None:
        if topic == self._sync_topic:
            if self._synced is not None:
                self._synced.set()
            return
        link = self._link
        if link is None or topic.startswith(self._own):  # its own heartbeat, status
            return
        resource = self._heartbeats.get(topic)
        if resource is not None:
            link.alive(resource)
            return
        taken = self._inbox.take(topic, payload)
        if taken is None:
            return
        target, value, newer = taken
        if newer:
            link.report({target.variable: value})
        link.alive(target.resource)
