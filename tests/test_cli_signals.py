"""Issue 14, class 6: pipes and signals end `seqplan` with the documented exit code, and leave
no process and no temporary file behind (the NuSMV executable, pynusmv's worker, its log).

Each test runs `seqplan` in a process group of its own with a temporary directory of its
own, waits (with a deadline) until NuSMV runs, signals it, and then looks at what is left.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from seqplan import scratch
from seqplan.backends.nusmv.executable import find_executable
from seqplan.backends.nusmv.process import nusmv_available

ROOT = Path(__file__).resolve().parent.parent
SEQPLAN = Path(sys.executable).parent / "seqplan"
TIMEOUT = 30.0
PIGEONS = " && ".join(f"cell.p{i} != none" for i in range(9))
"""A goal NuSMV's BMC needs far longer than a test to refute."""

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")


def group_members(group: int) -> list[int]:
    """The processes of a process group, from /proc."""
    members = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if fields[0] != "Z" and int(fields[2]) == group:  # state, ppid, pgrp
            members.append(int(entry.name))
    return members


def wait_for(condition: Callable[[], object], what: str) -> None:
    deadline = time.monotonic() + TIMEOUT
    while not condition():
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.02)


@contextmanager
def seqplan_group(args: list[str], tmp: Path) -> Iterator[subprocess.Popen[str]]:
    """`seqplan ARGS` in its own process group with TMPDIR=tmp; whatever is left of the group
    when the test ends (only when it failed) is killed."""
    env = {**os.environ, "TMPDIR": str(tmp)}
    process = subprocess.Popen(
        [str(SEQPLAN), *args],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
        env=env,
        start_new_session=True,
    )
    try:
        yield process
    finally:
        if group_members(process.pid):
            os.killpg(process.pid, signal.SIGKILL)
        process.wait(timeout=TIMEOUT)
        if process.stderr is not None:
            process.stderr.close()


def nusmv_children(group: int, parent: int) -> list[int]:
    return [pid for pid in group_members(group) if pid != parent]


def plan_pigeons(backend: str) -> list[str]:
    return [
        "plan",
        "docs/examples/pigeons.yaml",
        "--goal",
        PIGEONS,
        "--unguarded",
        "--backend",
        backend,
        "--budget",
        "600",
    ]


needs_executable = pytest.mark.skipif(find_executable() is None, reason="no NuSMV executable")
needs_pynusmv = pytest.mark.skipif(not nusmv_available(), reason="pynusmv is not installed")


@needs_executable
@pytest.mark.parametrize(
    ("signum", "code"),
    [(signal.SIGINT, 130), (signal.SIGTERM, 143), (signal.SIGHUP, 129), (signal.SIGQUIT, 131)],
)
def test_a_signal_to_seqplan_alone_ends_the_executable_and_its_folder(
    tmp_path: Path, signum: int, code: int
) -> None:
    # the signal goes to seqplan only (as `kill` sends it), not to NuSMV as Ctrl-C would
    with seqplan_group(plan_pigeons("nuxmv"), tmp_path) as process:
        wait_for(lambda: nusmv_children(process.pid, process.pid), "NuSMV to run")
        wait_for(lambda: list(tmp_path.glob("seqplan-tmp-*/smv-*/model.smv")), "its files")
        process.send_signal(signum)
        assert process.wait(timeout=TIMEOUT) == code
        assert process.stderr is not None
        err = process.stderr.read()
        assert "Traceback" not in err
        assert err.splitlines() == [
            "Proving the shortest plan: up to 600 s (--budget S to change, Ctrl-C to stop)",
            "interrupted"
            if signum == signal.SIGINT
            else f"terminated ({signal.Signals(signum).name})",
        ]
        wait_for(lambda: not group_members(process.pid), "NuSMV to end")
        assert list(tmp_path.iterdir()) == []


@needs_pynusmv
def test_sigterm_ends_the_pynusmv_worker_and_removes_its_log(tmp_path: Path) -> None:
    with seqplan_group(plan_pigeons("nusmv"), tmp_path) as process:
        wait_for(lambda: nusmv_children(process.pid, process.pid), "the worker to run")
        wait_for(lambda: list(tmp_path.glob("seqplan-tmp-*/nusmv-*.log")), "the worker's log")
        process.send_signal(signal.SIGTERM)
        assert process.wait(timeout=TIMEOUT) == 143
        wait_for(lambda: not group_members(process.pid), "the worker to end")
        assert list(tmp_path.iterdir()) == []


@needs_executable
def test_after_sigkill_nusmv_dies_too_and_the_next_run_sweeps_the_folder(tmp_path: Path) -> None:
    with seqplan_group(plan_pigeons("nuxmv"), tmp_path) as process:
        wait_for(lambda: nusmv_children(process.pid, process.pid), "NuSMV to run")
        process.send_signal(signal.SIGKILL)
        assert process.wait(timeout=TIMEOUT) == -signal.SIGKILL
        wait_for(lambda: not group_members(process.pid), "NuSMV to die with seqplan")
    assert len(list(tmp_path.glob("seqplan-tmp-*/smv-*/model.smv"))) == 1  # nothing removed it
    other = tmp_path / "seqplan-test-journals-x"  # not ours: kept
    other.mkdir()
    env = {**os.environ, "TMPDIR": str(tmp_path)}
    shown = subprocess.run(
        [str(SEQPLAN), "show", "examples/conveyor.yaml"],
        capture_output=True,
        cwd=ROOT,
        env=env,
        timeout=TIMEOUT,
        check=False,
    )
    assert shown.returncode == 0
    assert list(tmp_path.iterdir()) == [other]


def test_the_sweep_keeps_the_folders_of_live_processes(tmp_path: Path) -> None:
    mine = tmp_path / f"seqplan-tmp-{os.getpid()}-abc"
    parent = tmp_path / f"seqplan-tmp-{os.getppid()}-abc"
    with subprocess.Popen([sys.executable, "-c", "pass"]) as gone:
        gone.wait(timeout=TIMEOUT)
    dead = tmp_path / f"seqplan-tmp-{gone.pid}-abc"
    old_log = tmp_path / f"seqplan-nusmv-{gone.pid}-1234"
    for folder in (mine, parent, dead):
        folder.mkdir()
        (folder / "model.smv").write_text("MODULE main")
    old_log.write_text("log")
    assert sorted(scratch.sweep(tmp_path)) == sorted([dead, old_log])
    assert sorted(tmp_path.iterdir()) == sorted([mine, parent])


def closed_stdout(args: list[str]) -> subprocess.CompletedProcess[str]:
    """`seqplan ARGS | head -0`, made deterministic: the pipe is closed before it writes."""
    read, write = os.pipe()
    os.close(read)
    try:
        return subprocess.run(
            [str(SEQPLAN), *args],
            stdout=write,
            stderr=subprocess.PIPE,
            text=True,
            cwd=ROOT,
            check=False,
            timeout=TIMEOUT,
        )
    finally:
        os.close(write)


@pytest.mark.parametrize(
    ("args", "code"),
    [
        (["show", "examples/conveyor_robot.yaml"], 0),
        (["show", "--json", "examples/conveyor_robot.yaml"], 0),
        (["guards", "examples/conveyor_robot.yaml"], 0),
        (["smv", "examples/conveyor_robot.yaml"], 0),
        (["plan", "examples/conveyor.yaml", "--goal", "conveyor.s2"], 0),
        (["plan", "examples/conveyor.yaml", "--goal", "conveyor.s2 && conveyor.s1"], 1),
        (["check", "examples/conveyor_robot.yaml", "--backend", "sat"], 1),
        (["--help"], 0),
    ],
)
def test_a_closed_output_ends_quietly_with_the_code_of_the_work_done(
    args: list[str], code: int
) -> None:
    result = closed_stdout(args)
    assert (result.returncode, result.stderr) == (code, "")


def test_errors_into_a_closed_pipe_still_exit_2() -> None:
    # `seqplan show bad.yaml 2>&1 | head -0`
    read, write = os.pipe()
    os.close(read)
    try:
        result = subprocess.run(
            [str(SEQPLAN), "show", "examples/errors/typos.yaml"],
            stdout=write,
            stderr=write,
            cwd=ROOT,
            check=False,
            timeout=TIMEOUT,
        )
    finally:
        os.close(write)
    assert result.returncode == 2
