"""The controller's side of a cell on OPC UA: one `Driver` for every resource of the model,
its devices' variables nodes on a server (a PLC's, or `seqplan serve-plant --opcua`).

Measured values come as data-change notifications of one subscription, which also watches
each resource's heartbeat counter: a count is the resource saying it is alive. Goal values
and the controller's own heartbeat count are written; a write that fails (the server is
away) is kept and written again once the session is back, only the newest value of each
node. At the start the controller-lost values go to the devices' fallback nodes (SEMANTICS
§9: a PLC that stops hearing the controller takes them by itself), and the start waits (up
to `START_WAIT`) for the first value of every measured node. asyncua's client reconnects by
itself and re-creates the subscription, whose first notifications are the values as they
are now; when even the first connection fails it is tried again with backoff.
"""

from __future__ import annotations

import asyncio
import contextlib
from collections.abc import Mapping
from typing import Any

import structlog
from asyncua import ua
from asyncua.client.client import Client
from asyncua.crypto import security_policies
from asyncua.ua.attribute_ids import AttributeIds
from asyncua.ua.uaerrors import UaError

from seqplan.domains import Value
from seqplan.model import Model, VarKind
from seqplan.runtime.drivers import ControllerLink
from seqplan.runtime.network.opcua_nodes import (
    Bindings,
    NodeMap,
    OpcuaEndpoint,
    canonical,
    from_wire,
    variant,
)
from seqplan.runtime.network.refusals import Refusals

log = structlog.get_logger("seqplan.opcua")

START_WAIT = 5.0
"""Seconds the engine's start waits for the server and the first readings."""
BACKOFF = (0.1, 5.0)
PUBLISHING_MS = 1.0
"""The subscription's publishing interval: how long a change may wait on the server."""
REQUEST_TIMEOUT = 4.0


async def secure(client: Client, endpoint: OpcuaEndpoint, application_uri: str) -> None:
    """Basic256Sha256, sign and encrypt, with this side's certificate; user and password."""
    client.application_uri = application_uri
    if endpoint.secure:
        assert endpoint.cert is not None and endpoint.key is not None
        await client.set_security(
            security_policies.SecurityPolicyBasic256Sha256,
            endpoint.cert,
            endpoint.key,
            server_certificate=endpoint.server_cert,
            mode=ua.MessageSecurityMode.SignAndEncrypt,
        )
    if endpoint.username:
        client.set_user(endpoint.username)
        client.set_password(endpoint.password or "")


class OpcuaDriver:
    """See the module docstring."""

    def __init__(
        self,
        model: Model,
        endpoint: OpcuaEndpoint,
        bindings: Bindings | None = None,
        *,
        application_uri: str = "urn:seqplan:controller",
    ) -> None:
        self.model = model
        self.endpoint = endpoint
        self.nodes = NodeMap(model, bindings)
        self.resources = tuple(r.name for r in model.resources)
        self.connections = 0
        self.refused = Refusals("seqplan.opcua", "opcua_refused")
        self._application_uri = application_uri
        self._measured = {
            canonical(node): name for name, node in self.nodes.of_kind(VarKind.MEASURED).items()
        }
        self._heartbeat_of = {canonical(node): r for r, node in self.nodes.heartbeats.items()}
        self._writes: dict[str, ua.Variant] = {}
        self._wrote = asyncio.Event()
        self._empty = asyncio.Event()
        self._seen: set[str] = set()
        self._all_seen = asyncio.Event()
        self._link: ControllerLink | None = None
        self._client: Client | None = None
        self._task: asyncio.Task[None] | None = None
        self._count = 0

    # the driver protocol -----------------------------------------------------------------

    async def start(self, link: ControllerLink) -> None:
        self._link = link
        self._wrote = asyncio.Event()
        self._empty = asyncio.Event()
        self._all_seen = asyncio.Event()
        if not self._measured:
            self._all_seen.set()
        for name, node in self.nodes.fallbacks.items():
            lost = dict(self._lost_values())
            self._write(node, variant(self.model, name, lost[name]))
        self._write(self.nodes.controller_status, ua.Variant("online", ua.VariantType.String))
        self._task = asyncio.create_task(self._run(), name="opcua-controller")
        with contextlib.suppress(TimeoutError):
            await asyncio.wait_for(self._all_seen.wait(), START_WAIT)
        if not self._all_seen.is_set():
            log.warning("opcua_start_without_readings", server=str(self.endpoint))

    def send_goals(self, values: Mapping[str, Value]) -> None:
        for name, value in values.items():
            node = self.nodes.variables.get(name)
            if node is not None:
                self._write(node, variant(self.model, name, value))

    def heartbeat(self) -> None:
        self._count += 1
        self._write(self.nodes.controller_heartbeat, ua.Variant(self._count, ua.VariantType.Int64))

    async def stop(self, *, controller_leaving: bool) -> None:
        if controller_leaving:
            self._write(self.nodes.controller_status, ua.Variant("stopped", ua.VariantType.String))
            with contextlib.suppress(TimeoutError):
                await asyncio.wait_for(self._empty.wait(), 2.0)
        if self._task is not None:
            self._task.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await self._task
        self._link = None

    # the wire ----------------------------------------------------------------------------

    def _lost_values(self) -> list[tuple[str, Value]]:
        return [pair for r in self.model.resources for pair in r.controller_lost]

    def _write(self, node: str, value: ua.Variant) -> None:
        self._writes.pop(node, None)
        self._writes[node] = value
        self._empty.clear()
        self._wrote.set()

    async def _run(self) -> None:
        delay = BACKOFF[0]
        while True:
            client = Client(self.endpoint.url, timeout=REQUEST_TIMEOUT, auto_reconnect=True)
            try:
                await secure(client, self.endpoint, self._application_uri)
                await client.connect()
            except (OSError, TimeoutError, UaError) as error:
                log.warning("opcua_connect_failed", server=str(self.endpoint), error=str(error))
                await asyncio.sleep(delay)
                delay = min(delay * 2, BACKOFF[1])
                continue
            self.connections += 1
            log.info("opcua_connected", server=str(self.endpoint))
            try:
                await self._serve(client)
            finally:
                self._client = None
                with contextlib.suppress(Exception):
                    await client.disconnect()
            return

    async def _serve(self, client: Client) -> None:
        self._client = client
        subscription = await client.create_subscription(PUBLISHING_MS, self)
        watched = [*self._measured, *self._heartbeat_of]
        await subscription.subscribe_data_change([client.get_node(n) for n in watched])
        failing = False
        while True:
            await self._wrote.wait()
            self._wrote.clear()
            batch = dict(self._writes)
            nodes = [client.get_node(n) for n in batch]
            try:
                results = await client.uaclient.write_attributes(
                    [node.nodeid for node in nodes],
                    [ua.DataValue(v) for v in batch.values()],
                    AttributeIds.Value,
                )
            except (OSError, TimeoutError, UaError) as error:  # kept, written again
                if not failing:
                    log.info("opcua_write_failed", error=str(error))
                failing = True
                await asyncio.sleep(BACKOFF[0])
                self._wrote.set()
                continue
            failing = False
            for (node, value), result in zip(batch.items(), results, strict=True):
                if self._writes.get(node) is value:
                    del self._writes[node]
                if not result.is_good():
                    self.refused.add(node, f"the server refused the write: {result.name}")
            if not self._writes:
                self._empty.set()

    def datachange_notification(self, node: Any, value: Any, _data: Any) -> None:
        """asyncua's subscription handler: a node's new value."""
        link = self._link
        if link is None:
            return
        key = node.nodeid.to_string()
        resource = self._heartbeat_of.get(key)
        if resource is not None:
            link.alive(resource)
            return
        name = self._measured.get(key)
        if name is None:
            return
        checked = from_wire(self.model, name, value)
        if checked is None:
            self.refused.add(key, f"{value!r} is not a value of {name}")
            return
        link.report({name: checked})
        resource = self.model.variables[name].resource
        if resource is not None:
            link.alive(resource)
        self._seen.add(key)
        if len(self._seen) == len(self._measured):
            self._all_seen.set()
