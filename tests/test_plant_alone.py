"""A discrete plant that cannot read the controller's memory (served over a network) infers
what it needs of it from the commands it receives: the controlled step each one is."""

from __future__ import annotations

import asyncio
from collections.abc import Mapping

import pytest

from seqplan.backends.guards import guarded
from seqplan.backends.sat import SatPlanner
from seqplan.backends.sat.operations import SatOperationPlanner
from seqplan.domains import Value
from seqplan.loader import load_model
from seqplan.runtime.clock import virtual_event_loop
from seqplan.runtime.discrete_plant import DiscretePlant
from seqplan.runtime.engine import Engine


@pytest.mark.parametrize("example", ["assembly_cell", "conveyor_robot"])
def test_the_examples_run_against_a_plant_that_does_not_follow_the_engine(example: str) -> None:
    model = guarded(load_model(f"examples/{example}.yaml"))
    plant = DiscretePlant(model)
    engine = Engine(
        model,
        transition_planner=SatPlanner,
        operation_planner=SatOperationPlanner,
        drivers=[plant],
        inline_planning=True,
    )
    loop = virtual_event_loop()
    with asyncio.Runner(loop_factory=lambda: loop) as runner:
        summary = runner.run(engine.run(until=300))
    assert summary.ok, summary.end_reason


class _Link:
    def report(self, values: Mapping[str, Value]) -> None:
        pass

    def alive(self, resource: str) -> None:
        pass


async def test_a_command_writes_the_estimated_variables_of_the_step_it_is() -> None:
    """robot.to_gstand sets ref and the estimated moving: the plant, told ref = gstand,
    knows the robot moves (its arrive effect reads moving); where no enabled step writes a
    goal value, nothing else changes."""
    model = load_model("examples/assembly_cell.yaml")
    plant = DiscretePlant(model)
    await plant.start(_Link())
    assert plant.state["robot.moving"] is False
    plant.send_goals({"robot.ref": "gstand"})
    assert plant.state["robot.ref"] == "gstand" and plant.state["robot.moving"] is True
    await plant.stop(controller_leaving=False)
    other = DiscretePlant(model)  # the tool changer locking: to_gstand is not enabled
    other.state["robot.lock"] = True
    await other.start(_Link())
    other.send_goals({"robot.ref": "gstand"})
    assert other.state["robot.ref"] == "gstand" and other.state["robot.moving"] is False
    await other.stop(controller_leaving=False)
