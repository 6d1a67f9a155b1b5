"""Where a cell's variables live on an OPC UA server, how its values are typed, and where
the server is.

By convention every variable is the node `ns=2;s=<resource>.<variable>` (namespace 2 is the
first a server registers), each resource has a heartbeat counter `ns=2;s=<resource>.heartbeat`
that the device counts up, each goal variable with a controller-lost value a fallback node
`ns=2;s=<resource>.controller_lost.<variable>` the controller fills at its start, and the
controller has `ns=2;s=controller.heartbeat` (a counter it counts up) and
`ns=2;s=controller.status` (online, stopped). A bindings file names other nodes where a
PLC's names differ (`load_bindings`). Booleans are OPC UA Boolean, integers Int64, the values
of an enumeration String.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from urllib.parse import urlunsplit

from asyncua import ua
from asyncua.ua.uaerrors import UaStringParsingError
from ruamel.yaml.comments import CommentedMap

from seqplan.domains import BoolDomain, RangeDomain, Value
from seqplan.errors import Location
from seqplan.model import Model, VarKind
from seqplan.runtime.network.addresses import check_files, read_address
from seqplan.runtime.script_reader import ScriptReader, parse_script, read_script

logging.getLogger("asyncua").setLevel(logging.CRITICAL)
"""asyncua's own log (reconnect attempts, tracebacks of failures seqplan reports itself in
its words) is for asyncua's developers; seqplan logs what happens to the cell."""

NAMESPACE = 2
CONTROLLER = "controller"
PASSWORD_ENV = "SEQPLAN_OPCUA_PASSWORD"
SECURE = "Basic256Sha256_SignAndEncrypt"
PLAIN = "none"


@dataclass(frozen=True)
class OpcuaEndpoint:
    """`opc.tcp://[user[:password]@]host:port[/path]?cert=FILE&key=FILE[&server_cert=FILE]`:
    Basic256Sha256 with sign-and-encrypt unless `security=none` asks for a plain endpoint.
    The server's side (`serve-plant --opcua`) takes `cert`, `key` and `trust=FOLDER` (the
    client certificates it accepts; none given: any, the password decides)."""

    url: str
    """Without user and query."""
    username: str | None = None
    password: str | None = None
    secure: bool = True
    cert: str | None = None
    key: str | None = None
    server_cert: str | None = None
    trust: str | None = None

    def __str__(self) -> str:
        user = f"{self.username}@" if self.username else ""
        scheme, rest = self.url.split("://", 1)
        return f"{scheme}://{user}{rest}" + ("" if self.secure else " (plain)")


def parse_opcua_endpoint(text: str, where: str) -> OpcuaEndpoint:
    """`text` as an endpoint; bad input is `ModelErrors` located at `where`."""
    address, bad = read_address(
        text,
        where,
        schemes=("opc.tcp",),
        what="an OPC UA address",
        expected="opc.tcp://[USER[:PASSWORD]@]HOST:PORT[/PATH]?cert=FILE&key=FILE"
        "[&server_cert=FILE] (or ?security=none for a plain endpoint)",
        options=("cert", "key", "server_cert", "trust", "security"),
        password_env=PASSWORD_ENV,
    )
    query = address.query
    security = query.get("security", SECURE)
    if security not in (SECURE, PLAIN):
        raise bad(f"security is {SECURE} (the default) or {PLAIN}, not {security!r}")
    secure = security == SECURE
    if secure and not ("cert" in query and "key" in query):
        raise bad("a secure endpoint needs this side's certificate: ?cert=FILE&key=FILE")
    if not secure and set(query) - {"security"}:
        raise bad("certificates are for a secure endpoint (not with security=none)")
    check_files(address, bad, ("cert", "key", "server_cert"))
    if "trust" in query and not os.path.isdir(query["trust"]):
        raise bad(f"the trust folder {query['trust']} does not exist")
    netloc = f"{address.host}:{address.port}" if address.port else address.host
    return OpcuaEndpoint(
        url=urlunsplit(("opc.tcp", netloc, address.parts.path, "", "")),
        username=address.username,
        password=address.password,
        secure=secure,
        cert=query.get("cert"),
        key=query.get("key"),
        server_cert=query.get("server_cert"),
        trust=query.get("trust"),
    )


@dataclass(frozen=True)
class Bindings:
    """Node ids (strings like `ns=3;s=PLC1.Sensor1`) that differ from the convention."""

    variables: Mapping[str, str] = field(default_factory=dict)
    heartbeats: Mapping[str, str] = field(default_factory=dict)


class NodeMap:
    """Every node id the cell uses, by what it is."""

    def __init__(self, model: Model, bindings: Bindings | None = None) -> None:
        given = bindings or Bindings()
        self.model = model
        self.variables: dict[str, str] = {}
        """Full variable name → node id, for every measured and goal variable."""
        self.heartbeats: dict[str, str] = {}
        self.fallbacks: dict[str, str] = {}
        """Goal variable with a controller-lost value → its fallback node."""
        for resource in model.resources:
            for variable in resource.variables:
                if variable.kind in (VarKind.MEASURED, VarKind.GOAL):
                    self.variables[variable.name] = given.variables.get(
                        variable.name, _node(f"{resource.name}.{variable.local_name}")
                    )
            self.heartbeats[resource.name] = given.heartbeats.get(
                resource.name, _node(f"{resource.name}.heartbeat")
            )
            for name, _ in resource.controller_lost:
                local = model.variables[name].local_name
                self.fallbacks[name] = _node(f"{resource.name}.controller_lost.{local}")
        self.controller_heartbeat = _node(f"{CONTROLLER}.heartbeat")
        self.controller_status = _node(f"{CONTROLLER}.status")

    def of_kind(self, kind: VarKind) -> dict[str, str]:
        return {
            n: node for n, node in self.variables.items() if self.model.variables[n].kind is kind
        }


def canonical(node: str) -> str:
    """A node id as asyncua writes it, so that ids written two ways compare equal."""
    text: str = ua.NodeId.from_string(node).to_string()
    return text


def _node(name: str) -> str:
    return f"ns={NAMESPACE};s={name}"


def variant(model: Model, name: str, value: Value) -> ua.Variant:
    """`value` typed for the wire as the variable's domain says."""
    domain = model.variables[name].domain
    if isinstance(domain, BoolDomain):
        return ua.Variant(bool(value), ua.VariantType.Boolean)
    if isinstance(domain, RangeDomain):
        return ua.Variant(int(value), ua.VariantType.Int64)
    return ua.Variant(str(value), ua.VariantType.String)


def from_wire(model: Model, name: str, raw: Any) -> Value | None:
    """A node's value as the variable's, or None when it is not one of its domain."""
    domain = model.variables[name].domain
    value: Value
    if isinstance(domain, BoolDomain):
        if not isinstance(raw, bool):
            return None
        value = raw
    elif isinstance(domain, RangeDomain):
        if isinstance(raw, bool) or not isinstance(raw, int):
            return None
        value = raw
    else:
        if not isinstance(raw, str):
            return None
        value = raw
    return value if domain.contains(value) else None


def load_bindings(path: str | Path, model: Model) -> Bindings:
    """A bindings file:

        variables: {conveyor.s1: "ns=3;s=PLC1.Sensor1", conveyor.motor: "ns=3;s=PLC1.Motor"}
        heartbeats: {conveyor: "ns=3;s=PLC1.Alive"}

    Every mistake is `ModelErrors`, located in the file."""
    file = str(path)
    reader = _BindingsReader(read_script(path, "a bindings file"), file, model)
    bindings = reader.bindings(parse_script(reader))
    reader.sink.raise_if_any()
    return bindings


class _BindingsReader(ScriptReader):
    what = "a bindings file"

    def bindings(self, root: Any) -> Bindings:
        if root is None:
            return Bindings()
        if not isinstance(root, CommentedMap):
            self.error(
                "a bindings file maps `variables:` and `heartbeats:` to node ids",
                Location(self.file, 1, 1),
                "",
            )
            return Bindings()
        for key in root:
            if key not in ("variables", "heartbeats"):
                self.error(
                    f"unknown key '{key}' (a bindings file has variables and heartbeats)",
                    self.key_at(root, str(key)),
                    str(key),
                )
        variables = self._section(root, "variables", self._variable_names())
        resources = {r.name: "a resource" for r in self.model.resources}
        heartbeats = self._section(root, "heartbeats", resources)
        return Bindings(variables, heartbeats)

    def _variable_names(self) -> dict[str, str]:
        return {
            n: "a measured or goal variable"
            for n, v in self.model.variables.items()
            if v.kind in (VarKind.MEASURED, VarKind.GOAL)
        }

    def _section(self, root: CommentedMap, key: str, names: Mapping[str, str]) -> dict[str, str]:
        if key not in root:
            return {}
        node = root[key]
        if not isinstance(node, CommentedMap):
            self.error(
                f'`{key}:` maps names to node ids, like {{conveyor.s1: "ns=3;s=PLC1.S1"}}',
                self.value_at(root, key),
                key,
            )
            return {}
        found: dict[str, str] = {}
        seen: dict[str, str] = {}
        for name in node:
            text, raw = str(name), node[name]
            if text not in names:
                what = "measured or goal variables" if key == "variables" else "resources"
                self.error(
                    f"no {what[:-1]} '{text}' in the model (bindings name {what})",
                    self.key_at(node, text),
                    f"{key}.{text}",
                )
                continue
            if not isinstance(raw, str) or not _is_node_id(raw):
                self.error(
                    f'{raw!r} is not a node id: expected like "ns=3;s=PLC1.Sensor1" or '
                    '"ns=3;i=1042"',
                    self.value_at(node, text),
                    f"{key}.{text}",
                )
                continue
            if raw in seen:
                self.error(
                    f"the node {raw} is bound to {seen[raw]} already",
                    self.value_at(node, text),
                    f"{key}.{text}",
                )
                continue
            seen[raw] = text
            found[text] = raw
        return found


def _is_node_id(text: str) -> bool:
    try:
        ua.NodeId.from_string(text)
    except (ValueError, UaStringParsingError):
        return False
    return True
