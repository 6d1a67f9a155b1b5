"""`seqplan dashboard`: build the engine as `seqplan run` does, then run it under the app.

Everything that can be wrong with the input (the model, the fault script, the journal, the
plant) is found here, before any screen opens, and raised as `ModelErrors` (exit 2).
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from typing import IO

from seqplan.durations import LONGEST
from seqplan.errors import Location, ModelErrors
from seqplan.model import Model
from seqplan.plant2d.drivers import Plant2D
from seqplan.runtime.discrete_plant import DiscretePlant
from seqplan.runtime.engine import Engine
from seqplan.runtime.journal import Journal
from seqplan.tui.dashboard.app import Dashboard
from seqplan.tui.dashboard.fault_menu import FaultTarget, discrete_faults, plant2d_faults
from seqplan.tui.run import (
    RunOptions,
    build_engine,
    build_plant2d_engine,
    open_journal,
    prepare,
    summary_lines,
)


@dataclass(frozen=True)
class DashboardOptions:
    plant: str = "discrete"
    faults: str | None = None
    layout: str | None = None
    """plant2d's layout file; None: the model's, `MODEL.plant2d.yaml`."""
    commissioning: bool = False
    seed: int = 0
    journal: str | None = None
    no_journal: bool = False


@dataclass(frozen=True)
class Cell:
    """The engine the dashboard attaches to, the plant it drives, and the run's journal."""

    engine: Engine
    plant: DiscretePlant | Plant2D
    journal: Journal | None

    def faults(self) -> FaultTarget:
        """What the commissioning menu offers and where it sends it."""
        if isinstance(self.plant, Plant2D):
            return plant2d_faults(self.plant)
        return discrete_faults(self.plant)


def build_cell(model: Model, options: DashboardOptions) -> Cell:
    """The engine on its plant, its start intentions started; it runs until the operator
    stops it (an operator is there to start the next intention or confirm a step), not until
    its intentions are finished or stuck as a headless run does."""
    starts = tuple(i.name for i in model.intentions if i.start)
    # `prepare` refuses a run with nothing to start; the dashboard may start with nothing
    # (the operator starts intentions with `a`), so it is then named one it does not start
    run_options = RunOptions(
        intents=starts or tuple(i.name for i in model.intentions[:1]),
        faults=options.faults,
        plant=options.plant,
        layout=options.layout,
        seed=options.seed,
        journal=options.journal,
        no_journal=options.no_journal,
    )
    prepared = prepare(model, run_options) if model.intentions else None
    if prepared is None:
        raise ModelErrors.single(
            "the model has no intentions: the dashboard runs a model's intentions",
            Location(model.source or f"model {model.name}"),
        )
    journal = open_journal(model, run_options)
    intents = prepared.intents if starts else []
    plant: DiscretePlant | Plant2D
    if prepared.layout is not None:
        engine, plant = build_plant2d_engine(
            prepared.model,
            intents,
            prepared.layout,
            prepared.plant_faults,
            seed=options.seed,
            virtual=False,
            journal=journal,
        )
    else:
        engine, plant = build_engine(
            prepared.model,
            intents,
            prepared.faults,
            seed=options.seed,
            virtual=False,
            journal=journal,
        )
    engine.expect_until(LONGEST)
    return Cell(engine, plant, journal)


def run_dashboard(model: Model, options: DashboardOptions, out: IO[str] | None = None) -> int:
    """Open the dashboard; after the operator quits and the cell is at rest, print the
    summary. Exit code 0 after a clean stop, 1 when the engine failed, 128 + the signal's
    number when a stop signal stopped it (the cell is brought to rest all the same)."""
    cell = build_cell(model, options)
    app = Dashboard(
        cell.engine,
        plant_view=cell.plant.world if isinstance(cell.plant, Plant2D) else None,
        faults=cell.faults(),
        commissioning=options.commissioning,
    )
    summary = app.run()
    stream = out or sys.stdout
    if summary is None:
        stream.write("the engine did not stop cleanly\n")
        return 1
    stream.write("".join(line + "\n" for line in summary_lines(summary)))
    if cell.journal is not None:
        stream.write(f"Journal: {cell.journal.path}\n")
    return 0 if app.signal is None else 128 + app.signal
