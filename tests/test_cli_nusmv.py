"""`seqplan check` with CTL and LTL, `seqplan smv` and `seqplan plan --backend`, run for real."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from test_cli import ROOT, run

from seqplan import load_model
from seqplan.backends.nusmv.executable import ExecutableChecker, find_executable
from seqplan.planning import Plan, PlanStep
from seqplan.protocols import BackendError
from seqplan.system import System


def check_json(*args: str) -> tuple[int, dict[str, dict[str, object]]]:
    result = run("check", *args, "--json")
    assert "Traceback" not in result.stderr, result.stderr
    return result.returncode, {entry["property"]: entry for entry in json.loads(result.stdout)}


def as_plan(trace: dict[str, object]) -> Plan:
    steps = trace["steps"]
    assert isinstance(steps, list) and isinstance(trace["initial"], dict)
    return Plan(trace["initial"], tuple(PlanStep(s["transition"], s["state"]) for s in steps))


def is_path(system: System, plan: Plan) -> bool:
    state = plan.initial
    for step in plan.steps:
        t = system.by_name[step.transition]
        if dict(step.state) not in list(system.successors(t, state)):
            return False
        state = step.state
    return True


def test_liveness_fails_without_fairness_with_a_lasso_and_holds_with_it() -> None:
    code, unfair = check_json("docs/examples/liveness.yaml")
    assert code == 1
    arrives = unfair["arrives"]
    assert arrives["verdict"] == "violated" and arrives["trace_is"] == "counterexample"
    loop = arrives["loop_start"]
    assert isinstance(loop, int)
    trace = as_plan(arrives["trace"])  # type: ignore[arg-type]
    states = trace.states()
    assert states[-1] == states[loop]  # the lasso closes
    assert all(s["conveyor.motor"] and not s["conveyor.s2"] for s in states[loop:])
    system = System(load_model(ROOT / "docs/examples/liveness.yaml"), spontaneous=True)
    assert is_path(system, trace)
    witness = unfair["can_arrive"]
    assert witness["verdict"] == "holds" and witness["trace_is"] == "witness"
    assert as_plan(witness["trace"]).states()[-1]["conveyor.s2"] is True  # type: ignore[arg-type]

    code, fair = check_json("docs/examples/liveness_fair.yaml")
    assert code == 0
    assert fair["arrives"]["verdict"] == "holds"


def test_the_lasso_is_marked_in_the_table() -> None:
    out = run("check", "docs/examples/liveness.yaml").stdout
    assert "arrives is violated: G (conveyor.motor -> F conveyor.s2); a counterexample" in out
    assert "↺ the last state is state 1 again" in out
    assert "can_arrive holds: EF conveyor.s2; a path that shows it" in out


def test_operations_and_deadlock_checks() -> None:
    code, results = check_json("examples/conveyor_robot.yaml", "--operations", "--deadlock")
    assert code == 1
    assert set(results) == {"op.move", "op.pick", "op.place", "op.scan", "deadlock"}
    assert results["op.move"]["verdict"] == "holds"
    assert results["deadlock"]["verdict"] == "holds"
    # open loop: the robot may pick before the camera looked, and then scan can never finish
    scan = results["op.scan"]
    assert scan["verdict"] == "violated"
    last = as_plan(scan["trace"]).states()[-1]  # type: ignore[arg-type]
    assert last["product"] == "s2" and last["robot.holding"] is True


def test_a_reachable_deadlock_is_found(tmp_path: Path) -> None:
    model = tmp_path / "stuck.yaml"
    model.write_text(
        "model: stuck\nresources:\n  r:\n    goal: {x: 0..2 = 0}\n"
        "    controlled:\n      up: 'x < 2 / x := x + 1'\n"
    )
    code, results = check_json(str(model), "--deadlock")
    assert code == 1
    trace = as_plan(results["deadlock"]["trace"])  # type: ignore[arg-type]
    assert trace.transitions == ("r.up", "r.up") and trace.states()[-1]["r.x"] == 2


def test_a_ctl_syntax_error_points_at_its_column(tmp_path: Path) -> None:
    model = tmp_path / "bad.yaml"
    model.write_text(
        "model: bad\nresources:\n  r:\n    goal: {x: bool = false}\n"
        'verify:\n  p: {ctl: "AG (r.x -> EF"}\n  q: {ltl: "AG r.x"}\n'
    )
    result = run("check", str(model))
    assert result.returncode == 2
    assert f"{model}:6:26: verify.p: the expression ends too early" in result.stderr
    assert f"{model}:7:13: verify.q: 'AG' is a CTL operator" in result.stderr
    assert "Traceback" not in result.stderr


def test_both_nusmv_backends_give_the_same_verdicts() -> None:
    _, library = check_json("examples/conveyor_robot.yaml", "--backend", "nusmv")
    _, executable = check_json("examples/conveyor_robot.yaml", "--backend", "nuxmv")
    assert {n: r["verdict"] for n, r in library.items()} == {
        n: r["verdict"] for n, r in executable.items()
    }
    assert library["not_home_loaded"]["verdict"] == "violated"
    assert str(executable["motor_safe"]["backend"]).startswith(("NuSMV", "nuXmv"))


def test_ltl_by_bmc_refutes_but_does_not_prove() -> None:
    _, results = check_json("docs/examples/liveness.yaml", "--engine", "bmc", "--depth", "6")
    assert results["arrives"]["verdict"] == "violated"
    assert results["arrives"]["backend"] == "nusmv bmc"
    _, fair = check_json("docs/examples/liveness_fair.yaml", "--engine", "bmc", "--depth", "6")
    assert fair["arrives"]["verdict"] == "unknown"
    assert "BMC cannot prove" in str(fair["arrives"]["detail"])


def test_plan_with_nusmv_is_as_short_as_the_optimal_sat_plan() -> None:
    args = ("plan", "examples/conveyor_robot.yaml", "--goal", "bin.full", "--json")
    sat = json.loads(run(*args, "--optimal").stdout)
    for backend in ("nusmv", "nuxmv"):
        result = run(*args, "--backend", backend)
        assert result.returncode == 0, result.stderr
        # a proof asked for by hand: the optimal mode's budget, not the runtime's 2 s, and
        # nothing of the worker's clean-up at exit on stderr
        assert result.stderr == (
            "Proving the shortest plan: up to 60 s (--budget S to change, Ctrl-C to stop)\n"
        )
        found = json.loads(result.stdout)
        assert found["stats"]["proven_shortest"] is True
        assert len(found["plan"]["transitions"]) == len(sat["plan"]["transitions"]) == 14


def test_smv_writes_a_model_nusmv_accepts(tmp_path: Path) -> None:
    target = tmp_path / "model.smv"
    result = run("smv", "examples/conveyor_robot.yaml", "-o", str(target))
    assert result.returncode == 0, result.stderr
    text = target.read_text()
    assert "IVAR" in text and "conveyor__start : boolean;" in text
    assert "--   conveyor__motor = conveyor.motor" in text  # the name map, for the reader
    assert "CTLSPEC NAME motor_safe :=" in text and "JUSTICE" in text
    executable = find_executable()
    assert executable is not None
    ran = subprocess.run(
        [executable, str(target)], capture_output=True, text=True, check=False, cwd=tmp_path
    )
    assert "-- invariant !(robot__holding & robot__act = home)  is false" in ran.stdout
    assert "is true" in ran.stdout and "rror" not in ran.stdout + ran.stderr

    plan = run(
        "smv", "examples/conveyor_robot.yaml", "--goal", "bin.full", "--from", "bin.full=false"
    )
    assert plan.returncode == 0
    assert "LTLSPEC NAME plan := G !_final;" in plan.stdout


def test_a_missing_executable_says_how_to_get_one(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(shutil, "which", lambda name: None)
    monkeypatch.setattr(sys, "executable", str(tmp_path / "python"))
    assert find_executable() is None
    with pytest.raises(BackendError) as caught:
        ExecutableChecker(load_model(ROOT / "examples" / "conveyor.yaml"))
    message = str(caught.value)
    assert "no nuXmv or NuSMV executable found on PATH" in message
    assert "make setup" in message and "https://nuxmv.fbk.eu" in message


def test_the_executable_reads_lassos_too() -> None:
    code, results = check_json("docs/examples/liveness.yaml", "--backend", "nuxmv")
    assert code == 1
    arrives = results["arrives"]
    loop = arrives["loop_start"]
    assert arrives["verdict"] == "violated" and isinstance(loop, int)
    states = as_plan(arrives["trace"]).states()  # type: ignore[arg-type]
    assert states[-1] == states[loop]


def test_invariants_and_deadlocks_do_not_depend_on_fairness(tmp_path: Path) -> None:
    """Fairness restricts the paths CTL and LTL speak of; an invariant is about every
    reachable state, and a dead end is one even where no fair path passes."""
    model = tmp_path / "dead_end.yaml"
    model.write_text(
        "model: dead_end\nresources:\n  c:\n    goal: {motor: bool = false, lamp: bool = false}\n"
        "    controlled:\n      start: '!motor / motor := true'\n"
        "      blink: '!motor / lamp := !lamp'\n"
        "verify:\n  never_on: {invar: '!c.motor'}\n  ag_never_on: {ctl: 'AG !c.motor'}\n"
        "fairness:\n  - '!c.motor'\n"
    )
    for backend in ("auto", "sat", "nusmv", "nuxmv"):
        _, results = check_json(str(model), "--backend", backend, "--property", "never_on")
        assert results["never_on"]["verdict"] == "violated", backend
    for backend in ("nusmv", "nuxmv"):
        _, results = check_json(str(model), "--backend", backend, "--deadlock")
        assert results["deadlock"]["verdict"] == "violated", backend
        # fair CTL: the dead end has no fair path, so AG !c.motor holds on the fair paths
        _, ctl = check_json(str(model), "--backend", backend, "--property", "ag_never_on")
        assert ctl["ag_never_on"]["verdict"] == "holds", backend
