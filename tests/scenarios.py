"""Running a whole cell in virtual time, for the scenario tests.

`run_scenario` runs the engine against the discrete plant on a looptime loop with inline
planning, records every event and every state the controller passes through, and checks
each of those states against every resource specification (a violation is a test failure
with the state and the specification named, not just a flag).
"""

from __future__ import annotations

import asyncio
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

from seqplan.backends.guards import guarded
from seqplan.domains import Value
from seqplan.loader import load_model, load_model_text
from seqplan.model import Model
from seqplan.runtime import events as ev
from seqplan.runtime.clock import virtual_event_loop
from seqplan.runtime.command_script import load_commands_text
from seqplan.runtime.discrete_plant import DiscretePlant
from seqplan.runtime.engine import Engine, Summary
from seqplan.runtime.faults import load_faults_text
from seqplan.system import System
from seqplan.tui.run import build_engine

Action = Callable[[Engine], object]

PRESS = """
model: out_of_order
resources:
  press:
    goal: {on: bool = false}
    measured: {x: bool = false, y: bool = false}
    controlled: {start: "!on / on := true", stop: "on / on := false"}
    effects:
      first: {do: "on && !x / x := true", timeout: 5s}
      second: {do: "on && !y / y := true", timeout: 5s}
    specs:
      together: "!(x && !y && !on) && !(y && !x && !on)"
decisions:
  done: bool = false
operations:
  press_it: {pre: "!done", goal: "press.x && press.y", effects: "done := true"}
intentions:
  go: {goal: "done", start: true}
"""
"""A press with two effects that the plan orders through a specification (each of `x` and
`y` alone is allowed only while it runs), so the world can take them in the other order."""


@dataclass
class Scenario:
    engine: Engine
    plant: DiscretePlant
    summary: Summary
    events: list[ev.Event]
    states: list[Mapping[str, Value]]
    violations: list[tuple[float, str]] = field(default_factory=list)

    def of(self, kind: type[ev.Event]) -> list[ev.Event]:
        return [e for e in self.events if isinstance(e, kind)]

    def kinds(self) -> list[str]:
        return [e.kind for e in self.events]

    @property
    def final(self) -> Mapping[str, Value]:
        return self.engine.runner.state

    def operation_changes(self, operation: str) -> list[tuple[str, str]]:
        return [
            (e.before, e.after)
            for e in self.of(ev.OperationChanged)
            if isinstance(e, ev.OperationChanged) and e.operation == operation
        ]

    def intention_states(self, name: str) -> list[str]:
        return [
            e.after
            for e in self.of(ev.IntentionChanged)
            if isinstance(e, ev.IntentionChanged) and e.intention == name
        ]


def model_from(path_or_text: str) -> Model:
    if "\n" in path_or_text:
        return load_model_text(path_or_text, "<scenario>")
    return load_model(path_or_text)


def run_scenario(
    model: Model,
    *,
    intents: Sequence[str] = (),
    faults: str = "",
    commands: str = "",
    actions: Sequence[tuple[float, Action]] = (),
    until: float | None = 600.0,
    seed: int = 0,
    extract: bool = True,
) -> Scenario:
    """Run `model` (guards are extracted here) with the intentions `intents` (default: the
    model's `start: true` ones), the fault script text `faults`, the command script text
    `commands` and engine calls at given times (`actions`), in virtual time. With
    `extract=False` the model is taken as already guarded (a large model's guards, extracted
    once for several tests)."""
    if extract:
        model = guarded(model)
    script = load_faults_text(faults, model, "<faults>") if faults else None
    engine, plant = build_engine(model, (), script, seed=seed, virtual=True)
    if commands:
        load_commands_text(commands, model, "<commands>").attach(engine)
    recorded: list[ev.Event] = []
    system = System(model)
    states: list[Mapping[str, Value]] = []
    violations: list[tuple[float, str]] = []
    current = dict(engine.runner.state)

    def record(event: ev.Event) -> None:
        recorded.append(event)
        if isinstance(event, ev.StateChanged):
            current.update(event.changes)
            states.append(dict(current))
            for spec in system.violated_specs(current):
                violations.append((event.at, spec.name))

    engine.bus.listen(record)
    for name in intents:
        engine.start_intention(name)

    async def main() -> Summary:
        loop = asyncio.get_running_loop()
        for at, action in actions:
            loop.call_later(at, action, engine)
        return await engine.run(until=until)

    loop = virtual_event_loop()
    with asyncio.Runner(loop_factory=lambda: loop) as runner:
        summary = runner.run(main())
    return Scenario(engine, plant, summary, recorded, states, violations)
