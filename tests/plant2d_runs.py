"""Running a cell on the plant2d physics in virtual time, for the plant2d tests: the engine,
the plant and its world, every event, and the states the controller passed through, each
checked against every resource specification."""

from __future__ import annotations

import asyncio
import functools
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from seqplan.backends.guards import guarded
from seqplan.domains import Value
from seqplan.loader import load_model
from seqplan.model import Model
from seqplan.plant2d.drivers import Plant2D
from seqplan.plant2d.faults import load_plant_faults_text
from seqplan.plant2d.layout import Layout, load_layout
from seqplan.runtime import events as ev
from seqplan.runtime.clock import virtual_event_loop
from seqplan.runtime.command_script import load_commands_text
from seqplan.runtime.engine import Engine, Summary
from seqplan.system import System
from seqplan.tui.run import build_plant2d_engine

ROOT = Path(__file__).resolve().parent.parent
ROBOT = ROOT / "examples" / "conveyor_robot.yaml"
ASSEMBLY = ROOT / "examples" / "assembly_cell.yaml"


@functools.cache
def cell(path: Path) -> tuple[Model, Layout]:
    """The guarded model and its layout (guard extraction once per test session)."""
    model = guarded(load_model(path))
    return model, load_layout(path.with_name(path.stem + ".plant2d.yaml"), model)


@dataclass
class Run:
    engine: Engine
    plant: Plant2D
    summary: Summary
    events: list[ev.Event]
    violations: list[tuple[float, str]] = field(default_factory=list)

    def of(self, kind: type[ev.Event]) -> list[Any]:
        return [e for e in self.events if isinstance(e, kind)]

    @property
    def final(self) -> Mapping[str, Value]:
        return self.engine.runner.state

    def operation_states(self, operation: str) -> list[str]:
        return [e.after for e in self.of(ev.OperationChanged) if e.operation == operation]

    def trace(self) -> list[tuple[Any, ...]]:
        """The run as data that must repeat exactly (no wall-clock planning times)."""
        shown = []
        for event in self.events:
            data = {k: v for k, v in event.data().items() if k not in ("seconds",)}
            shown.append((round(event.at, 6), repr(sorted(data.items()))))
        return shown


def run_cell(
    path: Path,
    *,
    faults: str = "",
    commands: str = "",
    until: float | None = 400.0,
    seed: int = 0,
) -> Run:
    """Run the example at `path` on its layout, with the fault script text `faults` and the
    command script text `commands`, in virtual time."""
    model, layout = cell(path)
    script = load_plant_faults_text(faults, model, layout, "<faults>") if faults else None
    engine, plant = build_plant2d_engine(model, (), layout, script, seed=seed, virtual=True)
    if commands:
        load_commands_text(commands, model, "<commands>").attach(engine)
    recorded: list[ev.Event] = []
    system = System(model)
    current = dict(engine.runner.state)
    violations: list[tuple[float, str]] = []

    def record(event: ev.Event) -> None:
        recorded.append(event)
        if isinstance(event, ev.StateChanged):
            current.update(event.changes)
            violations.extend((event.at, s.name) for s in system.violated_specs(current))

    engine.bus.listen(record)
    loop = virtual_event_loop()
    with asyncio.Runner(loop_factory=lambda: loop) as runner:
        summary = runner.run(engine.run(until=until))
    return Run(engine, plant, summary, recorded, violations)
