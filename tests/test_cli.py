"""The `seqplan` console script, run for real: output, JSON and exit codes."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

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
    assert "3 resources, 12 variables (5 measured, 4 goal, 1 estimated, 2 decision)" in out
    assert "state space: 41,472 states (2^15.3)" in out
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
