"""What a network driver refused to apply, and why: each message logged, the newest kept
(for the tests, and for a look at a running driver)."""

from __future__ import annotations

from collections import deque
from collections.abc import Iterator

import structlog

KEPT = 100


class Refusals:
    def __init__(self, logger: str, event: str) -> None:
        self._log = structlog.get_logger(logger)
        self._event = event
        self._kept: deque[str] = deque(maxlen=KEPT)

    def add(self, where: str, why: str) -> None:
        """`where`: the topic or node; `why`: in words."""
        self._log.warning(self._event, where=where, why=why)
        self._kept.append(f"{where}: {why}")

    def __iter__(self) -> Iterator[str]:
        return iter(self._kept)

    def __len__(self) -> int:
        return len(self._kept)
