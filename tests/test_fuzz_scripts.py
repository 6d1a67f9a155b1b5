"""The model-file fuzz test's mutator over the engine's scripts (issue 14): whatever a
mutation makes of a fault script or a command script, reading it against its model either
works or raises `ModelErrors` whose every error has a file, a line and a column — never
another exception — and no case takes longer than `CASE_LIMIT` seconds.

The corpus is the example scripts of docs/examples and the scripts the tests run (every key
of both formats), each with the model it was written for. `make test` runs `FUZZ_CASES`
cases (default 400, a few seconds); `make fuzz` runs thousands (`SEQPLAN_FUZZ_CASES`,
`SEQPLAN_FUZZ_SEED`). A failure names the case's seed and writes the mutated script.
"""

from __future__ import annotations

import functools
import os
import random
from collections.abc import Callable
from pathlib import Path
from typing import Any

from mutator import finding, mutate_text

from seqplan import Model, ModelErrors, load_model
from seqplan.runtime.command_script import load_commands_text
from seqplan.runtime.faults import load_faults_text

ROOT = Path(__file__).parent.parent
CONVEYOR = "examples/conveyor.yaml"
ROBOT = "examples/conveyor_robot.yaml"
ASSEMBLY = "examples/assembly_cell.yaml"

ALL_FAULTS = """\
delays:
  default: 500ms
  jitter: 0.2
  effects: {conveyor.arrive: 1s, robot.reach: 250ms}
faults:
  - {at: 0s, drop: conveyor.arrive, for: 2s}
  - {at: 1s, delay: conveyor.arrive, by: 3s}
  - {at: 3s, freeze: camera, for: 5s}
  - {when: "conveyor.between", set: {conveyor.s2: true}}
  - {when: "product == s2", do: robot.drop}
  - at: 1.5min
    freeze: robot
"""
"""Every key of a fault script (docs/cli.md's example, on the robot cell)."""

ALL_COMMANDS = """\
commands:
  - {at: 5s, hold: lift_frame, by: anna, why: "the frame is caught on the rack"}
  - {when: "frame.at == rack", release: lift_frame}
  - {at: 8s, pause: cell}
  - {at: 9s, resume: cell}
  - {at: 12s, correct: {frame_on: false}, why: "taken off by hand"}
  - {when: "agv.at == station", clear: agv.dock}
  - {at: 1s, start: assemble}
  - {at: 2s, cancel: "#2"}
  - {at: 3s, restart: assemble}
  - {when: "nutrunner.at == robot", confirm: robot.hang_up_gripper, by: anna}
  - {at: 4s, ack: operator.go_left}
  - {at: 20s, explain: tighten_b3}
"""
"""Every command of a command script (runtime/command_script.py's example, on the assembly
cell)."""

Reader = Callable[[str, Model, str], Any]
CORPUS: list[tuple[str, str, Reader, str]] = [
    ("docs/examples/lift.yaml", CONVEYOR, load_faults_text, ""),
    ("docs/examples/gripper_knocked_off.yaml", ASSEMBLY, load_faults_text, ""),
    ("docs/examples/shift.yaml", CONVEYOR, load_commands_text, ""),
    ("docs/examples/gripper_recovery.yaml", ASSEMBLY, load_commands_text, ""),
    ("all faults", ROBOT, load_faults_text, ALL_FAULTS),
    ("all commands", ASSEMBLY, load_commands_text, ALL_COMMANDS),
    (  # tests/test_cli_run.py
        "slow.yaml",
        CONVEYOR,
        load_faults_text,
        "delays:\n  default: 200ms\n  effects: {conveyor.arrive: 1s}\nfaults:\n"
        "  - {when: conveyor.between, delay: conveyor.arrive, by: 3s}\n",
    ),
    (  # tests/test_engine_scenarios.py
        "freeze.yaml",
        ROBOT,
        load_faults_text,
        "faults:\n  - {at: 0s, freeze: camera, for: 12s}\n",
    ),
]
"""(name, model, reader, text): a script, the model it is read against and its reader; the
text is the file's when empty."""

FUZZ_CASES = int(os.environ.get("SEQPLAN_FUZZ_CASES", "400"))
FUZZ_SEED = int(os.environ.get("SEQPLAN_FUZZ_SEED", "14"))
CASE_LIMIT = 5.0
"""Seconds a case may take: an example script reads in milliseconds."""


@functools.cache
def model(path: str) -> Model:
    return load_model(ROOT / path)


def source(name: str, text: str) -> str:
    return text or (ROOT / name).read_text(encoding="utf-8")


def test_the_corpus_reads_cleanly() -> None:
    """Every unmutated script is valid, so the mutations are what the fuzz test tries."""
    for name, model_path, read, text in CORPUS:
        read(source(name, text), model(model_path), name)


def mutate(seed: int) -> tuple[str, str, Reader, str]:
    """The case of `seed`: one corpus script with one to four mutations."""
    rng = random.Random(seed)
    name, model_path, read, text = rng.choice(CORPUS)
    return name, model_path, read, mutate_text(rng, source(name, text))


def test_mutated_scripts_never_crash_and_every_error_is_located(tmp_path: Path) -> None:
    failures: list[str] = []
    for seed in range(FUZZ_SEED * 1_000_000, FUZZ_SEED * 1_000_000 + FUZZ_CASES):
        name, model_path, read, text = mutate(seed)
        found = finding(functools.partial(read, text, model(model_path), "fuzz.yaml"), CASE_LIMIT)
        if found is not None:
            case = tmp_path / f"case-{seed}.yaml"
            case.write_text(text, encoding="utf-8", errors="surrogatepass")
            failures.append(f"seed {seed} ({name} on {model_path}, saved as {case}):\n{found}")
    assert not failures, f"{len(failures)} of {FUZZ_CASES} cases failed\n" + "\n".join(failures[:5])


HOSTILE = {
    "control character": ("faults:\n  - {at: 0s, drop: conveyor.\x1barrive}\n", (2, 29)),
    "line separator": ("faults:\n  - {at: 0s,\u2028 drop: conveyor.arrive}\n", (2, 13)),
    "tag": ("faults: !!omap\n  - {at: 0s, drop: conveyor.arrive}\n", (1, 9)),
    "recursive alias": ("faults: &a\n  - *a\n", (2, 5)),
    "too deep": ("faults: " + "[" * 60 + "]" * 60 + "\n", (1, 58)),
    "duplicate key": ("faults:\n  - {at: 0s, at: 1s, drop: conveyor.arrive}\n", (2, 14)),
    "merged unknown key": ("faults:\n  - <<: {at: 0s, drop: conveyor.arrive, x: 1}\n", (2, 5)),
}
"""What the model loader's YAML passes catch, in a fault script: (text, (line, column))."""


def test_hostile_yaml_in_a_script_is_located_like_in_a_model() -> None:
    for case, (text, (line, column)) in HOSTILE.items():
        try:
            load_faults_text(text, model(CONVEYOR), "f.yaml")
        except ModelErrors as errors:
            where = errors.errors[0].location
            assert where is not None, case
            assert (where.line, where.column) == (line, column), (case, errors.errors[0].render())
            assert "model file" not in str(errors), (case, str(errors))
        else:
            raise AssertionError(f"{case}: read without an error")
