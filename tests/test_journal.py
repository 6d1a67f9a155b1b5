"""The journal (issue 10, item 6): every event and command in SQLite, the memory committed
before a goal that depends on it is sent, a run resumed from what a crash left, and
`seqplan journal` reading it back. The crash itself is a real `kill -9` of `seqplan run`."""

from __future__ import annotations

import asyncio
import os
import signal
import sqlite3
import subprocess
import sys
import time
from collections.abc import Mapping
from pathlib import Path

from scenarios import model_from

from seqplan.adhoc import with_goal_intention
from seqplan.backends.guards import guarded
from seqplan.backends.sat import SatPlanner
from seqplan.backends.sat.operations import SatOperationPlanner
from seqplan.domains import Value
from seqplan.model import Model
from seqplan.runtime import events as ev
from seqplan.runtime.clock import virtual_event_loop
from seqplan.runtime.command_script import load_commands_text
from seqplan.runtime.discrete_plant import DiscretePlant
from seqplan.runtime.drivers import ControllerLink
from seqplan.runtime.engine import Engine, Summary
from seqplan.runtime.journal import Journal, JournalReader, Memory
from seqplan.tui.run import build_engine

ROOT = Path(__file__).resolve().parent.parent
SEQPLAN = Path(sys.executable).parent / "seqplan"


def conveyor() -> tuple[Model, str]:
    model, name = with_goal_intention(model_from("examples/conveyor.yaml"), "product == s2")
    return guarded(model), name


def run_engine(engine: Engine, until: float = 60.0) -> Summary:
    loop = virtual_event_loop()
    with asyncio.Runner(loop_factory=lambda: loop) as runner:
        return runner.run(engine.run(until=until))


def test_every_event_and_the_final_memory_are_in_the_journal(tmp_path: Path) -> None:
    model, name = conveyor()
    path = tmp_path / "run.sqlite"
    engine, _ = build_engine(
        model, [], None, seed=0, virtual=True, journal=Journal(path, {"model": "conveyor"})
    )
    seen: list[ev.Event] = []
    engine.bus.listen(seen.append)
    load_commands_text(
        "commands:\n  - {at: 200ms, hold: move, by: anna, why: check}\n"
        "  - {at: 1s, release: move, by: anna}\n",
        model,
    ).attach(engine)
    engine.start_intention(name)
    summary = run_engine(engine)
    assert summary.ok
    reader = JournalReader(path)
    records = list(reader.events())
    assert [r.kind for r in records] == [e.kind for e in seen]
    assert [r.data for r in records] == [e.data() for e in seen]
    commands = list(reader.events(("command",)))
    assert [(c.data["command"], c.data["by"], c.data["why"], c.at) for c in commands] == [
        ("hold", "anna", "check", 0.2),
        ("release", "anna", "", 1.0),
    ]
    assert reader.memory() == engine.memory()
    assert reader.memory().values["product"] == "s2"
    assert reader.meta["model"] == "conveyor" and reader.meta["runs"] == "1"


class GoalWitness:
    """A driver in front of the plant: on every goal sent, reads the journal from another
    connection (as a process that survives a crash would) and notes what it finds."""

    def __init__(self, inner: DiscretePlant, path: Path) -> None:
        self.inner = inner
        self.resources = inner.resources
        self.path = path
        self.seen: list[tuple[dict[str, Value], Memory]] = []

    async def start(self, link: ControllerLink) -> None:
        await self.inner.start(link)

    def send_goals(self, values: Mapping[str, Value]) -> None:
        reader = JournalReader(self.path)
        self.seen.append((dict(values), reader.memory()))
        reader.close()
        self.inner.send_goals(values)

    def heartbeat(self) -> None:
        self.inner.heartbeat()

    async def stop(self, *, controller_leaving: bool) -> None:
        await self.inner.stop(controller_leaving=controller_leaving)


def test_what_a_goal_follows_from_is_committed_before_the_goal_is_sent(tmp_path: Path) -> None:
    """`conveyor.start` sets the motor; when the driver is told, the journal (read as a
    survivor would) already holds motor = true and `move` executing."""
    model, name = conveyor()
    path = tmp_path / "run.sqlite"
    plant = DiscretePlant(model, None, seed=0)
    witness = GoalWitness(plant, path)
    engine = Engine(
        model,
        transition_planner=SatPlanner,
        operation_planner=SatOperationPlanner,
        drivers=[witness],
        inline_planning=True,
        journal=Journal(path),
    )
    engine.bus.listen(plant.follow(lambda: engine.runner.state))
    engine.start_intention(name)
    assert run_engine(engine).ok
    motor_on = [m for values, m in witness.seen if values.get("conveyor.motor") is True]
    assert motor_on, witness.seen
    committed = motor_on[0]
    assert committed.values["conveyor.motor"] is True
    assert committed.operations["move"] == "executing"
    assert [(i.name, i.state) for i in committed.intentions] == [(name, "executing")]


def test_a_run_resumed_from_what_a_crash_left_goes_on_from_there(tmp_path: Path) -> None:
    """The journal is copied as it is on disk just after the product departed (what a crash
    then leaves: committed transactions only); a new engine resumed from the copy
    has that memory, and the plant its world, and it completes `move` without starting
    the belt's work again."""
    model, name = conveyor()
    live, crashed = tmp_path / "live.sqlite", tmp_path / "crashed.sqlite"
    engine, _ = build_engine(model, [], None, seed=0, virtual=True, journal=Journal(live))

    def copy() -> None:
        source, target = sqlite3.connect(live), sqlite3.connect(crashed)
        source.backup(target)
        source.close()
        target.close()

    def snapshot(event: ev.Event) -> None:
        # just after the tick that observed it (the tick commits at its end)
        if isinstance(event, ev.EffectObserved) and event.effect == "conveyor.depart":
            asyncio.get_running_loop().call_soon(copy)

    engine.bus.listen(snapshot)
    engine.start_intention(name)
    assert run_engine(engine).ok

    left = JournalReader(crashed).memory()
    assert left.values["conveyor.between"] is True and left.measured["conveyor.s1"] is False
    assert left.operations["move"] == "executing"
    assert [(i.number, i.state) for i in left.intentions] == [(1, "executing")]

    resumed, plant = build_engine(
        model, [], None, seed=0, virtual=True, journal=Journal(crashed), memory=left
    )
    restored = resumed.memory()
    assert restored.values == left.values
    assert (restored.intentions, restored.operations) == (left.intentions, left.operations)
    assert plant.state["conveyor.s1"] is False and plant.state["conveyor.between"] is True
    seen: list[ev.Event] = []
    resumed.bus.listen(seen.append)
    summary = run_engine(resumed)
    assert summary.ok and [i.number for i in summary.intentions] == [1]
    taken = [e.transition for e in seen if isinstance(e, ev.TransitionTaken)]
    observed = [e.effect for e in seen if isinstance(e, ev.EffectObserved)]
    assert taken == ["op.move"] and observed == ["conveyor.arrive"]
    reader = JournalReader(crashed)
    assert reader.meta["runs"] == "2"
    assert {r.run for r in reader.events()} == {1, 2}
    assert reader.memory().values["product"] == "s2"


def _acknowledged(journal: Path, operation: str) -> bool:
    """The journal (as committed, read by another process) has `operation` completed."""
    reader = JournalReader(journal)
    try:
        return any(
            r.data["operation"] == operation and r.data["after"] == "idle"
            for r in reader.events(("operation_changed",))
        )
    finally:
        reader.close()


def test_kill_9_mid_assembly_loses_nothing_acknowledged_and_the_resume_ends_done(
    tmp_path: Path,
) -> None:
    """A real `seqplan run` of the assembly cell (in real time, sped up) is killed with
    SIGKILL as soon as the journal, read from outside, has `lift_frame`'s completion (a line
    printed is not yet acknowledged: the tick commits at its end); `--resume` goes on from
    its journal, redoes none of the operations that had completed, and assembles the
    engine."""
    journal = tmp_path / "assembly.sqlite"
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    args = ["run", "examples/assembly_cell.yaml", "--speed", "3", "--journal", str(journal)]
    with subprocess.Popen(
        [str(SEQPLAN), *args],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
        env=env,
    ) as process:
        assert process.stdout is not None
        deadline = time.monotonic() + 60.0
        lines = []
        lifted = False
        for line in process.stdout:
            lines.append(line)
            lifted = lifted or "operation lift_frame: executing → idle (completed)" in line
            if lifted and _acknowledged(journal, "lift_frame"):
                break  # kill the moment the completion is acknowledged, not before
            assert time.monotonic() < deadline, "".join(lines)
        else:
            raise AssertionError("the run ended before lift_frame completed:\n" + "".join(lines))
        os.kill(process.pid, signal.SIGKILL)
        process.wait(timeout=30)
    assert process.returncode == -signal.SIGKILL

    left = JournalReader(journal)
    memory = left.memory()
    completed_before = {
        r.data["operation"]
        for r in left.events(("operation_changed",))
        if r.data["after"] == "idle" and r.data["reason"].startswith("completed")
    }
    assert {"bring_engine", "lift_frame"} <= completed_before
    assert memory.measured["frame.at"] == "engine" and memory.values["frame_on"] is True
    assert [(i.name, i.state) for i in memory.intentions] == [("assemble", "executing")]
    left.close()

    resumed = subprocess.run(
        [str(SEQPLAN), "run", "--resume", str(journal), "--virtual"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert resumed.returncode == 0, (resumed.stdout, resumed.stderr)
    assert "every intention finished" in resumed.stdout
    assert "  assemble#1  done (its goal holds)" in resumed.stdout
    after = JournalReader(journal)
    redone = {
        r.data["operation"]
        for r in after.events(("operation_changed",))
        if r.run == 2 and r.data["after"] == "executing"
    }
    assert not redone & completed_before, redone & completed_before
    final = after.memory().values
    assert final["engine_at"] == "gone" and all(final[f"tight{i}"] for i in range(1, 7))
    assert [(i.name, i.state) for i in after.memory().intentions] == [("assemble", "done")]
    after.close()
