"""The `seqplan` command line: one click group, one subcommand per job.

Exit codes are the same for every subcommand: 0 ok (a plan found, a property holds), 1 a
negative answer (no plan, a property violated), 2 bad input, 128 + the signal's number when
a signal ended it (130 Ctrl-C, 143 SIGTERM, 129 SIGHUP). Mistakes in a model are printed as
located messages on standard error, never as a traceback.

One exit path: a signal seqplan catches becomes an exception where the program was, so every
`finally` (a planner's `close`, a temporary folder) runs and `seqplan.scratch` kills what is
left at exit; a closed standard output ends the command quietly with the code of the work
done (`seqplan show ... | head -1` exits 0), as git and ripgrep do.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import signal
import sys
from collections.abc import Callable
from functools import wraps
from pathlib import Path
from typing import Any, TypeVar

import click

from seqplan import __name__ as _package
from seqplan import scratch
from seqplan.describe import describe_model
from seqplan.domains import Value
from seqplan.durations import LONGEST, DurationError, parse_duration
from seqplan.errors import Location, ModelError, ModelErrors
from seqplan.model import MAX_STEPS, Model
from seqplan.planning import Mode, PlanningProblem, PlanStatus
from seqplan.plant2d.recording import RECORD_EVERY
from seqplan.protocols import BackendError, Planner
from seqplan.python_models import load_any_model as load_model
from seqplan.query import parse_assignment, resolve_predicate
from seqplan.tui.plans import render_plan
from seqplan.tui.show import render_model
from seqplan.tui.tables import result_json

# Each command imports what only it needs where it runs (the engine, NuSMV, Jinja2, the
# BDDs, the physics): a `seqplan plan` does not pay for loading `seqplan run`.

PLANNERS = ("sat", "nusmv", "nuxmv")
CHECK_BACKENDS = ("auto", "sat", "nusmv", "nuxmv")

EXIT_OK = 0
EXIT_NEGATIVE = 1
EXIT_BAD_INPUT = 2
EXIT_SIGNAL = 128
"""Plus the signal's number: 130 after Ctrl-C, as a shell reports a process a signal ended."""

CAUGHT_SIGNALS = (signal.SIGTERM, signal.SIGHUP, signal.SIGQUIT)
"""Besides SIGINT (Python's KeyboardInterrupt): the signals that end a process by default and
that a careful tool cleans up after (git catches the same)."""

F = TypeVar("F", bound=Callable[..., Any])


class Stopped(BaseException):
    """A signal ended the command. Not an `Exception`, so no `except Exception` swallows it;
    raised where the program was, so every `finally` on the way out runs."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


class OutputClosed(BaseException):
    """Standard output was closed (`| head`): past click, which would exit with 1."""


class _Cli(click.Group):
    """The command group, turning a closed standard output anywhere (a command's result, a
    `--help`) into `OutputClosed` for `main`."""

    def make_context(self, *args: Any, **kwargs: Any) -> click.Context:
        try:
            return super().make_context(*args, **kwargs)
        except BrokenPipeError:
            raise OutputClosed from None

    def invoke(self, ctx: click.Context) -> Any:
        try:
            return super().invoke(ctx)
        except BrokenPipeError:
            raise OutputClosed from None


class _Outcome:
    code = EXIT_OK
    """The exit code of the work done, declared before its result is printed: a closed
    standard output then ends the command with it."""


def outcome(code: int) -> int:
    """Declare the command's exit code before printing its result; returns it."""
    _Outcome.code = code
    return code


def reports_bad_input(command: F) -> F:
    """Turn the errors a user can cause into messages and exit code 2, and Ctrl-C into
    `Stopped` (click would print "Aborted!" and exit with 1)."""

    @wraps(command)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        outcome(EXIT_OK)
        try:
            try:
                return command(*args, **kwargs)
            finally:
                _flush()  # a closed pipe shows here, not in Python's last flush at exit
        except ModelErrors as errors:
            outcome(EXIT_BAD_INPUT)
            _report(errors.render())
            count = len(errors)
            _report(f"{count} error{'s' if count != 1 else ''}")
        except BackendError as error:
            outcome(EXIT_BAD_INPUT)
            from seqplan.backends.nusmv.process import NusmvUserError  # loaded if raised

            if isinstance(error, NusmvUserError):
                _report(f"NuSMV rejected the model seqplan generated: {error.message}")
                _report("This is a bug in seqplan's SMV generation; please report it.")
            else:
                _report(f"error: {error}")
        except KeyboardInterrupt:  # click would turn it into "Aborted!" and exit code 1
            raise Stopped(signal.SIGINT) from None
        sys.exit(_Outcome.code)

    return wrapper  # type: ignore[return-value]


def _flush() -> None:
    if sys.stdout is not None:
        sys.stdout.flush()


def _report(text: str) -> None:
    """A message on standard error; one that cannot be written is dropped (stderr closed)."""
    try:
        click.echo(text, err=True)
    except BrokenPipeError:
        _discard(sys.stderr)


def _discard(stream: Any) -> None:
    """Send a closed stream to /dev/null, so that what is still buffered for it goes nowhere
    and Python's last flush at exit does not fail (and print an error) as well."""
    try:
        fd = stream.fileno()
    except (AttributeError, OSError, ValueError):
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, fd)
    finally:
        os.close(devnull)


def _load(path: str, *, guards: bool = True) -> Model:
    """The model, with its extracted guards unless `guards` is off (SEMANTICS §6); guard
    extraction's diagnostics (a forbidden initial state, ...) are bad input too."""
    model = load_model(Path(path))
    if not guards:
        return model
    from seqplan.backends import with_guards

    return with_guards(model)


class _Value(click.Option):
    """An option that takes a value, and takes none of the command's option names for it:
    `--goal --optimal` is a forgotten goal, not the goal "--optimal"."""

    def process_value(self, ctx: click.Context, value: Any) -> Any:
        names = {n for p in ctx.command.params for n in (*p.opts, *p.secondary_opts)}
        given = value if isinstance(value, (list, tuple)) else (value,)
        for text in given:
            if isinstance(text, str) and text in names:
                raise click.BadParameter(
                    f"it needs a value, and {text} is an option (give the value right after"
                    f" {self.opts[-1]})",
                    ctx=ctx,
                    param=self,
                )
        return super().process_value(ctx, value)


class _Once(_Value):
    """A one-value option given twice is an error, not the last one silently winning: a
    repeated `--goal` or `--max-steps` in a long command line is a mistake to point out."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self.single_default = kwargs.pop("default", None)
        kwargs["multiple"] = True
        super().__init__(*args, **kwargs)

    def get_help_extra(self, ctx: click.Context) -> Any:
        extra = super().get_help_extra(ctx)
        if self.show_default and self.single_default is not None:
            extra["default"] = str(self.single_default)
        return extra

    def process_value(self, ctx: click.Context, value: Any) -> Any:
        values = super().process_value(ctx, value)
        if len(values) > 1:
            shown = ", ".join(str(v) for v in values)
            raise click.BadParameter(
                f"given {len(values)} times ({shown}): give it once", ctx=ctx, param=self
            )
        return values[0] if values else self.single_default


def once(*names: str, **options: Any) -> Callable[[F], F]:
    """`click.option` for an option that takes one value, once."""
    return click.option(*names, cls=_Once, **options)


class _Finite(click.FloatRange):
    """`FloatRange` that also refuses `nan` (which every comparison lets through)."""

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        number = super().convert(value, param, ctx)
        if math.isnan(number):
            self.fail(f"{value} is not a number", param, ctx)
        return number


SECONDS = _Finite(min=0, max=LONGEST, min_open=True)
"""Every time budget on the command line: more than 0, at most a week (no `inf`, no `nan`),
as a model's durations."""
SPEED = _Finite(min=0.001, max=1000.0)
"""`run --speed`: from a thousand times slower to a thousand times faster than real time
(no `inf`, no `nan`, no 0). Beyond that the run's timers outpace the planning and the plant's
reports; `--virtual` is the way to run as fast as the computer allows."""
STEPS = click.IntRange(min=0, max=MAX_STEPS)
"""Every search bound on the command line, as a model's `defaults: max_steps`."""


UNGUARDED = click.option(
    "--unguarded",
    is_flag=True,
    help="Use the model as written, without the guards extracted from its specifications.",
)


START_VALUES = click.option(
    "--from",
    "assignments",
    cls=_Value,
    multiple=True,
    metavar="NAME=VALUE",
    help="Start value (repeatable).",
)
MAX_STEPS_OPTION = once("--max-steps", type=STEPS, help="Bound (default: the model's).")


@click.group(cls=_Cli, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name=_package, prog_name="seqplan")
def cli() -> None:
    """seqplan: model an automation cell, then plan, check and run it."""


@cli.command()
@click.argument("model", type=click.Path(dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="Print the model as JSON.")
@reports_bad_input
def show(model: str, as_json: bool) -> None:
    """Show a model: resources, variables, transitions, specifications, operations."""
    from seqplan.backends.diagnostics import model_warnings
    from seqplan.backends.guards import extract_guards

    loaded = load_model(Path(model))
    # its diagnostics: a model that cannot be controlled is bad input
    supervisor = extract_guards(loaded)
    found = model_warnings(loaded, supervisor.guarded())
    if as_json:
        described = describe_model(loaded)
        described["warnings"] = [_warning_data(w) for w in found]
        click.echo(json.dumps(described, indent=2))
    else:
        render_model(loaded)
    _flush()  # the model first, then what is wrong with it
    for warning in found:
        _report(warning.render())


def _warning_data(warning: ModelError) -> dict[str, object]:
    loc = warning.location
    return {
        "message": warning.message.removeprefix("warning: "),
        "file": None if loc is None else loc.file,
        "line": None if loc is None else loc.line,
        "column": None if loc is None else loc.column,
    }


def _start_state(model: Model, assignments: tuple[str, ...]) -> dict[str, Value]:
    state = model.initial_state()
    errors = []
    given: dict[str, str] = {}
    for text in assignments:
        try:
            name, value = parse_assignment(model, text)
        except ModelErrors as error:
            errors.extend(error.errors)
            continue
        if name in given:  # not the last one silently winning
            where = Location("--from", None, None, text, 1, max(1, len(text)))
            errors.append(ModelError(f"{name} is given twice (first as {given[name]!r})", where))
            continue
        given[name] = text
        state[name] = value
    if errors:
        raise ModelErrors(errors)
    return state


@cli.command()
@click.argument("model", type=click.Path(dir_okay=False))
@once("--goal", "goal_text", required=True, help="The goal, a predicate in full names.")
@START_VALUES
@MAX_STEPS_OPTION
@click.option("--optimal", is_flag=True, help="The fewest transitions, proven.")
@once("--budget", type=SECONDS, help="Seconds to search.")
@once(
    "--backend",
    type=click.Choice(PLANNERS),
    default="sat",
    show_default=True,
    help="sat: python-sat; nusmv: NuSMV's BMC via pynusmv; nuxmv: a nuXmv/NuSMV executable.",
)
@click.option("--json", "as_json", is_flag=True, help="Print the result as JSON.")
@UNGUARDED
@reports_bad_input
def plan(
    model: str,
    goal_text: str,
    assignments: tuple[str, ...],
    max_steps: int | None,
    optimal: bool,
    budget: float | None,
    backend: str,
    as_json: bool,
    unguarded: bool,
) -> None:
    """Plan from the initial state (or --from values) to a stable --goal.

    The NuSMV backends always find a shortest plan (BMC, one transition per step)."""
    loaded = _load(model, guards=not unguarded)
    proving = optimal or backend in ("nusmv", "nuxmv")  # BMC: always the shortest plan
    if proving and budget is None:
        budget = max(OPTIMAL_BUDGET, loaded.defaults.plan_budget)
    problem = _problem(loaded, goal_text, assignments, max_steps, budget, optimal)
    if proving:
        click.echo(
            f"Proving the shortest plan: up to {problem.budget:g} s"
            " (--budget S to change, Ctrl-C to stop)",
            err=True,
        )
    planner = _planner(loaded, backend)
    try:
        result = planner.plan(problem)
    finally:
        planner.close()
    code = outcome(EXIT_OK if result.status is PlanStatus.FOUND else EXIT_NEGATIVE)
    if as_json:
        click.echo(json.dumps(result_json(result), indent=2))
    else:
        render_plan(result, goal_text)
    sys.exit(code)


OPTIMAL_BUDGET = 60.0
"""Seconds `plan --optimal` (and `plan` on a NuSMV backend, which always proves the shortest
plan) searches unless told: a proof asked for by hand deserves more than the runtime's
`plan_budget` (2 s unless the model sets it), which the fast mode is for."""


def _planner(model: Model, backend: str) -> Planner:
    if backend == "nusmv":
        from seqplan.backends.nusmv.planner import NusmvPlanner

        return NusmvPlanner(model)
    if backend == "nuxmv":
        from seqplan.backends.nusmv.executable import ExecutablePlanner

        return ExecutablePlanner(model)
    from seqplan.backends.sat import SatPlanner

    return SatPlanner(model, explain=True)


def _problem(
    loaded: Model,
    goal_text: str,
    assignments: tuple[str, ...],
    max_steps: int | None,
    budget: float | None,
    optimal: bool,
) -> PlanningProblem:
    errors: list[ModelError] = []
    try:
        goal = resolve_predicate(loaded, goal_text, "--goal")
    except ModelErrors as error:
        errors += error.errors
    try:
        start = _start_state(loaded, assignments)
    except ModelErrors as error:
        errors += error.errors
    if errors:
        raise ModelErrors(errors)
    return PlanningProblem(
        initial=start,
        goal=goal,
        max_steps=max_steps if max_steps is not None else loaded.defaults.max_steps,
        budget=budget if budget is not None else loaded.defaults.plan_budget,
        mode=Mode.OPTIMAL if optimal else Mode.FAST,
    )


@cli.command()
@click.argument("model", type=click.Path(dir_okay=False))
@click.option(
    "--property", "names", cls=_Value, multiple=True, help="Check only this property (repeatable)."
)
@once(
    "--backend",
    type=click.Choice(CHECK_BACKENDS),
    default="auto",
    show_default=True,
    help="auto: SAT for invariants, NuSMV for CTL and LTL; sat: invariants only;"
    " nusmv: pynusmv; nuxmv: a nuXmv or NuSMV executable on PATH.",
)
@once(
    "--engine",
    type=click.Choice(("bdd", "bmc")),
    default="bdd",
    show_default=True,
    help="For LTL with NuSMV: BDDs (proofs), or BMC (counterexamples up to --depth).",
)
@click.option("--operations", is_flag=True, help="Check that every operation can be completed.")
@click.option("--deadlock", is_flag=True, help="Look for reachable states where nothing happens.")
@once("--depth", type=STEPS, help="Deepest path to search (default: max_steps).")
@once(
    "--budget",
    type=SECONDS,
    default=10.0,
    show_default=True,
    help="Seconds per property.",
)
@click.option("--json", "as_json", is_flag=True, help="Print the results as JSON.")
@UNGUARDED
@reports_bad_input
def check(
    model: str,
    names: tuple[str, ...],
    backend: str,
    engine: str,
    operations: bool,
    deadlock: bool,
    depth: int | None,
    budget: float,
    as_json: bool,
    unguarded: bool,
) -> None:
    """Prove or refute the model's `verify` properties (CTL, LTL, invariants).

    Checks are open-loop: every transition may happen in any order. With --operations or
    --deadlock, only those checks run, and the properties named with --property."""
    from seqplan.tui.checks import Checks, render_checks, select_properties

    loaded = _load(model, guards=not unguarded)
    chosen = select_properties(loaded, names, operations=operations, deadlock=deadlock)
    checks = Checks(
        loaded,
        backend=backend,
        engine=engine,
        depth=depth if depth is not None else loaded.defaults.max_steps,
        budget=budget,
        named=frozenset(names) | {p.name for p in chosen if p not in loaded.properties},
    )
    try:
        outcomes = checks.run(chosen)
    finally:
        checks.close()
    negative = any(o.verdict in ("violated", "unknown") for o in outcomes)
    code = outcome(EXIT_NEGATIVE if negative else EXIT_OK)
    if as_json:
        click.echo(json.dumps([o.as_json() for o in outcomes], indent=2))
    else:
        render_checks(outcomes)
    sys.exit(code)


@cli.command()
@click.argument("model", type=click.Path(dir_okay=False))
@once("--goal", "goal_text", help="Write the planning problem for this goal.")
@START_VALUES
@MAX_STEPS_OPTION
@click.option("--from-any", is_flag=True, help="Checking model: start from any state.")
@once("-o", "--output", type=click.Path(dir_okay=False), help="Write to this file.")
@UNGUARDED
@reports_bad_input
def smv(
    model: str,
    goal_text: str | None,
    assignments: tuple[str, ...],
    max_steps: int | None,
    from_any: bool,
    output: str | None,
    unguarded: bool,
) -> None:
    """Write the model as SMV for NuSMV or nuXmv: with its `verify` properties, or with
    --goal the planning problem (a counterexample to `plan` is a plan)."""
    loaded = _load(model, guards=not unguarded)
    if goal_text is None:
        if assignments:
            raise ModelErrors(
                [
                    ModelError(
                        "only with --goal: it sets the planning problem's start state",
                        None,
                        "--from",
                    )
                ]
            )
        from seqplan.backends.smv.generate import check_model

        props = [p for p in loaded.properties if p.from_any == from_any]
        text = check_model(loaded, props, from_any=from_any).text
    else:
        from seqplan.backends.smv.generate import plan_model

        text = plan_model(
            loaded, _problem(loaded, goal_text, assignments, max_steps, None, True)
        ).text
    if output is None:
        click.echo(text, nl=False)
        return
    try:
        Path(output).write_text(text)
    except OSError as error:  # a missing folder, no permission, a full disk
        raise ModelErrors.single(
            f"cannot write the SMV text: {error.strerror or error}", Location(output)
        ) from None


@cli.command()
@click.argument("model", type=click.Path(dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="Print the guards as JSON.")
@reports_bad_input
def guards(model: str, as_json: bool) -> None:
    """The guards extracted from the resource specifications, per controlled transition."""
    from seqplan.backends.guards import extract_guards
    from seqplan.tui.guard_tables import render_guards, supervisor_json

    supervisor = extract_guards(load_model(Path(model)))
    if as_json:
        click.echo(json.dumps(supervisor_json(supervisor), indent=2))
    else:
        render_guards(supervisor)


# options `run`, `dashboard` and `serve-plant` share ---------------------------------------


def simulated_plant_option(what: str) -> Callable[[F], F]:
    """`--plant discrete|plant2d`, introduced by `what` (the dashboard's engine drives it,
    serve-plant serves it)."""
    return click.option(
        "--plant",
        type=click.Choice(["discrete", "plant2d"]),
        default="discrete",
        show_default=True,
        help=f"{what}: the discrete plant runs any model without physics; plant2d is the 2D "
        "physics cell of the model's layout.",
    )


PLANT_OPTION = simulated_plant_option("What the engine drives")
RUN_PLANT_OPTION = click.option(
    "--plant",
    default="discrete",
    show_default=True,
    metavar="discrete|plant2d|mqtt://HOST[:PORT]/CELL|opc.tcp://HOST:PORT",
    help="What the engine drives: the discrete plant runs any model without physics; "
    "plant2d is the 2D physics cell of the model's layout; an MQTT address (mqtts:// for "
    "TLS, ?ca=FILE&cert=FILE&key=FILE) drives devices on that broker, an OPC UA address "
    "(?cert=FILE&key=FILE for Basic256Sha256, or ?security=none) the nodes of that server, "
    "such as `seqplan serve-plant`'s. Passwords may come from $SEQPLAN_MQTT_PASSWORD and "
    "$SEQPLAN_OPCUA_PASSWORD.",
)
BINDINGS_OPTION = click.option(
    "--bindings",
    type=click.Path(dir_okay=False),
    help="OPC UA: a YAML file of the nodes that differ from ns=2;s=RESOURCE.VARIABLE.",
)
LAYOUT_OPTION = click.option(
    "--layout",
    type=click.Path(dir_okay=False),
    help="plant2d's layout (YAML). Default: MODEL's .yaml replaced by .plant2d.yaml.",
)
FAULTS_OPTION = click.option(
    "--faults",
    type=click.Path(dir_okay=False),
    help="A fault script (YAML): the discrete plant's, or plant2d's with --plant plant2d.",
)
SEED_OPTION = click.option(
    "--seed",
    type=int,
    default=0,
    show_default=True,
    help="Seed of the plant's randomness (its delays; plant2d's colours, the operator's pace).",
)
JOURNAL_OPTION = click.option(
    "--journal",
    type=click.Path(dir_okay=False),
    help="Journal the run into FILE (SQLite). Default: a new file in .seqplan/journals/.",
)
NO_JOURNAL_OPTION = click.option("--no-journal", is_flag=True, help="Do not journal the run.")


@cli.command()
@click.argument("model", type=click.Path(dir_okay=False), required=False)
@RUN_PLANT_OPTION
@click.option(
    "--operators",
    metavar="USER,…",
    default="",
    help="On the network: the users whose commands (on commands/USER) the engine carries out.",
)
@click.option(
    "--publish",
    metavar="mqtt://HOST[:PORT]/CELL",
    help="Publish the engine's state and events on this broker and take operators' commands "
    "there (default: the plant's broker, with an MQTT plant).",
)
@BINDINGS_OPTION
@LAYOUT_OPTION
@click.option(
    "--snapshot",
    type=click.Path(dir_okay=False),
    help="plant2d: write the run's last frame as a PNG picture.",
)
@click.option(
    "--record",
    type=click.Path(dir_okay=False),
    help="plant2d: write the run as an animated GIF.",
)
@click.option(
    "--record-every",
    type=click.IntRange(1, 100_000),
    default=RECORD_EVERY,
    show_default=True,
    help="World steps (1/120 s each) between two frames of --record.",
)
@click.option(
    "--intent",
    "intents",
    multiple=True,
    metavar="NAME",
    help="Start this intention (repeatable; default: the model's start: true ones).",
)
@click.option("--goal", metavar="EXPR", help="Run one ad-hoc intention for this goal.")
@FAULTS_OPTION
@click.option(
    "--commands",
    type=click.Path(dir_okay=False),
    help="A script of operator commands (YAML): hold, release, pause, correct, clear, ...",
)
@click.option(
    "--until",
    "until",
    default="done",
    show_default=True,
    metavar="done|DURATION",
    help="End when every intention is finished, or at this time (like 30s).",
)
@click.option(
    "--speed",
    type=SPEED,
    default=None,
    help="Run the clock this many times faster than real time.",
)
@click.option(
    "--virtual",
    is_flag=True,
    help="Virtual time: as fast as the computer allows, plans computed inline.",
)
@SEED_OPTION
@click.option(
    "--log",
    type=click.Path(dir_okay=False, allow_dash=True),
    help="Write every event as a JSON line to FILE (`-`: readable, on stderr).",
)
@click.option("--json", "as_json", is_flag=True, help="Events as JSON lines, summary last.")
@JOURNAL_OPTION
@NO_JOURNAL_OPTION
@click.option(
    "--watch",
    is_flag=True,
    help="Run the model file's changes as they are saved (refused ones are reported).",
)
@click.option(
    "--resume",
    type=click.Path(dir_okay=False),
    metavar="FILE",
    help="Go on from a journal (after a crash) and go on writing it; MODEL may be left out.",
)
@reports_bad_input
def run(
    model: str | None,
    plant: str,
    operators: str,
    publish: str | None,
    bindings: str | None,
    layout: str | None,
    snapshot: str | None,
    record: str | None,
    record_every: int,
    intents: tuple[str, ...],
    goal: str | None,
    faults: str | None,
    commands: str | None,
    until: str,
    speed: float | None,
    virtual: bool,
    seed: int,
    log: str | None,
    as_json: bool,
    journal: str | None,
    no_journal: bool,
    watch: bool,
    resume: str | None,
) -> None:
    """Run the cell headless: plan, act, watch, replan, until the intentions are done."""
    from seqplan.tui.run import RunOptions, journal_model, run_model

    if resume is not None and (journal is not None or no_journal):
        raise click.UsageError("--resume goes on writing its journal: not with --journal")
    _refuse_clashes(plant, layout, journal, no_journal)
    if model is None and resume is None:
        raise click.UsageError("Missing argument 'MODEL' (or --resume FILE)")
    if model is None:
        assert resume is not None
        model = journal_model(resume)
    if virtual and speed is not None:
        raise click.UsageError("--speed and --virtual exclude each other")
    if intents and goal is not None:
        raise click.UsageError("give --intent or --goal, not both")
    limit = None if until == "done" else _duration(until, longest=LONGEST)
    rate = 1.0 if speed is None else speed
    options = RunOptions(
        intents,
        goal,
        faults,
        limit,
        rate,
        virtual,
        seed,
        log,
        as_json,
        commands=commands,
        journal=journal,
        no_journal=no_journal,
        resume=resume,
        watch=watch,
        plant=plant,
        operators=tuple(u for u in (x.strip() for x in operators.split(",")) if u),
        publish=publish,
        bindings=bindings,
        layout=layout,
        snapshot=snapshot,
        record=record,
        record_every=record_every,
    )
    sys.exit(run_model(load_model(Path(model)), options))


@cli.command()
@click.argument("file", type=click.Path(dir_okay=False))
@click.option(
    "--kind",
    "kinds",
    multiple=True,
    metavar="K",
    help="Only events of this kind (repeatable): command, intention_changed, plan_found, ...",
)
@click.option("--since", metavar="DURATION", help="Only events at this run time or later.")
@click.option("--json", "as_json", is_flag=True, help="The events as JSON lines.")
@reports_bad_input
def journal(file: str, kinds: tuple[str, ...], since: str | None, as_json: bool) -> None:
    """Print a run's journal: its events, the operators' commands among them."""
    from seqplan.tui.run import journal_report

    start = None if since is None else _duration(since, "--since")
    journal_report(file, kinds, start, as_json, sys.stdout)


@cli.command("serve-plant")
@click.argument("model", type=click.Path(dir_okay=False))
@click.option(
    "--mqtt",
    metavar="mqtt://HOST[:PORT]/CELL",
    help="The broker to serve the devices on (mqtts:// for TLS, ?ca=FILE&cert=FILE&key=FILE; "
    "the password may come from $SEQPLAN_MQTT_PASSWORD).",
)
@click.option(
    "--opcua",
    metavar="opc.tcp://[USER@]HOST:PORT",
    help="Serve the devices as an OPC UA server at this address (?cert=FILE&key=FILE for "
    "Basic256Sha256 with sign-and-encrypt, &trust=FOLDER for the client certificates it "
    "accepts; ?security=none for a plain endpoint). With USER, only that user logs in, "
    "with the password from the address or $SEQPLAN_OPCUA_PASSWORD.",
)
@BINDINGS_OPTION
@simulated_plant_option("The simulated cell")
@LAYOUT_OPTION
@FAULTS_OPTION
@SEED_OPTION
@click.option("--speed", type=SPEED, default=None, help="Run the plant's clock this much faster.")
@click.option("--until", "until", metavar="DURATION", help="Stop after this long (like 10m).")
@reports_bad_input
def serve_plant(
    model: str,
    mqtt: str | None,
    opcua: str | None,
    bindings: str | None,
    plant: str,
    layout: str | None,
    faults: str | None,
    seed: int,
    speed: float | None,
    until: str | None,
) -> None:
    """Serve a simulated cell's devices on a broker or as an OPC UA server, for
    `seqplan run --plant mqtt://…` or `--plant opc.tcp://…`."""
    from seqplan.tui.serve import ServeOptions, serve_endpoint, serve_plant

    _refuse_clashes(plant, layout, None, False)
    if (mqtt is None) == (opcua is None):
        raise click.UsageError("give --mqtt URL or --opcua URL (one of them)")
    if bindings is not None and opcua is None:
        raise click.UsageError("--bindings goes with --opcua")
    options = ServeOptions(
        endpoint=serve_endpoint(mqtt, opcua),
        bindings=bindings,
        plant=plant,
        layout=layout,
        faults=faults,
        seed=seed,
        speed=1.0 if speed is None else speed,
        until=None if until is None else _duration(until, "--until", longest=LONGEST),
    )
    sys.exit(serve_plant(load_model(Path(model)), options))


# `seqplan dashboard` ----------------------------------------------------------------------


@cli.command()
@click.argument("model", type=click.Path(dir_okay=False), required=False)
@click.option(
    "--connect",
    metavar="mqtt://USER@HOST[:PORT]/CELL",
    help="Watch (and, with command rights, command) an engine that runs elsewhere, from what "
    "it publishes on this broker; no MODEL then. The password may come from "
    "$SEQPLAN_MQTT_PASSWORD.",
)
@PLANT_OPTION
@LAYOUT_OPTION
@FAULTS_OPTION
@click.option(
    "--commissioning",
    is_flag=True,
    help="Commissioning mode: the fault menu (f) injects the plant's faults on demand.",
)
@SEED_OPTION
@JOURNAL_OPTION
@NO_JOURNAL_OPTION
@reports_bad_input
def dashboard(
    model: str | None,
    connect: str | None,
    plant: str,
    layout: str | None,
    faults: str | None,
    commissioning: bool,
    seed: int,
    journal: str | None,
    no_journal: bool,
) -> None:
    """Run the cell under the operator dashboard: watch, start, cancel, hold, ask why not."""
    if connect is not None:
        from seqplan.runtime.network.mqtt_session import parse_endpoint
        from seqplan.tui.dashboard.remote import run_remote_dashboard

        if model is not None:
            raise click.UsageError("--connect watches an engine elsewhere: give no MODEL")
        sys.exit(run_remote_dashboard(parse_endpoint(connect, "--connect")))
    if model is None:
        raise click.UsageError("Missing argument 'MODEL' (or --connect mqtt://USER@HOST/CELL)")
    from seqplan.tui.dashboard.launch import DashboardOptions, run_dashboard

    _refuse_clashes(plant, layout, journal, no_journal)
    options = DashboardOptions(
        plant=plant,
        faults=faults,
        layout=layout,
        commissioning=commissioning,
        seed=seed,
        journal=journal,
        no_journal=no_journal,
    )
    sys.exit(run_dashboard(load_model(Path(model)), options))


def _duration(text: str, option: str = "--until", longest: float | None = None) -> float:
    try:
        seconds = parse_duration(text, longest=longest)
    except DurationError as error:
        hint = " (or done)" if option == "--until" else ""
        raise click.BadParameter(f"{error}{hint}", param_hint=option) from None
    assert seconds is not None
    return seconds


def _refuse_clashes(plant: str, layout: str | None, journal: str | None, no_journal: bool) -> None:
    """The shared options of `run` and `dashboard` that exclude each other."""
    if journal is not None and no_journal:
        raise click.UsageError("--journal and --no-journal exclude each other")
    if layout is not None and plant != "plant2d":
        raise click.UsageError("--layout goes with --plant plant2d")


def _raise_stopped(signum: int, _frame: object) -> None:
    raise Stopped(signum)


def main() -> None:
    """The console script: every way out of a command ends here, with one exit code."""
    for signum in CAUGHT_SIGNALS:
        if signal.getsignal(signum) is not signal.SIG_IGN:  # `nohup seqplan ...` stays immune
            signal.signal(signum, _raise_stopped)
    scratch.sweep()  # what a seqplan killed with SIGKILL left behind
    try:
        code: Any = cli.main(prog_name="seqplan", standalone_mode=False)
    except SystemExit as done:
        code = done.code
    except click.exceptions.Abort:  # Ctrl-C inside click itself (parsing the command line)
        code = _stopped(signal.SIGINT)
    except click.ClickException as error:
        with contextlib.suppress(BrokenPipeError):
            error.show()
        code = EXIT_BAD_INPUT
    except KeyboardInterrupt:  # Ctrl-C before a command could handle it (while importing)
        code = _stopped(signal.SIGINT)
    except Stopped as stopped:
        code = _stopped(stopped.signum)
    except OutputClosed:
        _discard(sys.stdout)
        code = _Outcome.code
    if code is None:
        code = EXIT_OK
    elif not isinstance(code, int):
        _report(str(code))
        code = EXIT_NEGATIVE
    sys.exit(code)


def _stopped(signum: int) -> int:
    _report(
        "interrupted" if signum == signal.SIGINT else f"terminated ({signal.Signals(signum).name})"
    )
    return EXIT_SIGNAL + signum
