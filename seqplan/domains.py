"""Finite domains of variables: booleans, enumerations of names, bounded integer ranges."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

Value = bool | int | str
"""A value of some domain: `bool` for booleans, `int` for ranges, `str` for enumerations."""

MAX_INTEGER = 2**31 - 1
"""The largest integer a model may write (and, negated, the smallest): NuSMV's integers are
32-bit, and so are those of most PLCs a cell is programmed on (docs/model-format.md)."""

MAX_RANGE_VALUES = 2**16
"""How many values an integer range may hold: every part of seqplan enumerates a range's
values somewhere (the BDD encoding, the explicit search, the runner's checks)."""


def range_problem(low: int, high: int) -> str | None:
    """What is wrong with the range `low..high` for a variable, if anything: the one check
    that the YAML reader and the Python API share."""
    for bound in (low, high):
        if abs(bound) > MAX_INTEGER:
            return f"{bound} is out of range: integers are between {-MAX_INTEGER} and {MAX_INTEGER}"
    if high - low + 1 > MAX_RANGE_VALUES:
        return (
            f"the range {low}..{high} holds {high - low + 1} values, more than the"
            f" {MAX_RANGE_VALUES} a variable may take; model the quantity more coarsely"
        )
    return None


@dataclass(frozen=True)
class BoolDomain:
    """`bool`: the values `false` and `true`."""

    def values(self) -> tuple[Value, ...]:
        return (False, True)

    def index(self, value: Value) -> int:
        """The position of `value` in `values()`, in constant time."""
        return int(value)

    def contains(self, value: object) -> bool:
        return isinstance(value, bool)

    def size(self) -> int:
        return 2

    def __str__(self) -> str:
        return "bool"


@dataclass(frozen=True)
class EnumDomain:
    """`{a, b, c}`: a set of names; the order written is kept for display and encoding."""

    names: tuple[str, ...]

    def values(self) -> tuple[Value, ...]:
        return self.names

    def index(self, value: Value) -> int:
        """The position of `value` in `values()`, in constant time."""
        return self._positions[str(value)]

    @cached_property
    def _positions(self) -> dict[str, int]:
        return {name: k for k, name in enumerate(self.names)}

    def contains(self, value: object) -> bool:
        return isinstance(value, str) and value in self.names

    def size(self) -> int:
        return len(self.names)

    def same_values(self, other: EnumDomain) -> bool:
        """Two enumerations are one type when they hold the same names, in any order."""
        return set(self.names) == set(other.names)

    def __str__(self) -> str:
        return "{" + ", ".join(self.names) + "}"


@dataclass(frozen=True)
class RangeDomain:
    """`LO..HI`: the integers from `low` to `high`, both included."""

    low: int
    high: int

    def values(self) -> tuple[Value, ...]:
        return self._values

    @cached_property
    def _values(self) -> tuple[Value, ...]:  # built once: callers ask for it in loops
        return tuple(range(self.low, self.high + 1))

    def index(self, value: Value) -> int:
        """The position of `value` in `values()`, in constant time."""
        assert isinstance(value, int)
        return value - self.low

    def contains(self, value: object) -> bool:
        return (
            isinstance(value, int)
            and not isinstance(value, bool)
            and self.low <= value <= self.high
        )

    def size(self) -> int:
        return self.high - self.low + 1

    def __str__(self) -> str:
        return f"{self.low}..{self.high}"


Domain = BoolDomain | EnumDomain | RangeDomain


def format_value(value: Value) -> str:
    """A value as it is written in a model: `true`, `3`, `home`."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)
