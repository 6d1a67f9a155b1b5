"""`seqplan run`: run a model headless against a plant and report what happened.

One line per meaningful event (an operation started or completed, a plan found with its
length and time, an effect failed, an error, a cancel), never one per tick; at the end a
summary. `--json` prints every event as a JSON line and the summary as the last line.
Exit codes: 0 every intention done, 1 otherwise, 2 bad input, 130 after Ctrl-C (143 after
SIGTERM, 129 after SIGHUP, 131 after SIGQUIT, 141 when standard output was closed) once the
cell has been brought to rest and the drivers told.
"""

from __future__ import annotations

import asyncio
import hashlib
import json
import os
import sqlite3
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any, TextIO

import structlog

from seqplan.adhoc import with_goal_intention
from seqplan.backends import with_guards
from seqplan.backends.sat import SatPlanner
from seqplan.backends.sat.operations import SatOperationPlanner
from seqplan.domains import format_value
from seqplan.errors import Location, ModelError, ModelErrors
from seqplan.model import Model
from seqplan.plant2d.drivers import Plant2D
from seqplan.plant2d.faults import PlantFaultScript, load_plant_faults
from seqplan.plant2d.layout import Layout, default_layout_path, load_layout
from seqplan.plant2d.recording import RECORD_EVERY, Pictures, unwritable
from seqplan.plant2d.render_image import RenderError
from seqplan.runtime import events as ev
from seqplan.runtime.clock import scaled_event_loop, virtual_event_loop
from seqplan.runtime.command_script import CommandScript, load_commands
from seqplan.runtime.discrete_plant import DiscretePlant
from seqplan.runtime.drivers import Driver
from seqplan.runtime.engine import Engine, Summary
from seqplan.runtime.event_log import EventLogger
from seqplan.runtime.faults import FaultScript, load_faults
from seqplan.runtime.journal import Journal, JournalError, JournalReader, Memory
from seqplan.tui.signals import STOP_SIGNALS, catchable, stop_reason
from seqplan.tui.watch import ModelWatcher

if TYPE_CHECKING:  # the network's libraries load only for a run that uses them
    from seqplan.runtime.network.mqtt_gateway import MqttGateway
    from seqplan.tui.network import NetworkPlan

EXIT_INTERRUPTED = 130
EXIT_OUTPUT_CLOSED = 141
"""128 + SIGPIPE, as if the pipe had ended the process; but the cell was brought to rest."""


@dataclass(frozen=True)
class RunOptions:
    intents: tuple[str, ...] = ()
    goal: str | None = None
    faults: str | None = None
    until: float | None = None
    speed: float = 1.0
    virtual: bool = False
    seed: int = 0
    log: str | None = None
    as_json: bool = False
    commands: str | None = None
    journal: str | None = None
    """The journal file; None: a new one under `.seqplan/journals/`."""
    no_journal: bool = False
    resume: str | None = None
    """A journal to go on from (and to go on writing)."""
    watch: bool = False
    """Run the model file's changes as they are saved (`tui.watch`)."""
    plant: str = "discrete"
    """`discrete` (any model, no physics), `plant2d` (the physics cell of a layout), or a
    device's address (`mqtt://HOST[:PORT]/CELL`, `mqtts://…`, `opc.tcp://…`)."""
    operators: tuple[str, ...] = ()
    """On the network: the users whose commands the engine carries out."""
    publish: str | None = None
    """A broker for the engine's state, events and commands (default: the plant's broker)."""
    bindings: str | None = None
    """OPC UA: the nodes where they differ from the convention."""
    layout: str | None = None
    """plant2d's layout file; None: the model's, `MODEL.plant2d.yaml`."""
    snapshot: str | None = None
    """plant2d: a PNG of the run's last frame."""
    record: str | None = None
    """plant2d: an animated GIF of the run."""
    record_every: int = RECORD_EVERY
    """World steps between two frames of the animation."""


@dataclass(frozen=True)
class Prepared:
    model: Model
    """Guarded, with the ad-hoc intention of `--goal`."""
    intents: list[str]
    faults: FaultScript
    commands: CommandScript
    layout: Layout | None = None
    """plant2d's layout (read against the model)."""
    plant_faults: PlantFaultScript | None = None
    network: NetworkPlan | None = None
    """Devices on the network, and the broker the engine is seen on (None: neither)."""


def prepare(model: Model, options: RunOptions) -> Prepared:
    """The guarded model to run, the intentions to start, the fault and command scripts;
    every mistake is `ModelErrors` (exit 2) before anything runs."""
    names = list(options.intents)
    if options.goal is not None:
        model, name = with_goal_intention(model, options.goal)
        names.append(name)
    known = [i.name for i in model.intentions]
    listing = (
        f"the model's intentions: {', '.join(known)}"
        if known
        else "the model has no intentions; give --goal EXPR"
    )
    unknown = [name for name in options.intents if name not in known]
    if unknown:
        raise ModelErrors(
            ModelError(
                f"unknown intention '{name}' ({listing})",
                Location("--intent", None, None, name, 1, max(1, len(name))),
            )
            for name in unknown
        )
    if not names and options.resume is None:
        names = [i.name for i in model.intentions if i.start]
    layout = plant_faults = None
    network = None
    if options.plant not in ("discrete", "plant2d") or (
        options.publish or options.bindings or options.operators
    ):
        from seqplan.tui.network import network_plan

        network = network_plan(
            model, options.plant, options.publish, options.bindings, options.operators
        )
    endpoint = None if network is None else network.plant
    if endpoint is not None:
        for flag, local in (
            ("--virtual", options.virtual),
            ("--watch", options.watch),
            ("--faults", options.faults is not None),
            ("--snapshot", options.snapshot is not None),
            ("--record", options.record is not None),
        ):
            if local:
                raise ModelErrors.single(
                    f"{flag} is for a plant in this process; with devices on the network give "
                    "faults and pictures to `seqplan serve-plant`, and run in real time",
                    Location(flag),
                )
    if options.plant == "plant2d":
        layout = load_layout(layout_path(model, options), model)
        plant_faults = (
            PlantFaultScript()
            if options.faults is None
            else load_plant_faults(options.faults, model, layout)
        )
        for flag, path in (("--snapshot", options.snapshot), ("--record", options.record)):
            problem = "" if path is None else unwritable(path)
            if problem:
                raise ModelErrors.single(problem, Location(flag))
        for flag, given in (("--watch", options.watch), ("--resume", options.resume)):
            if given:
                raise ModelErrors.single(
                    f"{flag} runs on the discrete plant only (a physics world cannot be "
                    "changed or restored while it runs)",
                    Location(flag),
                )
    else:
        for flag, given in (("--snapshot", options.snapshot), ("--record", options.record)):
            if given:
                raise ModelErrors.single(
                    f"{flag} draws the plant2d cell: it needs --plant plant2d", Location(flag)
                )
    script = (
        FaultScript()
        if options.faults is None or layout is not None
        else load_faults(options.faults, model)
    )
    commands = (
        CommandScript() if options.commands is None else load_commands(options.commands, model)
    )
    if endpoint is None and options.plant not in ("discrete", "plant2d"):
        raise ModelErrors.single(
            f"unknown plant '{options.plant}': discrete, plant2d, a broker's address "
            "mqtt://HOST[:PORT]/CELL (mqtts:// for TLS), or an OPC UA server's opc.tcp://…",
            Location("--plant", None, None, options.plant, 1, max(1, len(options.plant))),
        )
    if not names and options.resume is None and not commands.starts_intentions:
        hint = (
            f"name one with --intent NAME ({listing}), give --goal EXPR, or start one from "
            "a command script"
            if known
            else "give --goal EXPR (the model has no intentions)"
        )
        raise ModelErrors.single(
            f"nothing to run: no intention of the model has `start: true`; {hint}",
            Location(model.source or f"model {model.name}"),
        )
    return Prepared(with_guards(model), names, script, commands, layout, plant_faults, network)


def layout_path(model: Model, options: RunOptions) -> str:
    """`--layout`, or the model file's `.plant2d.yaml` beside it; bad input when neither
    is there."""
    if options.layout is not None:
        return options.layout
    if model.source is None:
        raise ModelErrors.single("--plant plant2d needs --layout FILE", Location("--layout"))
    path = default_layout_path(model.source)
    if not path.is_file():
        raise ModelErrors.single(
            f"no plant2d layout for this model: {path} does not exist; give --layout FILE "
            "(see examples/*.plant2d.yaml)",
            Location(model.source),
        )
    return str(path)


def build_plant2d_engine(
    model: Model,
    names: Sequence[str],
    layout: Layout,
    script: PlantFaultScript | None,
    *,
    seed: int,
    virtual: bool,
    journal: Journal | None = None,
) -> tuple[Engine, Plant2D]:
    """An engine on the SAT planners driving the plant2d cell of `layout` (one driver per
    resource), then the intentions `names` started."""
    plant = Plant2D(model, layout, script, seed=seed)
    engine = Engine(
        model,
        transition_planner=SatPlanner,
        operation_planner=SatOperationPlanner,
        drivers=plant.drivers,
        inline_planning=virtual,
        journal=journal,
    )
    engine.bus.listen(plant.follow(lambda: engine.runner.state))
    plant.on_crash = lambda error: engine.request_stop(f"internal error in plant2d: {error!r}")
    for name in names:
        engine.start_intention(name)
    return engine, plant


def build_engine(
    model: Model,
    names: Sequence[str],
    script: FaultScript | None,
    *,
    seed: int,
    virtual: bool,
    journal: Journal | None = None,
    memory: Memory | None = None,
) -> tuple[Engine, DiscretePlant]:
    """An engine on the SAT planners driving the discrete plant, which follows its memory;
    resumed from `memory` (the plant where the world was), then the intentions `names`
    started (attach listeners first to see them start)."""
    plant = DiscretePlant(model, script, seed=seed)
    engine = Engine(
        model,
        transition_planner=SatPlanner,
        operation_planner=SatOperationPlanner,
        drivers=[plant],
        inline_planning=virtual,
        journal=journal,
    )
    if memory is not None:
        engine.restore(memory)
        plant.restore(memory)
    engine.bus.listen(plant.follow(lambda: engine.runner.state))
    for name in names:
        engine.start_intention(name)
    return engine, plant


def run_model(model: Model, options: RunOptions, out: IO[str] | None = None) -> int:
    """Run and report; the exit code."""
    stream = out or sys.stdout
    try:
        prepared = prepare(model, options)
        log = _open_log(options.log)
        memory = None if options.resume is None else read_journal(options.resume).memory()
        journal = open_journal(model, options)
        plant: DiscretePlant | Plant2D | Driver
        if prepared.network is not None and prepared.network.plant is not None:
            from seqplan.tui.network import build_network_engine

            engine, plant = build_network_engine(
                prepared.model,
                (),
                prepared.network,
                journal=journal,
                memory=memory,
            )
        elif prepared.layout is not None:
            engine, plant = build_plant2d_engine(
                prepared.model,
                (),
                prepared.layout,
                prepared.plant_faults,
                seed=options.seed,
                virtual=options.virtual,
                journal=journal,
            )
        else:
            engine, plant = build_engine(
                prepared.model,
                (),
                prepared.faults,
                seed=options.seed,
                virtual=options.virtual,
                journal=journal,
                memory=memory,
            )
        on_broker = None
        if prepared.network is not None:
            from seqplan.tui.network import gateway

            on_broker = gateway(engine, prepared.network, options.operators)
        for name in prepared.intents:  # after the gateway: it publishes their start too
            engine.start_intention(name)
        prepared.commands.attach(engine)
        pictures = Pictures(options.snapshot, options.record, options.record_every)
        if isinstance(plant, Plant2D):
            plant.on_frame = pictures.frame
        if options.watch and isinstance(plant, DiscretePlant):
            if model.source is None:
                raise ModelErrors.single("--watch needs a model file", Location("--watch"))
            watcher = ModelWatcher(
                Path(model.source), plant, goal=options.goal, virtual=options.virtual
            )
            watcher.attach(engine)
    except KeyboardInterrupt:  # Ctrl-C before anything ran: nothing to bring to rest
        print("interrupted before the run started", file=sys.stderr)
        return EXIT_INTERRUPTED
    configure_logging(options.log, log)
    engine.bus.listen(EventLogger())
    kind = JsonPrinter if options.as_json else LinePrinter
    printer = kind(stream, lambda: engine.request_stop("the output was closed"))
    engine.bus.listen(printer)
    loop = virtual_event_loop() if options.virtual else scaled_event_loop(options.speed)
    received: list[int] = []

    def stop(signum: int) -> Callable[[], None]:
        def handler() -> None:
            received.append(signum)
            engine.request_stop(stop_reason(signum))

        return handler

    with asyncio.Runner(loop_factory=lambda: loop) as runner:
        for signum in STOP_SIGNALS:
            if catchable(signum):
                loop.add_signal_handler(signum, stop(signum))
        summary = runner.run(_run_engine(engine, on_broker, options.until))
    printer.summary(summary)
    if isinstance(plant, Plant2D):
        try:
            pictures.save(plant.world)
        except RenderError as error:
            raise ModelErrors.single(str(error), Location("--snapshot/--record")) from None
    if journal is not None and not options.as_json:
        printer.write(f"Journal: {journal.path}\n")
    if received:
        return 128 + received[0]
    if printer.closed:
        _discard(stream)
        return EXIT_OUTPUT_CLOSED
    return 0 if summary.ok else 1


async def _run_engine(engine: Engine, gateway: MqttGateway | None, until: float | None) -> Summary:
    """The run, with the engine on the broker while it lasts (its last state included)."""
    if gateway is None:
        return await engine.run(until=until)
    gateway.start()
    try:
        return await engine.run(until=until)
    finally:
        await gateway.stop()


def journals_folder() -> Path:
    """Where a run's journal goes when `--journal` does not say: `$SEQPLAN_JOURNALS`, or
    `.seqplan/journals` under the working directory."""
    return Path(os.environ.get("SEQPLAN_JOURNALS") or Path(".seqplan") / "journals")


def model_hash(model: Model) -> str:
    """The model file's content hash: a journal is resumed only with the model it ran."""
    source = model.source
    if source is None or not Path(source).is_file():
        return ""
    return hashlib.sha256(Path(source).read_bytes()).hexdigest()


def read_journal(path: str) -> JournalReader:
    try:
        return JournalReader(path)
    except JournalError as error:
        raise ModelErrors.single(str(error).split(": ", 1)[-1], Location(path)) from None


def journal_model(path: str) -> str:
    """The model file a journal was written for (`seqplan run --resume FILE` alone)."""
    recorded = read_journal(path).meta.get("model", "")
    if not recorded:
        raise ModelErrors.single("the journal does not name its model file", Location(path))
    return recorded


def open_journal(model: Model, options: RunOptions) -> Journal | None:
    """The run's journal, open for writing: a new file, or the one resumed (which must have
    been written for this very model file)."""
    if options.no_journal and options.resume is None:
        return None
    digest = model_hash(model)
    meta = {
        "model": str(Path(model.source).resolve()) if model.source else "",
        "model_name": model.name,
        "model_sha256": digest,
        "goal": options.goal or "",
        "seed": str(options.seed),
        "started": datetime.now(UTC).isoformat(timespec="seconds"),
    }
    if options.resume is not None:
        recorded = read_journal(options.resume).meta
        if recorded.get("model_sha256", "") != digest:
            raise ModelErrors.single(
                f"the journal was written for another version of the model "
                f"({recorded.get('model', '?')}); resume it with the model file it ran",
                Location(options.resume),
            )
        if recorded.get("goal", "") != (options.goal or ""):
            raise ModelErrors.single(
                f"the journal's run had --goal {recorded.get('goal')!r}; give the same --goal",
                Location(options.resume),
            )
        path = Path(options.resume)
    elif options.journal is not None:
        path = Path(options.journal)
    else:
        stamp = datetime.now(UTC).strftime("%Y%m%d-%H%M%S")
        path = journals_folder() / f"{model.name}-{stamp}-{os.getpid()}.sqlite"
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        return Journal(path, meta)
    except (OSError, JournalError, sqlite3.Error) as error:
        message = str(error).split(": ", 1)[-1] if isinstance(error, JournalError) else error
        raise ModelErrors.single(
            f"cannot write the journal: {message}", Location(str(path))
        ) from None


def _discard(stream: IO[str]) -> None:
    """What is still buffered for a closed pipe goes nowhere, so that Python's last flush at
    exit does not fail (and print an error) as well."""
    try:
        fd = stream.fileno()
    except (OSError, ValueError):
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, fd)
    os.close(devnull)


def _open_log(path: str | None) -> TextIO | None:
    """The log file, opened before anything runs: a path that cannot be written is bad
    input (exit 2), not a traceback."""
    if path is None or path == "-":
        return None
    try:
        return Path(path).open("w", encoding="utf-8")  # open as long as the run
    except OSError as error:
        raise ModelErrors.single(
            f"cannot write the log: {error.strerror or error}", Location(path)
        ) from None


def configure_logging(path: str | None, handle: TextIO | None = None) -> None:
    """JSON lines to `handle` (the file `path`; `-`: readable lines on standard error);
    otherwise only errors, on standard error."""
    import logging

    shared: list[Any] = [
        structlog.contextvars.merge_contextvars,
        structlog.processors.add_log_level,
    ]
    if path is None:
        structlog.configure(
            processors=[*shared, structlog.dev.ConsoleRenderer(colors=sys.stderr.isatty())],
            wrapper_class=structlog.make_filtering_bound_logger(logging.ERROR),
            logger_factory=structlog.PrintLoggerFactory(sys.stderr),
            cache_logger_on_first_use=False,
        )
    elif path == "-":
        structlog.configure(
            processors=[*shared, structlog.dev.ConsoleRenderer(colors=sys.stderr.isatty())],
            wrapper_class=structlog.make_filtering_bound_logger(logging.DEBUG),
            logger_factory=structlog.PrintLoggerFactory(sys.stderr),
            cache_logger_on_first_use=False,
        )
    else:
        if handle is None:
            handle = _open_log(path)
        structlog.configure(
            processors=[*shared, structlog.processors.JSONRenderer(default=str)],
            wrapper_class=structlog.make_filtering_bound_logger(logging.DEBUG),
            logger_factory=structlog.WriteLoggerFactory(handle),
            cache_logger_on_first_use=False,
        )


def _value(value: object) -> str:
    return format_value(value) if isinstance(value, bool | int | str) else str(value)


def describe(event: ev.Event) -> str | None:
    """The line an event gets in the report, or None for the events not worth one."""
    if isinstance(event, ev.IntentionChanged):
        arrow = f"{event.before} → {event.after}" if event.before else event.after
        return f"intention {event.intention}#{event.instance}: {arrow} ({event.reason})"
    if isinstance(event, ev.OperationChanged):
        return f"operation {event.operation}: {event.before} → {event.after} ({event.reason})"
    if isinstance(event, ev.OperationBlocked):
        what = f"blocked: {event.reason}" if event.reason else "no longer blocked"
        return f"operation {event.operation} {what}"
    if isinstance(event, ev.PlanFound):
        steps = ", ".join(event.steps[:6]) + (", …" if len(event.steps) > 6 else "")
        kind = event.role if event.mode in ("", event.role) else f"{event.role}, {event.mode}"
        count = f"{event.length} step{'' if event.length == 1 else 's'}"
        took = f"{event.seconds * 1000:.1f} ms"
        return f"plan ({kind}) for {event.subject}: {count} in {took}" + (
            f": {steps}" if steps else ""
        )
    if isinstance(event, ev.PlanFailed):
        answer = "no plan" if event.status == "no_plan" else "no answer in time"
        return f"{answer} ({event.role}) for {event.subject}: {event.why}"
    if isinstance(event, ev.EffectFailed):
        within = "" if event.timeout is None else f" within {event.timeout:g} s"
        return f"effect {event.effect} failed: not seen{within}"
    if isinstance(event, ev.Unexpected):
        if event.transition:
            return f"unexpected: {event.transition} happened where the plan did not expect it"
        return f"unexpected: {event.variable} {_value(event.before)} → {_value(event.after)}"
    if isinstance(event, ev.AvailabilityChanged):
        return f"resource {event.resource} {'is back' if event.available else 'is unavailable'}"
    if isinstance(event, ev.CommandAnswered):
        who = f" by {event.by}" + (f" ({event.why})" if event.why else "")
        answer = "; ".join(event.changed) if event.accepted else f"refused: {event.refusal}"
        return f"command {event.command} {event.target}{who}: {answer}"
    if isinstance(event, ev.ModelChanged):
        if not event.accepted:
            return f"model change refused: {event.refusal}"
        parts = [f"added {', '.join(event.added)}"] if event.added else []
        parts += [f"removed {', '.join(event.removed)}"] if event.removed else []
        return f"model changed by {event.by}: " + ("; ".join(parts) or "nothing added or removed")
    if isinstance(event, ev.WorkInstruction):
        then = "; ".join(
            f"{name} ({text})" if text else name
            for name, text in zip(event.expected, event.texts, strict=False)
        )
        where = ", ".join(f"{n} = {_value(v)}" for n, v in event.where.items())
        return (
            f"instruction for {event.resource}: {event.instruction}"
            + (f" (expected: {then})" if then else "")
            + (f" (after it: {where})" if where else "")
        )
    if isinstance(event, ev.Suggested):
        steps = "; then ".join(
            f"{name} ({text})" + (f", unblocking {', '.join(unblocked)}" if unblocked else "")
            for name, text, unblocked in zip(event.steps, event.texts, event.unblocks, strict=False)
        )
        if event.violated:
            return f"suggestion to satisfy {', '.join(event.violated)} again: {steps}"
        return f"suggestion for {event.operation}: {steps}"
    if isinstance(event, ev.MaintenanceDone):
        return f"maintenance {event.transition} done"
    if isinstance(event, ev.Explained):
        reasons = "; ".join(str(r.get("text", "")) for r in event.answer.get("reasons", []))
        inner = "; ".join(
            f"{p.get('subject')}: {p.get('status')}" for p in event.answer.get("parts", [])
        )
        return (
            f"why not {event.subject}: {event.status}"
            + (f": {reasons}" if reasons else "")
            + (f" [{inner}]" if inner else "")
        )
    if isinstance(event, ev.EngineError):
        return f"error: {event.message}"
    if isinstance(event, ev.EngineStopped):
        return f"stopped: {event.reason}"
    return None


class _Printer:
    """Writes lines as they happen. A listener on the engine's bus must not raise, so when
    the output goes away (`seqplan run ... | head`) it stops writing, sets `closed` and
    calls `on_closed` (the run stops cleanly)."""

    def __init__(self, out: IO[str], on_closed: Callable[[], None] | None = None) -> None:
        self.out = out
        self.closed = False
        self._on_closed = on_closed

    def write(self, text: str) -> None:
        if self.closed:
            return
        try:
            self.out.write(text)
            self.out.flush()
        except (OSError, ValueError):  # a closed pipe, or a closed file
            self.closed = True
            if self._on_closed is not None:
                self._on_closed()


class LinePrinter(_Printer):
    def __call__(self, event: ev.Event) -> None:
        line = describe(event)
        if line is not None:
            self.write(f"{event.at:9.2f} s  {line}\n")

    def summary(self, summary: Summary) -> None:
        self.write("".join(line + "\n" for line in summary_lines(summary)))


class JsonPrinter(_Printer):
    def __call__(self, event: ev.Event) -> None:
        self.write(json.dumps(event.data(), default=str) + "\n")

    def summary(self, summary: Summary) -> None:
        self.write(json.dumps({"summary": summary_data(summary)}, default=str) + "\n")


def summary_data(summary: Summary) -> dict[str, Any]:
    return {
        "ok": summary.ok,
        "ended_at": summary.ended_at,
        "end_reason": summary.end_reason,
        "start_up_seconds": summary.start_up_seconds,
        "intentions": [
            {"name": i.name, "instance": i.number, "state": i.state, "reason": i.reason}
            for i in summary.intentions
        ],
        "completed_operations": dict(summary.completed_operations),
        "plans": [
            {
                "number": p.number,
                "role": p.role,
                "subject": p.subject,
                "reason": p.reason,
                "status": p.status,
                "length": p.length,
                "seconds": p.seconds,
                "at": p.at,
            }
            for p in summary.plans
        ],
        "errors": list(summary.errors),
    }


def summary_lines(summary: Summary) -> list[str]:
    lines = ["", f"Run ended after {summary.ended_at:.2f} s: {summary.end_reason}"]
    lines.append("Intentions:")
    for i in summary.intentions:
        lines.append(f"  {i.name}#{i.number}  {i.state}" + (f" ({i.reason})" if i.reason else ""))
    ops = ", ".join(f"{k} ×{v}" for k, v in summary.completed_operations.items()) or "none"
    lines.append(f"Operations completed: {ops}")
    if summary.plans:
        seconds = sorted(p.seconds for p in summary.plans)
        found = sum(1 for p in summary.plans if p.status == "found")
        median = seconds[len(seconds) // 2] * 1000
        lines.append(
            f"Plans: {len(summary.plans)} ({found} found), median {median:.1f} ms,"
            f" slowest {seconds[-1] * 1000:.1f} ms; start-up {summary.start_up_seconds:.2f} s"
        )
    lines.append("Errors: " + ("; ".join(summary.errors) if summary.errors else "none"))
    return lines


def journal_report(
    path: str, kinds: tuple[str, ...], since: float | None, as_json: bool, out: IO[str]
) -> None:
    """`seqplan journal`: the journal's events, one line each as `seqplan run` prints them
    (JSON lines with `--json`), each run of the file under a heading of its own."""
    reader = read_journal(path)
    run = 0
    for record in reader.events(kinds, since):
        if as_json:
            out.write(json.dumps({"seq": record.seq, "run": record.run, **record.data}) + "\n")
            continue
        if record.run != run:
            run = record.run
            out.write(f"run {run}" + (" (resumed)" if run > 1 else "") + "\n")
        event = ev.from_data(record.data)
        line = None if event is None else describe(event)
        if line is None:
            shown = {k: v for k, v in record.data.items() if k not in ("event", "at")}
            line = f"{record.kind} {json.dumps(shown, default=str)}"
        out.write(f"  {record.at:9.2f} s  {line}\n")
    reader.close()
