"""`seqplan run`, run for real: the console script as a subprocess, on virtual time (and on
slowed-down real time for Ctrl-C), with its output, JSON, event log and exit codes."""

from __future__ import annotations

import json
import os
import queue
import re
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from console import seqplan

ROOT = Path(__file__).resolve().parent.parent
SEQPLAN = Path(sys.executable).parent / "seqplan"
TIMEOUT = 120.0
"""Seconds any one run may take before the test fails (a run here takes about one)."""

CONVEYOR_GOAL = ("--goal", "product == s2")


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return seqplan("run", *args)


def ended_after(out: str) -> float:
    found = re.search(r"^Run ended after ([0-9.]+) s: ", out, re.MULTILINE)
    assert found is not None, out
    return float(found.group(1))


def bad_input(result: subprocess.CompletedProcess[str]) -> list[str]:
    """The lines of standard error of a run refused as bad input (after checking it was)."""
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert result.stdout == ""
    assert "Traceback" not in result.stderr
    return result.stderr.splitlines()


# runs that succeed ---------------------------------------------------------------------------


@pytest.mark.parametrize("model", ["examples/conveyor.yaml", "examples/conveyor.py"])
def test_a_goal_on_the_conveyor_is_reached(model: str) -> None:
    result = run(model, *CONVEYOR_GOAL, "--virtual")
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""
    out = result.stdout
    lines = out.splitlines()
    assert any(
        re.fullmatch(
            r" +0\.00 s  plan \(operations\) for goal#1: 2 steps in [0-9.]+ ms: "
            r"start move, complete move",
            line,
        )
        for line in lines
    ), out
    assert any(
        "plan (transitions, fast) for move: 4 steps in " in line
        and line.endswith(": conveyor.start, conveyor.depart, conveyor.arrive, op.move")
        for line in lines
    ), out
    # the default delay is 500 ms per effect: depart at 0.5 s, arrive at 1 s
    assert "     1.00 s  intention goal#1: executing → done (its goal holds)" in lines
    assert lines.index("     1.00 s  intention goal#1: executing → done (its goal holds)") > next(
        i for i, line in enumerate(lines) if "plan (transitions, fast) for move" in line
    )
    summary = lines[lines.index("") + 1 :]
    assert summary[:5] == [
        "Run ended after 1.00 s: every intention finished",
        "Intentions:",
        "  goal#1  done (its goal holds)",
        "Operations completed: move ×1",
        summary[4],
    ]
    assert summary[4].startswith("Plans: 2 (2 found), median ")
    assert summary[5] == "Errors: none"
    assert summary[6].startswith(f"Journal: {os.environ['SEQPLAN_JOURNALS']}/conveyor-")


def test_json_events_of_a_delivery_in_a_sensible_order() -> None:
    result = run("examples/conveyor_robot.yaml", "--virtual", "--json")
    assert result.returncode == 0, result.stderr
    records = [json.loads(line) for line in result.stdout.splitlines()]  # every line is JSON
    *events, last = records
    assert set(last) == {"summary"}
    summary = last["summary"]
    assert summary["ok"] is True
    assert summary["end_reason"] == "every intention finished"
    assert summary["intentions"] == [
        {"name": "deliver", "instance": 1, "state": "done", "reason": "its goal holds"}
    ]
    assert summary["completed_operations"] == {"move": 1, "scan": 1, "pick": 1, "place": 1}
    assert summary["errors"] == []
    assert all("event" in e and "at" in e for e in events)
    times = [e["at"] for e in events]
    assert times == sorted(times) and summary["ended_at"] == times[-1]

    def index(predicate: Any) -> int:
        found = [i for i, e in enumerate(events) if predicate(e)]
        assert len(found) == 1, found
        return found[0]

    def started(op: str) -> int:
        return index(
            lambda e: (
                e["event"] == "operation_changed"
                and e["operation"] == op
                and e["after"] == "executing"
            )
        )

    def completed(op: str) -> int:
        return index(
            lambda e: (
                e["event"] == "operation_changed"
                and e["operation"] == op
                and e["before"] == "executing"
                and e["after"] == "idle"
                and e["reason"].startswith("completed")
            )
        )

    def planned(op: str) -> int:
        return index(
            lambda e: (
                e["event"] == "plan_found" and e["role"] == "transitions" and e["subject"] == op
            )
        )

    begun = index(lambda e: e["event"] == "intention_changed" and e["after"] == "executing")
    operation_plan = next(  # the first; a surprise (another colour) replans
        i for i, e in enumerate(events) if e["event"] == "plan_found" and e["role"] == "operations"
    )
    done = index(lambda e: e["event"] == "intention_changed" and e["after"] == "done")
    for op in ("move", "scan", "pick", "place"):
        assert begun < operation_plan < started(op) < planned(op) < completed(op) < done, op
    # the model's operation specifications: move and scan before pick, one at a time
    assert completed("move") < started("pick") and completed("scan") < started("pick")
    assert completed("pick") < started("place")
    assert events[-1]["event"] == "stopped"
    assert events[-1]["reason"] == "every intention finished"


def test_the_plant_reads_the_controllers_memory_in_the_assembly_cell() -> None:
    # effects there are guarded by estimated variables that controlled transitions write:
    # without the plant following the engine's memory the cell is stuck after two operations
    result = run("examples/assembly_cell.yaml", "--virtual", "--json")
    assert result.returncode == 0, result.stdout[-3000:]
    summary = json.loads(result.stdout.splitlines()[-1])["summary"]
    assert summary["ok"] is True and summary["end_reason"] == "every intention finished"
    assert [i["state"] for i in summary["intentions"]] == ["done"]


def test_until_ends_the_run_and_names_what_did_not_finish() -> None:
    result = run("examples/conveyor_robot.yaml", "--virtual", "--until", "2s")
    assert result.returncode == 1, result.stderr
    out = result.stdout
    assert ended_after(out) == 2.0
    assert "Run ended after 2.00 s: reached 2 s" in out
    assert "  deliver#1  cancelled (the run ended (reached 2 s))" in out.splitlines()
    assert "Operations completed: move ×1, scan ×1" in out.splitlines()
    # the pick that was under way is given up, and the cell brought to rest
    assert "     2.00 s  operation pick: executing → idle (no intention needs it)" in out
    assert re.search(r"plan \(transitions, fast\) for quiet: \d+ steps? in", out), out


def test_a_fault_that_lasts_ends_in_error_and_says_why(tmp_path: Path) -> None:
    faults = tmp_path / "drop.yaml"
    faults.write_text("faults:\n  - {at: 0s, drop: conveyor.arrive}\n")
    result = run("examples/conveyor.yaml", *CONVEYOR_GOAL, "--virtual", "--faults", str(faults))
    assert result.returncode == 1, result.stderr
    out = result.stdout
    lines = out.splitlines()
    # depart happens at 0.5 s; arrive's watchdog (10 s) gives up at 10.5 s
    assert "    10.50 s  effect conveyor.arrive failed: not seen within 10 s" in lines
    assert "    10.50 s  operation move: executing → error (no plan: no plan within 30 rounds)" in (
        lines
    )
    assert "  goal#1  error (no operation plan: no operation can make product == s2)" in lines
    assert "what remains is stuck: goal#1 error" in out
    assert ended_after(out) < 60.0  # bounded: five recheck periods after the error


def test_a_fault_script_with_delays_and_a_delay_fault(tmp_path: Path) -> None:
    faults = tmp_path / "slow.yaml"
    faults.write_text(
        "delays:\n"
        "  default: 200ms\n"
        "  effects: {conveyor.arrive: 1s}\n"
        "faults:\n"
        "  - {when: conveyor.between, delay: conveyor.arrive, by: 3s}\n"
    )
    result = run(
        "examples/conveyor.yaml", *CONVEYOR_GOAL, "--virtual", "--json", "--faults", str(faults)
    )
    assert result.returncode == 0, result.stderr
    events = [json.loads(line) for line in result.stdout.splitlines()]
    observed = {e["effect"]: e["at"] for e in events if e.get("event") == "effect_observed"}
    # depart after 200 ms; arrive 1 s after it became enabled, 3 s later still
    assert observed == {"conveyor.depart": pytest.approx(0.2), "conveyor.arrive": 4.2}
    assert events[-1]["summary"]["ok"] is True


# the event log -------------------------------------------------------------------------------


def test_log_writes_every_event_as_a_json_line(tmp_path: Path) -> None:
    log = tmp_path / "run.jsonl"
    result = run("examples/conveyor.yaml", *CONVEYOR_GOAL, "--virtual", "--log", str(log))
    assert result.returncode == 0, result.stderr
    records = [json.loads(line) for line in log.read_text().splitlines()]
    assert records and all(isinstance(r.get("event"), str) for r in records)
    plans = [r for r in records if r["event"] == "plan_found"]
    assert [(p["role"], p["subject"], p["length"]) for p in plans] == [
        ("operations", "goal#1", 2),
        ("transitions", "move", 4),
    ]
    for plan in plans:
        assert plan["reason"] and isinstance(plan["reason"], str)
        assert isinstance(plan["seconds"], float) and 0 <= plan["seconds"] < 60
    assert plans[1]["reason"] == "started move"
    assert {"intention_changed", "operation_changed", "effect_observed", "stopped"} <= {
        r["event"] for r in records
    }
    assert result.stdout.count(" s  ") >= 5  # the readable report still goes to stdout


def test_an_unwritable_log_is_bad_input(tmp_path: Path) -> None:
    log = tmp_path / "missing" / "run.jsonl"
    lines = bad_input(run("examples/conveyor.yaml", *CONVEYOR_GOAL, "--virtual", "--log", str(log)))
    assert lines == [f"{log}: cannot write the log: No such file or directory", "1 error"]


def test_a_closed_output_stops_the_run_cleanly() -> None:
    # `seqplan run ... | head -1`, made deterministic: the pipe is closed before the first line
    read, write = os.pipe()
    os.close(read)
    try:
        result = subprocess.run(
            [str(SEQPLAN), "run", "examples/conveyor_robot.yaml", "--virtual", "--json"],
            stdout=write,
            stderr=subprocess.PIPE,
            text=True,
            cwd=ROOT,
            check=False,
            timeout=TIMEOUT,  # a printer that raised into the engine left it running for ever
        )
    finally:
        os.close(write)
    assert result.returncode == 141, result.stderr
    assert result.stderr == ""


# bad input -----------------------------------------------------------------------------------


def test_unknown_intention_lists_the_models_intentions() -> None:
    lines = bad_input(run("examples/conveyor_robot.yaml", "--intent", "delivr", "--virtual"))
    assert lines == [
        "--intent: unknown intention 'delivr' (the model's intentions: deliver)",
        "    delivr",
        "    ^^^^^^",
        "1 error",
    ]


def test_a_goal_on_an_unknown_variable_has_a_caret_under_it() -> None:
    result = run("examples/conveyor.yaml", "--goal", "product == s2 && conveyor.s3", "--virtual")
    assert bad_input(result) == [
        "--goal: unknown variable 'conveyor.s3' in the expression",
        "    product == s2 && conveyor.s3",
        "                     ^^^^^^^^^^^",
        "1 error",
    ]


def test_a_model_without_intentions_needs_intent_or_goal() -> None:
    lines = bad_input(run("examples/conveyor.yaml", "--virtual"))
    assert lines[0].startswith("examples/conveyor.yaml: nothing to run: ")
    assert "give --goal EXPR (the model has no intentions)" in lines[0]
    lines = bad_input(run("examples/conveyor.yaml", "--intent", "move", "--virtual"))
    assert lines[0] == (
        "--intent: unknown intention 'move' (the model has no intentions; give --goal EXPR)"
    )


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--speed", "2", "--virtual"), "--speed and --virtual exclude each other"),
        (("--intent", "deliver", *CONVEYOR_GOAL), "give --intent or --goal, not both"),
        (("--until", "2x"), "Invalid value for --until: bad duration '2x'"),
        (("--resume", "j.sqlite", "--journal", "k"), "--resume goes on writing its journal"),
        (("--journal", "k", "--no-journal"), "--journal and --no-journal exclude each other"),
        (("--speed", "nan"), "Invalid value for '--speed': nan is not a number"),
        (("--speed", "inf"), "Invalid value for '--speed': inf is not in the range 0.001<=x<="),
        (("--speed", "0"), "Invalid value for '--speed': 0.0 is not in the range 0.001<=x<="),
        (("--speed", "-2"), "Invalid value for '--speed': -2.0 is not in the range 0.001<=x<="),
        (("--speed", "1e-300"), "Invalid value for '--speed': 1e-300 is not in the range"),
        (("--until", "0s"), "Invalid value for --until: bad duration '0s': it must be longer"),
        (("--until", "99999999min"), "Invalid value for --until: bad duration '99999999min': at"),
    ],
)
def test_options_that_exclude_each_other_or_are_malformed(
    args: tuple[str, ...], message: str
) -> None:
    result = run("examples/conveyor_robot.yaml", *args)
    lines = bad_input(result)
    assert lines[0] == "Usage: seqplan run [OPTIONS] [MODEL]"
    assert lines[-1].startswith(f"Error: {message}"), lines


def test_a_run_needs_a_model_or_a_journal_to_resume() -> None:
    lines = bad_input(run("--virtual"))
    assert lines[-1] == "Error: Missing argument 'MODEL' (or --resume FILE)"


def test_a_missing_fault_script(tmp_path: Path) -> None:
    missing = tmp_path / "nowhere.yaml"
    lines = bad_input(run("examples/conveyor.yaml", *CONVEYOR_GOAL, "--faults", str(missing)))
    assert lines == [f"{missing}: no such file", "1 error"]


EFFECTS = "(the model's effects: conveyor.arrive, conveyor.depart)"

BAD_SCRIPTS = {
    "unknown effect": (
        "faults:\n  - {at: 1s, drop: conveyor.arive}\n",
        [
            f"2:20: faults[0].drop: unknown effect 'conveyor.arive' {EFFECTS}",
            "      - {at: 1s, drop: conveyor.arive}",
            "                       ^^^^^^^^^^^^^^",
        ],
    ),
    "unknown effect in delays": (
        "delays:\n  effects: {conveyor.arive: 1s}\n",
        [
            f"2:13: delays.effects.conveyor.arive: unknown effect 'conveyor.arive' {EFFECTS}",
            "      effects: {conveyor.arive: 1s}",
            "                ^^^^^^^^^^^^^^",
        ],
    ),
    "bad duration": (
        "faults:\n  - {at: 1s, drop: conveyor.arrive, for: 2 s}\n"
        "  - {at: 5, do: conveyor.depart}\n",
        [
            "3:10: faults[1].at: bad duration '5': write a number and a unit, like 250ms, 2s, "
            "1.5min",
            "      - {at: 5, do: conveyor.depart}",
            "             ^",
        ],
    ),
    "unknown top-level key": (
        "delays: {default: 1s}\nfault:\n  - {at: 1s, drop: conveyor.arrive}\n",
        [
            "2:1: fault: unknown key 'fault' (expected delays or faults)",
            "    fault:",
            "    ^^^^^",
        ],
    ),
    "unknown key of a fault": (
        "faults:\n  - at: 1s\n    drop: conveyor.arrive\n    until: 3s\n",
        [
            "4:5: faults[0]: unknown key 'until' (a fault has at or when, and one of drop, "
            "delay, freeze, set, do)",
            "        until: 3s",
            "        ^^^^^",
        ],
    ),
    "set of a goal variable": (
        "faults:\n  - {at: 1s, set: {conveyor.s2: true, conveyor.motor: false}}\n",
        [
            "2:39: faults[0].set.conveyor.motor: conveyor.motor is a goal variable: the world "
            "changes measured variables only",
            "      - {at: 1s, set: {conveyor.s2: true, conveyor.motor: false}}",
            "                                          ^^^^^^^^^^^^^^",
        ],
    ),
    "set of a value outside the domain": (
        "faults:\n  - {at: 1s, set: {conveyor.s2: 5}}\n",
        [
            "2:33: faults[0].set.conveyor.s2: '5' is not in the domain bool of conveyor.s2",
            "      - {at: 1s, set: {conveyor.s2: 5}}",
            "                                    ^",
        ],
    ),
    "condition with a type error": (
        'faults:\n  - {when: "conveyor.s1 && product == 3", drop: conveyor.arrive}\n',
        [
            "2:28: faults[0].when: cannot compare product ({s1, s2, robot}) with 3 (integer) "
            "in the expression",
            '      - {when: "conveyor.s1 && product == 3", drop: conveyor.arrive}',
            "                               ^^^^^^^^^^^^",
        ],
    ),
    "condition with a type error, over two lines": (
        "faults:\n"
        "  - drop: conveyor.arrive\n"
        "    when: >-\n"
        "      conveyor.motor &&\n"
        "        conveyor.s1 + 1 > 0\n",
        [
            "5:9: faults[0].when: '+' needs integers, but conveyor.s1 is bool in the expression",
            "            conveyor.s1 + 1 > 0",
            "            ^^^^^^^^^^^",
        ],
    ),
    "a fault without a time or a condition": (
        "faults:\n  - {at: 1s, drop: conveyor.arrive}\n  - {drop: conveyor.depart}\n",
        [
            "3:5: faults[1]: a fault needs exactly one of at (a time) or when (a condition)",
            "      - {drop: conveyor.depart}",
            "        ^",
        ],
    ),
}


@pytest.mark.parametrize("case", list(BAD_SCRIPTS))
def test_a_bad_fault_script_is_located(tmp_path: Path, case: str) -> None:
    text, expected = BAD_SCRIPTS[case]
    faults = tmp_path / "faults.yaml"
    faults.write_text(text)
    result = run("examples/conveyor.yaml", *CONVEYOR_GOAL, "--virtual", "--faults", str(faults))
    assert bad_input(result) == [f"{faults}:{expected[0]}", *expected[1:], "1 error"]


def test_every_mistake_of_a_fault_script_at_once(tmp_path: Path) -> None:
    faults = tmp_path / "faults.yaml"
    faults.write_text(
        "faults:\n"
        "  - {at: 1s, drop: conveyor.arive}\n"
        "  - {at: soon, freeze: belt}\n"
        "  - {when: conveyor.s9, set: {product: s2}}\n"
    )
    result = run("examples/conveyor.yaml", *CONVEYOR_GOAL, "--virtual", "--faults", str(faults))
    lines = bad_input(result)
    located = [line.split(": ")[0] for line in lines if line.startswith(str(faults))]
    assert located == [f"{faults}:{where}" for where in ("2:20", "3:10", "3:24", "4:12", "4:31")]
    assert lines[-1] == "5 errors"


# Ctrl-C, SIGTERM, SIGHUP and SIGQUIT ------------------------------------------------------------


def _lines_of(pipe: Any, into: queue.Queue[str | None]) -> None:
    for line in pipe:
        into.put(line)
    into.put(None)


SIGNALS = [(signal.SIGINT, 130), (signal.SIGTERM, 143), (signal.SIGHUP, 129), (signal.SIGQUIT, 131)]
REASONS: dict[int, str] = {
    signal.SIGINT: "interrupted",
    signal.SIGTERM: "terminated",
    signal.SIGHUP: "terminated (SIGHUP)",
    signal.SIGQUIT: "terminated (SIGQUIT)",
}


def _ignore_sighup() -> None:
    signal.signal(signal.SIGHUP, signal.SIG_IGN)  # as `nohup` starts a program


def _signalled_run(
    tmp_path: Path,
    *signums: int,
    ignore_sighup: bool = False,
    before: Callable[[int], None] = lambda pid: None,
) -> tuple[int, str, str, int]:
    """A real-time run of the conveyor, sent `signums` (in turn) once its plan for move is
    printed (and `before` has looked at its process id): its exit code, standard output and
    error, and its process group."""
    # at a fifth of real time the product needs 5 s to arrive, so the signal comes mid-run
    errors = tmp_path / "stderr"
    seen: list[str] = []
    with (
        errors.open("w") as stderr,
        subprocess.Popen(
            [str(SEQPLAN), "run", "examples/conveyor.yaml", *CONVEYOR_GOAL, "--speed", "0.2"],
            stdout=subprocess.PIPE,
            stderr=stderr,
            text=True,
            cwd=ROOT,
            start_new_session=True,  # its own process group, so what it leaves behind is seen
            preexec_fn=_ignore_sighup if ignore_sighup else None,
        ) as process,
    ):
        group = process.pid
        lines: queue.Queue[str | None] = queue.Queue()
        reader = threading.Thread(target=_lines_of, args=(process.stdout, lines), daemon=True)
        reader.start()
        try:
            deadline = time.monotonic() + TIMEOUT
            while not any("plan (transitions, fast) for move" in line for line in seen):
                line = lines.get(timeout=max(0.1, deadline - time.monotonic()))
                assert line is not None, ("the run ended before its plan", seen)
                seen.append(line)
            before(process.pid)
            for signum in signums:
                process.send_signal(signum)
            returncode = process.wait(timeout=TIMEOUT)
            reader.join(timeout=TIMEOUT)
            while (line := lines.get_nowait()) is not None:
                seen.append(line)
        finally:
            if process.poll() is None:  # only when the test failed: leave nothing behind
                os.killpg(group, signal.SIGKILL)
                process.wait(timeout=TIMEOUT)
    return returncode, "".join(seen), errors.read_text(), group


@pytest.mark.parametrize(("signum", "code"), SIGNALS)
def test_a_signal_in_real_time_brings_the_cell_to_rest(
    tmp_path: Path, signum: int, code: int
) -> None:
    returncode, out, err, group = _signalled_run(tmp_path, signum)
    assert returncode == code, (out, err)
    assert "Traceback" not in err
    reason = REASONS[signum]
    assert f"intention goal#1: executing → cancelled (the run ended ({reason}))" in out
    assert re.search(
        r"plan \(transitions, fast\) for quiet: 1 step in [0-9.]+ ms: conveyor.stop\n", out
    ), out
    assert f"stopped: {reason}" in out
    assert f"Run ended after {ended_after(out):.2f} s: {reason}" in out
    assert ended_after(out) < 0.5  # before the product left the first sensor
    assert "Errors: none" in out  # in particular, the quiet state was reached
    with pytest.raises(ProcessLookupError):  # no process of its group is left
        os.killpg(group, 0)


def _ignored_signals(pid: int) -> set[int]:
    """The signals the process ignores, from the kernel's own record (Linux)."""
    status = Path(f"/proc/{pid}/status").read_text()
    mask = int(
        next(line for line in status.splitlines() if line.startswith("SigIgn:")).split()[1], 16
    )
    return {n for n in range(1, 65) if mask >> (n - 1) & 1}


def test_a_run_started_under_nohup_ignores_sighup(tmp_path: Path) -> None:
    ignored: list[set[int]] = []
    returncode, out, err, group = _signalled_run(
        tmp_path,
        signal.SIGTERM,
        ignore_sighup=True,
        before=lambda pid: ignored.append(_ignored_signals(pid)),
    )
    assert returncode == 143, (out, err)
    # while the run went on, with its own handlers in place, SIGHUP was still ignored
    assert signal.SIGHUP in ignored[0] and signal.SIGTERM not in ignored[0]
    with pytest.raises(ProcessLookupError):
        os.killpg(group, 0)


def test_a_command_script_holds_and_releases_and_each_answer_is_printed() -> None:
    """The script of docs/examples/shift.yaml, as docs/cli.md shows it."""
    commands = "docs/examples/shift.yaml"
    result = run("examples/conveyor.yaml", *CONVEYOR_GOAL, "--virtual", "--commands", commands)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert (
        "     0.20 s  command hold move by anna (misplaced): move held: blocked, no longer "
        "planned for" in lines
    )
    assert "     2.00 s  command release move by anna: move released" in lines
    assert (
        "     3.00 s  command release move by operator: refused: move is not held (held: none)"
        in lines
    )
    assert 3.0 <= ended_after(result.stdout) < 4.0  # it waits for the last timed command


def test_a_bad_command_script_is_located_and_nothing_runs(tmp_path: Path) -> None:
    commands = tmp_path / "shift.yaml"
    commands.write_text("commands:\n  - {at: 1s, hold: lift}\n  - {at: 2s, pause: belt}\n")
    lines = bad_input(
        run("examples/conveyor.yaml", *CONVEYOR_GOAL, "--virtual", "--commands", str(commands))
    )
    text = "\n".join(lines)
    assert f"{commands}:2:20: commands[0].hold: unknown operation 'lift' (the model's: move)" in (
        text
    )
    assert f"{commands}:3:21: commands[1].pause: `pause:` takes `cell` (the whole cell)" in text


# the journal ---------------------------------------------------------------------------------


def journal_cli(*args: str) -> subprocess.CompletedProcess[str]:
    return seqplan("journal", *args)


def test_the_journal_of_a_run_reads_back_with_its_commands(tmp_path: Path) -> None:
    journal = tmp_path / "shift.sqlite"
    ran = run(
        "examples/conveyor.yaml",
        *CONVEYOR_GOAL,
        "--virtual",
        "--commands",
        "docs/examples/shift.yaml",
        "--journal",
        str(journal),
    )
    assert ran.returncode == 0, ran.stderr
    assert ran.stdout.splitlines()[-1] == f"Journal: {journal}"
    shown = journal_cli(str(journal), "--kind", "command")
    assert shown.returncode == 0, shown.stderr
    assert shown.stdout.splitlines() == [
        "run 1",
        "       0.20 s  command hold move by anna (misplaced): move held: blocked, no longer "
        "planned for",
        "       2.00 s  command release move by anna: move released",
        "       3.00 s  command release move by operator: refused: move is not held (held: none)",
    ]
    since = journal_cli(str(journal), "--since", "2s", "--kind", "command", "--json")
    rows = [json.loads(line) for line in since.stdout.splitlines()]
    assert [(r["command"], r["at"], r["accepted"]) for r in rows] == [
        ("release", 2.0, True),
        ("release", 3.0, False),
    ]
    everything = journal_cli(str(journal)).stdout
    assert "plan (transitions, fast) for quiet: 1 step" in everything
    assert "state_changed {" in everything  # events without a line of their own, as data


def test_no_journal_writes_none_and_a_default_one_goes_under_seqplan_journals(
    tmp_path: Path,
) -> None:
    folder = tmp_path / "journals"
    env = {**os.environ, "SEQPLAN_JOURNALS": str(folder)}
    base = [str(SEQPLAN), "run", "examples/conveyor.yaml", *CONVEYOR_GOAL, "--virtual"]
    quiet = subprocess.run(
        [*base, "--no-journal"], capture_output=True, text=True, cwd=ROOT, env=env, check=False
    )
    assert quiet.returncode == 0 and not folder.exists()
    assert "Journal:" not in quiet.stdout
    default = subprocess.run(base, capture_output=True, text=True, cwd=ROOT, env=env, check=False)
    assert default.returncode == 0
    (made,) = folder.iterdir()
    assert made.name.startswith("conveyor-") and made.suffix == ".sqlite"
    assert default.stdout.splitlines()[-1] == f"Journal: {made}"


def test_journal_mistakes_are_bad_input(tmp_path: Path) -> None:
    not_a_journal = tmp_path / "notes.sqlite"
    not_a_journal.write_text("shopping list\n")
    lines = bad_input(run("--resume", str(not_a_journal), "--virtual"))
    assert lines[0].startswith(f"{not_a_journal}: ") and "not a journal" in lines[0]
    shown = journal_cli(str(tmp_path / "nowhere.sqlite"))
    assert shown.returncode == 2 and "no such journal" in shown.stderr
    assert "Traceback" not in shown.stderr

    journal = tmp_path / "run.sqlite"
    copy = tmp_path / "conveyor.yaml"
    copy.write_text((ROOT / "examples/conveyor.yaml").read_text())
    assert run(str(copy), *CONVEYOR_GOAL, "--virtual", "--journal", str(journal)).returncode == 0
    copy.write_text(copy.read_text().replace("s1: bool = true", "s1: bool = false"))
    lines = bad_input(run("--resume", str(journal), "--virtual"))
    assert "the journal was written for another version of the model" in lines[0]

    blocked = tmp_path / "file"
    blocked.write_text("")
    lines = bad_input(
        run("examples/conveyor.yaml", *CONVEYOR_GOAL, "--journal", str(blocked / "j.sqlite"))
    )
    assert lines[0].startswith(f"{blocked / 'j.sqlite'}: cannot write the journal")
