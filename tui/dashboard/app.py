"""The dashboard app: the panels, the operator's keys, and the engine beside it.

The engine runs as a worker on the app's loop. Another worker drains the engine's bounded
subscription into the `Digest`; a timer redraws every panel at `REDRAW_HZ` inside one
`batch_update`, so the screen's cost does not grow with the event rate. Every operator action
goes through `Engine.command` (or `Engine.explain`), so it lands in the journal.
"""

from __future__ import annotations

import asyncio
import signal
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any, ClassVar

from rich.text import Text
from textual import events
from textual.app import App, ComposeResult, SystemCommand
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, Vertical
from textual.css.query import NoMatches
from textual.screen import Screen
from textual.widget import Widget
from textual.widgets import Input, Tab, Tabs
from textual.worker import Worker, WorkerState

from seqplan.domains import format_value
from seqplan.errors import ModelErrors
from seqplan.query import parse_assignment
from seqplan.runtime.commands import CELL, Action, Answer, Command
from seqplan.runtime.engine import Engine, Summary
from seqplan.runtime.intentions import IntentionRun
from seqplan.runtime.why_not import UnknownSubject
from seqplan.tui.dashboard import rows
from seqplan.tui.dashboard.digest import Digest, LogLine
from seqplan.tui.dashboard.fault_menu import FaultTarget
from seqplan.tui.dashboard.panels import (
    KeysFooter,
    Line,
    Note,
    PlanTimes,
    PlantPanel,
    PlantView,
    RowTable,
)
from seqplan.tui.dashboard.screens import AskScreen, ConfirmScreen, PickerScreen, TextScreen
from seqplan.tui.signals import STOP_SIGNALS, catchable, stop_reason

REDRAW_HZ = 6.0
"""Redraws per second, however many events arrive."""
SUBSCRIPTION_SIZE = 2000
"""Events the engine queues for the dashboard before it drops (and counts) the rest."""
NARROW_WIDTH = 120
NARROW_HEIGHT = 34
"""Below either, the panels become tabs."""
BY = "operator (dashboard)"

PANELS = (
    ("p-intentions", "1 Intentions"),
    ("p-operations", "2 Operations"),
    ("p-plan", "3 Plan"),
    ("p-plant", "4 Plant"),
    ("p-values", "5 Values"),
    ("p-log", "6 Log"),
)
HELP = """\
Keys (also in the footer; ctrl+p opens the command palette)

  a  start an intention (a new instance), picked from the model's
  c  cancel the selected intention instance (asks first)
  r  restart the selected intention: cancel its unfinished instances and
     start a new one (asks first)
  h  hold the selected operation, or release it when held
  w  why not? for the selected intention, operation, plan step or transition
  e  correct an estimated or decision variable (asks first)
  d  done: confirm a suggested maintenance step you did by hand (asks first)
  k  acknowledge your work instruction as done
  x  clear a failed effect: the planners may use it again
  p  pause the cell (no new controlled steps), or resume it
  f  fault menu (only with --commissioning)
  /  filter the focused list; escape clears the filter
  l  log: follow the newest line, or stop following
  1-6  go to a panel (a tab in a small terminal)
  tab / shift+tab  move between panels
  q  quit: asks when intentions are unfinished, then stops the cell cleanly

Symbols: ✔ done  ▶ executing / ready  ⏳ waiting  ⏸ held  ✖ error  ⊘ cancelled  · idle
A value marked * has just changed; an offline resource's values are dimmed."""


class Dashboard(App[Summary | None]):
    """See the module docstring. `plant_view`: what the plant panel draws (None: the plant
    draws nothing); `faults`: where the commissioning fault menu sends its faults."""

    CSS_PATH = Path(__file__).with_name("dashboard.tcss")
    TITLE = "seqplan"
    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("a", "start", "start"),
        Binding("c", "cancel_intention", "cancel"),
        Binding("r", "restart", "restart", show=False),
        Binding("h", "hold", "hold"),
        Binding("w", "why_not", "why?"),
        Binding("e", "correct", "edit"),
        Binding("d", "done", "done"),
        Binding("k", "ack", "ack"),
        Binding("x", "clear_effect", "clear effect", show=False),
        Binding("p", "pause", "pause", show=False),
        Binding("f", "faults", "faults"),
        Binding("slash", "filter", "filter"),
        Binding("l", "follow", "follow log", show=False),
        Binding("question_mark", "help", "help"),
        Binding("q", "quit", "quit"),
        *(Binding(str(n), f"page({n})", show=False) for n in range(1, 7)),
    ]

    def __init__(
        self,
        engine: Engine,
        *,
        plant_view: PlantView | None = None,
        faults: FaultTarget | None = None,
        commissioning: bool = False,
        redraw_hz: float = REDRAW_HZ,
    ) -> None:
        super().__init__()
        self.engine = engine
        self.plant_view = plant_view
        self.fault_target = faults
        self.commissioning = commissioning
        self.redraw_hz = redraw_hz
        self.digest = Digest()
        self.subscription = engine.bus.subscribe(SUBSCRIPTION_SIZE)
        self.redraws = 0
        """How many times the panels were redrawn (the flood test counts them)."""
        self.narrow = False
        self.page = "p-intentions"
        self.stopping = False
        self.engine_worker: Worker[Summary] | None = None
        """The engine's run, a worker of the app: cancelled when the app goes, the engine
        still brings the cell to rest (SEMANTICS §9)."""
        self._filter_target: RowTable | None = None
        self._log_rows: list[rows.Row] = []
        self._log_seen = 0
        self._shown_situational: frozenset[str] = frozenset()
        self.signal: int | None = None
        """The stop signal that ended the run, if one did."""
        self._caught: dict[int, Any] = {}

    # layout ------------------------------------------------------------------------------

    def compose(self) -> ComposeResult:
        yield Line(id="header")
        yield Note(id="banner")
        yield Tabs(*(Tab(label, id=f"tab-{pid}") for pid, label in PANELS), id="pages")
        with Horizontal(classes="row", id="row-a"):
            with Vertical(classes="panel", id="p-intentions"):
                yield RowTable(("state", "instance", "ops", "in state", "why"), id="intentions")
            with Vertical(classes="panel", id="p-operations"):
                yield RowTable(("state", "operation", "for", "why"), id="operations")
        with Horizontal(classes="row", id="row-b"):
            with Vertical(classes="panel", id="p-plan"):
                yield RowTable(("", "operation plan", "waits for"), id="opplan")
                yield RowTable(("", "transition plan", "timer"), id="steps")
            with Vertical(classes="panel", id="p-plant"):
                yield PlantPanel(self.plant_view, id="plant")
        with Horizontal(classes="row", id="row-c"):
            with Vertical(classes="panel", id="p-values"):
                yield RowTable(("resource", "variable", "kind", "value"), id="variables")
            with Vertical(classes="panel", id="p-log"):
                yield RowTable(("time", "kind", "event"), id="log", follow=True)
                yield PlanTimes(id="plantimes")
        yield Note(id="instructions")
        yield Input(placeholder="filter: type, enter keeps it, escape clears it", id="filter")
        yield KeysFooter()

    @property
    def main_screen(self) -> Screen[object]:
        """The panels' screen: queried even while a dialog is on top of it."""
        return self.screen_stack[0]

    def on_mount(self) -> None:
        self._catch_signals()
        titles = dict(PANELS)
        for pid in titles:
            self.main_screen.query_one(f"#{pid}").border_title = titles[pid].split(" ", 1)[1]
        self.main_screen.query_one("#p-log").border_subtitle = "following"
        self.main_screen.query_one("#filter").display = False
        self.run_worker(self._read_events(), name="events", exclusive=True, group="events")
        self.engine_worker = self.run_worker(self.engine.run(), name="engine", group="engine")
        self.set_interval(1 / self.redraw_hz, self.redraw, name="redraw")
        self._layout(self.size.width, self.size.height)
        self.redraw()
        self.main_screen.query_one("#intentions", RowTable).focus()

    def on_resize(self, event: events.Resize) -> None:
        self._layout(event.size.width, event.size.height)

    def _layout(self, width: int, height: int) -> None:
        """Side by side when it fits (without the plant panel when the plant draws nothing:
        the plan takes its room); one panel at a time, as tabs, when it does not fit."""
        self.narrow = width < NARROW_WIDTH or height < NARROW_HEIGHT
        _show(self.main_screen.query_one("#pages"), self.narrow)
        for pid, _label in PANELS:
            shown = (
                pid == self.page if self.narrow else pid != "p-plant" or self.plant_view is not None
            )
            _show(self.main_screen.query_one(f"#{pid}"), shown)
        for row in self.main_screen.query(".row"):
            _show(row, any(child.display for child in row.children))

    def on_tabs_tab_activated(self, event: Tabs.TabActivated) -> None:
        tab_id = event.tab.id or ""
        self.page = tab_id.removeprefix("tab-")
        self._layout(self.size.width, self.size.height)

    def action_page(self, number: int) -> None:
        pid = PANELS[number - 1][0]
        self.page = pid
        if self.narrow:
            self.main_screen.query_one("#pages", Tabs).active = f"tab-{pid}"
        self._layout(self.size.width, self.size.height)
        tables = self.main_screen.query_one(f"#{pid}").query(RowTable)
        if tables:
            tables.first().focus()

    # the engine's events -----------------------------------------------------------------

    async def _read_events(self) -> None:
        async for event in self.subscription:
            self.digest.fold(event)

    def redraw(self) -> None:
        """Every panel from the engine's state and the digest, in one batch."""
        try:
            self.main_screen.query_one("#header")
        except NoMatches:  # the app is closing and its panels are gone: a last timer tick
            return
        self.redraws += 1
        engine, digest = self.engine, self.digest
        with self.batch_update():
            self.main_screen.query_one("#header", Line).show(
                rows.header_text(engine, digest, self.commissioning)
            )
            self._banner()
            self._table("intentions").set_rows(rows.intention_rows(engine))
            self._table("operations").set_rows(rows.operation_rows(engine))
            self._table("opplan").set_rows(rows.operation_plan_rows(engine))
            self._table("steps").set_rows(rows.transition_plan_rows(engine))
            self._table("variables").set_rows(rows.variable_rows(engine, digest))
            self._redraw_log()
            self.main_screen.query_one("#plantimes", PlanTimes).redraw(list(digest.plan_times))
            self.main_screen.query_one("#plant", PlantPanel).redraw()
            self._instructions()
        situational = self._situational()
        if situational != self._shown_situational:
            self._shown_situational = situational
            self.refresh_bindings()

    def _table(self, name: str) -> RowTable:
        return self.main_screen.query_one(f"#{name}", RowTable)

    def _banner(self) -> None:
        banner = self.main_screen.query_one("#banner", Note)
        found = rows.problems(self.engine, self.digest)
        _show(banner, bool(found))
        if banner.has_class("alarm") != bool(found):
            banner.set_class(bool(found), "alarm")
        if not found:
            return
        text = Text(f"⚠ {len(found)} problem{'s' if len(found) != 1 else ''}", style="bold")
        for problem in found[:4]:
            text.append(f"\n  {problem.text}")
            for n, (step, what) in enumerate(problem.steps, 1):
                text.append(f"\n    Suggested {n}. {what or step} (maintenance: {step})")
            if problem.steps:
                text.append("  [d] done", style="bold")
        banner.show(text)

    def _redraw_log(self) -> None:
        if self.digest.events != self._log_seen:
            self._log_seen = self.digest.events
            self._log_rows = [_log_row(line) for line in self.digest.log]
        self._table("log").set_rows(self._log_rows)

    def _instructions(self) -> None:
        panel = self.main_screen.query_one("#instructions", Note)
        shown = list(self.digest.instructions.values())
        _show(panel, bool(shown))
        lines = Text()
        for item in shown:
            what = item.instruction or ", ".join(f"{k} = {v}" for k, v in item.values.items())
            then = zip(item.expected, item.texts, strict=False)
            lines.append(f"☐ {item.who or item.resource}: {what}")
            if item.expected:
                lines.append(f" (then: {', '.join(text or name for name, text in then)})")
            lines.append("   [k] done\n", style="bold")
        panel.show(lines)

    # operator commands -------------------------------------------------------------------

    def send(self, command: Command) -> Answer:
        """One command to the engine (and so to the journal); the answer as a notice."""
        answer = self.engine.command(command)
        self.notify(
            str(answer),
            title=command.describe(),
            severity="information" if answer.accepted else "error",
            markup=False,
        )
        return answer

    def _selected(self, name: str) -> str | None:
        return self._table(name).selected

    def action_start(self) -> None:
        choices = [(i.name, f"{i.name}  {i.doc}".strip()) for i in self.engine.model.intentions]
        if not choices:
            self.notify("the model has no intentions", severity="warning", markup=False)
            return

        def picked(name: str | None) -> None:
            if name is not None:
                self.send(Command(Action.START, name, by=BY))

        self.push_screen(PickerScreen("Start which intention?", choices), picked)

    def _selected_run(self) -> IntentionRun | None:
        label = self._selected("intentions")
        return next((r for r in self.engine.intentions if r.label == label), None)

    def action_cancel_intention(self) -> None:
        run = self._selected_run()
        if run is None or run.finished:
            self.notify("select an unfinished intention first", severity="warning", markup=False)
            return
        target = f"#{run.number}"

        def answered(yes: bool | None) -> None:
            if yes:
                self.send(Command(Action.CANCEL, target, by=BY, why="from the dashboard"))

        self.push_screen(ConfirmScreen(f"Cancel {run.label} ({run.state})?", "Cancel it"), answered)

    def action_restart(self) -> None:
        """The selected instance's intention anew: its unfinished instances are cancelled and a
        new one is started (the next product after a spoilt one)."""
        run = self._selected_run()
        if run is None:
            self.notify("select an intention first", severity="warning", markup=False)
            return
        name = run.name
        unfinished = [r.label for r in self.engine.intentions if r.name == name and not r.finished]
        cancels = f", cancelling {', '.join(unfinished)}" if unfinished else ""

        def answered(yes: bool | None) -> None:
            if yes:
                self.send(Command(Action.RESTART, name, by=BY, why="from the dashboard"))

        question = f"Restart {name}: start a new instance{cancels}?"
        self.push_screen(ConfirmScreen(question, "Restart"), answered)

    def action_hold(self) -> None:
        focused = self.focused
        source = "opplan" if focused is self._table("opplan") else "operations"
        op = self._selected(source)
        if op is None:
            self.notify("select an operation first", severity="warning", markup=False)
            return
        action = Action.RELEASE if op in self.engine.held else Action.HOLD
        self.send(Command(action, op, by=BY, why="from the dashboard"))

    def action_why_not(self) -> None:
        subject = self._subject()
        if subject is None:
            self.notify(
                "select an operation, intention or plan step first",
                severity="warning",
                markup=False,
            )
            return
        try:
            answer = self.engine.explain(subject)
        except UnknownSubject as error:
            self.notify(str(error), severity="error", markup=False)
            return
        self.push_screen(TextScreen(f"Why not {subject}? — {answer.status}", answer.lines()))

    def _subject(self) -> str | None:
        focused = self.focused
        for name in ("intentions", "operations", "opplan", "steps"):
            if focused is self._table(name):
                return self._selected(name)
        return self._selected("operations")

    def action_correct(self) -> None:
        names = rows.correctable(self.engine)
        if not names:
            self.notify(
                "the model has no estimated or decision variables", severity="warning", markup=False
            )
            return
        chosen = self._selected("variables") if self.focused is self._table("variables") else None
        if chosen in names:
            self._ask_value(chosen)
            return
        state = self.engine.runner.state
        choices = [(n, f"{n} = {format_value(state[n])}") for n in names]
        self.push_screen(PickerScreen("Correct which variable?", choices), self._ask_value)

    def _ask_value(self, name: str | None) -> None:
        if name is None:
            return
        current = format_value(self.engine.runner.state[name])
        domain = self.engine.model.variables[name].domain

        def given(text: str | None) -> None:
            if text is None or not text.strip():
                return
            try:
                variable, value = parse_assignment(self.engine.model, f"{name}={text}", "value")
            except ModelErrors as errors:
                self.notify("; ".join(e.message for e in errors), severity="error", markup=False)
                return

            def answered(yes: bool | None) -> None:
                if yes:
                    why = "corrected from the dashboard"
                    self.send(Command(Action.CORRECT, values={variable: value}, by=BY, why=why))

            shown = format_value(value)
            self.push_screen(ConfirmScreen(f"Set {name} := {shown} (was {current})?"), answered)

        self.push_screen(AskScreen(f"{name} ({domain}), now {current}:", current), given)

    def action_done(self) -> None:
        steps = rows.suggested_steps(self.engine)
        if not steps:
            self.notify("no maintenance step is suggested now", severity="warning", markup=False)
            return

        def confirm(step: str | None) -> None:
            if step is None:
                return
            text = dict(steps).get(step, "") or step

            def answered(yes: bool | None) -> None:
                if yes:
                    self.send(Command(Action.CONFIRM, step, by=BY))

            self.push_screen(ConfirmScreen(f"Done: {text} ({step})?", "Done"), answered)

        if len(steps) == 1:
            confirm(steps[0][0])
        else:
            choices = [(s, f"{t or s} ({s})") for s, t in steps]
            self.push_screen(PickerScreen("Which step did you do?", choices), confirm)

    def _work(self) -> list[tuple[str, str]]:
        """The work instructions with an effect to acknowledge: (effect, what it says)."""
        return [
            (i.expected[0], f"{i.texts[0] if i.texts else ''} ({i.expected[0]})".strip())
            for i in self.digest.instructions.values()
            if i.expected
        ]

    def action_ack(self) -> None:
        work = self._work()
        if not work:
            self.notify("no work instruction to acknowledge", severity="warning", markup=False)
            return

        def acked(effect: str | None) -> None:
            if effect is not None:
                self.send(Command(Action.ACK, effect, by=BY))

        if len(work) == 1:
            acked(work[0][0])
        else:
            self.push_screen(PickerScreen("Which work is done?", work), acked)

    def action_clear_effect(self) -> None:
        failed = rows.failed_effects(self.engine)
        if not failed:
            self.notify("no effect has failed", severity="warning", markup=False)
            return

        def picked(effect: str | None) -> None:
            if effect is not None:
                self.send(Command(Action.CLEAR, effect, by=BY, why="from the dashboard"))

        choices = [(name, f"{name} (plan with it again)") for name in failed]
        self.push_screen(PickerScreen("Clear which failed effect?", choices), picked)

    def action_pause(self) -> None:
        action = Action.RESUME if self.engine.paused is not None else Action.PAUSE
        self.send(Command(action, CELL, by=BY, why="from the dashboard"))

    def action_faults(self) -> None:
        target = self.fault_target
        if not self.commissioning or target is None:
            return
        entries = {f.label: f.fault for f in target.entries}

        def picked(label: str | None) -> None:
            if label is None:
                return
            target.inject(entries[label])
            self.notify(label, title="fault injected", severity="warning", markup=False)

        self.push_screen(PickerScreen("Inject which fault?", [(k, k) for k in entries]), picked)

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        """The fault menu exists only in commissioning mode; `d` and `k` only while there is
        something to confirm or acknowledge (the footer keeps to what can be done now, and
        fits in 80 columns)."""
        if action == "faults":
            return self.commissioning and self.fault_target is not None
        if action in ("done", "ack"):
            return action in self._situational()
        return True

    def _situational(self) -> frozenset[str]:
        """The situational keys' actions that have something to act on now."""
        found = set()
        if rows.suggested_steps(self.engine):
            found.add("done")
        if self._work():
            found.add("ack")
        return frozenset(found)

    # filter, follow, help ----------------------------------------------------------------

    def action_filter(self) -> None:
        focused = self.focused
        target = focused if isinstance(focused, RowTable) else self._table("log")
        self._filter_target = target
        box = self.main_screen.query_one("#filter", Input)
        box.value = target.filter_text
        box.display = True
        box.focus()

    def on_input_changed(self, event: Input.Changed) -> None:
        if event.input.id == "filter" and self._filter_target is not None:
            self._filter_target.set_filter(event.value)

    def on_input_submitted(self, event: Input.Submitted) -> None:
        if event.input.id == "filter":
            self._close_filter(keep=True)

    def on_key(self, event: events.Key) -> None:
        if event.key == "escape" and self.focused is self.main_screen.query_one("#filter"):
            self._close_filter(keep=False)

    def _close_filter(self, *, keep: bool) -> None:
        box = self.main_screen.query_one("#filter", Input)
        target = self._filter_target
        box.display = False
        if target is None:
            return
        if not keep:
            target.set_filter("")
        target.focus()
        panel = target.parent
        if isinstance(panel, Widget):
            panel.border_subtitle = f"filter: {target.filter_text}" if target.filter_text else ""

    def action_follow(self) -> None:
        log = self._table("log")
        log.follow = not log.follow
        self.main_screen.query_one("#p-log").border_subtitle = (
            "following" if log.follow else "paused"
        )

    def action_help(self) -> None:
        self.push_screen(TextScreen("seqplan dashboard — help", HELP.splitlines()))

    def get_system_commands(self, screen: Screen[object]) -> Iterable[SystemCommand]:
        yield from super().get_system_commands(screen)
        entries: list[tuple[str, str, Callable[[], object]]] = [
            ("Start an intention", "a new instance of one of the model's", self.action_start),
            ("Cancel the selected intention", "asks first", self.action_cancel_intention),
            ("Hold or release the selected operation", "", self.action_hold),
            ("Why not?", "for the selected subject", self.action_why_not),
            ("Correct a variable", "estimated or decision", self.action_correct),
            ("Confirm a maintenance step", "done by hand", self.action_done),
            ("Acknowledge a work instruction", "", self.action_ack),
            ("Clear a failed effect", "plan with it again", self.action_clear_effect),
            ("Pause or resume the cell", "", self.action_pause),
            ("Quit", "stop the cell cleanly", self.action_quit),
        ]
        if self.commissioning and self.fault_target is not None:
            entries.append(("Inject a fault", "commissioning", self.action_faults))
        for title, help_text, callback in entries:
            yield SystemCommand(title, help_text, callback)

    # quitting ----------------------------------------------------------------------------

    async def action_quit(self) -> None:
        if self.engine_worker is None or self.engine_worker.is_finished:
            self.exit(self._summary())
            return
        unfinished = [r for r in self.engine.intentions if not r.finished]
        if not unfinished:
            self.stop_cell()
            return

        def answered(yes: bool | None) -> None:
            if yes:
                self.stop_cell()

        listing = ", ".join(f"{r.label} {r.state}" for r in unfinished)
        question = (
            f"Stop the cell? Unfinished: {listing}. "
            "They are cancelled and the cell brought to rest."
        )
        self.push_screen(ConfirmScreen(question, "Stop"), answered)

    def stop_cell(self, reason: str = "stopped from the dashboard") -> None:
        """SEMANTICS §9: cancel what runs, reach a quiet state, tell the drivers; then exit."""
        if self.stopping:
            return
        self.stopping = True
        self.notify("stopping the cell: bringing it to rest…", title="quit", markup=False)
        self.engine.request_stop(reason)
        self.run_worker(self._exit_when_stopped(), name="stop")

    def _catch_signals(self) -> None:
        """A stop signal (SIGTERM from a service manager, SIGHUP when the terminal goes,
        SIGINT or SIGQUIT from another shell) stops the cell as `q` does, without asking."""
        loop = asyncio.get_running_loop()
        for signum in STOP_SIGNALS:
            if catchable(signum):
                self._caught[signum] = signal.getsignal(signum)
                loop.add_signal_handler(signum, self._signalled, signum)

    def _signalled(self, signum: int) -> None:
        self.signal = self.signal or signum
        self.stop_cell(stop_reason(signum))

    def on_unmount(self) -> None:
        """The handlers the process had before, back in place."""
        loop = asyncio.get_running_loop()
        for signum, handler in self._caught.items():
            loop.remove_signal_handler(signum)
            signal.signal(signum, handler)
        self._caught.clear()

    async def _exit_when_stopped(self) -> None:
        assert self.engine_worker is not None
        self.exit(await self.engine_worker.wait())

    def _summary(self) -> Summary | None:
        worker = self.engine_worker
        return None if worker is None or worker.state is not WorkerState.SUCCESS else worker.result


def _show(widget: Widget, shown: bool) -> None:
    """Show or hide, touching the widget only when that changes (each change re-lays out)."""
    if widget.display != shown:
        widget.display = shown


def _log_row(line: LogLine) -> rows.Row:
    return rows.Row(str(line.seq), (f"{line.at:8.2f}", line.kind, line.text))
