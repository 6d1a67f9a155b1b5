"""Issue 14, class 5: the command line. Every numeric option has one bound (the model's
`defaults` the same), a search stops within its budget at any `--max-steps`, a one-value
option is given once, an option is never the value of another, and what cannot be written
or parsed is bad input (exit 2) with a message, never a traceback."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest
from console import seqplan

from seqplan import load_model_text
from seqplan.backends.sat import SatPlanner
from seqplan.errors import ModelErrors
from seqplan.model import MAX_STEPS
from seqplan.planning import Mode, PlanningProblem, PlanStatus
from seqplan.query import resolve_predicate

ROOT = Path(__file__).resolve().parent.parent
CONVEYOR = "examples/conveyor.yaml"
IMPOSSIBLE = "conveyor.s2 && conveyor.s1"  # s1 never comes back: only the solver can tell
MARGIN = 0.25
"""What docs/cli.md promises past `--budget` (it is a few milliseconds)."""


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return seqplan(*args)


def usage_error(result: subprocess.CompletedProcess[str]) -> str:
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert "Traceback" not in result.stderr
    return result.stderr.splitlines()[-1]


@pytest.mark.parametrize("value", ["inf", "nan", "-inf", "0", "-1", "1e9", "soon"])
def test_a_budget_is_a_finite_number_of_seconds_up_to_a_week(value: str) -> None:
    for args in (
        ("plan", CONVEYOR, "--goal", "conveyor.s2", "--budget", value),
        ("check", CONVEYOR, "--budget", value),
    ):
        assert "Invalid value for '--budget'" in usage_error(run(*args))


@pytest.mark.parametrize(
    "args",
    [
        ("plan", CONVEYOR, "--goal", "conveyor.s2", "--max-steps", str(MAX_STEPS + 1)),
        ("smv", CONVEYOR, "--goal", "conveyor.s2", "--max-steps", "9223372036854775808"),
        ("check", CONVEYOR, "--depth", str(MAX_STEPS + 1)),
    ],
)
def test_a_search_bound_is_at_most_max_steps(args: tuple[str, ...]) -> None:
    assert f"is not in the range 0<=x<={MAX_STEPS}" in usage_error(run(*args))


def test_the_models_max_steps_has_the_same_bound() -> None:
    text = (
        f"model: m\ndefaults:\n  max_steps: {MAX_STEPS + 1}\n"
        "resources:\n  r:\n    measured:\n      b: bool = false\n"
    )
    with pytest.raises(ModelErrors) as raised:
        load_model_text(text, "m.yaml")
    (error,) = raised.value.errors
    assert error.location is not None and error.location.line == 3
    assert f"at most {MAX_STEPS} (the bound of --max-steps), found {MAX_STEPS + 1}" in str(error)
    assert load_model_text(text.replace(str(MAX_STEPS + 1), str(MAX_STEPS)), "m.yaml")


def test_a_models_duration_is_at_most_a_week_like_the_budget() -> None:
    text = "model: m\ndefaults:\n  plan_budget: 10081min\n"
    with pytest.raises(ModelErrors) as raised:
        load_model_text(text, "m.yaml")
    (error,) = raised.value.errors
    assert error.location is not None and error.location.line == 3
    assert "bad duration '10081min': at most 10080min" in str(error)
    assert load_model_text(text.replace("10081", "10080"), "m.yaml").defaults.plan_budget == 604800


@pytest.mark.parametrize("mode", [Mode.FAST, Mode.OPTIMAL])
@pytest.mark.parametrize("model", ["examples/conveyor_robot.yaml", "examples/assembly_cell.yaml"])
def test_a_search_stops_within_its_budget_at_the_largest_bound(model: str, mode: Mode) -> None:
    # easy refutations of every horizon used to run past the deadline (35 s against 2 s)
    loaded = load_model_text(Path(ROOT, model).read_text(), model)
    first = next(iter(loaded.variables))
    goal = resolve_predicate(loaded, f"{first} != {first}", "--goal")
    problem = PlanningProblem(
        loaded.initial_state(), goal, max_steps=MAX_STEPS, budget=0.5, mode=mode
    )
    planner = SatPlanner(loaded)
    try:
        result = planner.plan(problem)
    finally:
        planner.close()
    assert result.status is PlanStatus.UNKNOWN
    assert result.stats.seconds < 0.5 + MARGIN


def test_fast_mode_refutes_every_round_up_to_the_largest_bound() -> None:
    # the conflict budget doubled past what the solver takes (OverflowError from 945 on)
    result = run(
        "plan", CONVEYOR, "--goal", IMPOSSIBLE, "--max-steps", str(MAX_STEPS), "--budget", "60"
    )
    assert result.returncode == 1, result.stderr
    assert "Traceback" not in result.stderr
    assert f"no plan within {MAX_STEPS} rounds" in result.stdout


@pytest.mark.parametrize(
    ("args", "option"),
    [
        (("--goal", "conveyor.s2", "--goal", "conveyor.s1"), "--goal"),
        (("--goal", "conveyor.s2", "--max-steps", "3", "--max-steps", "4"), "--max-steps"),
        (("--goal", "conveyor.s2", "--budget", "1", "--budget", "2"), "--budget"),
        (("--goal", "conveyor.s2", "--backend", "sat", "--backend", "nusmv"), "--backend"),
    ],
)
def test_a_one_value_option_given_twice_is_refused(args: tuple[str, ...], option: str) -> None:
    line = usage_error(run("plan", CONVEYOR, *args))
    assert f"Invalid value for '{option}': given 2 times" in line
    assert "give it once" in line


def test_check_and_smv_refuse_repeated_options_too() -> None:
    line = usage_error(run("check", CONVEYOR, "--depth", "3", "--depth", "4"))
    assert "given 2 times (3, 4)" in line
    line = usage_error(run("smv", CONVEYOR, "-o", "a.smv", "--output", "b.smv"))
    assert "given 2 times (a.smv, b.smv)" in line


def test_a_start_value_given_twice_is_refused_where_it_was_typed() -> None:
    result = run(
        "plan",
        CONVEYOR,
        "--goal",
        "conveyor.s2",
        "--from",
        "conveyor.motor=true",
        "--from",
        "conveyor.motor=false",
    )
    assert result.returncode == 2
    assert result.stderr.splitlines() == [
        "--from: conveyor.motor is given twice (first as 'conveyor.motor=true')",
        "    conveyor.motor=false",
        "    ^^^^^^^^^^^^^^^^^^^^",
        "1 error",
    ]


@pytest.mark.parametrize(
    ("args", "option", "taken"),
    [
        (("--goal", "--optimal"), "--goal", "--optimal"),
        (("--goal", "conveyor.s2", "--from", "--json"), "--from", "--json"),
        (("--goal", "conveyor.s2", "--budget", "--optimal"), "--budget", "--optimal"),
    ],
)
def test_an_option_is_not_taken_for_the_value_of_another(
    args: tuple[str, ...], option: str, taken: str
) -> None:
    line = usage_error(run("plan", CONVEYOR, *args))
    assert f"'{option}'" in line
    assert f"{taken} is an option" in line or "is not a valid float" in line


@pytest.mark.parametrize(
    ("goal", "hint"),
    [
        ("conveyor.s1 / 2", "there is no division"),
        ("AG conveyor.s1", "temporal operators"),
        ("F conveyor.s2", "temporal operators"),
        ("EF(conveyor.s2)", "temporal operators"),
        ("conveyor.s1 U conveyor.s2", "temporal operators"),
    ],
)
def test_a_goal_with_division_or_temporal_operators_gets_a_hint(goal: str, hint: str) -> None:
    result = run("plan", CONVEYOR, "--goal", goal)
    assert result.returncode == 2
    first = result.stderr.splitlines()[0]
    assert hint in first
    assert not first.endswith("expected ")  # never an empty list of what was expected


def test_smv_output_that_cannot_be_written_is_bad_input(tmp_path: Path) -> None:
    missing = tmp_path / "no" / "such" / "folder.smv"
    result = run("smv", CONVEYOR, "-o", str(missing))
    assert result.returncode == 2
    assert result.stderr.splitlines() == [
        f"{missing}: cannot write the SMV text: No such file or directory",
        "1 error",
    ]
    if Path("/dev/full").exists():  # a full disk
        result = run("smv", CONVEYOR, "-o", "/dev/full")
        assert result.returncode == 2
        assert "No space left on device" in result.stderr
        assert Path("/dev/full").exists()


def test_the_budget_is_reported_as_spent_in_json() -> None:
    result = run(
        "plan",
        "examples/assembly_cell.yaml",
        "--goal",
        "false",
        "--max-steps",
        str(MAX_STEPS),
        "--optimal",
        "--budget",
        "0.5",
        "--json",
    )
    assert result.returncode == 1, result.stderr
    data = json.loads(result.stdout)
    assert data["status"] == "unknown"
    assert data["stats"]["seconds"] < 0.5 + MARGIN


def test_optimal_mode_searches_a_minute_unless_told_and_says_so(tmp_path: Path) -> None:
    said = run("plan", "examples/conveyor.yaml", "--goal", "conveyor.s2", "--optimal")
    assert said.returncode == 0, said.stderr
    assert "Proving the shortest plan: up to 60 s (--budget S to change" in said.stderr
    told = run(
        "plan", "examples/conveyor.yaml", "--goal", "conveyor.s2", "--optimal", "--budget", "5"
    )
    assert "up to 5 s" in told.stderr
    slow = tmp_path / "slow.yaml"
    text = (ROOT / CONVEYOR).read_text()  # the test may run from any folder
    slow.write_text(
        text.replace("model: conveyor", "model: conveyor\ndefaults: {plan_budget: 90s}", 1)
    )
    assert "up to 90 s" in run("plan", str(slow), "--goal", "conveyor.s2", "--optimal").stderr
    fast = run("plan", "examples/conveyor.yaml", "--goal", "conveyor.s2")
    assert fast.returncode == 0 and "Proving" not in fast.stderr
    # the NuSMV backends always prove the shortest plan: the same budget, the same rules
    nuxmv = ("--goal", "conveyor.s2", "--backend", "nuxmv")
    assert "up to 5 s" in run("plan", "examples/conveyor.yaml", *nuxmv, "--budget", "5").stderr
    assert "up to 90 s" in run("plan", str(slow), *nuxmv).stderr


def test_check_says_which_properties_ran_out_of_their_budget() -> None:
    args = ("check", "examples/conveyor_robot.yaml", "--property", "never_both")
    short = run(*args, "--budget", "0.01")
    assert short.returncode == 1
    assert "never_both: no answer within the budget of 0.01 s a property" in short.stdout
    assert "--budget 0.1" in short.stdout
    assert json.loads(run(*args, "--budget", "0.01", "--json").stdout)[0]["out_of_budget"]
    enough = run(*args)  # decided well within the default 10 s
    assert enough.returncode == 0 and "no answer within" not in enough.stdout
    assert not json.loads(run(*args, "--json").stdout)[0]["out_of_budget"]
