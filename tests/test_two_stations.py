"""The two-station example `examples/two_stations.yaml` (issue 13, item 5): a plant-size model.

Two assembly stations share an AGV and an operator. These tests check its size (as the file
says it), that the file is what its generator writes, that it loads without warnings, that
the engine takes an engine through both stations on the discrete plant in virtual time
without any state it passes through violating a specification, and that a plan from
`seqplan plan` replays on the guarded model.

Guard extraction on this model (its specifications join through the AGV and the operator:
cones of up to 83 variables) runs once per session and is shared.
"""

from __future__ import annotations

import json
import re
import runpy
import subprocess
import sys
from functools import cache
from pathlib import Path

from console import seqplan
from scenarios import run_scenario

from seqplan import Model, load_model
from seqplan.backends.diagnostics import model_warnings
from seqplan.backends.guards import Supervisor, extract_guards
from seqplan.domains import Value
from seqplan.planning import PlanningProblem, PlanStep, replay
from seqplan.query import resolve_predicate
from seqplan.runtime import events as ev
from seqplan.system import System

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
PLANT = EXAMPLES / "two_stations.yaml"
GENERATOR = EXAMPLES / "two_stations.py"


@cache
def plant() -> Model:
    return load_model(PLANT)


@cache
def supervisor() -> Supervisor:
    return extract_guards(plant())  # raises ModelErrors if the initial state were forbidden


@cache
def guarded_plant() -> Model:
    return supervisor().guarded()


def test_the_plant_has_the_size_its_file_says() -> None:
    model = plant()
    transitions, specs = len(model.all_transitions), len(model.all_specs)
    assert transitions >= 200 and specs >= 300
    header = " ".join(line for line in PLANT.read_text().splitlines()[:4])
    found = re.search(r"(\d+) transitions, (\d+) specifications", header)
    assert found is not None
    assert (int(found[1]), int(found[2])) == (transitions, specs)
    # two stations, each with its own equipment, and the shared AGV and operator
    names = {r.name for r in model.resources}
    for station in ("st1", "st2"):
        for part in ("clamp", "robot", "gripper", "nutrunner", "camera"):
            assert f"{station}_{part}" in names
    assert {"agv", "operator", "frame", "sump", "frame_bolts", "sump_bolts"} <= names
    assert [r.name for r in model.resources if r.operator] == ["operator"]


def test_the_file_is_what_its_generator_writes() -> None:
    generator = runpy.run_path(str(GENERATOR))
    assert generator["with_counts"](generator["model_text"]()) == PLANT.read_text()


def test_the_plant_loads_and_shows_without_warnings() -> None:
    found = supervisor()
    assert not model_warnings(plant(), found.guarded())
    # the couplings a user would expect guards for: the AGV, the clamps, the shared operator
    # (only these four made readable: all of them take minutes, which is `seqplan guards`)
    transitions = {t.name: t for t in plant().all_transitions}
    for name in ("agv.go", "st1_clamp.unclamp", "st2_robot.to_rack", "operator.ask_st1_lift"):
        assert found.guard_of(transitions[name]).causes, name


def test_the_engine_assembles_at_both_stations() -> None:
    model = guarded_plant()
    run = run_scenario(model, extract=False, until=3600.0)
    assert run.summary.ok, run.summary
    assert run.intention_states("assemble") == ["waiting", "executing", "done"]
    assert dict(run.summary.completed_operations) == {op.name: 1 for op in model.operations}
    final = run.final
    for joint in ("frame_bolts", "sump_bolts"):
        bolts = [name for name in model.variables if re.fullmatch(rf"{joint}\.b\d+", name)]
        assert bolts and all(final[b] in ("robot", "hand") for b in bolts)
    assert final["frame.at"] == final["sump.at"] == "engine" and final["engine.filters"]
    assert final["agv.at"] == "outside" and final["engine_at"] == "gone"
    assert not run.of(ev.EffectFailed) and not run.of(ev.EngineError)
    assert run.states and not run.violations
    # every bolt of both stations was tightened once, by a robot or by the operator's hand
    observed = [e.effect for e in run.of(ev.EffectObserved) if isinstance(e, ev.EffectObserved)]
    for station, joint in (("st1", "frame_bolts"), ("st2", "sump_bolts")):
        bolts = [name for name in model.variables if re.fullmatch(rf"{joint}\.b\d+", name)]
        tightened = [
            e
            for e in observed
            if e.startswith((f"{station}_nutrunner.tighten_", f"operator.hand_{station}_"))
        ]
        assert len(tightened) == len(bolts), (station, tightened)
        assert any(str(s["operator.at"]).startswith(station) for s in run.states), station


def test_a_plan_from_seqplan_plan_replays() -> None:
    """At station 2 with the sump bolted in, the first bolt by the robot: the camera finds the
    nutrunner, the robot takes it, goes to the bolt and tightens it, under the guards."""
    start: dict[str, Value] = {
        "agv.at": "st2",
        "agv.dest": "st2",
        "st2_clamp.close": True,
        "st2_clamp.closed": True,
        "sump.at": "engine",
        "sump_bolts.bolts_in": True,
    }
    goal = "sump_bolts.b1 == robot"
    args = [f"--from={name}={str(value).lower()}" for name, value in start.items()]
    # the plan, not its speed, is tested here: the SAT search takes about 1.3 s of the default
    # 2 s, too close for a busy machine (benchmarks/ measures the speed)
    options = ("--json", "--budget", "600")
    result = seqplan("plan", str(PLANT), "--goal", goal, *args, *options, timeout=1800.0)
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["status"] == "found"
    plan = data["plan"]
    transitions = plan["transitions"]
    assert {"st2_camera.snap", "st2_robot.to_b1", "st2_nutrunner.tighten_b1"} <= set(transitions)
    model = guarded_plant()
    initial: dict[str, Value] = {**model.initial_state(), **start}
    assert plan["initial"] == initial
    problem = PlanningProblem(initial=initial, goal=resolve_predicate(model, goal))
    steps = [PlanStep(s["transition"], s["state"]) for s in plan["steps"]]
    judged = replay(System(model), problem, steps)
    assert judged.ok, judged


def test_a_script_that_never_closes_its_planner_exits_quietly(tmp_path: Path) -> None:
    """The API in a user's script: a planner left open is freed at exit while python-sat's
    modules are still there (its own `__del__` printed a TypeError per solver after them)."""
    script = tmp_path / "plan.py"
    script.write_text(
        "from seqplan import load_model\n"
        "from seqplan.backends.guards import guarded\n"
        "from seqplan.backends.sat import SatPlanner\n"
        "from seqplan.planning import PlanningProblem\n"
        "from seqplan.query import resolve_predicate\n"
        f"model = guarded(load_model({str(PLANT)!r}))\n"
        "goal = resolve_predicate(model, 'agv.at == st1 && !agv.drive && st1_clamp.closed')\n"
        "planner = SatPlanner(model)\n"
        "print(planner.plan(PlanningProblem(model.initial_state(), goal)).status.name)\n"
    )
    ran = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, check=False, timeout=600
    )
    assert (ran.returncode, ran.stdout, ran.stderr) == (0, "FOUND\n", "")
