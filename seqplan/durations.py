"""Durations as models write them: `250ms`, `2s`, `1.5min`, or `none` where allowed."""

from __future__ import annotations

import re
from decimal import Decimal

_DURATION = re.compile(r"\s*(\d+(?:\.\d+)?)\s*(ms|s|min)\s*\Z")
_SCALE = {"ms": 0.001, "s": 1.0, "min": 60.0}


LONGEST = 7 * 24 * 3600.0
"""The longest duration a model or an option may give (a week): beyond it no timer of the
runtime or the planner is meaningful, and `inf` or 10^20 s would overflow the clocks."""


class DurationError(ValueError):
    """Not a duration; the message says what would be right."""


def parse_duration(
    text: str, *, allow_none: bool = False, longest: float | None = None
) -> float | None:
    """Seconds; None for `none` where that is allowed; at most `longest` seconds if given."""
    if allow_none and text.strip() == "none":
        return None
    match = _DURATION.match(text)
    if match is None and text.strip().startswith("-"):
        raise DurationError(f"bad duration '{text}': it must be longer than zero")
    if match is None:
        options = "250ms, 2s, 1.5min" + (" or none" if allow_none else "")
        raise DurationError(f"bad duration '{text}': write a number and a unit, like {options}")
    number, unit = match.groups()
    seconds = float(number) * _SCALE[unit]
    if seconds <= 0:
        raise DurationError(f"bad duration '{text}': it must be longer than zero")
    if longest is not None and seconds > longest:
        raise DurationError(f"bad duration '{text}': at most {longest / 60:g}min")
    return seconds


def format_duration(seconds: float | None) -> str:
    """The shortest exact way to write a duration, so it reads back to the same seconds."""
    if seconds is None:
        return "none"
    millis = seconds * 1000
    if millis == int(millis) and int(millis) % 1000 != 0:
        return f"{int(millis)}ms"
    if seconds == int(seconds):
        return f"{int(seconds)}s"
    return f"{Decimal(repr(seconds)):f}s"
