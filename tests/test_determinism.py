"""Runs do not depend on Python's hash seed: the same model, plant seed and faults give the
same plans in every process (set iteration order once chose the SAT solver's variable order,
and with it which of several shortest plans the assembly cell got)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

PLANS = """
import sys
sys.path.insert(0, "tests")
from scenarios import model_from, run_scenario
from seqplan.runtime import events as ev

run = run_scenario(model_from("examples/assembly_cell.yaml"))
for event in run.events:
    if isinstance(event, ev.PlanFound):
        print(event.at, event.role, event.subject, " ".join(event.steps))
print(run.summary.end_reason)
"""


def _plans(hash_seed: str) -> str:
    env = {**os.environ, "PYTHONHASHSEED": hash_seed}
    done = subprocess.run(
        [sys.executable, "-c", PLANS], cwd=ROOT, env=env, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_the_assembly_cell_gets_the_same_plans_whatever_the_hash_seed() -> None:
    first = _plans("1")
    assert "every intention finished" in first and first.count("\n") > 10
    assert _plans("2") == first
