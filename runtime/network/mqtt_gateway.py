"""A running engine on MQTT: its state and events out, operators' commands in.

The state is one retained JSON message (`engine/state`), published at most every
`STATE_EVERY` seconds of engine time and at once when the run ends, so a dashboard that
connects at any time sees the cell as it is. Every event goes out on `engine/events` in the
order it happened. An operator sends a command on `commands/<user>`; the broker's ACL lets
each user write only their own topic, and the gateway carries out commands only from the
users given command rights (`operators`): others get a refusal. Each command has an `id`;
the answer goes to `answers/<user>` with that id, and a command that arrives again (QoS 1
delivers at least once) is answered again, not carried out twice. Commands are the
engine's own (`Engine.command`), so they are journaled and published like local ones.

A command: `{"id": "7", "command": "hold", "target": "lift_frame", "why": "jam"}`
(`values` for correct: `{"values": {"product": "s2"}}`). `explain` (why not?) is answered
for every user: it changes nothing.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
from collections import OrderedDict
from collections.abc import Collection
from typing import Any

import structlog

from seqplan.runtime import events as ev
from seqplan.runtime.commands import Action, Answer, Command, refused
from seqplan.runtime.engine import Engine
from seqplan.runtime.network.mqtt_session import MqttEndpoint, MqttSession
from seqplan.runtime.network.wire import Topics, json_object
from seqplan.runtime.why_not import UnknownSubject

log = structlog.get_logger("seqplan.mqtt")

STATE_EVERY = 0.1
"""Seconds of engine time between two state messages, at most."""
EXPLAIN = "explain"
"""Not an operator command: why does a transition, an operation or an intention not go on
(`{"command": "explain", "target": "lift_frame"}`; the answer's `lines` say it)."""
ANSWERS_KEPT = 1000
"""Answers remembered per gateway, to answer a repeated command without doing it again."""


class MqttGateway:
    """See the module docstring."""

    def __init__(
        self,
        engine: Engine,
        endpoint: MqttEndpoint,
        *,
        operators: Collection[str] = (),
        identifier: str = "",
    ) -> None:
        self.engine = engine
        self.topics = Topics(endpoint.cell)
        self.operators = frozenset(operators)
        self._answers: OrderedDict[tuple[str, str], dict[str, Any]] = OrderedDict()
        self._state_due: asyncio.TimerHandle | None = None
        self._last_state = -1e9
        self.session = MqttSession(
            endpoint,
            identifier=identifier or f"seqplan-engine-{endpoint.cell}",
            subscriptions=(f"{self.topics.root}/commands/+",),
            on_message=self._message,
            on_connect=self._publish_state,
        )
        engine.bus.listen(self._event)

    def start(self) -> None:
        self.session.start()

    async def stop(self) -> None:
        if self._state_due is not None:
            self._state_due.cancel()
        self._publish_state()
        await self.session.close()

    # out ---------------------------------------------------------------------------------

    def _event(self, event: ev.Event) -> None:
        self.session.publish(
            self.topics.events, json.dumps(event.data(), default=str).encode(), stream=True
        )
        if self._state_due is not None:
            return
        try:
            loop = asyncio.get_running_loop()
        except RuntimeError:  # an event before the run (an intention started)
            return
        wait = max(0.0, self._last_state + STATE_EVERY - loop.time())
        self._state_due = loop.call_later(wait, self._publish_state)

    def _publish_state(self) -> None:
        self._state_due = None
        with contextlib.suppress(RuntimeError):  # no loop: before the run
            self._last_state = asyncio.get_running_loop().time()
        payload = json.dumps(state_data(self.engine, self.operators), default=str).encode()
        self.session.publish(self.topics.state, payload, retain=True)

    # in ----------------------------------------------------------------------------------

    def _message(self, topic: str, payload: bytes) -> None:
        parts = self.topics.parts(topic)
        if len(parts) != 2 or parts[0] != "commands":
            return
        user = parts[1]
        data = json_object(payload)
        if data is None:
            self._answer(user, {"id": None, "accepted": False, "refusal": "not a JSON object"})
            return
        key = (user, str(data.get("id", "")))
        if key[1] and key in self._answers:
            self._answer(user, self._answers[key])
            return
        if data.get("command") == EXPLAIN:
            reply = self._explain(data)
        else:
            answer = self._carry_out(user, data)
            reply = {
                "id": data.get("id"),
                "accepted": answer.accepted,
                "changed": list(answer.changed),
                "refusal": answer.refusal,
            }
        if key[1]:
            self._answers[key] = reply
            while len(self._answers) > ANSWERS_KEPT:
                self._answers.popitem(last=False)
        self._answer(user, reply)

    def _explain(self, data: dict[str, Any]) -> dict[str, Any]:
        """Why not?, for anyone who may read the cell: it changes nothing (and is journaled
        as an `explained` event)."""
        target = str(data.get("target", ""))
        try:
            answer = self.engine.explain(target)
        except UnknownSubject:
            return {
                "id": data.get("id"),
                "accepted": False,
                "changed": [],
                "refusal": f"no transition, operation or intention {target!r}",
            }
        return {
            "id": data.get("id"),
            "accepted": True,
            "changed": [],
            "refusal": "",
            "why": answer.data(),
            "lines": answer.lines(),
        }

    def _carry_out(self, user: str, data: dict[str, Any]) -> Answer:
        try:
            action = Action(str(data.get("command", "")))
        except ValueError:
            known = ", ".join(a.value for a in Action)
            return refused(f"unknown command {data.get('command')!r} (known: {known})")
        values = data.get("values") or {}
        if not isinstance(values, dict):
            return refused("values must be an object of variable: value")
        command = Command(
            action,
            target=str(data.get("target", "")),
            values=values,
            by=user,
            why=str(data.get("why", "")),
        )
        if user not in self.operators:
            log.warning("mqtt_command_refused", user=user, why="no command rights")
            return self.engine.refuse(
                command, f"{user} has no command rights on this cell (the engine's --operators)"
            )
        return self.engine.command(command)

    def _answer(self, user: str, reply: dict[str, Any]) -> None:
        self.session.publish(self.topics.answer(user), json.dumps(reply).encode(), stream=True)


def state_data(engine: Engine, operators: Collection[str] = ()) -> dict[str, Any]:
    """What a remote dashboard shows of the cell, as plain data (`operators`: the users
    whose commands are carried out)."""
    return {
        "model": engine.model.name,
        "operators": sorted(operators),
        "model_intentions": [i.name for i in engine.model.intentions],
        "at": engine.now(),
        "values": dict(engine.runner.state),
        "operations": {
            op: {
                "state": state,
                "reason": engine.operation_reasons.get(op, ""),
                "blocked": engine.blocked.get(op, ""),
                "held": engine.held.get(op, ""),
            }
            for op, state in engine.operation_states.items()
        },
        "intentions": [
            {"name": r.name, "instance": r.number, "state": r.state, "reason": r.reason}
            for r in engine.intentions
        ],
        "unavailable": sorted(engine.unavailable),
        "paused": engine.paused,
        "failed": [f.name for f in engine.runner.failed],
        "suggestions": {op: s.data() for op, s in engine.suggestions.items()},
        "errors": list(engine.errors[-20:]),
        "plan": engine.plan_number,
    }
