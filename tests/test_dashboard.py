"""The operator dashboard (`seqplan dashboard`), driven by Textual's Pilot.

The engine runs in real time on the app's loop (a Textual app cannot run on looptime's
virtual loop), so the test model's timings are tiny (tests/models/dashboard/: effects in
50 ms, a 1 s effect timeout) or long where a test needs the cell to stay busy (slow.yaml).
Every test stops the cell as the operator would and waits for the engine to end.
"""

from __future__ import annotations

import asyncio
import fcntl
import os
import select
import signal
import struct
import subprocess
import sys
import termios
import time
from collections.abc import AsyncIterator, Callable
from contextlib import asynccontextmanager
from pathlib import Path

from console import seqplan
from textual.pilot import Pilot
from textual.widgets import Button

from seqplan.plant2d.drivers import Plant2D
from seqplan.plant2d.scene import Circle, Item, Polygon, Scene
from seqplan.python_models import load_any_model
from seqplan.runtime import events as ev
from seqplan.runtime.engine import Summary
from seqplan.tui.dashboard.app import Dashboard
from seqplan.tui.dashboard.launch import DashboardOptions, build_cell
from seqplan.tui.dashboard.panels import PlantView, RowTable
from seqplan.tui.dashboard.screens import ConfirmScreen, PickerScreen, TextScreen

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "tests" / "models" / "dashboard"
AppPilot = Pilot[Summary | None]
WIDE = (160, 50)
SMALL = (80, 24)


class Recorder:
    """Every event the engine publishes (a bus listener: it sees what the journal sees)."""

    def __init__(self) -> None:
        self.events: list[ev.Event] = []

    def __call__(self, event: ev.Event) -> None:
        self.events.append(event)

    def commands(self, action: str) -> list[ev.CommandAnswered]:
        return [e for e in self.events if isinstance(e, ev.CommandAnswered) and e.command == action]


@asynccontextmanager
async def dashboard(
    faults: str = "fast.yaml",
    *,
    commissioning: bool = False,
    size: tuple[int, int] = WIDE,
    plant_view: PlantView | None = None,
    model_file: str = "line.yaml",
) -> AsyncIterator[tuple[Dashboard, AppPilot, Recorder]]:
    model = load_any_model(MODELS / model_file)
    cell = build_cell(model, DashboardOptions(faults=str(MODELS / faults), no_journal=True))
    recorder = Recorder()
    cell.engine.bus.listen(recorder)
    app = Dashboard(
        cell.engine,
        plant_view=plant_view,
        faults=cell.faults(),
        commissioning=commissioning,
    )
    async with app.run_test(size=size) as pilot:
        for button in app.query(Button):
            button.active_effect_duration = 0
        yield app, pilot, recorder
        if app.is_running and not app.stopping:
            app.stop_cell()
        await until(pilot, lambda: app.engine_worker is None or app.engine_worker.is_finished)


async def until(pilot: AppPilot, condition: Callable[[], bool], seconds: float = 10) -> None:
    """Let the app and the engine run until `condition` holds (fails after `seconds`)."""
    loop = asyncio.get_running_loop()
    end = loop.time() + seconds
    while not condition():
        assert loop.time() < end, "the condition did not come true in time"
        await pilot.pause(0.05)


def cells(app: Dashboard, table: str) -> list[list[str]]:
    return [[str(c) for c in row.cells] for row in app.query_one(f"#{table}", RowTable).shown]


def state_of(app: Dashboard, label: str) -> str:
    return next(run.state for run in app.engine.intentions if run.label == label)


async def test_the_panels_show_a_run_from_its_events() -> None:
    async with dashboard() as (app, pilot, _):
        await until(pilot, lambda: state_of(app, "deliver#1") == "done")
        await pilot.pause(0.3)  # one more redraw after the last event
        assert cells(app, "intentions")[0][:3] == ["✔ done", "deliver#1", "1/1"]
        assert ["· idle", "move", "—", "completed"] in cells(app, "operations")
        values = {row[1]: row[3].rstrip(" *") for row in cells(app, "variables")}
        assert values["s2"] == "true" and values["product"] == "s2"
        log = [row[1] for row in cells(app, "log")]
        assert "plan_found" in log and "operation_changed" in log
        header = str(app.query_one("#header").render())
        assert "line" in header and "running" in header and "COMMISSIONING" not in header


async def test_cancel_asks_first_then_the_engine_cancels_the_instance() -> None:
    async with dashboard("slow.yaml") as (app, pilot, recorder):
        await until(pilot, lambda: state_of(app, "deliver#1") == "executing")
        await pilot.press("c")
        assert isinstance(app.screen, ConfirmScreen)
        await pilot.press("n")
        assert not isinstance(app.screen, ConfirmScreen)
        assert recorder.commands("cancel") == [] and state_of(app, "deliver#1") == "executing"
        await pilot.press("c")
        await pilot.click("#yes")
        await until(pilot, lambda: state_of(app, "deliver#1") == "cancelled")
        [answer] = recorder.commands("cancel")
        assert answer.accepted and answer.target == "#1" and answer.by == "operator (dashboard)"
        await pilot.pause(0.3)
        assert cells(app, "intentions")[0][0] == "⊘ cancelled"


async def test_start_picks_one_of_the_models_intentions() -> None:
    async with dashboard() as (app, pilot, recorder):
        await until(pilot, lambda: state_of(app, "deliver#1") == "done")
        await pilot.press("a")
        assert isinstance(app.screen, PickerScreen)
        await pilot.press("a", "g", "a", "enter")  # typed: the list keeps `again` only
        await until(pilot, lambda: any(r.label == "again#2" for r in app.engine.intentions))
        [answer] = recorder.commands("start")
        assert answer.accepted and answer.target == "again"
        await until(pilot, lambda: cells(app, "intentions")[0][1] == "again#2")


async def test_hold_and_release_the_selected_operation() -> None:
    async with dashboard("slow.yaml") as (app, pilot, recorder):
        await until(pilot, lambda: app.engine.operation_states["move"] == "executing")
        await pilot.pause(0.3)
        await pilot.press("2")  # the operations panel
        assert app.query_one("#operations", RowTable).selected == "move"
        await pilot.press("h")
        assert "move" in app.engine.held
        await pilot.pause(0.3)
        assert cells(app, "operations")[0][0] == "⏸ held"
        await pilot.press("h")
        assert "move" not in app.engine.held
        assert [c.command for c in recorder.events if isinstance(c, ev.CommandAnswered)] == [
            "hold",
            "release",
        ]


async def test_why_not_shows_the_engines_answer() -> None:
    async with dashboard("slow.yaml") as (app, pilot, recorder):
        await until(pilot, lambda: state_of(app, "deliver#1") == "executing")
        await pilot.pause(0.3)
        await pilot.press("2", "w")
        assert isinstance(app.screen, TextScreen)
        explained = [e for e in recorder.events if isinstance(e, ev.Explained)]
        assert explained[-1].subject == "operation move"
        body = "\n".join(app.screen.lines)
        assert body == "\n".join(app.engine.why_not("move").lines())
        assert "its goal does not hold yet: conveyor.s2" in body
        await pilot.press("escape")
        assert not isinstance(app.screen, TextScreen)
        steps = app.query_one("#steps", RowTable)
        assert steps.selected == "conveyor.depart"  # the plan's step that happens now
        steps.focus()
        await pilot.press("w")
        assert isinstance(app.screen, TextScreen)
        assert app.screen.lines[0] == app.engine.why_not("conveyor.depart").lines()[0]
        assert "the plan waits for the world to do it" in app.screen.lines[1]
        assert explained != [e for e in recorder.events if isinstance(e, ev.Explained)]


async def test_a_correction_is_confirmed_then_sent() -> None:
    async with dashboard("slow.yaml") as (app, pilot, recorder):
        await until(pilot, lambda: state_of(app, "deliver#1") == "executing")
        await pilot.press("e")
        assert isinstance(app.screen, PickerScreen)
        names = [value for value, _ in app.screen.choices]
        assert names == ["conveyor.between", "product"]  # estimated and decision only
        await pilot.press("b", "e", "t", "enter")
        await pilot.press(*"true", "enter")  # the current value is selected: typing replaces it
        assert isinstance(app.screen, ConfirmScreen)
        assert "conveyor.between := true (was false)" in app.screen.question
        await pilot.press("y")
        [answer] = recorder.commands("correct")
        assert answer.accepted and answer.target == "conveyor.between=True"
        assert answer.changed == ("conveyor.between := true",)
        assert any(
            isinstance(e, ev.StateChanged) and e.changes == {"conveyor.between": True}
            for e in recorder.events
        )


async def test_an_injected_fault_shows_as_an_error_with_a_suggestion_confirmed_by_d() -> None:
    async with dashboard("steady.yaml", commissioning=True) as (app, pilot, recorder):
        header = str(app.query_one("#header").render())
        assert "COMMISSIONING" in header
        await until(pilot, lambda: state_of(app, "deliver#1") == "executing")
        await until(pilot, lambda: "faults" in app.export_screenshot())  # the footer's key
        await pilot.press("f")
        assert isinstance(app.screen, PickerScreen)
        await pilot.press(*"drop", "down", "enter")  # drop depart, drop arrive: the second
        assert [f.action for f in app.fault_target.plant.fired] == ["drop"]  # type: ignore[union-attr]
        await until(pilot, lambda: bool(app.engine.suggestions), seconds=15)
        await pilot.pause(0.3)
        banner = str(app.query_one("#banner").render())
        assert "operation move" in banner
        assert "carry the product to the end of the belt by hand" in banner
        if app.engine.runner.failed_names:  # `x` offers the failed effect (escape: keep it)
            await pilot.press("x")
            assert isinstance(app.screen, PickerScreen)
            assert [v for v, _ in app.screen.choices] == ["conveyor.arrive"]
            await pilot.press("escape")
        await pilot.press("d")
        assert isinstance(app.screen, ConfirmScreen) and "conveyor.carry" in app.screen.question
        await pilot.press("y")
        [answer] = recorder.commands("confirm")
        assert answer.accepted and answer.target == "conveyor.carry"
        await until(pilot, lambda: state_of(app, "deliver#1") == "done", seconds=15)


async def test_a_work_instruction_is_shown_and_acknowledged() -> None:
    async with dashboard("person.yaml", model_file="station.yaml") as (app, pilot, recorder):
        await until(pilot, lambda: bool(app.digest.instructions))
        await pilot.pause(0.3)
        shown = str(app.query_one("#instructions").render())
        assert "put the product on the belt" in shown and "[k] done" in shown
        await pilot.press("k")
        [answer] = recorder.commands("ack")
        assert answer.accepted and answer.target == "worker.place"
        await until(pilot, lambda: state_of(app, "load#1") == "done")  # not 40 s later
        await pilot.pause(0.3)
        assert not app.query_one("#instructions").display


async def test_no_fault_menu_without_commissioning() -> None:
    async with dashboard() as (app, pilot, _):
        await until(pilot, lambda: state_of(app, "deliver#1") != "waiting")
        await pilot.press("f")
        assert not isinstance(app.screen, PickerScreen)
        shown = {key for key, b in app.active_bindings.items() if b.binding.show and b.enabled}
        assert "f" not in shown and "c" in shown
        await until(pilot, lambda: "cancel" in app.export_screenshot())  # the footer is drawn
        assert "faults" not in app.export_screenshot()


async def test_quit_asks_while_intentions_run_and_stops_the_cell() -> None:
    async with dashboard("slow.yaml") as (app, pilot, _):
        await until(pilot, lambda: state_of(app, "deliver#1") == "executing")
        await pilot.press("q")
        assert isinstance(app.screen, ConfirmScreen) and "deliver#1" in app.screen.question
        await pilot.press("n")
        assert app.is_running and not app.stopping
        await pilot.press("q", "y")
        await until(pilot, lambda: not app.is_running)
    summary = app.return_value
    assert summary is not None and summary.end_reason == "stopped from the dashboard"
    assert [i.state for i in summary.intentions] == ["cancelled"]
    assert app.engine.runner.state["conveyor.motor"] is False  # brought to rest


async def test_small_and_large_terminals() -> None:
    async with dashboard(size=SMALL) as (app, pilot, _):
        await pilot.pause(0.3)
        assert app.narrow and app.query_one("#pages").display
        shown = [p.id for p in app.query(".panel") if p.display]
        assert shown == ["p-intentions"]
        await pilot.press("6")
        assert [p.id for p in app.query(".panel") if p.display] == ["p-log"]
        await pilot.resize_terminal(*WIDE)
        await pilot.pause(0.3)
        assert not app.narrow and not app.query_one("#pages").display
        shown = [p.id for p in app.query(".panel") if p.display]
        assert shown == ["p-intentions", "p-operations", "p-plan", "p-values", "p-log"]
        assert "Intentions" in app.export_screenshot() and "Log" in app.export_screenshot()
        await pilot.resize_terminal(*SMALL)
        await pilot.press("4")  # the plant's tab says why it is empty
        assert "no plant view (discrete plant)" in str(app.query_one("#plant").render())


class Picture:
    """A plant that draws itself (as plant2d's world will): a belt, a product, a sensor."""

    def __init__(self) -> None:
        self.calls = 0

    def scene(self) -> Scene:
        self.calls += 1
        belt = Polygon(((0.5, 1.0), (5.5, 1.0), (5.5, 1.4), (0.5, 1.4)))
        product = Polygon(((1.0, 1.4), (1.6, 1.4), (1.6, 1.9), (1.0, 1.9)))
        return Scene(
            1.0,
            (0.0, 0.0, 6.0, 4.0),
            (
                Item("belt", "belt", belt, active=True),
                Item("product", "p1", product, label="p1"),
                Item("sensor", "eye", Circle((5.3, 2.2), 0.1), active=True),
            ),
        )


async def test_the_plant_panel_draws_the_plants_scene() -> None:
    picture = Picture()
    async with dashboard(plant_view=picture) as (app, pilot, _):
        await pilot.pause(0.5)
        assert app.query_one("#p-plant").display and picture.calls > 0
        screen = app.export_screenshot()
        assert "no plant view" not in screen and "p1" in screen
        assert any("\u2800" < ch <= "\u28ff" for ch in screen)  # the canvas's braille dots


async def test_the_filter_narrows_the_focused_list() -> None:
    async with dashboard() as (app, pilot, _):
        await until(pilot, lambda: state_of(app, "deliver#1") == "done")
        await pilot.pause(0.3)
        await pilot.press("6", "slash", *"plan_found", "enter")
        kinds = {row[1] for row in cells(app, "log")}
        assert kinds == {"plan_found"}
        assert "filter: plan_found" in (app.query_one("#p-log").border_subtitle or "")
        await pilot.press("slash", "escape")
        assert len({row[1] for row in cells(app, "log")}) > 1


async def test_help_lists_the_keys() -> None:
    async with dashboard() as (app, pilot, _):
        await pilot.press("question_mark")
        assert isinstance(app.screen, TextScreen)
        text = "\n".join(app.screen.lines)
        for key in ("c  cancel", "w  why not?", "e  correct", "d  done", "q  quit"):
            assert key in text
        await pilot.press("escape")
        assert not isinstance(app.screen, TextScreen)


async def test_an_event_flood_does_not_flood_the_screen() -> None:
    async with dashboard("slow.yaml") as (app, pilot, _):
        await until(pilot, lambda: app.digest.started)
        loop = asyncio.get_running_loop()
        before, started = app.redraws, loop.time()
        for n in range(10_000):
            app.engine.bus.publish(ev.OperationBlocked(float(n), operation="move", reason="x"))
            if n % 1000 == 0:
                await pilot.pause()  # the engine and the app's reader get their turns
            if n == 5000:  # the log stops following for a while, and follows again
                await pilot.press("l")
            if n == 7000:
                await pilot.press("l")
        await until(pilot, lambda: app.digest.events >= 10_000 or app.digest.dropped > 0)
        await pilot.pause(0.3)
        elapsed = loop.time() - started
        redraws = app.redraws - before
        assert redraws <= elapsed * app.redraw_hz + 2
        assert app.digest.events + app.digest.dropped >= 10_000
        assert cells(app, "log")[-1][2] == "operation move blocked: x"


def test_a_model_that_does_not_load_exits_2_with_its_located_errors() -> None:
    done = seqplan("dashboard", "examples/errors/typos.yaml")
    assert done.returncode == 2
    assert "typos.yaml:" in done.stderr and "error" in done.stderr
    assert done.stdout == ""  # no screen was opened


async def test_on_plant2d_the_dashboard_draws_the_world_and_offers_its_faults() -> None:
    model = load_any_model(ROOT / "examples" / "conveyor_robot.yaml")
    cell = build_cell(model, DashboardOptions(plant="plant2d", no_journal=True))
    assert isinstance(cell.plant, Plant2D)
    app = Dashboard(
        cell.engine, plant_view=cell.plant.world, faults=cell.faults(), commissioning=True
    )
    async with app.run_test(size=WIDE) as pilot:
        await until(pilot, lambda: state_of(app, "deliver#1") == "executing")
        await pilot.pause(0.5)
        screen = app.export_screenshot()
        assert app.query_one("#p-plant").display and "no plant view" not in screen
        assert any("\u2800" < ch <= "\u28ff" for ch in screen)  # the world in braille
        assert "eye" in screen  # the photo-eyes' legend
        await pilot.press("f")
        assert isinstance(app.screen, PickerScreen)
        labels = [v for v, _ in app.screen.choices]
        assert "jam belt for 5 s" in labels and "lift p1" in labels
        await pilot.press(*"jam belt", "enter")
        assert cell.plant.world.belts["belt"].jammed
        assert [f.action for f in cell.plant.fired] == ["jam"]


async def test_sigterm_stops_the_cell_as_quit_does_and_restores_the_handlers() -> None:
    before = signal.getsignal(signal.SIGTERM)
    async with dashboard("slow.yaml") as (app, pilot, _):
        await until(pilot, lambda: state_of(app, "deliver#1") == "executing")
        assert signal.getsignal(signal.SIGTERM) is not before  # else the kill ends pytest
        os.kill(os.getpid(), signal.SIGTERM)
        await until(pilot, lambda: not app.is_running)
    summary = app.return_value
    assert app.signal == signal.SIGTERM
    assert summary is not None and summary.end_reason == "terminated"
    assert [i.state for i in summary.intentions] == ["cancelled"]
    assert app.engine.runner.state["conveyor.motor"] is False  # brought to rest
    assert signal.getsignal(signal.SIGTERM) is before


class Terminal:
    """`seqplan dashboard` in a pseudo-terminal of its own (120×40), as a person runs it."""

    def __init__(self, *args: str) -> None:
        master, slave = os.openpty()
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 120, 0, 0))
        command = [str(Path(sys.executable).parent / "seqplan"), "dashboard", *args]
        env = dict(os.environ, TERM="xterm-256color")
        self.process = subprocess.Popen(
            command, stdin=slave, stdout=slave, stderr=slave, env=env, start_new_session=True
        )
        os.close(slave)
        self.master = master
        self.screen = b""

    def read_until(self, wanted: bytes, seconds: float = 20) -> None:
        """Read the terminal until `wanted` appears after what was read before."""
        start, end = len(self.screen), time.monotonic() + seconds
        while wanted not in self.screen[start:]:
            assert time.monotonic() < end, f"{wanted!r} did not appear"
            assert self._read(), f"the process ended before {wanted!r} appeared"

    def finish(self, seconds: float = 20) -> int:
        """Read to the end of the output; the exit code."""
        end = time.monotonic() + seconds
        while self._read():
            assert time.monotonic() < end, "the process did not end"
        os.close(self.master)
        return self.process.wait(timeout=seconds)

    def _read(self) -> bool:
        """Whatever came in 0.1 s; False once the process has closed its side."""
        ready, _, _ = select.select([self.master], [], [], 0.1)
        if not ready:
            return True
        try:
            data = os.read(self.master, 65536)
        except OSError:  # EIO: the other side is closed
            return False
        self.screen += data
        return bool(data)


def test_in_a_terminal_q_asks_and_sigterm_stops_the_cell_clean() -> None:
    args = (str(MODELS / "line.yaml"), "--faults", str(MODELS / "slow.yaml"), "--no-journal")
    terminal = Terminal(*args)
    try:
        terminal.read_until(b"executing")
        os.write(terminal.master, b"q")
        terminal.read_until(b"Stop the cell?")
        os.write(terminal.master, b"n")
        terminal.process.send_signal(signal.SIGTERM)
        code = terminal.finish()
    finally:
        if terminal.process.poll() is None:
            terminal.process.kill()
    text = terminal.screen.decode(errors="replace")
    assert code == 128 + signal.SIGTERM
    assert "Run ended after" in text and ": terminated" in text
    assert "deliver#1  cancelled" in text


async def test_restart_cancels_the_unfinished_instance_and_starts_a_new_one() -> None:
    async with dashboard("slow.yaml") as (app, pilot, recorder):
        await until(pilot, lambda: state_of(app, "deliver#1") == "executing")
        await pilot.pause(0.3)
        await pilot.press("r")
        assert isinstance(app.screen, ConfirmScreen)
        assert app.screen.question == "Restart deliver: start a new instance, cancelling deliver#1?"
        await pilot.press("y")
        [answer] = recorder.commands("restart")
        assert answer.accepted and answer.target == "deliver"
        await until(pilot, lambda: state_of(app, "deliver#1") == "cancelled")
        await until(pilot, lambda: state_of(app, "deliver#2") == "executing")
        await pilot.pause(0.3)
        assert [row[:2] for row in cells(app, "intentions")] == [
            ["▶ executing", "deliver#2"],
            ["⊘ cancelled", "deliver#1"],
        ]
