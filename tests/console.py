"""The `seqplan` console script run as a user runs it, for the CLI tests."""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Mapping
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SEQPLAN = Path(sys.executable).parent / "seqplan"


def seqplan(
    *args: str,
    cwd: Path = ROOT,
    timeout: float = 120.0,
    env: Mapping[str, str] | None = None,
) -> subprocess.CompletedProcess[str]:
    """`seqplan ARGS` as in a pipe: no terminal and no COLUMNS, so tables print wide and
    unwrapped; `env` adds to the environment."""
    environment = {k: v for k, v in os.environ.items() if k != "COLUMNS"}
    environment.update(env or {})
    return subprocess.run(
        [str(SEQPLAN), *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        check=False,
        env=environment,
        timeout=timeout,
    )
