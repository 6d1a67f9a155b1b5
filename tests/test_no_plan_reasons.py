"""Issue 14, class 7: "no plan" says why when the reason is cheap to find, suggests a larger
`--max-steps` only when a longer plan could exist, and `seqplan show` warns about a livelock,
specifications that leave only the initial state or forbid every move, and operation goals
that cannot hold."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from seqplan import load_model_text
from seqplan.backends.diagnostics import model_warnings
from seqplan.backends.guards import extract_guards, guarded
from seqplan.backends.nusmv.executable import ExecutablePlanner
from seqplan.backends.nusmv.planner import NusmvPlanner
from seqplan.backends.sat import SatPlanner
from seqplan.model import Model
from seqplan.planning import Mode, PlanningProblem, PlanStatus
from seqplan.query import resolve_predicate

ROOT = Path(__file__).resolve().parent.parent
SEQPLAN = Path(sys.executable).parent / "seqplan"

LIVELOCK_AT_START = """\
model: livelock
resources:
  r:
    measured:
      done: bool = false
    estimated:
      b: bool = false
    goal:
      go: bool = false
    automatic:
      flip: "{guard} / b := !b"
    controlled:
      start: "!go / go := true"
    effects:
      finish: "go && !done / done := true"
"""

UNTIMED = """\
model: untimed
resources:
  conveyor:
    measured:
      s2: bool = false
    goal:
      motor: bool = false
    controlled:
      start: "!motor / motor := true"
    effects:
      arrive:
        do: "motor && !s2 / s2 := true"
        timeout: none
"""

FORBID_EVERY_MOVE = """\
model: stuck
resources:
  r:
    measured:
      m: bool = false
    goal:
      g: bool = false
    controlled:
      on: "!g / g := true"
    effects:
      sense: "g && !m / m := true"
specs:
  never_on: "!r.g"
"""

ONLY_INITIAL = """\
model: only_init
resources:
  r:
    goal:
      g: bool = false
    controlled:
      on: "!g / g := true"
specs:
  stay: "!r.g"
operations:
  switch:
    goal: r.g
"""


def load(text: str) -> Model:
    return load_model_text(text, "m.yaml")


def plan(
    model: Model, goal: str, *, max_steps: int = 30, mode: Mode = Mode.FAST, budget: float = 5.0
) -> str:
    planner = SatPlanner(model, explain=True)
    problem = PlanningProblem(
        model.initial_state(),
        resolve_predicate(model, goal, "--goal"),
        max_steps=max_steps,
        budget=budget,
        mode=mode,
    )
    try:
        result = planner.plan(problem)
    finally:
        planner.close()
    assert result.status is PlanStatus.NO_PLAN, result
    return result.reason


@pytest.mark.parametrize("mode", [Mode.FAST, Mode.OPTIMAL])
def test_a_livelock_at_the_start_is_named(mode: Mode) -> None:
    model = guarded(load(LIVELOCK_AT_START.format(guard="true")))
    assert plan(model, "r.done", mode=mode) == (
        "from the start state the automatic transitions never come to rest: r.flip keeps"
        " firing (a livelock; the runner stops after livelock_bound = 100 rounds)"
    )


def test_a_livelock_on_the_way_is_named_and_no_bound_is_suggested() -> None:
    model = guarded(load(LIVELOCK_AT_START.format(guard="go")))
    reason = plan(model, "r.done")
    assert reason == (
        "no plan within 30 rounds, and none at any length: no stable goal state among the 3"
        " states reachable from the start; in 2 of them automatic transitions never come to"
        " rest (r.flip keeps firing: a livelock), and no plan passes them"
    )
    assert "--max-steps" not in reason


def test_an_effect_without_a_timeout_is_named_as_the_only_writer() -> None:
    # the SAT backend said "no transition can make conveyor.s2" although arrive does
    assert plan(load(UNTIMED), "conveyor.s2") == (
        "no transition can make conveyor.s2 that a plan may wait for: conveyor.arrive could,"
        " but has no timeout (`timeout: none`: a world event no plan waits for; give it a"
        " timeout to plan with it)"
    )


def test_a_goal_literal_nothing_writes_blames_no_timeout() -> None:
    conveyor = guarded(load((ROOT / "examples/conveyor.yaml").read_text()))
    assert plan(conveyor, "product == robot") == "no transition can make product == robot"


def test_specifications_that_forbid_every_move_are_named() -> None:
    unguarded = load(FORBID_EVERY_MOVE)
    assert plan(unguarded, "r.m") == (
        "nothing may move from the start state: the specifications forbid every move"
        " (r.on would violate never_on)"
    )
    assert plan(guarded(unguarded), "r.m") == (
        "nothing may move from the start state: no transition is enabled there (the guards"
        " extracted from the specifications included: `seqplan guards` shows them)"
    )


@pytest.mark.parametrize(("mode", "unit"), [(Mode.FAST, "rounds"), (Mode.OPTIMAL, "transitions")])
def test_a_larger_bound_is_suggested_only_when_a_longer_plan_exists(mode: Mode, unit: str) -> None:
    conveyor = guarded(load((ROOT / "examples/conveyor.yaml").read_text()))
    assert plan(conveyor, "conveyor.s2", max_steps=2, mode=mode) == (
        f"no plan within 2 {unit}; a plan of 3 transitions exists: raise --max-steps to 3"
    )
    none = plan(conveyor, "conveyor.s2 && conveyor.s1", mode=mode)
    assert none == (
        f"no plan within 30 {unit}, and none at any length: no stable goal state among the 7"
        " states reachable from the start"
    )


def test_too_many_states_to_tell_suggest_a_larger_bound() -> None:
    robot = guarded(load((ROOT / "examples/assembly_cell.yaml").read_text()))
    first = next(iter(robot.variables))
    reason = plan(robot, f"{first} != {first}", max_steps=1, budget=60)
    assert reason == "no plan within 1 rounds; a longer plan may exist (raise --max-steps)"


def test_the_runners_planner_says_when_its_greedy_plan_was_beyond_the_bound() -> None:
    """The runner's planner explains nothing by searching, but a plan its greedy search
    found and had to refuse (three rounds in a chain, two allowed) is worth saying."""
    conveyor = guarded(load((ROOT / "examples/conveyor.yaml").read_text()))
    planner = SatPlanner(conveyor)
    goal = resolve_predicate(conveyor, "conveyor.s2", "--goal")
    result = planner.plan(PlanningProblem(conveyor.initial_state(), goal, max_steps=2))
    planner.close()
    assert result.status is PlanStatus.NO_PLAN
    assert result.reason == (
        "no plan within 2 rounds; a plan of 3 rounds exists, beyond the bound of 2"
    )


def test_the_runners_planner_does_not_spend_its_budget_on_explanations() -> None:
    conveyor = guarded(load((ROOT / "examples/conveyor.yaml").read_text()))
    planner = SatPlanner(conveyor)
    goal = resolve_predicate(conveyor, "conveyor.s2 && conveyor.s1", "--goal")
    result = planner.plan(PlanningProblem(conveyor.initial_state(), goal))
    planner.close()
    assert result.reason == "no plan within 30 rounds"


def warnings(text: str) -> list[str]:
    model = load(text)
    return [w.render() for w in model_warnings(model, extract_guards(model).guarded())]


def test_show_warns_about_a_reachable_livelock() -> None:
    (only,) = warnings(LIVELOCK_AT_START.format(guard="go"))
    assert only.splitlines()[0] == (
        "m.yaml:11:7: warning: the automatic transition r.flip can fire for ever (a livelock"
        " reachable from the initial state): no plan passes through those states, and the"
        " runner stops after livelock_bound = 100 rounds"
    )


def test_show_does_not_warn_about_a_livelock_that_cannot_be_reached() -> None:
    text = LIVELOCK_AT_START.format(guard="go && done && !go")
    assert warnings(text) == []
    unreachable = LIVELOCK_AT_START.format(guard="go").replace(
        'start: "!go / go := true"', 'start: "!go && done / go := true"'
    )
    assert warnings(unreachable) == []


def test_show_warns_about_specifications_that_forbid_every_move() -> None:
    (only,) = warnings(FORBID_EVERY_MOVE)
    assert only.splitlines()[0] == (
        "m.yaml:13:3: warning: the specifications forbid every move from the initial state"
        " (r.on would lead into a violation, or where the world could reach one)"
    )


def test_show_warns_about_only_the_initial_state_and_an_impossible_goal() -> None:
    found = [w.splitlines()[0] for w in warnings(ONLY_INITIAL)]
    assert found == [
        "m.yaml:9:3: warning: the specifications allow only the initial state: nothing may"
        " ever change",
        "m.yaml:11:3: warning: the goal of operation switch can never hold within the"
        " specifications",
    ]


GOALS = """\
model: goals
resources:
  r:
    goal:
      x: "0..3 = 0"
      y: "0..3 = 0"
    controlled:
      up_x: "x < 3 / x := x + 1"
      up_y: "y < 3 / y := y + 1"
specs:
  apart: "r.x + r.y <= 4"
operations:
  far:     {goal: "r.x == 3 && r.y == 2"}
  reach:   {goal: "r.x == 3 && r.y == 1"}
  never:   {goal: "r.x == 1 && r.x == 2"}
  later:   {goal: "r.x == 2 && r.y == 2"}
"""


def test_show_warns_about_each_goal_no_allowed_state_satisfies() -> None:
    """`far` holds only where the specification does not; `never` nowhere; `reach` and
    `later` in allowed states that are not the initial one (no warning for those)."""
    found = [w.splitlines()[0] for w in warnings(GOALS)]
    assert found == [
        "m.yaml:13:3: warning: the goal of operation far can never hold within the specifications",
        "m.yaml:15:3: warning: the goal of operation never can never hold",
    ]


@pytest.mark.parametrize(
    "example",
    sorted(
        p.relative_to(ROOT).as_posix()
        for p in ROOT.glob("examples/*.yaml")
        if not p.name.endswith(".plant2d.yaml")  # plant2d layouts, not models
        # test_two_stations.py checks it, on the guards its tests share (its warnings alone
        # take seconds)
        and p.name != "two_stations.yaml"
    ),
)
def test_the_examples_get_no_warning(example: str) -> None:
    assert warnings((ROOT / example).read_text()) == []


def test_show_prints_warnings_on_stderr_and_exits_0(tmp_path: Path) -> None:
    path = tmp_path / "only.yaml"
    path.write_text(ONLY_INITIAL)
    env = {k: v for k, v in os.environ.items() if k != "COLUMNS"}
    result = subprocess.run(
        [str(SEQPLAN), "show", str(path)],
        capture_output=True,
        text=True,
        check=False,
        env=env,
        timeout=60,
    )
    assert result.returncode == 0
    assert result.stdout.startswith("Model only_init")
    assert textwrap.dedent(result.stderr).count(": warning: ") == 2
    as_json = subprocess.run(
        [str(SEQPLAN), "show", "--json", str(path)], capture_output=True, text=True, timeout=60
    )
    assert as_json.returncode == 0
    assert json.loads(as_json.stdout)["warnings"] == [
        {
            "message": "the specifications allow only the initial state: nothing may ever change",
            "file": str(path),
            "line": 9,
            "column": 3,
        },
        {
            "message": "the goal of operation switch can never hold within the specifications",
            "file": str(path),
            "line": 11,
            "column": 3,
        },
    ]


@pytest.mark.parametrize("backend", ["nusmv", "nuxmv"])
def test_the_nusmv_planners_give_the_reasons_found_without_search(backend: str) -> None:
    cases = {
        guarded(load(LIVELOCK_AT_START.format(guard="true"))): "r.done",
        load(UNTIMED): "conveyor.s2",
    }
    for model, goal in cases.items():
        planner = NusmvPlanner(model) if backend == "nusmv" else ExecutablePlanner(model)
        problem = PlanningProblem(model.initial_state(), resolve_predicate(model, goal, "--goal"))
        try:
            result = planner.plan(problem)
        finally:
            planner.close()
        assert result.status is PlanStatus.NO_PLAN
        assert result.reason == plan(model, goal), backend
