"""A Python model file that fails (issue 14): `seqplan show x.py` reports it as bad input
(exit 2) at the user's own lines, with no traceback and no frame of seqplan's, whether the
file is not valid Python, fails while it is read, or fails (or exits) in build()."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).parent.parent
SEQPLAN = ROOT / ".venv" / "bin" / "seqplan"

CASES = {
    "syntax error": (
        "def build():\n    return (1 +\n",
        ["m.py:2:12: SyntaxError: '(' was never closed", "        return (1 +", "               ^"],
    ),
    "indentation": (
        "def build():\nreturn 1\n",
        [
            "m.py:2:1: IndentationError: expected an indented block after function definition"
            " on line 1",
            "    return 1",
            "    ^^^^^^",
        ],
    ),
    "raises while read": (
        "import nonexistent_module_for_the_test\n",
        [
            "m.py:1: ModuleNotFoundError: No module named 'nonexistent_module_for_the_test'",
            "    import nonexistent_module_for_the_test",
            "    ^",
        ],
    ),
    "build() raises": (
        "def helper(n):\n    raise ValueError(f'bad {n}')\n\n\n"
        "def build():\n    return helper(3)\n",
        [
            "m.py:2: build() failed: ValueError: bad 3 (in helper(), called from build() at"
            " line 6)",
            "    raise ValueError(f'bad {n}')",
            "    ^",
        ],
    ),
    "build() returns something else": (
        "from seqplan import ModelBuilder\n\n\ndef build():\n"
        "    return ModelBuilder('m').resource('r')\n",
        ["m.py:4:1: build() returned ResourceBuilder, not a Model"],
    ),
    "build() exits": (
        "import sys\n\n\ndef build():\n    sys.exit(3)\n",
        [
            "m.py:5: build() failed: the file called sys.exit(3); a model file must not exit",
            "    sys.exit(3)",
            "    ^",
        ],
    ),
}


@pytest.mark.parametrize("case", list(CASES))
def test_a_failing_python_model_is_reported_in_the_users_lines_only(
    tmp_path: Path, case: str
) -> None:
    text, expected = CASES[case]
    (tmp_path / "m.py").write_text(text)
    result = subprocess.run(
        [str(SEQPLAN), "show", "m.py"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        check=False,
        env={k: v for k, v in os.environ.items() if k != "COLUMNS"},
        timeout=60,
    )
    lines = result.stderr.splitlines()
    assert result.returncode == 2, result.stderr
    assert result.stdout == ""
    assert "Traceback" not in result.stderr
    assert "seqplan/" not in result.stderr and "runpy" not in result.stderr, result.stderr
    assert lines[-1] == "1 error"
    assert lines[: len(expected)] == expected
