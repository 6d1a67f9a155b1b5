"""The devices' side of a cell on OPC UA: a plant in this process served as an OPC UA server
(asyncua), the nodes `opcua_nodes` names, so a controller elsewhere drives it as it would
drive a PLC (`seqplan serve-plant --opcua`).

Measured variables and heartbeat counters are read-only to clients (a client that writes
one is refused by the server, `BadUserAccessDenied`); goal variables, the fallback nodes
and the controller's heartbeat and status are writable. What the plant reports is written
to its nodes; what a client writes reaches the plant as the server takes it (asyncua's
PostWrite callback: no publishing interval in between). The controller's heartbeat count
goes to every driver as its heartbeat, and `stopped` on its status makes each driver that
can take its controller-lost values at once. The endpoint is Basic256Sha256 with
sign-and-encrypt unless a plain one is asked for; with a user in the address, that user and
password are the only login; with a trust folder, only client certificates it holds (or
that its CAs signed) connect.
"""

from __future__ import annotations

import asyncio
import contextlib
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import structlog
from asyncua import ua
from asyncua.common.callback import CallbackType
from asyncua.crypto.permission_rules import User, UserRole
from asyncua.crypto.truststore import TrustStore
from asyncua.crypto.validator import CertificateValidator, CertificateValidatorOptions
from asyncua.server.server import Server
from asyncua.ua.attribute_ids import AttributeIds

from seqplan.domains import Value
from seqplan.model import Model, VarKind
from seqplan.runtime.drivers import Driver
from seqplan.runtime.network.opcua_nodes import (
    Bindings,
    NodeMap,
    OpcuaEndpoint,
    canonical,
    from_wire,
    variant,
)

log = structlog.get_logger("seqplan.opcua")


class _Users:
    """Only the endpoint's user, with its password."""

    def __init__(self, username: str, password: str) -> None:
        self._login = (username, password)

    def get_user(
        self,
        iserver: Any,
        username: str | None = None,
        password: str | None = None,
        certificate: Any = None,
    ) -> User | None:
        if (username, password) == self._login:
            return User(role=UserRole.User, name=username)
        log.warning("opcua_login_refused", user=username)
        return None


class OpcuaDevices:
    """See the module docstring."""

    def __init__(
        self,
        model: Model,
        drivers: Sequence[Driver],
        endpoint: OpcuaEndpoint,
        bindings: Bindings | None = None,
        *,
        application_uri: str = "urn:seqplan:plant",
    ) -> None:
        self.model = model
        self.drivers = tuple(drivers)
        self.endpoint = endpoint
        self.nodes = NodeMap(model, bindings)
        self.controller_status = ""
        self.on_status: Callable[[str], None] | None = None
        """Told each new controller status."""
        self.fallbacks: dict[str, Value] = {}
        """What the controller wrote to the fallback nodes (its controller-lost values)."""
        self._application_uri = application_uri
        self._driver_of = {r: d for d in self.drivers for r in d.resources}
        self._goals = {canonical(n): name for name, n in self.nodes.of_kind(VarKind.GOAL).items()}
        self._fallback_of = {canonical(n): name for name, n in self.nodes.fallbacks.items()}
        self._counts: dict[str, int] = {r: 0 for r in self.nodes.heartbeats}
        self._writes: dict[str, ua.Variant] = {}
        self._readings: dict[str, ua.Variant] = {}
        """Every node the plant wrote, as it last wrote it (for a restarted server)."""
        self._wrote = asyncio.Event()
        self._server: Server | None = None
        self._task: asyncio.Task[None] | None = None

    async def start(self) -> None:
        """Start the server with every node, then the drivers (their first readings go to
        the nodes)."""
        await self._start_server()
        for driver in self.drivers:
            await driver.start(self)

    async def stop(self) -> None:
        for driver in self.drivers:
            await driver.stop(controller_leaving=False)
        await self._stop_server()

    async def restart_server(self) -> None:
        """The server goes down and comes back (a PLC's reboot); the plant goes on, and
        the nodes come back with its readings as they are now."""
        await self._stop_server()
        await self._start_server()

    async def _start_server(self) -> None:
        endpoint = self.endpoint
        users = _Users(endpoint.username, endpoint.password or "") if endpoint.username else None
        server = Server(user_manager=users)  # type: ignore[arg-type]
        await server.init()
        server.set_endpoint(endpoint.url)
        server.set_server_name(f"seqplan plant {self.model.name}")
        await server.set_application_uri(self._application_uri)
        if endpoint.secure:
            assert endpoint.cert is not None and endpoint.key is not None
            server.set_security_policy([ua.SecurityPolicyType.Basic256Sha256_SignAndEncrypt])
            await server.load_certificate(endpoint.cert)
            await server.load_private_key(endpoint.key)
            if endpoint.trust is not None:
                store = TrustStore([Path(endpoint.trust)], [])
                await store.load()
                validator = CertificateValidator(
                    CertificateValidatorOptions.TRUSTED_VALIDATION
                    | CertificateValidatorOptions.PEER_CLIENT,
                    store,
                )
                server.set_certificate_validator(validator)
        else:
            server.set_security_policy([ua.SecurityPolicyType.NoSecurity])
        await self._add_nodes(server)
        for node, value in self._readings.items():
            await server.write_attribute_value(ua.NodeId.from_string(node), ua.DataValue(value))
        await server.start()
        self._server = server
        server.subscribe_server_callback(CallbackType.PostWrite, self._written)
        self._task = asyncio.create_task(self._write_loop(server), name="opcua-plant")

    async def _stop_server(self) -> None:
        if self._task is not None:
            self._task.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await self._task
            self._task = None
        if self._server is not None:
            await self._server.stop()
            self._server = None

    async def _add_nodes(self, server: Server) -> None:
        used = {ua.NodeId.from_string(n).NamespaceIndex for n in self._all_nodes()}
        for index in range(2, max(used, default=2) + 1):
            got = await server.register_namespace(f"urn:seqplan:{self.model.name}:ns{index}")
            assert got == index, (got, index)
        objects = server.nodes.objects
        folders: dict[str, Any] = {}

        async def folder(name: str) -> Any:
            if name not in folders:
                folders[name] = await objects.add_object(
                    ua.NodeId.from_string(f"ns=2;s={name}"), name
                )
            return folders[name]

        for resource in self.model.resources:
            holder = await folder(resource.name)
            for variable in resource.variables:
                node = self.nodes.variables.get(variable.name)
                if node is None:
                    continue
                added = await holder.add_variable(
                    ua.NodeId.from_string(node),
                    variable.local_name,
                    variant(self.model, variable.name, variable.initial),
                )
                if variable.kind is VarKind.GOAL:
                    await added.set_writable()
            await holder.add_variable(
                ua.NodeId.from_string(self.nodes.heartbeats[resource.name]),
                "heartbeat",
                ua.Variant(0, ua.VariantType.Int64),
            )
            for name, value in resource.controller_lost:
                fallback = await holder.add_variable(
                    ua.NodeId.from_string(self.nodes.fallbacks[name]),
                    f"controller_lost.{self.model.variables[name].local_name}",
                    variant(self.model, name, value),
                )
                await fallback.set_writable()
        controller = await folder("controller")
        for node, browse, initial in (
            (self.nodes.controller_heartbeat, "heartbeat", ua.Variant(0, ua.VariantType.Int64)),
            (self.nodes.controller_status, "status", ua.Variant("", ua.VariantType.String)),
        ):
            added = await controller.add_variable(ua.NodeId.from_string(node), browse, initial)
            await added.set_writable()

    def _all_nodes(self) -> list[str]:
        return [
            *self.nodes.variables.values(),
            *self.nodes.heartbeats.values(),
            *self.nodes.fallbacks.values(),
        ]

    # the drivers' ControllerLink ---------------------------------------------------------

    def report(self, values: Mapping[str, Value]) -> None:
        for name, value in values.items():
            node = self.nodes.variables.get(name)
            if node is not None:
                self._write(node, variant(self.model, name, value))

    def alive(self, resource: str) -> None:
        self._counts[resource] = self._counts.get(resource, 0) + 1
        node = self.nodes.heartbeats.get(resource)
        if node is not None:
            self._write(node, ua.Variant(self._counts[resource], ua.VariantType.Int64))

    def _write(self, node: str, value: ua.Variant) -> None:
        self._readings[node] = value
        self._writes.pop(node, None)
        self._writes[node] = value
        self._wrote.set()

    async def _write_loop(self, server: Server) -> None:
        while True:
            await self._wrote.wait()
            self._wrote.clear()
            batch, self._writes = self._writes, {}
            for node, value in batch.items():
                await server.write_attribute_value(ua.NodeId.from_string(node), ua.DataValue(value))

    # what clients wrote --------------------------------------------------------------------

    def _written(self, event: Any, _dispatcher: Any) -> None:
        """After a client's write request (asyncua's PostWrite callback, before the answer
        goes back): each value the server took."""
        for item, status in zip(
            event.request_params.NodesToWrite, event.response_params, strict=False
        ):
            if item.AttributeId == AttributeIds.Value and status.is_good():
                self._changed(item.NodeId.to_string(), item.Value.Value.Value)

    def _changed(self, key: str, value: Any) -> None:
        """A writable node's new value."""
        if key == canonical(self.nodes.controller_heartbeat):
            if value:  # the initial 0 is no controller
                for driver in self.drivers:
                    driver.heartbeat()
            return
        if key == canonical(self.nodes.controller_status):
            self._status(str(value))
            return
        fallback = self._fallback_of.get(key)
        if fallback is not None:
            checked = from_wire(self.model, fallback, value)
            if checked is not None:
                self.fallbacks[fallback] = checked
            return
        name = self._goals.get(key)
        if name is None:
            return
        checked = from_wire(self.model, name, value)
        resource = self.model.variables[name].resource
        serving = self._driver_of.get(resource or "")
        if checked is not None and serving is not None:
            serving.send_goals({name: checked})

    def _status(self, status: str) -> None:
        if status == self.controller_status:
            return
        self.controller_status = status
        log.info("opcua_controller_status", status=status)
        if self.on_status is not None:
            self.on_status(status)
        if status == "stopped":
            for driver in self.drivers:
                gone = getattr(driver, "controller_gone", None)
                if gone is not None:
                    gone()
