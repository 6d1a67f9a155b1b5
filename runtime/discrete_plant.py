"""A plant without physics that runs any model: the model's effects are the world.

The plant keeps a state of its own (what the world is), takes the goal values the engine
sends, and lets each enabled effect with a timeout happen after a delay (fixed or random
from a seed, always below the effect's timeout), applying all its writes to its own state
and reporting the measured ones. Effect guards may read the controller's memory (estimated
and decision variables, which no device has): a plant that runs beside an engine `follow`s
its state and reads that memory from it; alone (served over a network), it mirrors the
writes of automatic transitions to estimated variables itself (never their goal writes:
those are the controller's), and those of the controlled step each command it receives is.
A fault script can drop, delay or perform effects, freeze a resource and change measured
values by itself.

It serves every resource of the model through one driver; it runs on asyncio timers alone,
so it goes as fast as virtual time lets it.
"""

from __future__ import annotations

import asyncio
import random
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from seqplan.domains import Value
from seqplan.model import Model, TransitionKind, VarKind
from seqplan.runtime.drivers import ControllerLink
from seqplan.runtime.faults import Fault, FaultScript
from seqplan.runtime.journal import Memory
from seqplan.semantics import evaluate, holds
from seqplan.system import CompiledTransition, System

SAFETY = 0.8
"""A delay is at most this share of the effect's timeout: the plant is not the fault."""


@dataclass
class _Pending:
    handle: asyncio.TimerHandle
    due: float


class DiscretePlant:
    """The `Driver` of every resource of a model; see the module docstring."""

    def __init__(self, model: Model, script: FaultScript | None = None, *, seed: int = 0) -> None:
        self.model = model
        self.script = script or FaultScript()
        self.resources = tuple(r.name for r in model.resources)
        self.system = System(model, spontaneous=True)
        self.state: dict[str, Value] = dict(model.initial_state())
        self.stopped_by_controller = False
        """Whether the engine said goodbye (`stop(controller_leaving=True)`)."""
        self.fired: list[Fault] = []
        """Faults that have fired, in order (for tests and the summary)."""
        self._random = random.Random(seed)
        self._link: ControllerLink | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        self._t0 = 0.0
        self._pending: dict[str, _Pending] = {}
        self._dropped: dict[str, float | None] = {}
        """Effect → until when it is dropped (None: for good)."""
        self._extra: dict[str, float] = {}
        self._frozen: dict[str, float | None] = {}
        self._waiting_faults = [f for f in self.script.faults]
        self._controller_seen = 0.0
        self._lost_applied = False
        self._timers: list[asyncio.TimerHandle] = []
        self._heartbeat: asyncio.Handle | None = None
        self._memory: Callable[[], Mapping[str, Value]] | None = None
        self._effects = tuple(t for t in self.system.transitions if t.kind is TransitionKind.EFFECT)
        self._mirrored = tuple(
            t for t in self.system.transitions if t.kind is TransitionKind.AUTOMATIC
        )
        self._derive_commanded()

    def _derive_commanded(self) -> None:
        self._kinds = {n: v.kind for n, v in self.model.variables.items()}
        self._commanded = tuple(
            t
            for t in self.system.transitions
            if t.kind is TransitionKind.CONTROLLED
            and any(self._kinds[w] is VarKind.ESTIMATED for w in t.transition.writes)
        )

    def change_model(self, model: Model) -> None:
        """The engine runs a changed model (SEMANTICS §11): the simulated world gets its new
        resources and variables (at their initial values) and loses the removed ones."""
        self.model = model
        self.resources = tuple(r.name for r in model.resources)
        self.system = System(model, spontaneous=True)
        self.state = {
            n: self.state[n] if n in self.state and v.domain.contains(self.state[n]) else v.initial
            for n, v in model.variables.items()
        }
        self._effects = tuple(t for t in self.system.transitions if t.kind is TransitionKind.EFFECT)
        self._mirrored = tuple(
            t for t in self.system.transitions if t.kind is TransitionKind.AUTOMATIC
        )
        self._derive_commanded()
        for name in [n for n in self._pending if n not in self.system.by_name]:
            self._cancel_pending(name)
        if self._link is not None:
            self._link.report(self._measured())
            for resource in self.resources:
                self._link.alive(resource)
            self._after_change()

    def restore(self, memory: Memory) -> None:
        """Before it starts: the world as the journal last saw it (a simulated world dies
        with its process; a real cell simply still is where it was)."""
        for name, value in {**memory.measured, **memory.values}.items():
            if name in self.state and self.model.variables[name].domain.contains(value):
                self.state[name] = value

    def follow(self, memory: Callable[[], Mapping[str, Value]]) -> Callable[[object], None]:
        """Read the controller's estimated and decision variables from `memory` (the engine's
        state); returns a bus listener that re-evaluates the effects when that memory
        changes (`engine.bus.listen(plant.follow(lambda: engine.runner.state))`), and plays
        the person who confirmed a maintenance step: its measured writes happen after the
        default delay (`command` events, `confirm` accepted), and the person whose work was
        acknowledged (`ack`: it is done in the world at once)."""
        self._memory = memory
        remembered = {
            n
            for n, v in self.model.variables.items()
            if v.kind in (VarKind.ESTIMATED, VarKind.DECISION)
        }

        def listener(event: object) -> None:
            changes = getattr(event, "changes", None)
            if self._link is not None and changes and remembered & set(changes):
                self._after_change()
            command = getattr(event, "command", "")
            if not getattr(event, "accepted", False) or self._loop is None:
                return
            name = str(getattr(event, "target", ""))
            if command == "confirm":  # the person does it now
                self._loop.call_later(self.script.delays.default, self._maintain, name)
            elif command == "ack":  # the person has done it
                self._maintain(name)

        return listener

    def _maintain(self, name: str) -> None:
        """A person does a maintenance step or their work in the world: its measured
        writes."""
        transition = self.model.transition(name)
        view = self._view()
        changed = {
            a.target: value
            for a in transition.actions
            if a.value is not None
            and self.model.variables[a.target].kind is VarKind.MEASURED
            and (value := evaluate(a.value, view)) != self.state[a.target]
        }
        if changed:
            self.state.update(changed)
            self._report(changed)
            self._after_change()

    def _view(self) -> dict[str, Value]:
        """The world as the effects' guards see it: the plant's state, with the controller's
        memory where the plant follows an engine."""
        if self._memory is None:
            return self.state
        view = dict(self.state)
        memory = self._memory()
        for name, variable in self.model.variables.items():
            if variable.kind in (VarKind.ESTIMATED, VarKind.DECISION):
                view[name] = memory[name]
        return view

    # the driver protocol -----------------------------------------------------------------

    async def start(self, link: ControllerLink) -> None:
        self._link = link
        self._loop = asyncio.get_running_loop()
        self._t0 = self._loop.time()
        self._controller_seen = 0.0
        link.report(self._measured())
        for resource in self.resources:
            link.alive(resource)
        for fault in self._waiting_faults:
            if fault.at is not None:
                self._timers.append(self._loop.call_later(fault.at, self._fire, fault))
        self._heartbeat = self._loop.call_soon(self._heartbeat_loop)
        self._after_change()

    def send_goals(self, values: Mapping[str, Value]) -> None:
        before = dict(self.state)
        changed: dict[str, Value] = {}
        for name, value in values.items():
            resource = self.model.variables[name].resource
            if resource is not None and self._is_frozen(resource):
                continue
            if self.state[name] != value:
                self.state[name] = value
                changed[name] = value
        if changed:
            if self._memory is None:
                self._infer_memory(before, changed)
            self._after_change()

    def _infer_memory(self, before: Mapping[str, Value], changed: Mapping[str, Value]) -> None:
        """Alone, the plant cannot read the controller's memory (a plant served over the
        network): a command it receives is the controller taking a controlled step, so the
        step whose goal writes these are, enabled before them, writes its estimated
        variables here too (a robot knows it was sent moving)."""
        by_resource: dict[str | None, dict[str, Value]] = {}
        for name, value in changed.items():
            by_resource.setdefault(self.model.variables[name].resource, {})[name] = value
        for commands in by_resource.values():
            step = self._step_of(before, commands)
            if step is not None:
                self.state.update(step)

    def _step_of(
        self, before: Mapping[str, Value], commands: Mapping[str, Value]
    ) -> dict[str, Value] | None:
        """The estimated writes of the controlled step that `commands` (one resource's new
        goal values) are, or None when no step enabled in `before` writes them."""
        for t in self._commanded:
            goals = {w for w in t.transition.writes if self._kinds[w] is VarKind.GOAL}
            if not commands.keys() <= goals:
                continue
            for after in self.system.successors(t, before, unforbidden=False):
                if all(after[n] == v for n, v in commands.items()):
                    return {
                        w: after[w]
                        for w in t.transition.writes
                        if self._kinds[w] is VarKind.ESTIMATED
                    }
        return None

    def heartbeat(self) -> None:
        self._controller_seen = self._now()
        self._lost_applied = False

    async def stop(self, *, controller_leaving: bool) -> None:
        self.stopped_by_controller = controller_leaving
        if controller_leaving:
            self._controller_lost()
        for timer in self._timers:
            timer.cancel()
        if self._heartbeat is not None:
            self._heartbeat.cancel()
        for pending in self._pending.values():
            pending.handle.cancel()
        self._pending.clear()
        self._link = None

    # the world ---------------------------------------------------------------------------

    def _now(self) -> float:
        return 0.0 if self._loop is None else self._loop.time() - self._t0

    def _measured(self) -> dict[str, Value]:
        return {
            n: v for n, v in self.state.items() if self.model.variables[n].kind is VarKind.MEASURED
        }

    def _is_frozen(self, resource: str) -> bool:
        if resource not in self._frozen:
            return False
        until = self._frozen[resource]
        if until is not None and self._now() >= until:
            del self._frozen[resource]
            return False
        return True

    def _is_dropped(self, effect: str) -> bool:
        if effect not in self._dropped:
            return False
        until = self._dropped[effect]
        if until is not None and self._now() >= until:
            del self._dropped[effect]
            return False
        return True

    def _after_change(self) -> None:
        """Mirror the controller's memory, fire conditional faults, (re)schedule effects."""
        if self._memory is None:
            self._mirror()
        view = self._view()
        for fault in list(self._waiting_faults):
            if fault.when is not None and holds(fault.when, view):
                self._fire(fault)
        view = self._view()
        for effect in self._effects:
            self._schedule(effect, view)

    def _mirror(self) -> None:
        for _ in range(self.model.defaults.livelock_bound):
            moved = False
            for t in self._mirrored:
                for after in self.system.successors(t, self.state):
                    writes = {
                        n: after[n]
                        for n in t.transition.writes
                        if self.model.variables[n].kind is not VarKind.GOAL
                        and after[n] != self.state[n]
                    }
                    if writes:
                        self.state.update(writes)
                        moved = True
                    break
            if not moved:
                return

    def _schedule(self, effect: CompiledTransition, view: Mapping[str, Value]) -> None:
        name = effect.name
        enabled = self.system.enabled(effect, view)
        pending = self._pending.get(name)
        if not enabled or effect.transition.timeout is None or self._is_dropped(name):
            if pending is not None:
                pending.handle.cancel()
                del self._pending[name]
            return
        resource = effect.transition.resource
        if pending is not None or (resource is not None and self._is_frozen(resource)):
            return
        assert self._loop is not None
        delay = self._delay(name, effect.transition.timeout) + self._extra.pop(name, 0.0)
        handle = self._loop.call_later(delay, self._happen, name)
        self._pending[name] = _Pending(handle, self._now() + delay)

    def _delay(self, name: str, timeout: float) -> float:
        delays = self.script.delays
        base = delays.effects.get(name, delays.default)
        if delays.jitter:
            base *= 1 + self._random.uniform(-delays.jitter, delays.jitter)
        return min(base, SAFETY * timeout)

    def _happen(self, name: str, *, forced: bool = False) -> None:
        self._pending.pop(name, None)
        effect = self.system.by_name[name]
        resource = effect.transition.resource
        if not forced and (self._is_dropped(name) or (resource and self._is_frozen(resource))):
            return
        view = self._view()
        options = list(self.system.successors(effect, view))
        if not options:
            return
        after = options[0] if len(options) == 1 else self._random.choice(options)
        changed = {n: v for n, v in after.items() if view[n] != v}
        self.state.update(changed)
        self._report(changed)
        self._after_change()

    def _report(self, changed: Mapping[str, Value]) -> None:
        if self._link is None:
            return
        measured = {
            n: v
            for n, v in changed.items()
            if self.model.variables[n].kind is VarKind.MEASURED
            and not self._is_frozen(self.model.variables[n].resource or "")
        }
        if measured:
            self._link.report(measured)

    def inject(self, fault: Fault) -> None:
        """Fire a fault now, as if a script's line had come due (the dashboard's menu)."""
        self._waiting_faults.append(fault)
        self._fire(fault)

    def _fire(self, fault: Fault) -> None:
        if fault not in self._waiting_faults:
            return
        self._waiting_faults.remove(fault)
        self.fired.append(fault)
        now = self._now()
        until = None if fault.seconds is None else now + fault.seconds
        if fault.action == "drop":
            self._dropped[fault.target] = until
            self._cancel_pending(fault.target)
            if until is not None:
                self._later(fault.seconds or 0.0)
        elif fault.action == "delay":
            self._extra[fault.target] = fault.seconds or 0.0
            if self._cancel_pending(fault.target):
                self._schedule(self.system.by_name[fault.target], self._view())
        elif fault.action == "freeze":
            self._frozen[fault.target] = until
            for effect in self._effects:
                if effect.transition.resource == fault.target:
                    self._cancel_pending(effect.name)
            if until is not None:
                self._later(fault.seconds or 0.0, thaw=fault.target)
        elif fault.action == "set":
            changed = {n: v for n, v in fault.values.items() if self.state[n] != v}
            self.state.update(changed)
            self._report(changed)
            self._after_change()
        elif fault.action == "do":
            self._happen(fault.target, forced=True)

    def _cancel_pending(self, name: str) -> bool:
        pending = self._pending.pop(name, None)
        if pending is not None:
            pending.handle.cancel()
        return pending is not None

    def _later(self, seconds: float, thaw: str | None = None) -> None:
        assert self._loop is not None

        def again() -> None:
            if thaw is not None and self._link is not None and not self._is_frozen(thaw):
                self._link.report(
                    {
                        v.name: self.state[v.name]
                        for r in self.model.resources
                        if r.name == thaw
                        for v in r.variables
                        if v.kind is VarKind.MEASURED
                    }
                )
            self._after_change()

        self._timers.append(self._loop.call_later(seconds + 1e-6, again))

    def _heartbeat_loop(self) -> None:
        """Each resource that is not frozen says it is alive; a resource that has not heard
        the controller for the availability timeout takes its controller-lost values."""
        if self._link is None or self._loop is None:
            return
        for resource in self.resources:
            if not self._is_frozen(resource):
                self._link.alive(resource)
        timeout = self.model.defaults.availability_timeout
        if not self._lost_applied and self._now() - self._controller_seen > timeout:
            self._controller_lost()
        self._heartbeat = self._loop.call_later(timeout / 5, self._heartbeat_loop)

    def controller_gone(self) -> None:
        """The controller said it left, or its will said it was lost (over a network): its
        controller-lost values now, not only after the availability timeout."""
        self._controller_lost()

    def _controller_lost(self) -> None:
        self._lost_applied = True
        changed = False
        for resource in self.model.resources:
            for name, value in resource.controller_lost:
                if self.state[name] != value:
                    self.state[name] = value
                    changed = True
        if changed and self._link is not None:
            self._after_change()
