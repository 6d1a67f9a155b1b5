"""The commissioning fault menu (`f`): the plant's faults, injected on demand.

A fault here is what a line of the plant's fault script would do (runtime/faults.py for the
discrete plant, plant2d/faults.py for the physics), fired now through the plant's `inject`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

from seqplan.model import Model, TransitionKind
from seqplan.plant2d.drivers import Plant2D
from seqplan.plant2d.faults import targets
from seqplan.runtime.discrete_plant import DiscretePlant
from seqplan.runtime.faults import Fault

DROP_SECONDS = 30.0
DELAY_SECONDS = 3.0
FREEZE_SECONDS = 8.0
JAM_SECONDS = 5.0
BLOCK_SECONDS = 6.0


@dataclass(frozen=True)
class MenuFault:
    label: str
    fault: Fault


class Injectable(Protocol):
    def inject(self, fault: Fault) -> None: ...


class FaultTarget:
    """A plant that can be given a fault now, and the faults its menu offers."""

    def __init__(self, plant: Injectable, entries: Sequence[MenuFault]) -> None:
        self.plant = plant
        self.entries = tuple(entries)

    def inject(self, fault: Fault) -> None:
        self.plant.inject(fault)


def discrete_faults(plant: DiscretePlant) -> FaultTarget:
    return FaultTarget(plant, menu(plant.model))


def plant2d_faults(plant: Plant2D) -> FaultTarget:
    """Per product: lift it; per belt: jam it; per robot or tool: drop the tool; per
    resource: freeze or disconnect it; per robot: an operator in its way; per task: done
    unasked."""
    limited = {"jam": JAM_SECONDS, "freeze": FREEZE_SECONDS, "disconnect": FREEZE_SECONDS}
    limited["block"] = BLOCK_SECONDS
    found = []
    for action, names in targets(plant.layout).items():
        for name in names:
            seconds = limited.get(action)
            label = f"{action} {name}" + ("" if seconds is None else f" for {seconds:g} s")
            found.append(MenuFault(label, Fault(action, name, seconds=seconds)))
    return FaultTarget(plant, found)


def menu(model: Model) -> list[MenuFault]:
    """Per effect: drop it for a while, delay its next occurrence; per resource: freeze it
    (no heartbeat, readings or goals); per operator effect: do it by hand now."""
    found = []
    people = {r.name for r in model.resources if r.operator}
    for t in model.all_transitions:
        if t.kind is not TransitionKind.EFFECT:
            continue
        drop = Fault("drop", t.name, seconds=DROP_SECONDS)
        delay = Fault("delay", t.name, seconds=DELAY_SECONDS)
        found.append(MenuFault(f"drop {t.name} for {DROP_SECONDS:g} s", drop))
        found.append(MenuFault(f"delay {t.name} by {DELAY_SECONDS:g} s", delay))
        if t.resource in people:
            found.append(MenuFault(f"do {t.name} now (by hand)", Fault("do", t.name)))
    for r in model.resources:
        found.append(
            MenuFault(
                f"freeze {r.name} for {FREEZE_SECONDS:g} s",
                Fault("freeze", r.name, seconds=FREEZE_SECONDS),
            )
        )
    return found
