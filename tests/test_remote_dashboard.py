"""`seqplan dashboard --connect`: the remote dashboard on a real broker (TLS, passwords, the
ACL), beside an engine that publishes its state and events there (Pilot drives the app)."""

from __future__ import annotations

import asyncio
from collections.abc import AsyncIterator, Callable

import pytest
from mosquitto import Broker
from network_runs import endpoint
from textual.pilot import Pilot

from seqplan.backends.guards import guarded
from seqplan.loader import load_model
from seqplan.runtime import events as ev
from seqplan.runtime.network.mqtt_gateway import MqttGateway
from seqplan.tui.dashboard.panels import Note, RowTable
from seqplan.tui.dashboard.remote import RemoteCell, RemoteDashboard
from seqplan.tui.dashboard.screens import AskScreen, TextScreen
from seqplan.tui.run import build_engine

ROBOT_CELL = "examples/conveyor_robot.yaml"


async def until(pilot: Pilot[None], condition: Callable[[], object], seconds: float = 20) -> None:
    loop = asyncio.get_running_loop()
    end = loop.time() + seconds
    while not condition():
        assert loop.time() < end, "the condition did not come true in time"
        await pilot.pause(0.05)


class Running:
    """An engine on the discrete plant, publishing on the broker, run on the test's loop."""

    def __init__(self, broker: Broker) -> None:
        model = guarded(load_model(ROBOT_CELL))
        self.engine, _ = build_engine(model, (), None, seed=0, virtual=False)
        self.gateway = MqttGateway(self.engine, endpoint(broker, "controller"), operators=("anna",))
        self.answered: list[ev.CommandAnswered] = []
        self.events: list[ev.Event] = []
        self.engine.bus.listen(self._record)
        self.task: asyncio.Task[object] | None = None

    def _record(self, event: ev.Event) -> None:
        self.events.append(event)
        if isinstance(event, ev.CommandAnswered):
            self.answered.append(event)

    def start(self) -> None:
        self.gateway.start()
        self.task = asyncio.create_task(self.engine.run(until=120))

    async def stop(self) -> None:
        self.engine.request_stop("the test ended")
        assert self.task is not None
        await self.task
        await self.gateway.stop()


@pytest.fixture
async def running(broker: Broker) -> AsyncIterator[Running]:
    found = Running(broker)
    found.start()
    yield found
    await found.stop()


def cells(app: RemoteDashboard, table: str) -> list[list[str]]:
    return [[str(c) for c in row.cells] for row in app.query_one(f"#{table}", RowTable).shown]


def note(app: RemoteDashboard) -> str:
    return str(app.query_one("#r-note", Note).render())


async def test_an_operator_watches_and_pauses_the_cell_from_a_remote_dashboard(
    broker: Broker, running: Running
) -> None:
    app = RemoteDashboard(RemoteCell(endpoint(broker, "anna"), "anna"))
    async with app.run_test(size=(160, 48)) as pilot:
        await until(pilot, lambda: app.cell.state.get("intentions"))
        await until(pilot, lambda: cells(app, "r-intentions"))
        assert cells(app, "r-intentions")[0][1] == "deliver#1"
        assert "anna (operator)" in str(app.query_one("#r-header").render())
        await pilot.press("p")
        await until(pilot, lambda: running.engine.paused is not None)
        assert running.answered[-1].by == "anna" and running.answered[-1].accepted
        await until(pilot, lambda: "answer:" in note(app))
        await until(pilot, lambda: app.cell.state.get("paused"))
        # a correction of a reading is refused by the engine, and the refusal shown
        table = app.query_one("#r-values", RowTable)
        table.focus()
        table.move_cursor(row=[r.key for r in table.shown].index("conveyor.s1"))
        await pilot.press("e")
        await until(pilot, lambda: isinstance(app.screen, AskScreen))
        await pilot.press("ctrl+a", "f", "a", "l", "s", "e", "enter")
        await until(pilot, lambda: "refused:" in note(app))
        assert "measured variable" in note(app)
        await pilot.press("p")
        await until(pilot, lambda: running.engine.paused is None)
        await until(pilot, lambda: cells(app, "r-intentions")[0][0].endswith("done"))
        values = dict((row[0], row[1]) for row in cells(app, "r-values"))
        assert values["product"] == "bin"
        assert any("command pause cell by anna" in row[1] for row in cells(app, "r-log"))
    commands = [(e.command, e.by, e.accepted) for e in running.answered]
    assert commands == [
        ("pause", "anna", True),
        ("correct", "anna", False),
        ("resume", "anna", True),
    ]


async def test_a_user_without_command_rights_sees_the_cell_read_only(
    broker: Broker, running: Running
) -> None:
    app = RemoteDashboard(RemoteCell(endpoint(broker, "bob"), "bob"))
    async with app.run_test(size=(160, 48)) as pilot:
        await until(pilot, lambda: app.cell.state.get("intentions"))
        await until(pilot, lambda: "bob (read-only)" in str(app.query_one("#r-header").render()))
        await pilot.press("p")
        assert "read-only: bob has no command rights" in note(app)
        # why not? is for everyone: it changes nothing
        await until(pilot, lambda: cells(app, "r-operations"))
        app.query_one("#r-operations", RowTable).focus()
        await pilot.press("w")
        await until(pilot, lambda: isinstance(app.screen, TextScreen))
        screen = app.screen
        assert isinstance(screen, TextScreen) and screen.title_text.startswith("Why not")
        await pilot.press("escape")
        await until(pilot, lambda: cells(app, "r-intentions")[0][0].endswith("done"))
    assert running.answered == []
    assert any(isinstance(e, ev.Explained) for e in running.events)
