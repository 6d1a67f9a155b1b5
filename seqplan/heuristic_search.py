"""Fast plans by greedy best-first search over states, guided by the FF heuristic.

Fast mode's SAT search (`backends/sat/planner.py`) buys speed with parallel rounds. On a
cell where most resources must wait while one works (robots that may not stand side by
side), the rounds buy nothing and the SAT calls grow hard: 11 s on the 6x10 bolt cell.
A search over states, guided by how far the delete relaxation (`seqplan.relaxation`) says
the goal still is, walks straight there: the FF heuristic (Hoffmann and Nebel, "The FF
planning system", JAIR 2001), evaluated lazily, with the relaxed plan's first steps tried
first (preferred operators; Richter and Helmert, ICAPS 2009).

Steps are the runner's (`seqplan.planning.replay`): automatic transitions first when one is
enabled, never into a state that violates a specification or that guard extraction
forbids, switched-off transitions never, frozen variables unchanged; the goal must be
stable and every required completion fired. The search holds no bound and proves nothing
shortest: it stops at its deadline (to go on later), on cancellation, or when every
reachable state was seen (then no plan exists).
"""

from __future__ import annotations

import heapq
import itertools
import math
import operator
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass

from seqplan.domains import Value
from seqplan.expr import Expr
from seqplan.model import TransitionKind
from seqplan.planning import PlanningProblem, PlanStep
from seqplan.relaxation import RelaxedTask, cheapest
from seqplan.system import CompiledTransition, State, System, compile_expr

PREFERRED_BONUS = 0.5
"""Taken off the heuristic value of a state reached by a step of the relaxed plan."""
CHECK_EVERY = 16
"""Expansions between two looks at the clock and the cancel flag."""

Key = tuple[tuple[Value, ...], frozenset[str]]
"""A search node: the state's values in `System.variables` order, and which of the required
completions have fired on the way."""
Link = tuple[Key, CompiledTransition, bool]
"""How a state was reached: the node before, the step, and whether that node was forbidden."""
_Entry = tuple[float, int, int, Key, State, "Link | None"]
"""In the queue: estimate, depth (ties go to the shallower), order of arrival, the node, its
state and how it was reached (the step not yet checked against the specifications and, for
a controlled one, the forbidden set)."""


@dataclass(frozen=True)
class SearchResult:
    steps: list[PlanStep] | None
    """A plan, or None: out of time, cancelled, or every reachable state seen."""
    expanded: int
    exhausted: bool = False
    """Whether every state reachable by the runner's steps was seen (no plan exists)."""
    stalled: int = 0
    """States expanded since one last came closer to the goal than all before it: a search
    on a plateau of the heuristic, where the relaxation does not see what stands in the way."""


class GreedySearch:
    """The relaxation, built once per system; `start` begins a search for one problem."""

    def __init__(self, system: System) -> None:
        self.system = system
        self.task = RelaxedTask(system)
        self.index = {t.name: i for i, t in enumerate(system.transitions)}
        self._goals: dict[Expr, list[int] | None] = {}

    def start(self, problem: PlanningProblem) -> StateSearch:
        if problem.goal not in self._goals:
            self._goals[problem.goal] = self.task.condition(problem.goal)
        return StateSearch(self, problem, self._goals[problem.goal])

    def search(
        self, problem: PlanningProblem, deadline: float, cancelled: Callable[[], bool]
    ) -> SearchResult:
        """One search, run to its end or to the deadline."""
        return self.start(problem).run(deadline, cancelled)


class StateSearch:
    """One search: its queue and the parents of the states it reached. `run` goes on from
    where the last call stopped, so a portfolio can give it slices of work."""

    def __init__(
        self, owner: GreedySearch, problem: PlanningProblem, goal_facts: list[int] | None
    ) -> None:
        self.system = owner.system
        self.task = owner.task
        self.index = owner.index
        self.problem = problem
        self.goal_facts = goal_facts or []
        self.goal = compile_expr(problem.goal)
        self.required = problem.completions.union(*problem.completion_choices)
        self.off_actions = {
            a
            for name in problem.disabled
            if name in self.index
            for a in self.task.copies[self.index[name]]
        }
        self.candidates = [t for t in self.system.transitions if t.name not in problem.disabled]
        self.values = _values_of(self.system.variables)
        start = dict(problem.initial)
        key = self._key(start, frozenset())
        self.parent: dict[Key, tuple[Key, str, State] | None] = {}
        """The states taken from the queue and found allowed, with how they were reached."""
        self.pushed: dict[Key, bool] = {key: True}
        """The states put in the queue, and whether one entry needs no forbidden check."""
        self.counter = itertools.count()
        self.queue: list[_Entry] = []
        if goal_facts is not None:  # else the goal holds nowhere: nothing to search
            self.queue.append((0.0, 0, next(self.counter), key, start, None))
        self.expanded = 0
        self.closest = math.inf
        """The lowest estimate of a state expanded so far."""
        self.stalled = 0

    def run(
        self,
        until: float,
        cancelled: Callable[[], bool],
        expansions: float = math.inf,
        stall: float = math.inf,
    ) -> SearchResult:
        """Go on until a plan, the deadline `until`, cancellation, `expansions` more states
        expanded (a budget that, unlike time, makes the answer deterministic), or `stall`
        states expanded without coming closer to the goal."""
        queue = self.queue
        countdown = CHECK_EVERY
        stop = self.expanded + expansions
        guarded = self.system.forbidden is not None
        while queue and self.expanded < stop and self.stalled < stall:
            countdown -= 1
            if not countdown:
                countdown = CHECK_EVERY
                if cancelled() or time.monotonic() >= until:
                    return SearchResult(None, self.expanded, stalled=self.stalled)
            _, depth, _, key, state, link = heapq.heappop(queue)
            if key in self.parent or (link is not None and not self._allowed(link, state)):
                continue
            self.parent[key] = None if link is None else (link[0], link[1].name, state)
            self.expanded += 1
            fired = key[1]
            if self._reached(state, fired):
                queue.clear()  # the search is over
                return SearchResult(self._path(key), self.expanded, stalled=self.stalled)
            estimate, preferred = self._heuristic(state, fired)
            if estimate is None:  # the relaxation cannot reach the goal from here
                continue
            if estimate < self.closest:
                self.closest, self.stalled = estimate, 0
            else:
                self.stalled += 1
            forbidden = self._forbidden(state)
            for t, after in self._steps(state):
                now = fired | {t.name} if t.name in self.required else fired
                child = self._key(after, now)
                certain = not (guarded and t.kind is TransitionKind.CONTROLLED)
                if child in self.parent or self.pushed.get(child) in (True, certain):
                    continue
                self.pushed[child] = certain
                bonus = PREFERRED_BONUS if t.name in preferred else 0.0
                entry = (
                    estimate - bonus,
                    depth + 1,
                    next(self.counter),
                    child,
                    after,
                    (key, t, forbidden),
                )
                heapq.heappush(queue, entry)
        return SearchResult(None, self.expanded, exhausted=not queue, stalled=self.stalled)

    def _forbidden(self, state: State) -> bool:
        check = self.system.forbidden
        return check is not None and bool(check(state))

    def _allowed(self, link: Link, after: State) -> bool:
        """Whether the step of `link` may lead to `after`, checked only when the state is
        taken from the queue, as most never are. Both checks are properties of the state:
        it violates a specification (the state before held them all), or it is forbidden
        and the step controlled. So a state first seen by a controlled step, and refused,
        is still queued again if an uncontrollable step reaches it (`pushed`)."""
        _, t, before_forbidden = link
        if not all(check(after) for _, check in self.system.specs_touching(t.transition.writes)):
            return False
        if t.kind is not TransitionKind.CONTROLLED or self.system.forbidden is None:
            return True
        if before_forbidden:
            return not self._forbidden(after)
        near = self.system.forbidden_touching(t.transition.writes)  # the rest stays false
        return near is None or not near(after)

    def _key(self, state: State, fired: frozenset[str]) -> Key:
        return self.values(state), fired

    def _path(self, key: Key) -> list[PlanStep]:
        steps: list[PlanStep] = []
        way = self.parent[key]
        while way is not None:
            previous, name, state = way
            steps.append(PlanStep(name, state))
            way = self.parent[previous]
        return steps[::-1]

    def _reached(self, state: State, fired: frozenset[str]) -> bool:
        problem = self.problem
        if not problem.completions <= fired:
            return False
        if any(not choice & fired for choice in problem.completion_choices):
            return False
        return self.system.stable(self.goal, state, problem.disabled)

    def _steps(self, state: State) -> Iterator[tuple[CompiledTransition, dict[str, Value]]]:
        """The runner's steps from `state` (`seqplan.planning.replay`'s rules), but for the
        specifications and the forbidden set (`_allowed`)."""
        system = self.system
        urgent = system.enabled_automatic(state, self.problem.disabled)
        frozen = self.problem.frozen
        for t in urgent or self.candidates:  # urgent: the enabled automatic ones only
            if not t.guard(state):  # most are not enabled: spare their generators
                continue
            for after in system.successors(t, state, unforbidden=False):
                if all(after[name] == state[name] for name in frozen):
                    yield t, after

    def _heuristic(self, state: State, fired: frozenset[str]) -> tuple[float | None, set[str]]:
        """FF: the size of a relaxed plan from `state` (h_add's best supporters), and the
        transitions of its steps that can be taken at once; None where the relaxation
        cannot reach the goal."""
        task = self.task
        given = task.facts_of(state)  # first: it may add facts
        found = cheapest(
            task.size,
            task.actions,
            task.costs,
            task.users,
            task.needs,
            given,
            sum,
            self.off_actions,
        )
        cost, supporter, action_cost = found.fact, found.supporter, found.action
        wanted = list(self.goal_facts)
        if any(cost[f] == math.inf for f in wanted):
            return None, set()
        plan: set[int] = set()
        for group in self._pending(fired):
            best = min(
                (a for t in group for a in task.copies[t] if a not in self.off_actions),
                key=action_cost.__getitem__,
                default=None,
            )
            if best is None or action_cost[best] == math.inf:
                return None, set()
            plan.add(best)
            wanted += task.actions[best].pre
        seen: set[int] = set()
        while wanted:
            fact = wanted.pop()
            if fact in seen or cost[fact] == 0:
                continue
            seen.add(fact)
            plan.add(supporter[fact])
            wanted += task.actions[supporter[fact]].pre
        preferred = {
            self.system.transitions[task.actions[a].transition].name
            for a in plan
            if task.actions[a].transition >= 0 and all(cost[p] == 0 for p in task.actions[a].pre)
        }
        return sum(task.costs[a] for a in plan), preferred

    def _pending(self, fired: frozenset[str]) -> list[list[int]]:
        """The required completions not yet fired, each as the transitions that would do."""
        problem = self.problem
        groups = [[self.index[name]] for name in sorted(problem.completions - fired)]
        groups += [
            [self.index[name] for name in sorted(choice)]
            for choice in problem.completion_choices
            if not choice & fired
        ]
        return groups


def _values_of(names: tuple[str, ...]) -> Callable[[State], tuple[Value, ...]]:
    """A state's values in the order of `names`, by one C call (`_key` runs for every
    successor the search sees)."""
    if len(names) > 1:
        return operator.itemgetter(*names)
    return lambda state: tuple(state[n] for n in names)  # itemgetter of one: not a tuple
