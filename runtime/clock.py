"""Event loops whose clock is not the wall clock: virtual time, and real time sped up.

The engine and the discrete plant read only `loop.time()` and use asyncio timers, so the
loop decides how time passes. `virtual_event_loop` (looptime) jumps to the next timer when
nothing else is ready: a run goes as fast as the computer allows and every instant is
deterministic. `scaled_event_loop(x)` runs x times faster (or slower) than the wall clock.
"""

from __future__ import annotations

import asyncio
import selectors
from typing import Any

import looptime


def virtual_event_loop() -> asyncio.AbstractEventLoop:
    """A loop on virtual time starting at 0 (plan inline on it: see the engine)."""
    loop: asyncio.AbstractEventLoop = looptime.new_event_loop(start=0)
    return loop


class _ScaledSelector(selectors.DefaultSelector):
    speed = 1.0

    def select(self, timeout: float | None = None) -> list[Any]:
        return super().select(None if timeout is None else timeout / self.speed)


class ScaledEventLoop(asyncio.SelectorEventLoop):
    """`time()` runs `speed` times as fast as the monotonic clock."""

    def __init__(self, speed: float) -> None:
        selector = _ScaledSelector()
        selector.speed = speed
        super().__init__(selector)
        self._speed = speed
        self._origin = super().time()

    def time(self) -> float:
        return self._origin + (super().time() - self._origin) * self._speed


def scaled_event_loop(speed: float) -> asyncio.AbstractEventLoop:
    if speed <= 0:
        raise ValueError("the speed must be above zero")
    return ScaledEventLoop(speed)
