"""`seqplan dashboard --connect mqtt://USER@HOST/CELL`: the operator's screen for an engine
that runs elsewhere, from what it publishes on its broker (`runtime.network.mqtt_gateway`).

The panels are the cell's intentions, operations, values and log, from the engine's
retained state (so a dashboard that connects at any time sees the cell as it is) and its
events. Commands (start, cancel, hold, pause, clear, confirm, ack, correct) go on the user's own
command topic and their answers come back on the user's answer topic, each shown when it
arrives; why not? is asked the same way and its answer opens as on the local dashboard. A
user the engine has not given command rights sees the cell read-only: the command keys say
so instead of sending anything (why not? changes nothing: everyone may ask).
"""

from __future__ import annotations

import contextlib
import itertools
import json
from collections.abc import Callable
from typing import Any, ClassVar

from rich.text import Text
from textual.app import App, ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, Vertical
from textual.css.query import NoMatches

from seqplan.domains import format_value
from seqplan.runtime import events as ev
from seqplan.runtime.network.mqtt_session import MqttEndpoint, MqttSession
from seqplan.runtime.network.wire import Topics, json_object
from seqplan.tui.dashboard.digest import Digest
from seqplan.tui.dashboard.panels import Line, Note, RowTable
from seqplan.tui.dashboard.rows import Row, badge
from seqplan.tui.dashboard.screens import AskScreen, PickerScreen, TextScreen

REDRAW_HZ = 6.0


class RemoteCell:
    """What the engine last published, and the way to send it commands."""

    def __init__(self, endpoint: MqttEndpoint, user: str) -> None:
        self.user = user
        self.topics = Topics(endpoint.cell)
        self.state: dict[str, Any] = {}
        self.digest = Digest()
        self.answers: list[dict[str, Any]] = []
        self.on_answer: Callable[[dict[str, Any]], None] | None = None
        self._ids = itertools.count(1)
        self.session = MqttSession(
            endpoint,
            identifier=f"seqplan-dashboard-{endpoint.cell}-{user}",
            subscriptions=(self.topics.state, self.topics.events, self.topics.answer(user)),
            on_message=self._message,
        )

    @property
    def connected(self) -> bool:
        return self.session.connected

    @property
    def may_command(self) -> bool:
        return self.user in self.state.get("operators", ())

    def send(
        self,
        command: str,
        target: str = "",
        why: str = "",
        values: dict[str, bool | int | str] | None = None,
    ) -> str:
        """Send a command; its id (the answer carries it)."""
        ident = f"{self.session.identifier}-{next(self._ids)}"
        payload: dict[str, Any] = {"id": ident, "command": command, "target": target, "why": why}
        if values is not None:
            payload["values"] = values
        self.session.publish(self.topics.command(self.user), json.dumps(payload).encode())
        return ident

    def _message(self, topic: str, payload: bytes) -> None:
        data = json_object(payload)
        if data is None:
            return
        if topic == self.topics.state:
            self.state = data
        elif topic == self.topics.events:
            event = ev.from_data(data)
            if event is not None:
                self.digest.fold(event)
        else:
            self.answers.append(data)
            if self.on_answer is not None:
                self.on_answer(data)


class RemoteDashboard(App[None]):
    """See the module docstring."""

    TITLE = "seqplan (remote)"
    CSS = """
    #r-top { height: 1fr; }
    #r-bottom { height: 1fr; }
    RowTable { height: 1fr; width: 1fr; }
    #r-header, #r-note { height: 1; }
    """
    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("a", "start", "start"),
        Binding("c", "cancel", "cancel"),
        Binding("h", "hold", "hold/release"),
        Binding("p", "pause", "pause/resume"),
        Binding("w", "why_not", "why not?"),
        Binding("x", "clear", "clear effect"),
        Binding("d", "confirm", "confirm maintenance"),
        Binding("k", "ack", "ack work"),
        Binding("e", "correct", "correct"),
        Binding("q", "quit", "quit"),
    ]

    def __init__(self, cell: RemoteCell) -> None:
        super().__init__()
        self.cell = cell
        cell.on_answer = self._answered

    def compose(self) -> ComposeResult:
        yield Line(id="r-header")
        with Vertical():
            with Horizontal(id="r-top"):
                yield RowTable(("state", "intention", "why"), id="r-intentions")
                yield RowTable(("state", "operation", "why"), id="r-operations")
            with Horizontal(id="r-bottom"):
                yield RowTable(("variable", "value"), id="r-values")
                yield RowTable(("at", "event"), id="r-log", follow=True)
        yield Note(id="r-note")

    def on_mount(self) -> None:
        self.cell.session.start()
        self.set_interval(1 / REDRAW_HZ, self.redraw)
        self.redraw()

    async def on_unmount(self) -> None:
        await self.cell.session.close()

    # what it shows -------------------------------------------------------------------------

    def redraw(self) -> None:
        with contextlib.suppress(NoMatches):  # the timer's last call, as the app closes
            self._redraw()

    def _redraw(self) -> None:
        state = self.cell.state
        link = "connected" if self.cell.connected else "connecting…"
        rights = "operator" if self.cell.may_command else "read-only"
        where = f"{state.get('model', '?')} at {state.get('at', 0.0):.1f} s" if state else "—"
        paused = f"  ⏸ paused {state['paused']}" if state.get("paused") else ""
        self.query_one("#r-header", Line).show(
            f"{self.cell.topics.cell}: {where}  ·  {link}  ·  {self.cell.user} ({rights}){paused}"
        )
        self.query_one("#r-intentions", RowTable).set_rows(
            [
                Row(
                    f"{i['name']}#{i['instance']}",
                    (badge(i["state"]), f"{i['name']}#{i['instance']}", i.get("reason", "")),
                )
                for i in reversed(state.get("intentions", []))
            ]
        )
        operations = state.get("operations", {})
        self.query_one("#r-operations", RowTable).set_rows(
            [
                Row(name, (badge(_operation_state(o)), name, _why(o)))
                for name, o in operations.items()
            ]
        )
        unavailable = set(state.get("unavailable", []))
        self.query_one("#r-values", RowTable).set_rows(
            [
                Row(name, (_name(name, unavailable), format_value(value)))
                for name, value in sorted(state.get("values", {}).items())
            ]
        )
        self.query_one("#r-log", RowTable).set_rows(
            [Row(str(line.seq), (f"{line.at:8.2f}", line.text)) for line in self.cell.digest.log]
        )

    def _note(self, text: str | Text) -> None:
        self.query_one("#r-note", Note).show(text)

    def _answered(self, answer: dict[str, Any]) -> None:
        lines = answer.get("lines")
        if answer.get("accepted") and isinstance(lines, list):  # why not?
            why = answer.get("why", {})
            title = f"Why not {why.get('subject', '?')}? — {why.get('status', '')}"
            self.push_screen(TextScreen(title, [str(line) for line in lines]))
            return
        if answer.get("accepted"):
            self._note("answer: " + ("; ".join(answer.get("changed", [])) or "accepted"))
        else:
            self._note(Text(f"refused: {answer.get('refusal', '')}", style="bold red"))

    # the operator's keys -------------------------------------------------------------------

    def _commanding(self) -> bool:
        if self.cell.may_command:
            return True
        self._note(
            Text(
                f"read-only: {self.cell.user} has no command rights on this cell",
                style="yellow",
            )
        )
        return False

    def _selected(self, table: str) -> str | None:
        return self.query_one(f"#{table}", RowTable).selected

    def action_start(self) -> None:
        if not self._commanding():
            return
        names = self.cell.state.get("model_intentions", [])

        def picked(name: str | None) -> None:
            if name:
                self.cell.send("start", name, "from the remote dashboard")
                self._note(f"sent: start {name}")

        self.push_screen(PickerScreen("Start which intention?", [(n, n) for n in names]), picked)

    def action_cancel(self) -> None:
        target = self._selected("r-intentions")
        if target and self._commanding():
            self.cell.send("cancel", target, "from the remote dashboard")
            self._note(f"sent: cancel {target}")

    def action_hold(self) -> None:
        target = self._selected("r-operations")
        if not target or not self._commanding():
            return
        held = self.cell.state.get("operations", {}).get(target, {}).get("held")
        command = "release" if held else "hold"
        self.cell.send(command, target, "from the remote dashboard")
        self._note(f"sent: {command} {target}")

    def action_why_not(self) -> None:
        """For everyone: it changes nothing."""
        focused = self.focused
        table = focused.id if isinstance(focused, RowTable) else "r-operations"
        target = self._selected(table or "r-operations")
        if table not in ("r-intentions", "r-operations") or not target:
            self._note("select an intention or an operation first")
            return
        self.cell.send("explain", target)
        self._note(f"asked: why not {target}?")

    def _pick_and_send(self, command: str, title: str, choices: list[tuple[str, str]]) -> None:
        if not self._commanding():
            return
        if not choices:
            self._note(f"nothing to {command} now")
            return

        def picked(target: str | None) -> None:
            if target:
                self.cell.send(command, target, "from the remote dashboard")
                self._note(f"sent: {command} {target}")

        self.push_screen(PickerScreen(title, choices), picked)

    def action_clear(self) -> None:
        failed = [str(name) for name in self.cell.state.get("failed", [])]
        self._pick_and_send("clear", "Clear which failed effect?", [(n, n) for n in failed])

    def action_confirm(self) -> None:
        steps = {
            str(step): f"{step} (for {op})"
            for op, suggestion in self.cell.state.get("suggestions", {}).items()
            for step in suggestion.get("steps", [])
        }
        self._pick_and_send(
            "confirm", "Confirm which maintenance step (done by hand)?", list(steps.items())
        )

    def action_ack(self) -> None:
        work = {
            name: f"{name} ({resource})"
            for resource, instruction in self.cell.digest.instructions.items()
            for name in instruction.expected[:1]
        }
        self._pick_and_send("ack", "Acknowledge which work as done?", list(work.items()))

    def action_correct(self) -> None:
        """The selected variable's true value; the engine says whether it may be corrected
        (estimated and decision variables) and whether the value is one of its domain."""
        name = self._selected("r-values")
        if not name or not self._commanding():
            if not name:
                self._note("select a variable in the values panel first")
            return
        current = self.cell.state.get("values", {}).get(name)
        shown = format_value(current) if isinstance(current, bool | int | str) else ""

        def given(text: str | None) -> None:
            if text is None or not text.strip():
                return
            value = _typed(text.strip())
            self.cell.send("correct", values={name: value}, why="from the remote dashboard")
            self._note(f"sent: correct {name} := {format_value(value)}")

        self.push_screen(AskScreen(f"{name}, now {shown}:", shown), given)

    def action_pause(self) -> None:
        if not self._commanding():
            return
        command = "resume" if self.cell.state.get("paused") else "pause"
        self.cell.send(command, "cell", "from the remote dashboard")
        self._note(f"sent: {command} cell")


def _typed(text: str) -> bool | int | str:
    """A value as typed: true and false, whole numbers, else the name of an enumeration's
    value (the engine checks it against the variable's domain)."""
    if text in ("true", "false"):
        return text == "true"
    try:
        return int(text)
    except ValueError:
        return text


def _operation_state(operation: dict[str, Any]) -> str:
    if operation.get("held") and operation.get("state") != "error":
        return "held"
    if operation.get("blocked") and operation.get("state") == "executing":
        return "blocked"
    return str(operation.get("state", "?"))


def _why(operation: dict[str, Any]) -> str:
    return str(operation.get("held") or operation.get("blocked") or operation.get("reason", ""))


def _name(name: str, unavailable: set[str]) -> str | Text:
    resource = name.split(".", 1)[0] if "." in name else ""
    if resource in unavailable:
        return Text(f"{name} (away)", style="yellow")
    return name


def run_remote_dashboard(endpoint: MqttEndpoint) -> int:
    """Until the user quits; 0."""
    user = endpoint.username or "viewer"
    RemoteDashboard(RemoteCell(endpoint, user)).run()
    return 0
