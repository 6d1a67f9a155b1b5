"""The plant2d drivers: one `Driver` per resource, all on one `World` stepped by one timer.

`Plant2D` owns the world and steps it on the event loop's clock alone (`loop.call_at`;
`loop.time()` is the only clock), catching up to the loop's time at each frame, so a run on
virtual time goes as fast as the computer allows and a run on real time keeps pace with the
wall. After each frame the measured signals are read and what changed is reported, per
resource, by that resource's driver; each driver says its resource is alive and keeps its
own view of the controller's heartbeat: a resource that hears none for the availability
timeout takes its model's `controller_lost` values (as `runtime.discrete_plant` does).

A person's resource (`operator: true`) is played by the world's operator agent: its goal
values are instructions, which the agent carries out by walking and working. The model's
estimated and decision variables are never the plant's: it reads them only from the
controller (`follow`), for the conditions of fault scripts.
"""

from __future__ import annotations

import asyncio
import functools
import math
from collections.abc import Callable, Mapping

from seqplan.domains import Value
from seqplan.model import Model, VarKind
from seqplan.plant2d.faults import PlantFaultScript
from seqplan.plant2d.layout import Binding, Layout, check_model
from seqplan.plant2d.world import World
from seqplan.runtime import events as ev
from seqplan.runtime.drivers import ControllerLink
from seqplan.runtime.faults import Fault
from seqplan.semantics import evaluate, holds

FRAME_STEPS = 4
"""Physics steps per frame (at 1/120 s: 30 frames a second)."""
BY_HAND = 2.0
"""Seconds a person takes for a confirmed maintenance step."""


class Plant2D:
    """The world and the drivers of every resource its layout serves."""

    def __init__(
        self,
        model: Model,
        layout: Layout,
        script: PlantFaultScript | None = None,
        *,
        seed: int = 0,
    ) -> None:
        check_model(layout, model)
        self.model = model
        self.layout = layout
        self.world = World(layout, seed=seed)
        self.script = script or PlantFaultScript()
        self.fired: list[Fault] = []
        self._waiting = list(self.script.faults)
        self._undo: list[tuple[float, Callable[[], None]]] = []
        self._bindings: dict[str, list[Binding]] = {}
        for binding in layout.bindings:
            self._bindings.setdefault(binding.variable.split(".", 1)[0], []).append(binding)
        self.drivers = [
            ResourceDriver(self, r.name) for r in model.resources if r.name in self._bindings
        ]
        self._by_resource = {d.resource: d for d in self.drivers}
        self._components = {
            r: {b.signal.split(".", 1)[0] for b in bs} for r, bs in self._bindings.items()
        }
        self._reported: dict[str, Value] = {}
        self._link: ControllerLink | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        self._t0 = 0.0
        self._timer: asyncio.Handle | None = None
        self._running = 0
        self._memory: Callable[[], Mapping[str, Value]] | None = None
        self._transitions = {t.name: t for t in model.all_transitions}
        self.crashed: Exception | None = None
        self.on_crash: Callable[[Exception], None] | None = None
        """Told when stepping the world raised (a bug): the CLI stops the engine."""
        self.on_frame: Callable[[World], None] | None = None
        """Told after each frame stepped (`plant2d.recording` keeps pictures of the run)."""

    @property
    def resources(self) -> tuple[str, ...]:
        return tuple(d.resource for d in self.drivers)

    def follow(self, memory: Callable[[], Mapping[str, Value]]) -> Callable[[object], None]:
        """Read the controller's memory (for `when:` conditions of faults); returns a bus
        listener (`engine.bus.listen(plant.follow(lambda: engine.runner.state))`) through
        which the operator agent reads its work instructions: the work the plan expects
        comes first (the bolts it names, in its order)."""
        self._memory = memory
        people = {
            b.variable.split(".", 1)[0]: b.signal.split(".", 1)[0]
            for b in self.layout.bindings
            if b.signal.split(".", 1)[0] in self.world.people and b.goal
        }

        def listener(event: object) -> None:
            if isinstance(event, ev.CommandAnswered) and event.accepted and self._loop:
                if event.command == "confirm":  # the person does it now: it takes a while
                    self._loop.call_later(BY_HAND, self._by_hand, event.target)
                elif event.command == "ack":  # the person has done it
                    self._by_hand(event.target)
            if isinstance(event, ev.WorkInstruction) and event.resource in people:
                bolts = [
                    binding.signal.split(".", 1)[1]
                    for name in event.expected
                    if name in self._transitions
                    for action in self._transitions[name].actions
                    if (binding := self.layout.by_variable.get(action.target)) is not None
                ]
                self.world.instructed(people[event.resource], bolts)

        return listener

    # what the drivers share ------------------------------------------------------------

    def now(self) -> float:
        return 0.0 if self._loop is None else self._loop.time() - self._t0

    def values(self, resource: str | None = None) -> dict[str, Value]:
        """The measured variables (of `resource`, or all) as the world shows them now."""
        signals = self.world.read()
        return {
            b.variable: signals[b.signal]
            for r, bindings in self._bindings.items()
            if resource is None or r == resource
            for b in bindings
            if not b.goal and b.signal in signals
        }

    def command(self, values: Mapping[str, Value]) -> None:
        for name, value in values.items():
            binding = self.layout.by_variable.get(name)
            if binding is not None and binding.goal:
                self.world.command(binding.signal, value)

    def attach(self, link: ControllerLink) -> None:
        self._running += 1
        if self._link is not None:
            return
        self._link = link
        self._loop = asyncio.get_running_loop()
        self._t0 = self._loop.time()
        self._reported = self.values()
        for fault in self._waiting:
            if fault.at == 0.0:
                self._fire(fault)
        self._timer = self._loop.call_soon(self._frame)

    def detach(self) -> None:
        self._running -= 1
        if self._running <= 0:
            if self._timer is not None:
                self._timer.cancel()
            self._link = None

    def _frame(self) -> None:
        """One frame (`_step`); a bug in the world stops the run instead of leaving every
        resource silent (the loop's handler shows the traceback)."""
        try:
            self._step()
        except Exception as error:
            self.crashed = error
            if self.on_crash is not None:
                self.on_crash(error)
            raise

    def _step(self) -> None:
        """Step the world up to the loop's time, report what changed, fire faults, beat."""
        if self._link is None or self._loop is None:
            return
        due = int((self._loop.time() - self._t0) / self.world.dt + 1e-9)
        behind = min(due - self.world.steps, int(10 / self.world.dt))
        if behind > 0:
            self.world.step(behind)
        now = self.world.time
        for at, undo in [u for u in self._undo if u[0] <= now]:
            self._undo.remove((at, undo))
            undo()
        current = self.values()
        view: dict[str, Value] | None = None
        for fault in list(self._waiting):
            if fault.at is not None and fault.at <= now:
                self._fire(fault)
            elif fault.when is not None:
                if view is None:
                    view = self._view(current)
                if holds(fault.when, view):
                    self._fire(fault)
        current = self.values()
        changed = {n: v for n, v in current.items() if self._reported.get(n) != v}
        for driver in self.drivers:
            driver.frame(changed, now)
        if self.on_frame is not None:
            self.on_frame(self.world)
        nxt = self._t0 + (self.world.steps + FRAME_STEPS) * self.world.dt
        self._timer = self._loop.call_at(nxt, self._frame)

    def _view(self, measured: Mapping[str, Value]) -> dict[str, Value]:
        view: dict[str, Value] = {n: v.initial for n, v in self.model.variables.items()}
        if self._memory is not None:
            view.update(self._memory())
        view.update(measured)
        return view

    def reported(self, values: Mapping[str, Value]) -> None:
        self._reported.update(values)

    def _by_hand(self, name: str) -> None:
        """A person does a maintenance step or their work in the world: each of its measured
        writes that the world knows how to make by hand."""
        transition = self._transitions.get(name)
        if transition is None:
            return
        view = self._view(self.values())
        for action in transition.actions:
            binding = self.layout.by_variable.get(action.target)
            if binding is None or binding.goal or action.value is None:
                continue
            self.world.by_hand(binding.signal, evaluate(action.value, view))

    # faults ------------------------------------------------------------------------------

    def _later(self, seconds: float | None, undo: Callable[[], None]) -> None:
        if seconds is not None:
            self._undo.append((self.world.time + seconds, undo))

    def inject(self, fault: Fault) -> None:
        """Fire a fault now, as if a script's line had come due (the dashboard's menu)."""
        self._waiting.append(fault)
        self._fire(fault)

    def _fire(self, fault: Fault) -> None:
        if fault not in self._waiting:
            return
        self._waiting.remove(fault)
        self.fired.append(fault)
        world, target, seconds = self.world, fault.target, fault.seconds
        if fault.action == "lift":
            world.lift(target)
        elif fault.action == "jam":
            world.jam(target)
            self._later(seconds, lambda: world.jam(target, False))
        elif fault.action == "drop_tool":
            world.drop_tool(target)
        elif fault.action == "stick":
            for name, value in fault.values.items():
                signal = self.layout.by_variable[name].signal
                world.stick(signal, value)
                self._later(seconds, functools.partial(world.stick, signal, None))
        elif fault.action == "block":
            person = next(iter(world.people))
            world.block(person, target, seconds if seconds is not None else 1e9)
        elif fault.action == "work":
            world.work(next(iter(world.people)), target)
        elif fault.action in ("freeze", "disconnect"):
            driver = self._by_resource[target]
            driver.cut(physical=fault.action == "freeze")
            self._later(seconds, driver.mend)

    def freeze_components(self, resource: str, frozen: bool) -> None:
        for component in self._components.get(resource, ()):
            self.world.freeze(component, frozen)


class ResourceDriver:
    """The `Driver` of one resource of the plant (see the module docstring)."""

    def __init__(self, plant: Plant2D, resource: str) -> None:
        self.plant = plant
        self.resource = resource
        self.resources: tuple[str, ...] = (resource,)
        found = next(r for r in plant.model.resources if r.name == resource)
        self._lost = dict(found.controller_lost)
        self._measured = {v.name for v in found.variables if v.kind is VarKind.MEASURED}
        self._link: ControllerLink | None = None
        self._controller_seen = 0.0
        self._lost_applied = False
        self._last_alive = -math.inf
        self.cut_off = False
        """No heartbeat, no readings, no goals (a frozen or disconnected resource)."""
        self.frozen = False
        """Cut off because the device hangs (not only its cable)."""
        self.stopped_by_controller = False
        self.lost_count = 0
        """How often it took its controller-lost values (for tests)."""

    async def start(self, link: ControllerLink) -> None:
        self._link = link
        self.plant.attach(link)
        self._controller_seen = self.plant.now()
        values = self.plant.values(self.resource)
        link.report(values)
        self.plant.reported(values)
        link.alive(self.resource)
        self._last_alive = self.plant.now()

    def send_goals(self, values: Mapping[str, Value]) -> None:
        if not self.cut_off:
            self.plant.command(values)

    def heartbeat(self) -> None:
        if not self.cut_off:
            self._controller_seen = self.plant.now()
            self._lost_applied = False

    async def stop(self, *, controller_leaving: bool) -> None:
        self.stopped_by_controller = controller_leaving
        if controller_leaving:
            self._controller_lost()
        self._link = None
        self.plant.detach()

    def frame(self, changed: Mapping[str, Value], now: float) -> None:
        """After a frame: report this resource's changes, say it is alive, watch the
        controller's heartbeat."""
        if self._link is None:
            return
        timeout = self.plant.model.defaults.availability_timeout
        if not self._lost_applied and now - self._controller_seen > timeout:
            self._controller_lost()
        if self.cut_off:
            return
        mine = {n: v for n, v in changed.items() if n in self._measured}
        if mine:
            self._link.report(mine)
            self.plant.reported(mine)
        if now - self._last_alive >= timeout / 5:
            self._link.alive(self.resource)
            self._last_alive = now

    def cut(self, *, physical: bool) -> None:
        """Freeze (the device hangs where it is) or disconnect (its cable is cut)."""
        self.cut_off = True
        self.frozen = physical
        if physical:
            self.plant.freeze_components(self.resource, True)

    def mend(self) -> None:
        """Back: everything it measures is reported again, and it says it is alive."""
        self.cut_off = self.frozen = False
        self.plant.freeze_components(self.resource, False)
        if self._link is not None:
            values = self.plant.values(self.resource)
            self._link.report(values)
            self.plant.reported(values)
            self._link.alive(self.resource)
            self._last_alive = self.plant.now()

    def _controller_lost(self) -> None:
        """The resource takes its controller-lost goal values by itself."""
        self._lost_applied = True
        self.lost_count += 1
        if self._lost and not self.frozen:  # a hung device does nothing by itself
            self.plant.command(self._lost)
