"""Fresh variables and and/or gates (Tseitin) on an incremental solver, for the encodings.

Both encodings (the transition level in `encoding.py`, the operation level in
`operations.py`) build their formulas from the same few gates; each gate is made once per
set of inputs and reused, so re-encoding a goal on a replan adds no clauses.
"""

from __future__ import annotations

import weakref
from collections.abc import Iterable
from typing import Any

from pysat.solvers import Solver


class Gates:
    """Mixed into an encoding that sets `solver`, `top` (the last variable), `clauses`,
    `true` (a literal asserted true) and `_gates` (the cache) before it makes gates."""

    solver: Any
    top: int
    clauses: int
    true: int
    _gates: dict[tuple[object, ...], int]

    def _start_solver(self, name: str) -> Any:
        """A python-sat solver freed with this encoding, or at exit while the interpreter is
        still whole: python-sat's own `__del__` fails noisily once its modules are torn down
        (an encoding nobody closed, in a user's script)."""
        solver = Solver(name=name)
        weakref.finalize(self, solver.delete)
        return solver

    def _new(self) -> int:
        self.top += 1
        return self.top

    def _add(self, clause: list[int]) -> None:
        self.solver.add_clause(clause)
        self.clauses += 1

    def _and(self, lits: Iterable[int]) -> int:
        items = sorted(set(lits))
        if -self.true in items or any(-x in items for x in items):
            return -self.true
        items = [x for x in items if x != self.true]
        if not items:
            return self.true
        if len(items) == 1:
            return items[0]
        key = ("and", *items)
        gate = self._gates.get(key)
        if gate is None:
            gate = self._gates[key] = self._new()
            for x in items:
                self._add([-gate, x])
            self._add([gate, *(-x for x in items)])
        return gate

    def _or(self, lits: Iterable[int]) -> int:
        return -self._and(-x for x in lits)
