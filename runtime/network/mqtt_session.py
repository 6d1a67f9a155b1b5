"""One MQTT connection that stays up: where to connect, reconnecting with backoff, and an
outbox that keeps what must still be sent while the broker is away.

Both sides of a cell use it: the controller's driver and engine gateway, and the devices a
plant serves. Publishing never blocks the caller: a message goes into the outbox and a
writer task sends it once connected. Per topic only the newest message is kept (a goal or
a measured value: the older one is no longer true), except for topics that are streams
(events, answers), whose messages are kept in order up to `STREAM_LIMIT`. A message leaves
the outbox when the broker has acknowledged it; one that was not is sent again after the
reconnect (the receiver's `Sequencer` drops the duplicate). Backoff waits on asyncio timers,
so a sped-up loop reconnects sooner in wall-clock time, as everything else there does.
"""

from __future__ import annotations

import asyncio
import contextlib
import itertools
import logging
import socket
from collections import OrderedDict
from collections.abc import Awaitable, Callable, Iterable
from dataclasses import dataclass

import aiomqtt
import structlog

from seqplan.runtime.network.addresses import check_files, read_address

log = structlog.get_logger("seqplan.mqtt")
_client_log = logging.getLogger("seqplan.mqtt.client")
_client_log.setLevel(logging.ERROR)
"""aiomqtt's own logger: it warns of every eleventh publish in flight, which the outbox
allows by design."""

BACKOFF = (0.1, 5.0)
"""The first and the longest wait between two connection attempts, in seconds."""
KEEPALIVE = 5
"""Seconds of silence after which the broker counts a client as gone (and sends its will:
1.5 times this at most, by the MQTT specification)."""
STREAM_LIMIT = 10_000
"""Messages of stream topics kept while disconnected; the oldest go first beyond it."""
IN_FLIGHT = 200
"""Messages sent and not yet acknowledged, at most."""
PASSWORD_ENV = "SEQPLAN_MQTT_PASSWORD"
NO_DELAY = (socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
"""Small messages go out at once: with Nagle's algorithm and delayed acknowledgements, each
reading and each goal waited about 40 ms on loopback."""


@dataclass(frozen=True)
class MqttEndpoint:
    """Where a cell's broker is: `mqtt://[user[:password]@]host[:port]/cell`, or `mqtts://`
    for TLS, with `?ca=FILE&cert=FILE&key=FILE` for the certificates."""

    host: str
    port: int
    cell: str
    username: str | None = None
    password: str | None = None
    tls: bool = False
    ca: str | None = None
    cert: str | None = None
    key: str | None = None

    def __str__(self) -> str:
        scheme = "mqtts" if self.tls else "mqtt"
        user = f"{self.username}@" if self.username else ""
        return f"{scheme}://{user}{self.host}:{self.port}/{self.cell}"


def parse_endpoint(text: str, where: str) -> MqttEndpoint:
    """`text` as an endpoint; bad input is `ModelErrors` located at `where` (the option).
    The password may also come from `$SEQPLAN_MQTT_PASSWORD`, to keep it off command lines."""
    address, bad = read_address(
        text,
        where,
        schemes=("mqtt", "mqtts"),
        what="an MQTT address",
        expected="mqtt://[USER[:PASSWORD]@]HOST[:PORT]/CELL (mqtts:// for TLS, "
        "?ca=FILE&cert=FILE&key=FILE for its certificates)",
        options=("ca", "cert", "key"),
        password_env=PASSWORD_ENV,
    )
    cell = address.parts.path.strip("/")
    if not cell or "/" in cell or any(c in cell for c in "+#"):
        raise bad("the cell must be one topic level, the path of the address")
    query = address.query
    tls = address.parts.scheme == "mqtts"
    if not tls and query:
        raise bad("certificates are for mqtts:// addresses")
    check_files(address, bad, ("ca", "cert", "key"))
    if ("cert" in query) != ("key" in query):
        raise bad("a client certificate needs both cert and key")
    return MqttEndpoint(
        host=address.host,
        port=address.port or (8883 if tls else 1883),
        cell=cell,
        username=address.username,
        password=address.password,
        tls=tls,
        ca=query.get("ca"),
        cert=query.get("cert"),
        key=query.get("key"),
    )


@dataclass(frozen=True)
class _Outgoing:
    topic: str
    payload: bytes
    qos: int
    retain: bool


MessageHandler = Callable[[str, bytes], None]


class MqttSession:
    """See the module docstring. `on_connect` runs at every (re)connection, after the
    subscriptions, before the outbox is sent."""

    def __init__(
        self,
        endpoint: MqttEndpoint,
        *,
        identifier: str,
        subscriptions: Iterable[str],
        on_message: MessageHandler,
        will: aiomqtt.Will | None = None,
        on_connect: Callable[[], None] | None = None,
        backoff: tuple[float, float] = BACKOFF,
    ) -> None:
        self.endpoint = endpoint
        self.identifier = identifier
        self.subscriptions = tuple(subscriptions)
        self.connected = False
        self.connections = 0
        """Successful connections so far (a reconnect is the second)."""
        self._on_message = on_message
        self._will = will
        self._on_connect = on_connect
        self._backoff = backoff
        self._outbox: OrderedDict[str, _Outgoing] = OrderedDict()
        self._streamed = 0
        self._stream_keys = itertools.count()
        self._ready = asyncio.Event()
        self._empty = asyncio.Event()
        self._empty.set()
        self._side: set[asyncio.Task[None]] = set()
        self._task: asyncio.Task[None] | None = None
        self._client: aiomqtt.Client | None = None
        self._closing = False

    def start(self) -> None:
        self._task = asyncio.create_task(self._run(), name=f"mqtt-{self.identifier}")

    def publish(
        self,
        topic: str,
        payload: bytes,
        *,
        qos: int = 1,
        retain: bool = False,
        stream: bool = False,
    ) -> None:
        """Queue `payload` for `topic`; a `stream` topic keeps every message, another only
        its newest."""
        message = _Outgoing(topic, payload, qos, retain)
        if stream:
            self._outbox[f"{topic}#{next(self._stream_keys)}"] = message
            self._streamed += 1
            if self._streamed > STREAM_LIMIT:
                oldest = next(k for k in self._outbox if "#" in k)
                del self._outbox[oldest]
                self._streamed -= 1
        else:
            self._outbox.pop(topic, None)
            self._outbox[topic] = message
        self._empty.clear()
        self._ready.set()

    def send_now(self, topic: str, payload: bytes) -> None:
        """QoS 0, only if connected, never queued (heartbeats: an old one means nothing)."""
        if self._client is not None and self.connected:
            task = asyncio.create_task(_quietly(self._client.publish(topic, payload, qos=0)))
            self._side.add(task)
            task.add_done_callback(self._side.discard)

    @property
    def pending(self) -> int:
        """Messages not yet acknowledged by the broker."""
        return len(self._outbox)

    async def close(self, last: Iterable[tuple[str, bytes]] = (), timeout: float = 2.0) -> None:
        """Send what is queued and the `last` (retained) messages if connected (within
        `timeout`), then disconnect cleanly: the will is not sent."""
        for topic, payload in last:
            self.publish(topic, payload, retain=True)
        if self.connected:
            with contextlib.suppress(TimeoutError):
                await asyncio.wait_for(self._empty.wait(), timeout)
        self._closing = True
        if self._task is not None:
            self._task.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await self._task

    def _make_client(self) -> aiomqtt.Client:
        e = self.endpoint
        tls = (
            aiomqtt.TLSParameters(ca_certs=e.ca, certfile=e.cert, keyfile=e.key) if e.tls else None
        )
        return aiomqtt.Client(
            e.host,
            e.port,
            username=e.username,
            password=e.password,
            identifier=self.identifier,
            protocol=aiomqtt.ProtocolVersion.V5,
            will=self._will,
            keepalive=KEEPALIVE,
            timeout=KEEPALIVE,
            tls_params=tls,
            logger=_client_log,
            socket_options=[NO_DELAY],
        )

    async def _run(self) -> None:
        delay = self._backoff[0]
        while not self._closing:
            try:
                async with self._make_client() as client:
                    self._client = client
                    for topic in self.subscriptions:
                        await client.subscribe(topic, qos=1)
                    self.connected = True
                    self.connections += 1
                    delay = self._backoff[0]
                    log.info("mqtt_connected", client=self.identifier, broker=str(self.endpoint))
                    if self._on_connect is not None:
                        self._on_connect()
                    self._ready.set()
                    writer = asyncio.create_task(self._write(client))
                    try:
                        async for message in client.messages:
                            self._on_message(str(message.topic), _bytes(message.payload))
                    finally:
                        writer.cancel()
                        with contextlib.suppress(asyncio.CancelledError, aiomqtt.MqttError):
                            await writer
            except aiomqtt.MqttError as error:
                log.warning("mqtt_disconnected", client=self.identifier, error=str(error))
            finally:
                self.connected = False
                self._client = None
            if self._closing:
                return
            await asyncio.sleep(delay)
            delay = min(delay * 2, self._backoff[1])

    async def _write(self, client: aiomqtt.Client) -> None:
        """Send the outbox in order, at most `IN_FLIGHT` unacknowledged at a time."""
        slots = asyncio.Semaphore(IN_FLIGHT)
        sending: dict[str, _Outgoing] = {}
        tasks: set[asyncio.Task[None]] = set()

        async def send(key: str, message: _Outgoing) -> None:
            try:
                await client.publish(
                    message.topic, message.payload, qos=message.qos, retain=message.retain
                )
            except aiomqtt.MqttError as error:  # kept: sent again
                log.info("mqtt_publish_failed", topic=message.topic, error=str(error))
                self._ready.set()
            else:
                if self._outbox.get(key) is message:
                    del self._outbox[key]
                    if "#" in key:
                        self._streamed -= 1
                    if not self._outbox:
                        self._empty.set()
            finally:
                sending.pop(key, None)
                slots.release()

        try:
            while True:
                await self._ready.wait()
                self._ready.clear()
                for key, message in list(self._outbox.items()):
                    if sending.get(key) is message:
                        continue
                    await slots.acquire()
                    if self._outbox.get(key) is not message:
                        slots.release()
                        continue
                    sending[key] = message
                    task = asyncio.create_task(send(key, message))
                    tasks.add(task)
                    task.add_done_callback(tasks.discard)
        finally:
            for task in tasks:
                task.cancel()


async def _quietly(call: Awaitable[None]) -> None:
    with contextlib.suppress(aiomqtt.MqttError):
        await call


def _bytes(payload: object) -> bytes:
    if isinstance(payload, bytes | bytearray):
        return bytes(payload)
    return str(payload if payload is not None else "").encode()
