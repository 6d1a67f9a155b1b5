"""The asyncio engine: runs a model against its drivers (SEMANTICS §7–§9).

It owns the live `RunnerState` and runs the pure `tick` on every input, timer and arriving
plan, and at least every `tick_period`. Around the tick it keeps the intentions and the
operations' states, follows the operation plan (operations start as the steps they depend on
have happened), asks the transition planner for the completion of every executing operation,
replans when the world surprises it, sends what cannot be done to `error` and brings it back
by a background recheck, and cancels and stops without leaving a specification violated.

Time is the event loop's (`loop.time()`, asyncio timers) and nothing else, so a loop with
virtual time (looptime) drives everything. Plans are computed in worker threads within the
model's `plan_budget`, a newer request interrupting an older one; with `inline_planning`
(tests, `--virtual`) they are computed on the loop, so a plan arrives at a deterministic
instant of virtual time and no test depends on the solver's speed.

Decisions left open by the semantics are in `docs/architecture.md` ("The engine").
"""

from __future__ import annotations

import asyncio
import contextlib
import functools
import itertools
import threading
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, replace
from typing import TypeVar

from seqplan.domains import Value, format_value
from seqplan.errors import ModelErrors
from seqplan.expr import TRUE, Binary, Expr, variables_of
from seqplan.model import Model, TransitionKind, VarKind
from seqplan.operation_planning import OperationPlan, OperationProblem, OperationResult
from seqplan.planning import Mode, Plan, PlanningProblem, PlanResult, PlanStatus
from seqplan.protocols import CancelToken, OperationPlanner, Planner
from seqplan.recovery import maintenance_names, recovery_model, relaxed_model
from seqplan.runtime import events as ev
from seqplan.runtime import why_not
from seqplan.runtime.commands import CELL, Action, Answer, Command, refused
from seqplan.runtime.drivers import Driver
from seqplan.runtime.intentions import IntentionRun
from seqplan.runtime.journal import FailedMemory, IntentionMemory, Journal, Memory
from seqplan.runtime.model_change import Change, prepare_change
from seqplan.runtime.plan_check import plan_still_reaches
from seqplan.runtime.quiet import quiet_goal
from seqplan.runtime.runner_state import (
    FailedEffect,
    RunnerState,
    clear_failed,
    initial_runner_state,
    start_plan,
)
from seqplan.runtime.schedule import Completion, Schedule
from seqplan.runtime.tick import TickResult, tick
from seqplan.runtime.why_not import WhyNot
from seqplan.semantics import changes, evaluate, holds
from seqplan.system import System, compile_expr

R = TypeVar("R")

TransitionPlannerFactory = Callable[[Model], Planner]
OperationPlannerFactory = Callable[[Model], OperationPlanner]

STORM = 20
"""Plans invalidated at one instant before the engine stops asking (`_replan_storm`)."""

ROLES = ("transitions", "alone", "recheck", "recovery")
"""Transition-planning roles; each has a planner of its own (they may run at once). The
recovery role's plans on the model with maintenance transitions as steps (SEMANTICS §10)."""


@dataclass(frozen=True)
class PlanRecord:
    """One planning call, for the summary: who asked, why, what came back, how long."""

    number: int
    role: str
    reason: str
    subject: str
    status: str
    length: int
    seconds: float
    at: float


@dataclass(frozen=True)
class IntentionOutcome:
    name: str
    number: int
    state: str
    reason: str


@dataclass(frozen=True)
class Summary:
    """What a run did: how it ended, each intention's outcome, operations, plans, errors."""

    ended_at: float
    """Seconds since the engine started."""
    end_reason: str
    intentions: tuple[IntentionOutcome, ...]
    completed_operations: Mapping[str, int]
    plans: tuple[PlanRecord, ...]
    errors: tuple[str, ...]
    start_up_seconds: float = 0.0

    @property
    def ok(self) -> bool:
        """Every intention done, or cancelled because someone asked."""
        return all(
            i.state == "done" or (i.state == "cancelled" and i.reason == "cancelled by request")
            for i in self.intentions
        )


class UnknownIntention(KeyError):
    """The model has no intention of that name."""


class Engine:
    """Runs one (guarded) model; see the module docstring."""

    def __init__(
        self,
        model: Model,
        *,
        transition_planner: TransitionPlannerFactory,
        operation_planner: OperationPlannerFactory,
        drivers: Sequence[Driver] = (),
        inline_planning: bool = False,
        stop_timeout: float = 10.0,
        stuck_periods: int = 5,
        journal: Journal | None = None,
        wait_for_resources: bool = False,
        min_tick_gap: float = 0.0,
    ) -> None:
        self._derive(model)
        self.bus = ev.EventBus()
        self.journal = journal
        if journal is not None:
            self.bus.listen(journal.record)
        self.runner: RunnerState = initial_runner_state(self.system)
        self._drivers = tuple(drivers)
        self._driver_of = {r: d for d in self._drivers for r in d.resources}
        self._inline = inline_planning
        self._stop_timeout = stop_timeout
        self._stuck_periods = stuck_periods
        self._wait_for_resources = wait_for_resources
        """Devices on a network come back by themselves: a run that waits for one that is
        away is not stuck (a simulated plant's resource may be frozen for good)."""
        self._min_tick_gap = min_tick_gap
        """Seconds between the end of a tick and the next, at least: readings that arrive
        one by one (over a network, 1,000 a second) are taken in batches, each tick seeing
        all that came meanwhile, instead of one tick each."""
        self._transition_factory = transition_planner
        self._operation_factory = operation_planner
        self._planners: dict[str, Planner] = {}
        self._op_planners: dict[str, OperationPlanner] = {}
        self._executor: ThreadPoolExecutor | None = None
        self._locks = {
            f"{level}:{role}": threading.Lock()
            for level, roles in (("transitions", ROLES), ("operations", ("operations", "recheck")))
            for role in roles
        }
        """One per planner: a role's planner is built once, by whichever thread needs it first."""

        self.operation_states: dict[str, str] = {op.name: "idle" for op in model.operations}
        self.operation_reasons: dict[str, str] = {op.name: "" for op in model.operations}
        """Why each operation is in its state (`no plan: ...` for one in error)."""
        self.blocked: dict[str, str] = {}
        """Operation → why it waits ("waiting for camera", "held by anna: ...")."""
        self.held: dict[str, str] = {}
        """Operation → who holds it and why (operator commands)."""
        self.paused: str | None = None
        """Who paused the cell and why, while it is paused."""
        self.suggestions: dict[str, ev.Suggested] = {}
        """Operation in error → the maintenance suggested to bring it back."""
        self.violation_suggestion: ev.Suggested | None = None
        """The maintenance suggested to leave a state that violates specifications."""
        self._recovering: frozenset[str] | None = None
        """The violated specifications the plan being followed leads back from."""
        self._recovering_op: str | None = None
        """The operation in error whose recovery plan is being followed (while nothing else
        runs: its controlled steps are taken, its maintenance steps wait for confirmation)."""
        self._violation_planners: dict[frozenset[str], Planner] = {}
        self.awaiting: dict[str, dict[str, Value]] = {}
        """Confirmed maintenance step → the measured values it will bring (awaited)."""
        self.intentions: list[IntentionRun] = []
        self._numbers = itertools.count(1)
        self._retired: list[Planner | OperationPlanner] = []
        """Planners of a model changed since: closed when the run ends (a thread may still
        be using one)."""

        self.schedule: Schedule | None = None
        self.plan_number = 0
        """The number of the transition plan being followed (its `plan_found` event's)."""
        self.problem: PlanningProblem | None = None
        """The transition problem the current plan solves (to check it after surprises)."""
        self.completed_operations: dict[str, int] = {}
        self.plans: list[PlanRecord] = []
        self.errors: list[str] = []
        self._plan_numbers = itertools.count(1)
        self._request_times: dict[int, float] = {}
        self._updates: dict[str, Value] = {}
        self._last_seen: dict[str, float] = {}
        self.unavailable: set[str] = set()
        self._quiet = False
        self._violated: frozenset[str] = frozenset()
        self._livelocked = False
        self._livelock_left: RunnerState | None = None
        """The runner as a livelocked tick left it: until a driver reports something or
        anything else changes it, ticking again would only go round the same circle."""
        self._reasons: list[str] = []
        self._ops_wanted = False
        self._transitions_wanted = False
        self._token: CancelToken | None = None
        """The main planning call's token: a newer request cancels it."""
        self._tokens: set[CancelToken] = set()
        """Every running call's token, cancelled when the engine stops."""
        self._planning_busy = False
        self._plan_wanted: asyncio.Event | None = None
        self._wake: asyncio.Event | None = None
        self._recheck_now: asyncio.Event | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        self._t0 = 0.0
        self._started = False
        self._stopping: str | None = None
        self._crash: BaseException | None = None
        self._stuck_since: float | None = None
        self._storm: tuple[float, int] = (-1.0, 0)
        self._last_heartbeat = -1e9
        self.start_up_seconds = 0.0
        self._busy_until = 0.0

    def _derive(self, model: Model) -> None:
        """What the engine keeps of its model: the compiled system and the tables of
        operations, resources and transitions it looks things up in."""
        self.model = model
        # maintenance steps included: a recovery plan names them; the runner never takes
        # one (it takes controlled steps only), they wait for an operator's confirmation
        self.system = System(model, maintenance=True)
        self.defaults = model.defaults
        self._maintenance = maintenance_names(model)
        self._people = frozenset(r.name for r in model.resources if r.operator)
        self._recovery_model: Model | None = None
        self._completion_of: dict[str, tuple[str, str | None]] = {}
        self._completions: dict[str, frozenset[str]] = {}
        for op in model.operations:
            names = []
            for variant, t in zip(op.variants, op.transitions(), strict=True):
                self._completion_of[t.name] = (op.name, variant.name)
                names.append(t.name)
            self._completions[op.name] = frozenset(names)
        self._uses = {op.name: self._resources_used(op.name) for op in model.operations}
        self._writes = {
            op.name: frozenset(a.target for v in op.variants for a in v.effects)
            for op in model.operations
        }
        self._resource_transitions = {
            r.name: frozenset(
                t.name
                for t in r.transitions
                if t.kind in (TransitionKind.CONTROLLED, TransitionKind.EFFECT)
            )
            for r in model.resources
        }
        self._all_controlled = frozenset(
            t.name for t in self.system.transitions if t.kind is TransitionKind.CONTROLLED
        )
        self._controlled_of = {
            r.name: frozenset(t.name for t in r.transitions if t.kind is TransitionKind.CONTROLLED)
            for r in model.resources
        }

    # the public API ----------------------------------------------------------------------

    def change_model(self, model: Model, by: str = "operator") -> Change:
        """Run `model` (guarded) from now on (SEMANTICS §11), keeping the running state,
        the intentions, the operations' states, failed effects and holds; raises
        `ModelErrors` when the change is refused (`model_change.prepare_change`), and then
        nothing changed. The planners are rebuilt on their next use and everything replans."""
        unfinished = {r.name for r in self.intentions if not r.finished}
        executing = {op for op, s in self.operation_states.items() if s in ("executing", "error")}
        try:
            change = prepare_change(
                self.model, model, self.runner.state, unfinished=unfinished, executing=executing
            )
        except ModelErrors as errors:
            self._publish(
                ev.ModelChanged, accepted=False, by=by, refusal="; ".join(e.message for e in errors)
            )
            raise
        self._retired += [
            *self._planners.values(),
            *self._op_planners.values(),
            *self._violation_planners.values(),
        ]
        self._planners, self._op_planners, self._violation_planners = {}, {}, {}
        if self._token is not None:
            self._token.cancel()
        self._derive(change.model)
        carried = change.state
        self.runner = replace(
            initial_runner_state(self.system, carried),
            failed=tuple(
                replace(f, state={n: f.state.get(n, v) for n, v in carried.items()})
                for f in self.runner.failed
                if f.name in self.system.by_name
            ),
            in_progress=tuple(
                replace(e, start={n: e.start.get(n, v) for n, v in carried.items()})
                for e in self.runner.in_progress
                if e.name in self.system.by_name
            ),
        )
        self.problem, self.plan_number, self.schedule = None, 0, None
        self.operation_states = {
            op.name: self.operation_states.get(op.name, "idle") for op in model.operations
        }
        self.operation_reasons = {
            op.name: self.operation_reasons.get(op.name, "") for op in model.operations
        }
        self.held = {op: why for op, why in self.held.items() if op in self.operation_states}
        self.blocked = {op: why for op, why in self.blocked.items() if op in self.operation_states}
        self.suggestions = {}
        intentions = {i.name: i for i in model.intentions}
        for run in self.intentions:
            if run.name in intentions:
                run.intention = intentions[run.name]
        self._publish(
            ev.ModelChanged, accepted=True, by=by, added=change.added, removed=change.removed
        )
        self._commit()
        self._request("operations", "the model changed")
        if self._recheck_now is not None:
            self._recheck_now.set()
        return change

    def now(self) -> float:
        """Seconds since the engine started, on the loop's clock (0 before it runs)."""
        return self._time_or_zero()

    def start_intention(self, name: str) -> IntentionRun:
        """A new instance of the intention, `waiting` until its precondition holds and no
        other instance of it is unfinished."""
        found = [i for i in self.model.intentions if i.name == name]
        if not found:
            known = ", ".join(i.name for i in self.model.intentions) or "none"
            raise UnknownIntention(f"no intention '{name}' (the model has: {known})")
        run = IntentionRun(next(self._numbers), found[0], since=self._time_or_zero())
        self.intentions.append(run)
        self._publish(
            ev.IntentionChanged,
            intention=name,
            instance=run.number,
            before="",
            after="waiting",
            reason="started",
        )
        if self._started:
            self._update_intentions()
            self._wakeup()
        return run

    def cancel_intention(
        self, name_or_number: str | int, reason: str = "cancelled by request"
    ) -> bool:
        """Cancel the unfinished instances of an intention (by name) or one instance (by
        number); True when something was cancelled. The operation planner replans and the
        cell is brought to a quiet state where nothing else needs it."""
        hit = False
        for run in self.intentions:
            if run.finished or name_or_number not in (run.name, run.number):
                continue
            self._set_intention(run, "cancelled", reason)
            hit = True
        if hit:
            self._quiet = True
            self._request("operations", f"intention {name_or_number} cancelled")
        return hit

    def command(self, command: Command) -> Answer:
        """Carry out an operator's command, or refuse it with the reason and change nothing;
        either way the answer is published (`CommandAnswered`) with who, what and why."""
        handlers: dict[Action, Callable[[Command], Answer]] = {
            Action.HOLD: self._hold,
            Action.RELEASE: self._release,
            Action.PAUSE: self._pause,
            Action.RESUME: self._resume,
            Action.START: self._start_command,
            Action.CANCEL: self._cancel_command,
            Action.RESTART: self._restart,
            Action.CORRECT: self._correct,
            Action.CLEAR: self._clear,
            Action.CONFIRM: self._confirm,
            Action.ACK: self._ack,
        }
        answer = handlers[command.action](command)
        self._answer(command, answer)
        if answer.accepted:
            self._wakeup()
        return answer

    def refuse(self, command: Command, reason: str) -> Answer:
        """A command refused before it reached the engine (a user without command rights,
        over the network): published and journaled like every other answer."""
        answer = refused(reason)
        self._answer(command, answer)
        return answer

    def _answer(self, command: Command, answer: Answer) -> None:
        self._publish(
            ev.CommandAnswered,
            command=command.action.value,
            target=command.target or ", ".join(f"{k}={v}" for k, v in command.values.items()),
            by=command.by,
            why=command.why,
            accepted=answer.accepted,
            changed=answer.changed,
            refusal=answer.refusal,
        )
        self._commit()

    def drivers_changed(self) -> None:
        """The drivers serve other resources now (after a model change): goal values go by
        the new map, and every resource a driver serves is seen from now on."""
        self._driver_of = {r: d for d in self._drivers for r in d.resources}
        now = self._time_or_zero()
        self._last_seen = {r: self._last_seen.get(r, now) for r in self._driver_of}
        self.unavailable &= set(self._driver_of)
        self._send_goals(
            {
                n: v
                for n, v in self.runner.state.items()
                if self.model.variables[n].kind is VarKind.GOAL
            },
            instruct=False,
        )

    def why_not(self, name: str) -> WhyNot:
        """What keeps a transition, an operation or an intention (`name`, or `name#N` for
        one instance) from going on now; raises `UnknownSubject` for another name."""
        return why_not.explain(self, name)

    def explain(self, name: str) -> WhyNot:
        """`why_not`, also published as an `Explained` event (for the log and the journal)."""
        answer = self.why_not(name)
        self._publish(
            ev.Explained, subject=answer.subject, status=answer.status, answer=answer.data()
        )
        return answer

    def memory(self) -> Memory:
        """What the engine knows that the plant cannot tell it again (for the journal)."""
        variables = self.model.variables
        state = self.runner.state
        measured = VarKind.MEASURED
        return Memory(
            values={n: v for n, v in state.items() if variables[n].kind is not measured},
            measured={n: v for n, v in state.items() if variables[n].kind is measured},
            intentions=tuple(
                IntentionMemory(r.number, r.name, r.state, r.reason, tuple(sorted(r.completed)))
                for r in self.intentions
            ),
            operations=dict(self.operation_states),
            failed=tuple(FailedMemory(f.name, f.failed_at, f.state) for f in self.runner.failed),
            held=dict(self.held),
            paused=self.paused,
        )

    def restore(self, memory: Memory) -> None:
        """Before `run`: go on from a journaled run's memory. Its estimated, decision and
        goal values, intentions (numbers included), operation states, failed effects, holds
        and pause are taken as they were; measured values come from the plant's first
        readings, as at every start. Names the model no longer has are left out."""
        if self._loop is not None:
            raise RuntimeError("restore() is for an engine that has not started")
        state = dict(self.runner.state)
        for name, value in memory.values.items():
            variable = self.model.variables.get(name)
            if variable is not None and variable.domain.contains(value):
                state[name] = value
        intentions = {i.name: i for i in self.model.intentions}
        self.intentions = [
            IntentionRun(i.number, intentions[i.name], i.state, i.reason, 0.0, set(i.completed))
            for i in memory.intentions
            if i.name in intentions
        ]
        numbers = [i.number for i in memory.intentions]
        self._numbers = itertools.count(max(numbers, default=0) + 1)
        for op, op_state in memory.operations.items():
            if op in self.operation_states:
                self.operation_states[op] = op_state
        failed = tuple(
            FailedEffect(f.name, 0.0, {**state, **f.state})
            for f in memory.failed
            if f.name in self.system.by_name
        )
        self.runner = replace(self.runner, state=state, failed=failed)
        self.held = {op: why for op, why in memory.held.items() if op in self.operation_states}
        self.paused = memory.paused
        if any(r.state in ("executing", "error") for r in self.intentions):
            self._request("operations", "resumed from the journal")

    def _commit(self) -> None:
        """The memory into the journal, when something happened since the last commit (at
        every tick, so an idle tick costs nothing)."""
        if self.journal is not None and self.journal.dirty:
            self.journal.commit(self.memory())

    def expect_until(self, seconds: float) -> None:
        """Something outside will act until `seconds` of engine time (a command script's
        last timed command): the run does not end by itself before then."""
        self._busy_until = max(self._busy_until, seconds)

    def request_stop(self, reason: str = "stop requested") -> None:
        """Stop cleanly (SEMANTICS §9): from a signal handler or the dashboard."""
        if self._stopping is None:
            self._stopping = reason
            self._wakeup()

    def report(self, values: Mapping[str, Value]) -> None:
        """Measured values from a driver (the `ControllerLink` side of the engine)."""
        for name, value in values.items():
            variable = self.model.variables.get(name)
            if variable is None or variable.kind is not VarKind.MEASURED:
                self._error(f"a driver reported {name}, which is not a measured variable", name)
                continue
            if not variable.domain.contains(value):
                self._error(f"a driver reported {value!r} for {name} ({variable.domain})", name)
                continue
            if self._started:
                self._updates[name] = value
            else:  # the first reading overwrites the model's initial value (SEMANTICS §1)
                state = dict(self.runner.state)
                state[name] = value
                self.runner = replace(self.runner, state=state)
        self._wakeup()

    def alive(self, resource: str) -> None:
        self._last_seen[resource] = self._time_or_zero()

    def operation_of(self, transition: str) -> str | None:
        found = self._completion_of.get(transition)
        return None if found is None else found[0]

    # operator commands -----------------------------------------------------------------

    @staticmethod
    def _who(command: Command) -> str:
        return f"by {command.by}" + (f": {command.why}" if command.why else "")

    def _unknown_operation(self, name: str) -> Answer | None:
        if name in self.operation_states:
            return None
        known = ", ".join(self.operation_states) or "none"
        return refused(f"no operation '{name}' (the model has: {known})")

    def _hold(self, command: Command) -> Answer:
        op = command.target
        if (unknown := self._unknown_operation(op)) is not None:
            return unknown
        if op in self.held:
            return refused(f"{op} is already held ({self.held[op]})")
        self.held[op] = self._who(command)
        if self.operation_states[op] != "executing":
            return Answer(True, (f"{op} held: it does not start until released",))
        self._update_blocked()
        self._quiet = True  # what only it used comes to rest
        self._request("transitions", f"operation {op} held")
        return Answer(True, (f"{op} held: blocked, no longer planned for",))

    def _release(self, command: Command) -> Answer:
        op = command.target
        if (unknown := self._unknown_operation(op)) is not None:
            return unknown
        if op not in self.held:
            held = ", ".join(self.held) or "none"
            return refused(f"{op} is not held (held: {held})")
        del self.held[op]
        self._update_blocked()
        if self.operation_states[op] == "executing":
            self._request("transitions", f"operation {op} released")
        else:
            self._start_ready()
        return Answer(True, (f"{op} released",))

    def _pause(self, command: Command) -> Answer:
        if command.target != CELL:
            return refused(f"only the whole cell pauses (pause: {CELL}), not '{command.target}'")
        if self.paused is not None:
            return refused(f"the cell is already paused ({self.paused})")
        self.paused = self._who(command)
        return Answer(True, ("the cell paused: no new controlled steps, effects still watched",))

    def _resume(self, command: Command) -> Answer:
        if command.target != CELL:
            return refused(f"only the whole cell resumes (resume: {CELL}), not '{command.target}'")
        if self.paused is None:
            return refused("the cell is not paused")
        self.paused = None
        self._request("transitions", "the cell resumed")
        return Answer(True, ("the cell resumed",))

    def _start_command(self, command: Command) -> Answer:
        try:
            run = self.start_intention(command.target)
        except UnknownIntention as error:
            return refused(str(error))
        return Answer(True, (f"{run.label} started ({run.state})",))

    def _cancel_command(self, command: Command) -> Answer:
        target: str | int = command.target
        if command.target.startswith("#") and command.target[1:].isdigit():
            target = int(command.target[1:])
        unfinished = [
            r.label for r in self.intentions if not r.finished and target in (r.name, r.number)
        ]
        if not self.cancel_intention(target, f"cancelled {self._who(command)}"):
            return refused(f"no unfinished intention {command.target} to cancel")
        return Answer(True, tuple(f"{label} cancelled" for label in unfinished))

    def _restart(self, command: Command) -> Answer:
        if not any(i.name == command.target for i in self.model.intentions):
            return self._start_command(command)  # refused there, with the model's intentions
        cancelled: tuple[str, ...] = ()
        if any(r.name == command.target and not r.finished for r in self.intentions):
            cancelled = self._cancel_command(command).changed
        return Answer(True, cancelled + self._start_command(command).changed)

    def _correct(self, command: Command) -> Answer:
        problems = []
        for name, value in command.values.items():
            variable = self.model.variables.get(name)
            if variable is None:
                problems.append(f"no variable {name}")
            elif variable.kind not in (VarKind.ESTIMATED, VarKind.DECISION):
                problems.append(
                    f"{name} is a {variable.kind.value} variable (corrections are for estimated "
                    "and decision variables: the plant reports measured ones, the controller "
                    "sets goal ones)"
                )
            elif not variable.domain.contains(value):
                problems.append(f"{value!r} is not a value of {name} ({variable.domain})")
        if problems or not command.values:
            return refused("; ".join(problems) or "nothing to correct")
        state = dict(self.runner.state)
        changes = {n: v for n, v in command.values.items() if state[n] != v}
        if not changes:
            return Answer(True, ("nothing to change: the values were already so",))
        state.update(changes)
        self.runner = replace(self.runner, state=state)
        self._publish(ev.StateChanged, changes=changes)
        decisions = {d.name for d in self.model.decisions}
        level = "operations" if decisions & changes.keys() else "transitions"
        self._request(level, "corrected: " + ", ".join(changes))
        if self._started:
            self._update_intentions()
        return Answer(True, tuple(f"{n} := {format_value(v)}" for n, v in changes.items()))

    def _clear(self, command: Command) -> Answer:
        effect = command.target
        failed = self.runner.failed_names
        if effect not in failed:
            shown = ", ".join(sorted(failed)) or "none"
            return refused(f"{effect} has not failed (failed effects: {shown})")
        self.runner = clear_failed(self.runner, effect)
        self._publish(ev.EffectCleared, effect=effect)
        self._request("transitions", f"effect {effect} cleared")
        if self._recheck_now is not None:
            self._recheck_now.set()
        return Answer(True, (f"{effect} cleared: planned with again",))

    def _confirm(self, command: Command) -> Answer:
        """A maintenance step done by hand: refused unless it is one whose guard holds now;
        then its goal, estimated and decision writes are applied at once and its measured
        writes awaited, and what is in error is rechecked."""
        name = command.target
        if name not in self._maintenance:
            known = ", ".join(sorted(self._maintenance)) or "none"
            return refused(f"{name} is not a maintenance transition (the model's: {known})")
        transition = self.model.transition(name)
        state = self.runner.state
        false = why_not.false_conjuncts(transition.guard, state)
        if false:
            return refused(f"{name} cannot be done now: its guard is false: {' && '.join(false)}")
        if any(a.value is None for a in transition.actions):
            return refused(f"{name} chooses a value (`:= ?`): correct the variables instead")
        writes = changes(transition, state, self.system.domains)
        kind = self.model.variables
        measured = {n: v for n, v in writes.items() if kind[n].kind is VarKind.MEASURED}
        applied = {n: v for n, v in writes.items() if kind[n].kind is not VarKind.MEASURED}
        if applied:
            self.runner = replace(self.runner, state={**state, **applied})
            self._publish(ev.StateChanged, changes=applied)
            goals = {
                n: v for n, v in applied.items() if self.model.variables[n].kind is VarKind.GOAL
            }
            self._send_goals(goals)
        if not measured:
            self._step_happened(name)
        changed = [f"{name} confirmed {self._who(command)}"]
        changed += [f"{n} := {format_value(v)}" for n, v in applied.items()]
        if measured:
            self.awaiting[name] = measured
            waits = ", ".join(f"{n} = {format_value(v)}" for n, v in measured.items())
            changed.append(f"waiting for {waits}")
        else:
            self._publish(ev.MaintenanceDone, transition=name)
        self._request("operations", f"maintenance {name} confirmed")
        if self._recheck_now is not None:
            self._recheck_now.set()
        return Answer(True, tuple(changed))

    def _ack(self, command: Command) -> Answer:
        """A person says they did their work (an effect of an operator resource): refused
        unless its guard holds now; then its measured writes are reported as a driver would,
        and the next tick observes the effect."""
        name = command.target
        people = {r.name for r in self.model.resources if r.operator}
        mine = [
            t.name
            for t in self.model.all_transitions
            if t.kind is TransitionKind.EFFECT and t.resource in people
        ]
        if name not in mine:
            return refused(
                f"{name} is not a person's work (the effects of operator resources: "
                f"{', '.join(mine) or 'none'})"
            )
        transition = self.model.transition(name)
        state = self.runner.state
        false = why_not.false_conjuncts(transition.guard, state)
        if false:
            return refused(f"{name} cannot have happened: its guard is false: {' && '.join(false)}")
        writes = {
            n: v
            for n, v in changes(transition, state, self.system.domains).items()
            if self.model.variables[n].kind is VarKind.MEASURED
        }
        self.report(writes)
        shown = ", ".join(f"{n} = {format_value(v)}" for n, v in writes.items())
        return Answer(True, (f"{name} acknowledged {self._who(command)}: {shown}",))

    def _instruct(self, resource: str, values: Mapping[str, Value]) -> None:
        """Goal values for a person, published as a work instruction: with the person's
        work the plan expects before their next instruction, and where it leaves them."""
        found = next(r for r in self.model.resources if r.name == resource)
        doc = ""
        for t in found.transitions:
            if t.kind is TransitionKind.CONTROLLED and t.doc:
                fixed = {a.target: a.value for a in t.actions}
                if set(fixed) == set(values) and all(
                    v is not None and evaluate(v, self.runner.state) == values[n]
                    for n, v in fixed.items()
                ):
                    doc = t.doc
        what = ", ".join(f"{n.split('.', 1)[-1]} = {format_value(v)}" for n, v in values.items())
        progress = self.runner.progress
        expected: list[str] = []
        last: Mapping[str, Value] | None = None
        if progress is not None:
            for index in progress.pending():  # up to the person's next instruction
                step = progress.plan.steps[index].transition
                compiled = self.system.by_name.get(step)
                if compiled is None or compiled.transition.resource != resource:
                    continue
                if compiled.kind is TransitionKind.CONTROLLED:
                    break
                if compiled.kind is TransitionKind.EFFECT:
                    expected.append(step)
                    last = progress.plan.steps[index].state
        self._publish(
            ev.WorkInstruction,
            resource=resource,
            who=found.doc or resource,
            instruction=doc or what,
            values=values,
            expected=tuple(expected),
            texts=tuple(self.model.transition(n).doc for n in expected),
            where={
                v.name: last[v.name]
                for v in found.variables
                if last is not None
                and v.kind is VarKind.MEASURED
                and last[v.name] != self.runner.state[v.name]
            },
        )

    def _step_happened(self, name: str) -> None:
        """A maintenance step is done (confirmed, its measured writes seen): the plan's
        earliest pending step of it has happened, and what depends on it may go on."""
        progress = self.runner.progress
        step = None if progress is None else progress.earliest_pending(name)
        if progress is not None and step is not None:
            self.runner = replace(self.runner, progress=progress.happened(step))

    def _maintenance_seen(self, updates: dict[str, Value]) -> dict[str, Value]:
        """Measured updates that complete a confirmed maintenance step are its doing, not
        surprises: applied here, the rest go to the tick."""
        for name, expected in list(self.awaiting.items()):
            if not all(updates.get(n, self.runner.state[n]) == v for n, v in expected.items()):
                continue
            seen = {n: v for n, v in expected.items() if n in updates}
            for n in seen:
                del updates[n]
            if seen:
                self.runner = replace(self.runner, state={**self.runner.state, **seen})
                self._publish(ev.StateChanged, changes=seen)
            del self.awaiting[name]
            self._step_happened(name)
            self._publish(ev.MaintenanceDone, transition=name)
            self._request("operations", f"maintenance {name} done")
            if self._recheck_now is not None:
                self._recheck_now.set()
        return updates

    # running -----------------------------------------------------------------------------

    async def run(self, *, until: float | None = None) -> Summary:
        """Run until every intention is finished (or what remains is stuck in error, blocked
        or waiting for `stuck_periods` recheck periods), until `until` seconds, or until a
        stop is requested; then stop cleanly and return the summary."""
        loop = asyncio.get_running_loop()
        self._loop = loop
        self._t0 = loop.time()
        self._plan_wanted = asyncio.Event()
        if self._wanted():  # asked for before the run (a resumed memory)
            self._plan_wanted.set()
        self._wake = asyncio.Event()
        self._recheck_now = asyncio.Event()
        if not self._inline:
            self._executor = ThreadPoolExecutor(max_workers=2, thread_name_prefix="seqplan-plan")
        tasks: list[asyncio.Task[None]] = []
        end_reason = "stopped"
        try:
            await self._start_up()
            tasks = [
                asyncio.create_task(self._planning_loop(), name="seqplan-planning"),
                asyncio.create_task(self._recheck_loop(), name="seqplan-recheck"),
            ]
            for task in tasks:
                task.add_done_callback(self._task_ended)
            end_reason = await self._main_loop(until)
            if self._crash is None:
                await self._shut_down(end_reason)
            else:  # no plans to be had: only tell the devices the controller goes
                await self._stop_drivers()
        except asyncio.CancelledError:
            end_reason = "interrupted"
            await self._shut_down(end_reason)
            raise
        finally:
            for task in tasks:
                task.cancel()
            for task in tasks:
                with contextlib.suppress(asyncio.CancelledError):
                    await task
            for token in list(self._tokens):
                token.cancel()
            if self._executor is not None:  # no planner is closed while a thread still uses it
                await asyncio.to_thread(self._executor.shutdown, wait=True, cancel_futures=True)
            for retired in [*self._retired, *self._violation_planners.values()]:
                retired.close()
            for planner in self._planners.values():
                planner.close()
            for op_planner in self._op_planners.values():
                op_planner.close()
            self._publish(ev.EngineStopped, reason=end_reason)
            if self.journal is not None:
                self.journal.close(self.memory())
            self.bus.close()
        if self._crash is not None:
            raise self._crash  # a bug in seqplan: the caller shows its traceback
        return self.summary(end_reason)

    def _task_ended(self, task: asyncio.Task[None]) -> None:
        """A background task that dies (a bug, or a listener that raised) ends the run at
        once instead of leaving it waiting for plans that never come."""
        if task.cancelled() or task.exception() is None:
            return
        self._crash = task.exception()
        self.request_stop(f"internal error in {task.get_name()}: {self._crash!r}")

    def summary(self, end_reason: str = "") -> Summary:
        return Summary(
            ended_at=self._time_or_zero(),
            end_reason=end_reason,
            intentions=tuple(
                IntentionOutcome(r.name, r.number, r.state, r.reason) for r in self.intentions
            ),
            completed_operations=dict(self.completed_operations),
            plans=tuple(self.plans),
            errors=tuple(self.errors),
            start_up_seconds=self.start_up_seconds,
        )

    async def _start_up(self) -> None:
        started = time.perf_counter()  # a measurement for the summary, not a clock it runs on
        for driver in self._drivers:
            await driver.start(self)
        for resource in self._driver_of:
            self._last_seen.setdefault(resource, 0.0)
        await self._in_thread(self._build_planners)
        self.start_up_seconds = time.perf_counter() - started
        self._started = True
        initial = self.model.initial_state()
        first = {n: v for n, v in self.runner.state.items() if v != initial[n]}
        if first:  # the first readings, where they differ from the model's initial values
            self._publish(ev.StateChanged, changes=first)
        self._publish(ev.EngineStarted)
        self._commit()
        self._send_goals(
            {
                n: v
                for n, v in self.runner.state.items()
                if self.model.variables[n].kind is VarKind.GOAL
            },
            instruct=False,
        )
        if not self.intentions:
            for intention in self.model.intentions:
                if intention.start:
                    self.start_intention(intention.name)
        self._update_intentions()

    def _build_planners(self) -> None:
        """The planners the first plans need, encoders built (at start-up, not on the first
        request). The other roles' are built on their first use, in their worker thread:
        building them beside the first plans measurably held up the event loop (the solver
        library holds the interpreter while it sets up) and slowed those plans threefold."""
        self._transition_planner("transitions")
        self._operation_planner("operations")

    def _transition_planner(self, role: str) -> Planner:
        return _built(
            self._planners,
            role,
            self._transition_factory,
            self.model,
            self._locks[f"transitions:{role}"],
        )

    def _operation_planner(self, role: str) -> OperationPlanner:
        return _built(
            self._op_planners,
            role,
            self._operation_factory,
            self.model,
            self._locks[f"operations:{role}"],
        )

    async def _main_loop(self, until: float | None) -> str:
        assert self._wake is not None
        loop = asyncio.get_running_loop()
        while True:
            self._tick()
            if self._stopping is not None:
                return self._stopping
            ended = self._ended(until)
            if ended:
                return ended
            delay = self._next_deadline(until)
            handle = loop.call_later(delay, self._wake.set)
            ticked = loop.time()
            await self._wake.wait()
            handle.cancel()
            if self._min_tick_gap and self._stopping is None:
                gap = ticked + self._min_tick_gap - loop.time()
                if gap > 0:  # woken again at once: let more readings arrive for this tick
                    await asyncio.sleep(gap)
            self._wake.clear()

    async def _shut_down(self, reason: str) -> None:
        """Cancel what still runs, reach the quiet goal within `stop_timeout`, tell the
        drivers the controller leaves."""
        assert self._wake is not None
        loop = asyncio.get_running_loop()
        unfinished = [r for r in self.intentions if r.state in ("waiting", "executing")]
        if self._started and (unfinished or self._quiet):
            for run in unfinished:
                self._set_intention(run, "cancelled", f"the run ended ({reason})")
            self._quiet = True
            self._request("operations", f"stopping: {reason}")
            deadline = loop.time() + self._stop_timeout
            while loop.time() < deadline:
                self._tick()
                if not self._quiet and not self._planning_busy and not self._wanted():
                    break
                handle = loop.call_later(
                    min(self.defaults.tick_period, max(0.0, deadline - loop.time())), self._wake.set
                )
                await self._wake.wait()
                handle.cancel()
                self._wake.clear()
            if self._quiet:
                self._error("the cell did not reach a quiet state before stopping", "")
        await self._stop_drivers()

    async def _stop_drivers(self) -> None:
        for driver in self._drivers:
            await driver.stop(controller_leaving=True)

    def _ended(self, until: float | None) -> str:
        now = self.now()
        if until is not None and now >= until:
            return f"reached {until:g} s"
        if not self.intentions or now < self._busy_until:
            return ""
        settled = not self._quiet and not self._planning_busy and not self._wanted()
        if settled and all(r.finished for r in self.intentions):
            return "every intention finished"
        if self._is_stuck():
            if self._stuck_since is None:
                self._stuck_since = now
            elif now - self._stuck_since >= self._stuck_periods * self.defaults.recheck_period:
                return "what remains is stuck: " + "; ".join(self._stuck_reasons())
        else:
            self._stuck_since = None
        return ""

    def _is_stuck(self) -> bool:
        """Nothing moves and nothing will by itself. A hold or a pause is an operator's, who
        will release it: not stuck."""
        unfinished = [r for r in self.intentions if not r.finished]
        if not unfinished or self._planning_busy or self._wanted():
            return False
        if self.held or self.paused is not None:
            return False
        if self._wait_for_resources and self.unavailable:
            return False
        if self._waiting_for_confirmation():
            return True  # nobody may come: the stuck rule ends a headless run
        progress = self.runner.progress
        return progress is None or progress.finished

    def _waiting_for_confirmation(self) -> list[str]:
        """The maintenance steps a followed recovery plan waits for, when nothing else of it
        may happen now."""
        progress = self.runner.progress
        if self._recovering_op is None or progress is None or progress.finished:
            return []
        ready = [progress.plan.steps[i].transition for i in progress.ready_steps()]
        if not ready or any(name not in self._maintenance for name in ready):
            return []
        return ready

    def _stuck_reasons(self) -> list[str]:
        found = []
        waiting = self._waiting_for_confirmation()
        if waiting:
            found.append(f"waiting for an operator to confirm {', '.join(waiting)}")
        for run in self.intentions:
            if run.finished:
                continue
            found.append(f"{run.label} {run.state}" + (f" ({run.reason})" if run.reason else ""))
        for op, why in self.blocked.items():
            found.append(f"operation {op} blocked ({why})")
        return found

    def _next_deadline(self, until: float | None) -> float:
        now = self.now()
        deadlines = [self.defaults.tick_period]
        for name, since in self.runner.waiting.items():
            timeout = self.system.by_name[name].transition.timeout
            if timeout is not None:
                deadlines.append(since + timeout - now + 1e-6)
        for effect in self.runner.in_progress:
            timeout = self._timeout_of(effect.name)
            if timeout is not None:
                deadlines.append(effect.started + timeout - now + 1e-6)
        if until is not None:
            deadlines.append(until - now)
        return max(0.0, min(deadlines))

    def _timeout_of(self, effect: str) -> float | None:
        compiled = self.system.by_name.get(effect)
        if compiled is not None:
            return compiled.transition.timeout
        return self.model.transition(effect).timeout

    # one tick ----------------------------------------------------------------------------

    def _tick(self) -> None:
        now = self.now()
        self._heartbeats(now)
        self._check_availability(now)
        if self._livelocked and not self._updates and self._livelock_left is self.runner:
            return  # nothing new since the livelock: it would only go round again
        updates, self._updates = self._updates, {}
        if self.awaiting:
            updates = self._maintenance_seen(updates)
        before = self.runner.state
        disabled = self._switched_off_controlled()
        if self.paused is not None:
            disabled = self._all_controlled
        result = tick(self.system, self.runner, updates, now, disabled=disabled)
        self.runner = result.runner
        self._publish_tick(result, before)
        self._send_goals(result.goals)
        for taken in result.taken:
            if taken.transition in self._completion_of:
                op, variant = self._completion_of[taken.transition]
                self._operation_completed(op, variant)
        if result.timed_out:
            self._request("transitions", "effect failed: " + ", ".join(result.timed_out))
        self._check_surprises(result)
        self._check_violations(result)
        self._check_livelock(result)
        self._update_intentions()
        self._check_plan_finished()
        self._commit()

    def _publish_tick(self, result: TickResult, before: Mapping[str, Value]) -> None:
        for observed in result.observed:
            self._publish(
                ev.EffectObserved,
                effect=observed.effect,
                step=observed.step,
                seconds=observed.at - observed.started,
                in_order=observed.in_order,
                plan=self.plan_number if observed.step is not None else 0,
            )
        for taken in result.taken:
            self._publish(
                ev.TransitionTaken,
                transition=taken.transition,
                transition_kind=taken.kind.value,
                step=taken.step,
                plan=self.plan_number if taken.step is not None else 0,
            )
        for name in result.timed_out:
            self._publish(ev.EffectFailed, effect=name, timeout=self._timeout_of(name))
        for name in result.cleared:
            self._publish(ev.EffectCleared, effect=name)
        for surprise in result.unexpected:
            self._publish(
                ev.Unexpected,
                variable=surprise.variable,
                before=surprise.before,
                after=surprise.after,
            )
        changes = {n: v for n, v in result.state.items() if before[n] != v}
        if changes:
            self._publish(ev.StateChanged, changes=changes)

    def _check_surprises(self, result: TickResult) -> None:
        if self.runner.progress is None or self.problem is None:
            return
        off_plan = result.off_plan
        for name in off_plan:
            self._publish(ev.Unexpected, transition=name)
        if not (off_plan or result.unexpected):
            return
        progress = self.runner.progress
        if not plan_still_reaches(
            self.system, self.problem, progress.plan, progress.done, self.runner.state
        ):
            what = ", ".join([*off_plan, *(u.variable for u in result.unexpected)])
            self._drop_plan()
            if self._replan_storm():
                return
            self._request("transitions", f"the plan no longer reaches its goal after {what}")

    def _replan_storm(self) -> bool:
        """More than `STORM` invalidated plans at one instant: new plans keep going wrong
        the same way (a bug, or a model the planner and the runner read differently), so
        stop asking until time moves on, and say so, instead of spinning on the spot."""
        now = self.now()
        if self._storm[0] != now:
            self._storm = (now, 0)
        self._storm = (now, self._storm[1] + 1)
        if self._storm[1] == STORM:
            self._error(
                f"{STORM} plans in a row failed at {now:g} s as soon as they were followed; "
                "waiting for the next recheck",
                "",
            )
        return self._storm[1] >= STORM

    def _check_violations(self, result: TickResult) -> None:
        names = frozenset(s.name for s in result.violations)
        for name in sorted(names - self._violated):
            self._error(f"the specification {name} is violated (by the world)", name)
        if names - self._violated and self._recheck_now is not None:
            self._recheck_now.set()  # the way back: suggested by the recheck
        if names and self.runner.progress is not None and self._recovering != names:
            self._drop_plan()  # a plan made before the violation; the way back comes next
        if self._violated and not names:
            self.violation_suggestion, self._recovering = None, None
            self._request("transitions", "every specification holds again")
        self._violated = names

    def _check_livelock(self, result: TickResult) -> None:
        if result.livelock is not None and not self._livelocked:
            self._error(str(result.livelock), ", ".join(result.livelock.transitions))
            self._drop_plan()
        self._livelocked = result.livelock is not None
        self._livelock_left = self.runner if self._livelocked else None

    def _check_plan_finished(self) -> None:
        progress = self.runner.progress
        if progress is None or not progress.finished:
            return
        if self._quiet and not self._wanted() and not self._planning_busy:
            self._quiet = False
        if self._active_operations() and not self._wanted() and not self._planning_busy:
            # while a plan is computed, asking again would cancel it at every tick
            self._request("transitions", "the plan is done but operations still execute")

    # drivers -----------------------------------------------------------------------------

    def _send_goals(self, goals: Mapping[str, Value], *, instruct: bool = True) -> None:
        """Goal values to the drivers, once what they follow from is in the journal; for a
        person, also as a work instruction (`instruct`: not for the values every start
        sends)."""
        if goals:
            self._commit()
        by_driver: dict[int, dict[str, Value]] = {}
        by_resource: dict[str, dict[str, Value]] = {}
        for name, value in goals.items():
            resource = self.model.variables[name].resource
            if resource is None:
                continue
            by_resource.setdefault(resource, {})[name] = value
            driver = self._driver_of.get(resource)
            if driver is not None:
                by_driver.setdefault(id(driver), {})[name] = value
        for driver in self._drivers:
            values = by_driver.get(id(driver))
            if values:
                driver.send_goals(values)
        for resource, values in by_resource.items():
            self._publish(ev.GoalsSent, resource=resource, values=values)
            if resource in self._people and instruct:
                self._instruct(resource, values)

    def _heartbeats(self, now: float) -> None:
        if now - self._last_heartbeat >= self.defaults.availability_timeout / 5:
            self._last_heartbeat = now
            for driver in self._drivers:
                driver.heartbeat()

    def _check_availability(self, now: float) -> None:
        timeout = self.defaults.availability_timeout
        changed = False
        for resource, seen in self._last_seen.items():
            available = now - seen <= timeout
            if available == (resource not in self.unavailable):
                continue
            changed = True
            if available:
                self.unavailable.discard(resource)
            else:
                self.unavailable.add(resource)
            self._publish(ev.AvailabilityChanged, resource=resource, available=available)
            if available:
                self._forgive(resource)
        if changed:
            self._update_blocked()
            self._request("transitions", "resource availability changed")

    def _forgive(self, resource: str) -> None:
        """A resource is back: it gets its goal values again; its effects that failed
        meanwhile failed because it was away, so they are cleared; and what is in error is
        rechecked at once (`error` is only for what no plan reaches with every resource
        available)."""
        goals = {
            v.name: self.runner.state[v.name]
            for r in self.model.resources
            if r.name == resource
            for v in r.variables
            if v.kind is VarKind.GOAL
        }
        self._send_goals(goals)  # what it may have missed while away
        mine = self._resource_transitions[resource]
        cleared = [f.name for f in self.runner.failed if f.name in mine]
        if cleared:
            kept = tuple(f for f in self.runner.failed if f.name not in mine)
            self.runner = replace(self.runner, failed=kept)
            for name in cleared:
                self._publish(ev.EffectCleared, effect=name)
        if self._recheck_now is not None:
            self._recheck_now.set()

    def _switched_off_controlled(self) -> frozenset[str]:
        return frozenset().union(*(self._controlled_of[r] for r in self.unavailable))

    def _update_blocked(self) -> None:
        """Executing operations that are held, or use an unavailable resource, are blocked;
        an operation that is not executing waits for nothing."""
        for op, state in self.operation_states.items():
            missing = sorted(self._uses[op] & self.unavailable)
            why = ""
            if state == "executing" and op in self.held:
                why = f"held {self.held[op]}"
            elif state == "executing" and missing:
                why = f"waiting for {', '.join(missing)}"
            self._set_blocked(op, why)

    def _set_blocked(self, op: str, why: str) -> None:
        if self.blocked.get(op, "") == why:
            return
        if why:
            self.blocked[op] = why
        else:
            self.blocked.pop(op, None)
        self._publish(ev.OperationBlocked, operation=op, reason=why)
        if why:
            self.explain(op)

    def _resources_used(self, op_name: str) -> frozenset[str]:
        op = self.model.operation(op_name)
        names: set[str] = set()
        for variant in op.variants:
            names |= variables_of(variant.goal)
            names |= {a.target for a in variant.actions}
        return frozenset(r for n in names if (r := self.model.variables[n].resource) is not None)

    # intentions and operations -----------------------------------------------------------

    def _update_intentions(self) -> None:
        for run in self.intentions:
            if run.finished:
                continue
            if run.state == "waiting":
                pre = run.intention.pre
                if not self._may_start(run) or not (pre is None or holds(pre, self.runner.state)):
                    continue
                # its `reset:` first: the goal a previous instance reached is not this one's
                self._reset(run)
                if not holds(run.intention.goal, self.runner.state):
                    self._set_intention(run, "executing", "started")
                    self._request("operations", f"intention {run.label} started")
                    continue
            if holds(run.intention.goal, self.runner.state):
                self._set_intention(run, "done", "its goal holds")
                self._request("operations", f"intention {run.label} done")

    def _may_start(self, run: IntentionRun) -> bool:
        return not any(
            other.name == run.name and other.number < run.number and not other.finished
            for other in self.intentions
        )

    def _reset(self, run: IntentionRun) -> None:
        if not run.intention.reset:
            return
        state = dict(self.runner.state)
        changes = {}
        for name in run.intention.reset:
            initial = self.model.variables[name].initial
            if state[name] != initial:
                state[name] = changes[name] = initial
        if changes:
            self.runner = replace(self.runner, state=state)
            self._publish(ev.StateChanged, changes=changes)

    def _set_intention(self, run: IntentionRun, state: str, reason: str) -> None:
        if run.state == state and run.reason == reason:
            return
        before, run.state, run.reason, run.since = run.state, state, reason, self.now()
        if before == "waiting" and state == "executing":
            run.completed = set()
        self._publish(
            ev.IntentionChanged,
            intention=run.name,
            instance=run.number,
            before=before,
            after=state,
            reason=reason,
        )
        if state == "error":
            self.explain(run.label)

    def _set_operation(self, op: str, state: str, reason: str) -> None:
        before = self.operation_states[op]
        if before == state:
            return
        self.operation_states[op] = state
        self.operation_reasons[op] = reason
        if before == "error" and self._recovering_op == op:
            self._recovering_op = None
        self._publish(ev.OperationChanged, operation=op, before=before, after=state, reason=reason)
        if state == "error":
            self.explain(op)
        if state != "executing":
            self._set_blocked(op, "")
        elif self._uses[op] & self.unavailable or op in self.held:
            self._update_blocked()

    def _operation_completed(self, op: str, variant: str | None) -> None:
        """Its automatic transition fired: completed, planned or by hand (SEMANTICS §7)."""
        before = self.operation_states[op]
        how = "completed" if before == "executing" else f"completed while {before} (by hand)"
        outcome = f" as {variant}" if variant else ""
        self._set_operation(op, "idle", how + outcome)
        self.completed_operations[op] = self.completed_operations.get(op, 0) + 1
        for run in self.intentions:
            if run.state == "executing":
                run.completed.add(op)
        verdict = (
            Completion.UNPLANNED if self.schedule is None else self.schedule.completed(op, variant)
        )
        if verdict is Completion.AS_PLANNED and before == "executing":
            self._start_ready()
            if self._active_operations():
                self._request("transitions", f"operation {op} completed")
        else:
            why = {
                Completion.OTHER_VARIANT: f"{op} completed as {variant}, not as planned",
                Completion.UNPLANNED: f"{op} completed outside the plan",
                Completion.AS_PLANNED: f"{op} completed by hand",
            }[verdict]
            self._request("operations", why)

    def _active_operations(self) -> list[str]:
        """Executing and not blocked: what the transition planner plans for."""
        return [
            op
            for op, s in self.operation_states.items()
            if s == "executing" and op not in self.blocked
        ]

    def _follow(self, plan: OperationPlan) -> None:
        self.schedule = Schedule(plan)
        needed = set(plan.operations)
        for op, state in self.operation_states.items():
            if state == "executing" and op not in needed:
                self._set_operation(op, "idle", "no remaining plan needs it")
        self._start_ready()

    def _start_ready(self) -> None:
        if self.schedule is None:
            return
        started = []
        for index, op in self.schedule.ready_starts():
            if self.operation_states[op] != "idle" or op in self.held:
                continue
            if not holds(self.model.operation(op).pre, self.runner.state):
                self._request("operations", f"the precondition of {op} does not hold")
                return
            self.schedule.started(index)
            self._set_operation(op, "executing", "started by the operation plan")
            started.append(op)
        if started:
            self._request("transitions", "started " + ", ".join(started))

    # planning: requests ------------------------------------------------------------------

    def _request(self, level: str, reason: str) -> None:
        """Ask for a plan: `operations` (then transitions) or `transitions`. A newer request
        interrupts the one being computed."""
        if level == "operations":
            self._ops_wanted = True
        self._transitions_wanted = True
        if reason not in self._reasons:
            self._reasons.append(reason)
        if self._token is not None:
            self._token.cancel()
        if self._plan_wanted is not None:
            self._plan_wanted.set()

    def _wanted(self) -> bool:
        return self._ops_wanted or self._transitions_wanted

    def _drop_plan(self) -> None:
        self.runner = start_plan(self.system, self.runner, None)
        self.problem = None
        self.plan_number = 0

    async def _planning_loop(self) -> None:
        assert self._plan_wanted is not None
        while True:
            await self._plan_wanted.wait()
            self._plan_wanted.clear()
            self._planning_busy = True
            try:
                while self._wanted():
                    reason = "; ".join(self._reasons)
                    self._reasons = []
                    if self._ops_wanted:
                        self._ops_wanted = False
                        await self._plan_operations(reason)
                        continue
                    self._transitions_wanted = False
                    await self._plan_transitions(reason)
            finally:
                self._planning_busy = False
                self._wakeup()

    # planning: the operation level -------------------------------------------------------

    def _operation_problem(self, runs: Iterable[IntentionRun]) -> OperationProblem:
        chosen = list(runs)
        decisions = {d.name: self.runner.state[d.name] for d in self.model.decisions}
        return OperationProblem(
            decisions=decisions,
            operation_states=dict(self.operation_states),
            intention_states={r.name: r.state for r in self.intentions if not r.finished},
            completed={r.name: frozenset(r.completed) for r in chosen},
            goals={r.name: r.intention.goal for r in chosen},
            max_steps=self.defaults.max_steps,
            budget=self.defaults.plan_budget,
        )

    async def _plan_operations(self, reason: str) -> None:
        executing = [r for r in self.intentions if r.state == "executing"]
        if not executing:
            self.schedule = None
            for op, state in self.operation_states.items():
                if state == "executing":
                    self._set_operation(op, "idle", "no intention needs it")
            return
        result = await self._solve_operations(
            "operations",
            self._operation_problem(executing),
            reason,
            ", ".join(r.label for r in executing),
        )
        if result is None:
            return
        if result.status is PlanStatus.FOUND and result.plan is not None:
            self._follow(result.plan)
            return
        if len(executing) > 1:  # each alone: those without a plan go to error
            for run in executing:
                alone = await self._solve_operations(
                    "operations", self._operation_problem([run]), f"{reason}; each alone", run.label
                )
                if alone is None:
                    return
                if alone.status is not PlanStatus.FOUND:
                    self._set_intention(run, "error", f"no operation plan: {alone.reason}")
        else:
            self._set_intention(executing[0], "error", f"no operation plan: {result.reason}")
        self._request("operations", "intentions in error left out")

    async def _solve_operations(
        self, role: str, problem: OperationProblem, reason: str, subject: str
    ) -> OperationResult | None:
        planner = self._operation_planner(role)
        number = self._requested(role, reason, subject)
        result = await self._cancellable(lambda token: planner.plan(problem, token))
        if result is not None:
            steps = (
                ()
                if result.plan is None
                else tuple(
                    f"{s.kind.value} {s.operation}" + (f" ({s.variant})" if s.variant else "")
                    for s in result.plan.steps
                )
            )
            found = result.plan is not None
            self._answered(
                number,
                role,
                reason,
                subject,
                result.status,
                found,
                "operations",
                steps,
                result.seconds,
                result.reason,
            )
        return result

    # planning: the transition level ------------------------------------------------------

    def transition_problem(
        self, ops: Sequence[str], *, quiet: bool = False, everything_available: bool = False
    ) -> PlanningProblem:
        """The completion of `ops` (each variant operation by any one of its variants), with
        monotonicity, failed effects and unavailable resources switched off; with `quiet`,
        the resources no operation of `ops` uses are also brought to rest."""
        completions: set[str] = set()
        choices: list[frozenset[str]] = []
        for op in ops:
            names = self._completions[op]
            if len(names) == 1:
                completions |= names
            else:
                choices.append(names)
        written = frozenset().union(*(self._writes[op] for op in ops))
        frozen = frozenset(d.name for d in self.model.decisions) - written
        disabled = set(self.runner.failed_names)
        if not everything_available:
            for resource in self.unavailable:
                disabled |= self._resource_transitions[resource]
        goal: Expr = TRUE
        if quiet:
            used = frozenset().union(*(self._uses[op] for op in ops))
            resources = (
                None if not ops else [r.name for r in self.model.resources if r.name not in used]
            )
            goal = quiet_goal(self.system, resources=resources, disabled=disabled)
        return PlanningProblem(
            initial=self.runner.state,
            goal=goal,
            completions=frozenset(completions),
            completion_choices=tuple(choices),
            disabled=frozenset(disabled),
            frozen=frozen,
            max_steps=self.defaults.max_steps,
            budget=self.defaults.plan_budget,
            mode=Mode.FAST,
        )

    async def _plan_transitions(self, reason: str) -> None:
        if self._violated or self._livelocked:
            return
        active = self._active_operations()
        if not active and not self._quiet:
            if self._recovering_op is None:  # a recovery plan being followed stays
                self._drop_plan()
            return
        subject = ", ".join(active) if active else "quiet"
        problem = self.transition_problem(active, quiet=self._quiet)
        if not active and compile_expr(problem.goal)(self.runner.state) and self._stable(problem):
            self._quiet = False
            self._drop_plan()
            return
        result = await self._solve("transitions", problem, reason, subject)
        if result is None:
            return
        if result.status is PlanStatus.FOUND and result.plan is not None:
            self._adopt(problem, result.plan, self.plans[-1].number)
            return
        self._drop_plan()
        if not active:
            self._quiet = False
            self._error(f"no plan to a quiet state: {result.reason}", "quiet")
            return
        await self._each_alone(active, reason, result)

    def _stable(self, problem: PlanningProblem) -> bool:
        return self.system.stable(compile_expr(problem.goal), self.runner.state, problem.disabled)

    async def _each_alone(self, active: list[str], reason: str, joint: PlanResult) -> None:
        """No plan for all executing operations: plan each alone; those with no plan go to
        error (or are blocked, when a plan exists with every resource available)."""
        first_plan: tuple[PlanningProblem, Plan, int] | None = None
        failing: list[tuple[str, str]] = []
        for op in active if len(active) > 1 else []:
            problem = self.transition_problem([op])
            result = await self._solve("alone", problem, f"{reason}; each alone", op)
            if result is None:
                return
            if result.status is PlanStatus.FOUND and result.plan is not None:
                first_plan = first_plan or (problem, result.plan, self.plans[-1].number)
                continue
            failing.append((op, result.reason))
        if len(active) == 1:
            failing = [(active[0], joint.reason)]
        for op, why in failing:
            if self.unavailable:
                problem = self.transition_problem([op], everything_available=True)
                result = await self._solve("alone", problem, "is it only blocked?", op)
                if result is None:
                    return
                if result.status is PlanStatus.FOUND:
                    missing = ", ".join(sorted(self.unavailable))
                    self._set_blocked(op, f"waiting for {missing}")
                    continue
            self._set_operation(op, "error", f"no plan: {why}")
        if failing:
            self._request(
                "operations", "operations in error: " + ", ".join(op for op, _ in failing)
            )
        elif first_plan is not None:
            # each has a plan alone but not together: run them one after another
            self._adopt(*first_plan)

    def _adopt(self, problem: PlanningProblem, plan: Plan, number: int) -> None:
        if self.runner.state != problem.initial and not plan_still_reaches(
            self.system, problem, plan, frozenset(), self.runner.state
        ):
            self._request("transitions", "the world moved while the plan was computed")
            return
        self.problem = problem
        self.plan_number = number
        self._recovering_op = None
        self.runner = start_plan(self.system, self.runner, plan)
        self._wakeup()

    async def _solve(
        self, role: str, problem: PlanningProblem, reason: str, subject: str
    ) -> PlanResult | None:
        planner = self._transition_planner(role)
        number = self._requested(role, reason, subject)
        result = await self._cancellable(lambda token: planner.plan(problem, token))
        if result is not None:
            self._answered_transitions(number, role, reason, subject, result)
        return result

    def _answered_transitions(
        self, number: int, role: str, reason: str, subject: str, result: PlanResult
    ) -> None:
        steps = () if result.plan is None else result.plan.transitions
        self._answered(
            number,
            role,
            reason,
            subject,
            result.status,
            result.plan is not None,
            result.stats.mode.value,
            steps,
            result.stats.seconds,
            result.reason,
        )

    def _requested(self, role: str, reason: str, subject: str) -> int:
        number = next(self._plan_numbers)
        self._request_times[number] = self.now()
        self._publish(ev.PlanRequested, plan=number, role=role, reason=reason, subject=subject)
        return number

    def _answered(
        self,
        number: int,
        role: str,
        reason: str,
        subject: str,
        status: PlanStatus,
        has_plan: bool,
        mode: str,
        steps: tuple[str, ...],
        seconds: float,
        why: str,
    ) -> None:
        """Record a planning call's answer for the summary and publish it."""
        at = self._request_times.pop(number, self.now())
        self.plans.append(
            PlanRecord(number, role, reason, subject, status.value, len(steps), seconds, at)
        )
        common = {
            "plan": number,
            "role": role,
            "reason": reason,
            "subject": subject,
            "seconds": seconds,
        }
        if status is PlanStatus.FOUND and has_plan:
            self._publish(ev.PlanFound, mode=mode, length=len(steps), steps=steps, **common)
        else:
            self._publish(ev.PlanFailed, status=status.value, why=why, **common)

    async def _cancellable(self, call: Callable[[CancelToken], R]) -> R | None:
        """Run a planning call; None when a newer request superseded it (it was cancelled
        and its answer, if any, is stale)."""
        token = CancelToken()
        self._token = token
        self._tokens.add(token)
        try:
            result = await self._in_thread(lambda: call(token))
        finally:
            self._tokens.discard(token)
            if self._token is token:
                self._token = None
        return None if token.cancelled else result

    async def _in_thread(self, call: Callable[[], R]) -> R:
        if self._inline or self._executor is None:
            return call()
        loop = asyncio.get_running_loop()
        return await loop.run_in_executor(self._executor, call)

    # the background recheck --------------------------------------------------------------

    async def _recheck_loop(self) -> None:
        assert self._recheck_now is not None
        while True:
            with contextlib.suppress(TimeoutError):
                await asyncio.wait_for(self._recheck_now.wait(), self.defaults.recheck_period)
            self._recheck_now.clear()
            await self._recheck()

    async def _recheck(self) -> None:
        """What is in error: is there a plan again? On success it leaves error by itself."""
        if self._violated and self._maintenance:
            await self._suggest_way_back(self._violated)
        recovered = []
        for op, state in list(self.operation_states.items()):
            if state != "error":
                continue
            problem = self.transition_problem([op])
            result = await self._solve_quietly("recheck", problem)
            if result.status is PlanStatus.FOUND:
                self._set_operation(op, "idle", "a plan exists again")
                self.suggestions.pop(op, None)
                recovered.append(op)
            elif self._maintenance:
                await self._suggest(op, problem)
        for run in self.intentions:
            if run.state != "error":
                continue
            answer = await self._background(
                functools.partial(
                    self._operation_planner("recheck").plan, self._operation_problem([run])
                )
            )
            if answer.status is PlanStatus.FOUND:
                self._set_intention(run, "executing", "an operation plan exists again")
                recovered.append(run.label)
        if recovered:
            self._request("operations", "back from error: " + ", ".join(recovered))
        elif self._active_operations() and self.runner.progress is None and not self._wanted():
            self._request("transitions", "executing operations have no plan")

    async def _suggest(self, op: str, problem: PlanningProblem) -> None:
        """A recovery plan for `op` with maintenance steps: published as a suggestion when it
        is new (the same suggestion is not repeated at every recheck), and followed when
        nothing else runs: its controlled steps are taken, its maintenance steps wait for an
        operator's confirmation."""
        if self._recovering_op == op and self.runner.progress is not None:
            return  # being followed
        planner = self._recovery_planner()
        subject = f"{op} (maintenance allowed)"
        number = self._requested("recovery", f"{op} in error", subject)
        result = await self._background(lambda token: planner.plan(problem, token))
        self._answered_transitions(number, "recovery", f"{op} in error", subject, result)
        if self.operation_states.get(op) != "error":
            return
        if result.status is not PlanStatus.FOUND or result.plan is None:
            return
        plan = result.plan
        steps = [i for i, s in enumerate(plan.steps) if s.transition in self._maintenance]
        if not steps:
            return
        if not self._active_operations() and self.runner.progress is None and not self._violated:
            self.problem, self.plan_number, self._recovering_op = problem, number, op
            self.runner = start_plan(self.system, self.runner, plan)
            self._wakeup()
        depends = plan.depends_on or tuple(frozenset(range(i)) for i in range(len(plan.steps)))
        unblocks = tuple(
            tuple(
                s.transition
                for j, s in enumerate(plan.steps)
                if i in depends[j] and s.transition not in self._maintenance
            )
            for i in steps
        )
        names = tuple(plan.steps[i].transition for i in steps)
        previous = self.suggestions.get(op)
        if previous is not None and previous.steps == names:
            return
        suggestion = ev.Suggested(
            self._time_or_zero(),
            operation=op,
            steps=names,
            texts=tuple(self.model.transition(n).doc or n for n in names),
            unblocks=unblocks,
            plan=plan.transitions,
        )
        self.suggestions[op] = suggestion
        self.bus.publish(suggestion)

    async def _suggest_way_back(self, violated: frozenset[str]) -> None:
        """The world violated `violated`: a recovery plan back to a state where every
        specification holds, relaxing only those on the way; its maintenance steps are
        suggested (once for each set of violated specifications)."""
        if self._recovering == violated and self.runner.progress is not None:
            return
        specs = [s.predicate for s in self.model.all_specs if s.name in violated]
        goal = functools.reduce(lambda a, b: Binary("&&", a, b), specs)
        problem = PlanningProblem(
            initial=self.runner.state,
            goal=goal,
            disabled=frozenset(self.runner.failed_names),
            frozen=frozenset(d.name for d in self.model.decisions),
            max_steps=self.defaults.max_steps,
            budget=self.defaults.plan_budget,
            mode=Mode.FAST,
        )
        subject = "specifications " + ", ".join(sorted(violated))
        number = self._requested("recovery", "the world violated specifications", subject)
        result = await self._background(
            lambda token: self._violation_planner(violated).plan(problem, token)
        )
        self._answered_transitions(
            number, "recovery", "the world violated specifications", subject, result
        )
        if self._violated != violated or result.plan is None:
            return
        plan = result.plan
        # its controlled steps run (nothing else does while a specification is violated),
        # its maintenance steps wait for an operator's confirmation
        self.problem, self.plan_number, self._recovering = problem, number, violated
        self.runner = start_plan(self.system, self.runner, plan)
        self._wakeup()
        names = tuple(s.transition for s in plan.steps if s.transition in self._maintenance)
        previous = self.violation_suggestion
        if not names or (previous is not None and previous.steps == names):
            return
        suggestion = ev.Suggested(
            self._time_or_zero(),
            steps=names,
            texts=tuple(self.model.transition(n).doc or n for n in names),
            unblocks=tuple(() for _ in names),
            plan=plan.transitions,
            violated=tuple(sorted(violated)),
        )
        self.violation_suggestion = suggestion
        self.bus.publish(suggestion)

    def _violation_planner(self, violated: frozenset[str]) -> Planner:
        """The planner of the model without `violated`, built in the worker that needs it."""
        with self._locks["transitions:recovery"]:
            planner = self._violation_planners.get(violated)
            if planner is None:
                model = relaxed_model(self.model, violated)
                planner = self._violation_planners[violated] = self._transition_factory(model)
                planner.prepare()
            return planner

    def _recovery_planner(self) -> Planner:
        if self._recovery_model is None:
            self._recovery_model = recovery_model(self.model)
        return _built(
            self._planners,
            "recovery",
            self._transition_factory,
            self._recovery_model,
            self._locks["transitions:recovery"],
        )

    async def _solve_quietly(self, role: str, problem: PlanningProblem) -> PlanResult:
        planner = self._transition_planner(role)
        return await self._background(lambda token: planner.plan(problem, token))

    async def _background(self, call: Callable[[CancelToken], R]) -> R:
        """A planning call no newer request interrupts (the recheck's)."""
        token = CancelToken()
        self._tokens.add(token)
        try:
            return await self._in_thread(lambda: call(token))
        finally:
            self._tokens.discard(token)

    # small things ------------------------------------------------------------------------

    def _error(self, message: str, subject: str) -> None:
        self.errors.append(message)
        self._publish(ev.EngineError, message=message, subject=subject)

    def _publish(self, kind: type[ev.Event], **fields: object) -> None:
        self.bus.publish(kind(self._time_or_zero(), **fields))

    def _time_or_zero(self) -> float:
        return 0.0 if self._loop is None else self._loop.time() - self._t0

    def _wakeup(self) -> None:
        if self._wake is not None:
            self._wake.set()


P = TypeVar("P", Planner, OperationPlanner)


def _built(
    cache: dict[str, P],
    role: str,
    factory: Callable[[Model], P],
    model: Model,
    lock: threading.Lock,
) -> P:
    """The role's planner, built and prepared by whichever thread needs it first."""
    with lock:
        planner = cache.get(role)
        if planner is None:
            planner = cache[role] = factory(model)
            planner.prepare()
        return planner
