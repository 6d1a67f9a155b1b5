"""The commissioning fault menu (`f`): the discrete plant's faults, injected on demand.

A fault here is what a fault script's line would do (runtime/faults.py), fired now. The
plant has no public call for that yet, so `inject` hands the fault to the plant's own firing
path the way its script timer does (see the report of issue 12: `DiscretePlant.inject`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from seqplan.model import Model, TransitionKind
from seqplan.runtime.discrete_plant import DiscretePlant
from seqplan.runtime.faults import Fault

DROP_SECONDS = 30.0
DELAY_SECONDS = 3.0
FREEZE_SECONDS = 8.0


@dataclass(frozen=True)
class MenuFault:
    label: str
    fault: Fault


class FaultTarget(Protocol):
    """A plant that can be given a fault now."""

    def inject(self, fault: Fault) -> None: ...


class DiscreteFaults:
    """`FaultTarget` for the discrete plant."""

    def __init__(self, plant: DiscretePlant) -> None:
        self.plant = plant

    def inject(self, fault: Fault) -> None:
        self.plant._waiting_faults.append(fault)
        self.plant._fire(fault)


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
