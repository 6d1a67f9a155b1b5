"""Session-wide settings: `seqplan run` journals every run, by default under the working
directory; the tests' runs (in process or as subprocesses) journal into a folder of their
own instead, so the repository stays clean."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest
from mosquitto import Broker

os.environ.setdefault("SEQPLAN_JOURNALS", tempfile.mkdtemp(prefix="seqplan-test-journals-"))


@pytest.fixture
def broker(tmp_path: Path) -> Iterator[Broker]:
    """A real Mosquitto for the test (TLS, passwords, the project's ACL): `mosquitto.py`."""
    found = Broker(tmp_path / "mosquitto")
    found.start()
    yield found
    found.stop()
