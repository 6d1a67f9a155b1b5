"""The shipped examples load, and the Python example builds the same model as the YAML one."""

import runpy
from pathlib import Path

from seqplan import load_model

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def test_conveyor_python_equals_yaml() -> None:
    built = runpy.run_path(str(EXAMPLES / "conveyor.py"))["build"]()
    assert built == load_model(EXAMPLES / "conveyor.yaml")


def test_conveyor_state_space() -> None:
    # s1, s2, motor, between: 2^4; product: 3 values
    assert load_model(EXAMPLES / "conveyor.yaml").state_space_size() == 16 * 3
