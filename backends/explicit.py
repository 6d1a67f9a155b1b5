"""Invariant checking by explicit-state search, for models whose reachable states are few.

k-induction cannot prove an invariant that is not inductive (a property that holds in every
reachable state but not in some unreachable one), and cells are full of those. When the
reachable states number at most `max_states`, visiting all of them settles the question: a
breadth-first search, so a counterexample it finds is a shortest one.
Same step rules as the SAT checker: any transition but maintenance, automatic ones first,
states that violate a resource specification never entered.
"""

from __future__ import annotations

import itertools
import time
from collections import deque
from collections.abc import Iterator

from seqplan.domains import Value
from seqplan.expr import Expr
from seqplan.model import Model
from seqplan.planning import Plan, PlanStep
from seqplan.protocols import CheckResult, Verdict
from seqplan.system import State, System, compile_expr

Key = tuple[Value, ...]


class ExplicitChecker:
    name = "explicit"

    def __init__(self, model: Model, *, max_states: int = 200_000) -> None:
        self.model = model
        self.system = System(model, spontaneous=True)  # the world may do anything
        self.max_states = max_states
        self.names = self.system.variables

    def check_invariant(
        self, invariant: Expr, *, from_any: bool = False, max_depth: int = 0, budget: float = 10.0
    ) -> CheckResult:
        """`max_depth` is ignored: the search is exhaustive or it gives up (`unknown`).

        For `holds`, the result's `bound` is the number of reachable states visited.
        """
        started = time.monotonic()
        holds = compile_expr(invariant)
        if from_any and self.model.state_space_size() > self.max_states:
            return CheckResult(Verdict.UNKNOWN, time.monotonic() - started, 0, None, "explicit")
        starts = list(self._starts(from_any))
        parent: dict[Key, tuple[Key, str] | None] = {}
        queue: deque[Key] = deque()
        for state in starts:
            key = self._key(state)
            if key not in parent:
                parent[key] = None
                queue.append(key)
        while queue:
            key = queue.popleft()
            state = dict(zip(self.names, key, strict=True))
            if not holds(state):
                trace = self._trace(parent, key)
                seconds = time.monotonic() - started
                return CheckResult(Verdict.VIOLATED, seconds, len(trace.steps), trace, "explicit")
            if len(parent) > self.max_states or time.monotonic() - started > budget:
                return CheckResult(Verdict.UNKNOWN, time.monotonic() - started, 0, None, "explicit")
            for t, after in self.system.moves(state):
                after_key = self._key(after)
                if after_key not in parent:
                    parent[after_key] = (key, t.name)
                    queue.append(after_key)
        return CheckResult(Verdict.HOLDS, time.monotonic() - started, len(parent), None, "explicit")

    def _starts(self, from_any: bool) -> Iterator[State]:
        if not from_any:
            yield self.model.initial_state()
            return
        domains = [self.system.domains[n].values() for n in self.names]
        for values in itertools.product(*domains):
            state = dict(zip(self.names, values, strict=True))
            if self.system.specs_hold(state):
                yield state

    def _key(self, state: State) -> Key:
        return tuple(state[n] for n in self.names)

    def _trace(self, parent: dict[Key, tuple[Key, str] | None], key: Key) -> Plan:
        steps: list[PlanStep] = []
        link = parent[key]
        while link is not None:
            previous, name = link
            steps.append(PlanStep(name, dict(zip(self.names, key, strict=True))))
            key, link = previous, parent[previous]
        steps.reverse()
        return Plan(dict(zip(self.names, key, strict=True)), tuple(steps))
