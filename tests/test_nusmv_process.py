"""The NuSMV worker process: reused across calls, killed on timeout and cancel, restarted on
the next call, and a crash or a rejected model is an error with NuSMV's message."""

from __future__ import annotations

import os
import select
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest

from seqplan import Model, load_model
from seqplan.backends.guards import guarded
from seqplan.backends.nusmv.checker import NusmvChecker
from seqplan.backends.nusmv.executable import ExecutablePlanner
from seqplan.backends.nusmv.messages import explain_error
from seqplan.backends.nusmv.planner import NusmvPlanner
from seqplan.backends.nusmv.process import NusmvProcess, NusmvUserError
from seqplan.backends.smv.generate import check_model, plan_model
from seqplan.planning import Mode, PlanningProblem, PlanResult, PlanStatus
from seqplan.protocols import BackendError, Cancelled, CancelToken, Verdict
from seqplan.query import resolve_predicate

ROOT = Path(__file__).parent.parent


def conveyor_robot() -> Model:
    return guarded(load_model(ROOT / "examples" / "conveyor_robot.yaml"))


def long_problem(model: Model, budget: float) -> PlanningProblem:
    """Unreachable within the bound and expensive to refute: BMC works up to the end."""
    goal = resolve_predicate(model, "bin.full && conveyor.s1")
    return PlanningProblem(model.initial_state(), goal, max_steps=60, budget=budget)


def test_one_worker_answers_every_property_and_plan() -> None:
    model = conveyor_robot()
    process = NusmvProcess()
    try:
        checker = NusmvChecker(model, process)
        verdicts = {
            p.name: checker.check(p, together=model.properties).verdict for p in model.properties
        }
        assert verdicts["motor_safe"] is Verdict.HOLDS
        assert verdicts["not_home_loaded"] is Verdict.VIOLATED
        planner = NusmvPlanner(model, process)
        goal = resolve_predicate(model, "bin.full")
        result = planner.plan(PlanningProblem(model.initial_state(), goal, mode=Mode.OPTIMAL))
        assert result.status is PlanStatus.FOUND
        assert result.plan is not None and len(result.plan.steps) == 14
        assert process.starts == 1
    finally:
        process.stop()


def test_replans_from_other_states_reuse_the_loaded_model() -> None:
    model = conveyor_robot()
    planner = NusmvPlanner(model)
    goal = resolve_predicate(model, "bin.full")
    try:
        first = planner.plan(PlanningProblem(model.initial_state(), goal))
        assert first.plan is not None and len(first.plan.steps) == 14
        halfway = first.plan.steps[6].state  # a replan from where the cell got to
        again = planner.plan(PlanningProblem(halfway, goal))
        assert again.plan is not None and len(again.plan.steps) == 14 - 7
        assert again.plan.initial == halfway
        assert planner.process.loads == 1
        other = planner.plan(PlanningProblem(halfway, resolve_predicate(model, "robot.grip")))
        assert other.status is PlanStatus.FOUND
        assert planner.process.loads == 2  # another goal is another module
    finally:
        planner.process.stop()


def test_a_budget_kills_the_worker_and_the_next_call_starts_a_new_one() -> None:
    model = conveyor_robot()
    planner = NusmvPlanner(model)
    try:
        started = time.monotonic()
        result = planner.plan(long_problem(model, budget=0.5))
        assert result.status is PlanStatus.UNKNOWN
        assert "time budget" in result.reason
        assert time.monotonic() - started < 5
        goal = resolve_predicate(model, "conveyor.motor")
        again = planner.plan(PlanningProblem(model.initial_state(), goal))
        assert again.status is PlanStatus.FOUND
        assert again.plan is not None and again.plan.transitions == ("conveyor.start",)
        assert planner.process.starts == 2
    finally:
        planner.process.stop()


def test_cancel_from_another_thread_stops_a_running_search() -> None:
    model = conveyor_robot()
    process = NusmvProcess()
    smv = plan_model(model, long_problem(model, budget=60))
    working = threading.Event()
    outcome: list[BaseException] = []

    def search() -> None:
        try:
            process.request(
                "ltl_bmc",
                smv.specs[0][1],
                60,
                False,
                progress=lambda k: working.set() if k >= 2 else None,
                model=smv.text,
            )
        except BaseException as error:  # the thread reports what ended it
            outcome.append(error)

    thread = threading.Thread(target=search)
    thread.start()
    assert working.wait(timeout=30), "the worker never reported progress"
    process.cancel()
    thread.join(timeout=10)
    try:
        assert not thread.is_alive()
        assert len(outcome) == 1 and isinstance(outcome[0], Cancelled)
        assert outcome[0].reason == "cancelled"
        assert process.request("load", smv.text) == 1  # a fresh worker serves the next call
        assert process.starts == 2
    finally:
        process.stop()


class WatchedProcess(NusmvProcess):
    """A worker that says when a BMC search is under way (two lengths refuted)."""

    def __init__(self) -> None:
        super().__init__()
        self.working = threading.Event()

    def request(
        self, op: str, *args: Any, progress: Callable[[Any], None] | None = None, **options: Any
    ) -> Any:
        def report(k: int) -> None:
            if k >= 2:
                self.working.set()
            if progress is not None:
                progress(k)

        return super().request(op, *args, progress=report, **options)


def test_a_planners_token_kills_the_worker_and_the_next_call_starts_a_new_one() -> None:
    model = conveyor_robot()
    process = WatchedProcess()
    planner = NusmvPlanner(model, process)
    token = CancelToken()
    outcome: list[PlanResult] = []
    thread = threading.Thread(
        target=lambda: outcome.append(planner.plan(long_problem(model, 60), token))
    )
    thread.start()
    try:
        assert process.working.wait(timeout=30), "the worker never reported progress"
        token.cancel()
        thread.join(timeout=10)
        assert not thread.is_alive()
        (result,) = outcome
        assert result.status is PlanStatus.UNKNOWN
        assert result.reason.startswith("cancelled (no plan of up to ")
        goal = resolve_predicate(model, "conveyor.motor")
        again = planner.plan(PlanningProblem(model.initial_state(), goal), CancelToken())
        assert again.status is PlanStatus.FOUND
        assert process.starts == 2
    finally:
        process.stop()


def test_prepare_starts_the_worker_and_close_stops_it() -> None:
    model = conveyor_robot()
    planner = NusmvPlanner(model)
    try:
        planner.prepare()
        assert planner.process.starts == 1
        goal = resolve_predicate(model, "conveyor.motor")
        assert planner.plan(PlanningProblem(model.initial_state(), goal)).status is PlanStatus.FOUND
        assert planner.process.starts == 1  # the first problem found the worker running
    finally:
        planner.close()
    assert planner.process._process is None


def test_closing_a_planner_leaves_a_shared_worker_running() -> None:
    model = conveyor_robot()
    process = NusmvProcess()
    try:
        planner = NusmvPlanner(model, process)
        planner.prepare()
        planner.close()
        assert process._process is not None and process._process.poll() is None
    finally:
        process.stop()


def test_a_token_cancelled_before_the_call_starts_no_worker() -> None:
    model = conveyor_robot()
    planner = NusmvPlanner(model)
    token = CancelToken()
    token.cancel()
    result = planner.plan(long_problem(model, 60), token)
    assert result.status is PlanStatus.UNKNOWN and result.reason == "cancelled"
    assert planner.process.starts == 0


def test_a_worker_that_dies_mid_request_is_a_backend_error_not_a_hang() -> None:
    model = conveyor_robot()
    process = NusmvProcess()
    smv = plan_model(model, long_problem(model, budget=60))

    def kill_it(k: int) -> None:
        assert process._process is not None
        os.kill(process._process.pid, signal.SIGKILL)

    try:
        with pytest.raises(BackendError, match=r"NuSMV stopped \(exit code -9\)"):
            process.request("ltl_bmc", smv.specs[0][1], 60, False, progress=kill_it, model=smv.text)
        assert process.request("load", smv.text) == 1
        assert process.starts == 2
    finally:
        process.stop()


def test_nusmv_complaints_name_the_model_and_the_transition() -> None:
    model = conveyor_robot()
    smv = check_model(model, model.properties)
    broken = smv.text.replace("robot__close -> (", "robot__close -> (nowhere & ", 1)
    assert broken != smv.text
    process = NusmvProcess()
    try:
        with pytest.raises(NusmvUserError) as caught:
            process.request("ctl", "motor_safe", False, model=broken)
    finally:
        process.stop()
    message = explain_error(replace(smv, text=broken), model, caught.value.message)
    assert '"nowhere" undefined' in message
    line = next(t.location for t in model.all_transitions if t.name == "robot.close")
    assert line is not None
    assert f"controlled robot.close at {line.file}:{line.line}:{line.column}" in message
    assert ".smv" not in message


CALLER = """
import sys
sys.path.insert(0, sys.argv[1])
from bolt_cell import bolt_cell
from seqplan.backends.nusmv.process import NusmvProcess
from seqplan.backends.smv.generate import check_model
from seqplan.model import Property, PropertyKind
from seqplan.query import resolve_predicate

model, goal = bolt_cell(3, 6)  # unguarded, its reachable states take NuSMV minutes
holds = Property("p", PropertyKind.INVAR, "", predicate=resolve_predicate(model, goal + " || true"))
smv = check_model(model, [holds])
process = NusmvProcess()
conn = process._ensure()
conn.send(("load", smv.text))
conn.recv()
conn.send(("ctl", smv.specs[0][1], False))  # the worker is busy with this for minutes
print(process._process.pid, flush=True)
conn.recv()
"""


def test_the_worker_dies_with_a_caller_that_is_killed(tmp_path: Path) -> None:
    """Even in one long NuSMV computation, which reads no request and sends no report."""
    caller = subprocess.Popen(
        [sys.executable, "-c", CALLER, str(ROOT / "benchmarks")],
        stdout=subprocess.PIPE,
        text=True,
        env={**os.environ, "TMPDIR": str(tmp_path)},  # SIGKILL leaves its folder behind
    )
    assert caller.stdout is not None
    worker = int(caller.stdout.readline())
    watch = os.pidfd_open(worker)
    try:
        caller.kill()
        caller.wait(timeout=10)
        ended, _, _ = select.select([watch], [], [], 10)  # readable once the worker is gone
        assert ended, "the worker outlived its caller"
    finally:
        os.close(watch)
        caller.stdout.close()


def test_cancel_kills_a_running_executable() -> None:
    model = conveyor_robot()
    planner = ExecutablePlanner(model)
    token = CancelToken()
    outcome: list[PlanResult] = []
    thread = threading.Thread(
        target=lambda: outcome.append(planner.plan(long_problem(model, 60), token))
    )
    thread.start()
    assert planner.executable.busy.wait(timeout=30), "the executable never started"
    token.cancel()
    thread.join(timeout=10)
    assert not thread.is_alive()
    (result,) = outcome
    assert result.status is PlanStatus.UNKNOWN
    assert result.reason == f"{planner.name} was cancelled"
    again = planner.plan(
        PlanningProblem(model.initial_state(), resolve_predicate(model, "robot.grip"))
    )
    assert again.status is PlanStatus.FOUND  # the next call runs as usual
