"""What every benchmark's report shares: the machine it ran on, and numbers as text."""

from __future__ import annotations

import datetime
import os
import platform
from importlib import metadata
from typing import Any


def version(package: str) -> str:
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        return "not installed"


def environment(**extra: str) -> dict[str, Any]:
    """The machine, its load and the solver versions, for the JSON file of a run."""
    return {
        "date": datetime.datetime.now().isoformat(timespec="seconds"),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpus": os.cpu_count(),
        "load_average": list(os.getloadavg()),
        "python-sat": version("python-sat"),
        **extra,
        "seqplan": version("seqplan"),
    }


def ms(seconds: float) -> float:
    return round(seconds * 1000.0, 3)


def fixed(value: float | None, digits: int = 1) -> str:
    return "–" if value is None else f"{value:.{digits}f}"
