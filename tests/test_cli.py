"""The `seqplan` console script, run for real: output, JSON and exit codes."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from console import seqplan

ROOT = Path(__file__).resolve().parent.parent
SEQPLAN = Path(sys.executable).parent / "seqplan"


def run(*args: str) -> subprocess.CompletedProcess[str]:
    # as in a pipe: no terminal, no COLUMNS, so tables are printed wide and unwrapped
    env = {k: v for k, v in os.environ.items() if k != "COLUMNS"}
    return subprocess.run(
        [str(SEQPLAN), *args], capture_output=True, text=True, cwd=ROOT, check=False, env=env
    )


def test_show_lists_every_part_of_the_model() -> None:
    result = run("show", "examples/conveyor_robot.yaml")
    assert result.returncode == 0, result.stderr
    out = result.stdout
    assert "Model conveyor_robot (examples/conveyor_robot.yaml)" in out
    assert "4 resources, 13 variables (6 measured, 4 goal, 1 estimated, 2 decision)" in out
    assert "state space: 82,944 states (2^16.3)" in out
    for expected in [
        "robot.ref",
        "{home, conveyor, bin}",
        "robot.to_conveyor",
        "robot.act == robot.ref",
        "robot.ref := conveyor",
        "no_motor_near_robot",
        "scan",
        "camera.color == green",
        "deliver",
        "move before pick",
        "AG (product == s1 -> EF product == bin)",
        "effect_timeout 10s",
    ]:
        assert expected in out, expected
    # the depart effect has its own timeout, arrive the model's default
    depart = next(line for line in out.splitlines() if "conveyor.depart" in line)
    arrive = next(line for line in out.splitlines() if "conveyor.arrive" in line)
    assert depart.rstrip().endswith("2s") and arrive.rstrip().endswith("10s")
    assert result.stderr == ""


def test_show_json_is_the_model_as_data() -> None:
    result = run("show", "--json", "examples/conveyor.yaml")
    assert result.returncode == 0
    data = json.loads(result.stdout)
    assert data["model"] == "conveyor" and data["state_space"] == 48
    (conveyor,) = data["resources"]
    assert [v["name"] for v in conveyor["variables"]] == [
        "conveyor.s1",
        "conveyor.s2",
        "conveyor.motor",
        "conveyor.between",
    ]
    depart = next(t for t in conveyor["transitions"] if t["name"] == "conveyor.depart")
    assert depart == {
        "name": "conveyor.depart",
        "kind": "effect",
        "resource": "conveyor",
        "guard": "conveyor.motor && conveyor.s1 && !conveyor.between",
        "actions": "conveyor.s1 := false, conveyor.between := true",
        "timeout": 10.0,
        "doc": "",
    }
    assert data["decisions"][0]["domain"] == {
        "type": "enum",
        "text": "{s1, s2, robot}",
        "values": ["s1", "s2", "robot"],
        "size": 3,
    }
    assert data["operations"][0]["variants"][0]["effects"] == "product := s2"


def test_bad_model_exits_2_with_located_errors_on_stderr(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text('model: m\ndecisions:\n  x: "bool = true"\nspecs:\n  s: "x && y"\n')
    result = run("show", str(bad))
    assert result.returncode == 2
    assert result.stdout == ""
    assert result.stderr.splitlines() == [
        f"{bad}:5:12: specs.s: unknown variable 'y' in the specification",
        '      s: "x && y"',
        "               ^",
        "1 error",
    ]


def test_missing_file_and_usage_errors_exit_2() -> None:
    missing = run("show", "nowhere.yaml")
    assert missing.returncode == 2 and "nowhere.yaml: no such file" in missing.stderr
    assert "Traceback" not in missing.stderr
    usage = run("show")
    assert usage.returncode == 2 and "Missing argument 'MODEL'" in usage.stderr
    unknown = run("frobnicate")
    assert unknown.returncode == 2 and "No such command" in unknown.stderr


def test_python_dash_m_and_version() -> None:
    module = subprocess.run(
        [sys.executable, "-m", "seqplan", "show", "--json", "examples/conveyor.yaml"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        check=False,
    )
    assert module.returncode == 0 and json.loads(module.stdout)["model"] == "conveyor"
    version = run("--version")
    assert version.returncode == 0 and version.stdout.startswith("seqplan, version 0.1.0")


def test_plan_the_thesis_conveyor() -> None:
    result = run("plan", "examples/conveyor.yaml", "--goal", "conveyor.s2")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0].startswith("Plan to conveyor.s2: 3 steps (fast mode, 3 rounds")
    assert "not proven shortest" in lines[0]
    header = lines[1].split()
    assert "conveyor.motor" in header and header[-1] == "transition"
    rows = [line.split("│") for line in lines[3:]]
    assert [r[-1].strip() for r in rows] == [
        "conveyor.start",
        "conveyor.depart",
        "conveyor.arrive",
        "-",
    ]
    data = json.loads(
        run("plan", "examples/conveyor.yaml", "--goal", "conveyor.s2", "--json").stdout
    )
    assert data["status"] == "found"
    assert data["plan"]["transitions"] == ["conveyor.start", "conveyor.depart", "conveyor.arrive"]
    assert data["plan"]["steps"][2]["depends_on"] == [0, 1]


def test_plan_cancel_from_between_stops_the_motor() -> None:
    args = [
        "--from",
        "conveyor.motor=true",
        "--from",
        "conveyor.s1=false",
        "--from",
        "conveyor.between=true",
    ]
    for extra in ([], ["--optimal"]):
        result = run(
            "plan", "examples/conveyor.yaml", "--goal", "!conveyor.s2", *args, *extra, "--json"
        )
        assert result.returncode == 0
        data = json.loads(result.stdout)
        assert data["plan"]["transitions"] == ["conveyor.stop"]
        assert data["stats"]["proven_shortest"] is bool(extra)


def test_plan_without_a_plan_exits_1_and_says_why() -> None:
    result = run("plan", "examples/conveyor.yaml", "--goal", "conveyor.s2 && conveyor.s1")
    assert result.returncode == 1
    assert result.stdout.startswith(
        "No plan to conveyor.s2 && conveyor.s1: no plan within 30 rounds"
    )
    data = json.loads(
        run("plan", "examples/conveyor.yaml", "--goal", "product == robot", "--json").stdout
    )
    assert data == {**data, "status": "no_plan", "plan": None}
    assert data["reason"] == "no transition can make product == robot"


def test_plan_bad_goal_and_start_values_exit_2() -> None:
    result = run(
        "plan", "examples/conveyor.yaml", "--goal", "conveyor.s3", "--from", "conveyor.s1=maybe"
    )
    assert result.returncode == 2
    assert "--goal: unknown variable 'conveyor.s3' in the expression" in result.stderr
    assert "--from: 'maybe' is not in the domain bool of conveyor.s1" in result.stderr
    assert result.stderr.rstrip().endswith("2 errors")


def test_check_every_property_with_a_readable_counterexample() -> None:
    result = run("check", "examples/conveyor_robot.yaml")
    assert result.returncode == 1  # not_home_loaded is violated
    out = result.stdout
    rows = {
        line.split("│")[0].strip(): [cell.strip() for cell in line.split("│")[1:]]
        for line in out.splitlines()
        if "│" in line and line.split("│")[1].strip() in ("ctl", "ltl", "invar")
    }
    verdicts = {name: row[1] for name, row in rows.items()}
    assert verdicts == {
        "motor_safe": "holds",
        "delivers": "holds",
        "settles": "holds",
        "never_both": "holds",
        "not_home_loaded": "violated",
    }
    backends = {name: row[3].split()[0] for name, row in rows.items()}
    assert backends["motor_safe"] == backends["settles"] == "nusmv"  # auto: NuSMV for CTL/LTL
    assert backends["not_home_loaded"] == "sat"  # and SAT for invariants
    assert (
        "not_home_loaded is violated: !(robot.holding && robot.act == home) fails in the last state"
        in out
    )
    data = json.loads(
        run(
            "check", "examples/conveyor_robot.yaml", "--property", "not_home_loaded", "--json"
        ).stdout
    )
    (only,) = data
    assert only["verdict"] == "violated"
    trace = only["trace"]
    assert len(trace["transitions"]) == 12 and trace["transitions"][-1] == "robot.reach"
    last = trace["steps"][-1]["state"]
    assert last["robot.holding"] is True and last["robot.act"] == "home"
    holds = run("check", "examples/conveyor_robot.yaml", "--property", "never_both")
    assert holds.returncode == 0


def test_check_unknown_or_unsupported_property_exits_2() -> None:
    result = run(
        "check", "examples/conveyor_robot.yaml", "--property", "motor_safe", "--property", "nope"
    )
    assert result.returncode == 2
    assert "unknown property 'nope'" in result.stderr
    sat = run(
        "check", "examples/conveyor_robot.yaml", "--property", "motor_safe", "--backend", "sat"
    )
    assert sat.returncode == 2
    assert "the SAT backend checks invariants only, and motor_safe is CTL" in sat.stderr
    assert "Traceback" not in sat.stderr
    built_in = run("check", "examples/conveyor_robot.yaml", "--operations", "--backend", "sat")
    assert built_in.returncode == 2 and "op.move is CTL" in built_in.stderr
    # not asked for by name, the model's CTL and LTL properties are skipped on SAT
    all_of_them = run("check", "examples/conveyor_robot.yaml", "--backend", "sat", "--json")
    verdicts = {r["property"]: r["verdict"] for r in json.loads(all_of_them.stdout)}
    assert verdicts == {
        "motor_safe": "skipped",
        "delivers": "skipped",
        "settles": "skipped",
        "never_both": "holds",
        "not_home_loaded": "violated",
    }


LIGHT_COMMANDS = """
import sys
from click.testing import CliRunner
from seqplan.tui.cli import cli

result = CliRunner().invoke(cli, sys.argv[1:])
assert result.exit_code == 0, result.output
heavy = ("seqplan.runtime.engine", "seqplan.backends.nusmv.process", "jinja2", "pymunk", "PIL")
print(" ".join(name for name in heavy if name in sys.modules))
"""


@pytest.mark.parametrize(
    "args",
    [
        ["plan", "examples/conveyor.yaml", "--goal", "conveyor.s2"],
        ["show", "examples/conveyor.yaml"],
        ["guards", "examples/conveyor_robot.yaml"],
    ],
)
def test_a_command_loads_only_what_it_needs(args: list[str]) -> None:
    """Start-up is mostly imports: `plan` loads neither the engine, nor NuSMV, nor Jinja2,
    nor the physics and its pictures (issue 13's start-up target)."""
    done = subprocess.run(
        [sys.executable, "-c", LIGHT_COMMANDS, *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == ""


def test_the_grammar_is_cached_per_machine_and_a_bad_cache_is_rebuilt(tmp_path: Path) -> None:
    args = ("show", "examples/conveyor.yaml")
    env = {"XDG_CACHE_HOME": str(tmp_path)}
    first = seqplan(*args, env=env)
    cached = tmp_path / "seqplan" / "grammar.lark-cache"
    assert first.returncode == 0 and cached.stat().st_size > 1000
    again = seqplan(*args, env=env)
    assert (again.returncode, again.stdout, again.stderr) == (0, first.stdout, first.stderr)
    cached.write_bytes(b"not a cache")  # half written by another process, say
    spoilt = seqplan(*args, env=env)
    assert (spoilt.returncode, spoilt.stdout, spoilt.stderr) == (0, first.stdout, first.stderr)
    assert cached.stat().st_size > 1000  # written anew
    blocked = tmp_path / "file"
    blocked.write_text("a file where the cache folder would go")
    nowhere = seqplan(*args, env={"XDG_CACHE_HOME": str(blocked)})
    assert (nowhere.returncode, nowhere.stdout, nowhere.stderr) == (0, first.stdout, first.stderr)
