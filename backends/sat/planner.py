"""The SAT planner: bounded model checking on python-sat, in fast and optimal mode.

Fast mode searches horizons of parallel rounds as Rintanen, Heljanko and Niemelä (2006)
recommend (their algorithm B): several horizons at once, each with a share of the effort
that shrinks geometrically with its length, on one incremental solver whose learnt clauses
all horizons share; a plan found is linearized. Before each pass over the horizons, a
greedy best-first search over states (`seqplan.heuristic_search`) goes on for a slice of
work that grows with the pass's: it walks straight to the goal where the delete relaxation
tells well how far it is, which is where SAT calls grow hard (resources that must wait
while one works). Either plan is then stripped of the steps it does not need. Where
several completions are required (operations executing side by side), the same search for
each completion in turn takes turns with it (`first_plan`).

Optimal mode deepens one transition at a time and so proves the plan shortest: from the
LM-cut lower bound (`seqplan.lower_bound`) up to below the length of a plan a short greedy
search found, if it found one (which is then shortest if every length below it is refuted,
at once if it is as long as the lower bound).

Every call has a time budget (a timer interrupts the solver; the answer is then `unknown`)
and may carry a `CancelToken`: cancelled before the call, the answer is `unknown` at once;
cancelled during it, the token interrupts the solver and the answer is `unknown` soon. The
token belongs to that call only, so a late cancel never reaches the next one.
"""

from __future__ import annotations

import time
from collections.abc import Generator
from dataclasses import replace

from seqplan import no_plan
from seqplan.backends.sat.encoding import Unrolling
from seqplan.backends.sat.linearize import drop_unneeded, linearize
from seqplan.expr import TRUE
from seqplan.heuristic_search import GreedySearch, SearchResult, StateSearch
from seqplan.lower_bound import lower_bound
from seqplan.model import Model
from seqplan.planning import (
    Mode,
    Plan,
    PlanningProblem,
    PlanResult,
    PlanStats,
    PlanStatus,
    PlanStep,
    dependencies,
    replay,
    rounds,
)
from seqplan.protocols import CancelToken
from seqplan.system import System, compile_expr

GAMMA = 0.9
"""Rintanen's algorithm B: horizon n + 1 gets GAMMA times the effort of horizon n."""
WINDOW = 16
"""How many horizons are searched side by side."""
FIRST_BUDGET = 25
"""Conflicts given to the shortest open horizon in the first pass (doubled every pass)."""
MAX_EFFORT = float(2**31 - 1)
"""Where the doubling stops: a conflict budget the solver takes (a C long) at any bound."""
UPPER_BOUND_EXPANSIONS = 1000
"""States optimal mode's greedy search for an upper bound may expand."""
UPPER_BOUND_SHARE = 0.1
"""Of an optimal-mode call's budget, what that search may take at most."""
GREEDY_STATES = 500
"""Where fast mode gives up its greedy search: a heuristic that has not led to the goal by
then is lost on this problem (the bolt cells need at most 100; on the two-station cell,
whose interlocks the relaxation does not see, an expansion costs milliseconds and SAT
answers)."""
GREEDY_STALL = 100
"""Where fast mode also gives up its greedy search: this many states expanded without one
closer to the goal than all before (a plateau of the heuristic; on the bolt and assembly
cells a search that finds its plan has never gone more than 9 states without; on the
two-station cell's long plans it stalls at a few steps from the goal, where an interlock
the relaxation does not see stands in the way)."""
GREEDY_PAUSE = 10
"""A slice of the greedy search goes on, this many states at a time, while one of the last
this many came closer to the goal than all before: a search on its way there is not stopped
for a SAT pass (whose first horizons would cost more to encode than the search's last
steps; the 6x10 bolt cell's first plan 0.98 s -> 0.3 s)."""
IN_TURN_AFTER = 2
"""Slices the joint search has alone before the search in turn takes turns with it: its first
greedy slice and first pass. What they answer is easy, and a joint plan is the better one
there (it interleaves the operations: on the assembly cell, a bolt by hand where the operator
stands before walking to the filters, where the plan in turn walked there and back)."""
EXPANSIONS_PER_CONFLICT = 2.0
"""The greedy search's slice before a pass: states expanded per conflict the pass gives its
shortest horizon (50 in the first slice; chosen on the bolt cells and the assembly cell,
docs/performance.md)."""


class SatPlanner:
    """Plans for one model; the encodings are built on first use (or by `prepare`) and kept
    for replans. One call at a time: the engine gives each planning role a planner."""

    name = "sat"

    def __init__(self, model: Model, *, solver: str = "glucose4", explain: bool = False) -> None:
        """`explain`: after a bounded refutation, spend what is left of the budget (half a
        second at most) telling whether a longer plan exists (`seqplan plan` does; a
        replanning runner would rather have the time)."""
        self.model = model
        self.explain = explain
        self.system = System(model)
        self._solver = solver
        self._unrollings: dict[tuple[Mode, bool], Unrolling] = {}
        self._state_search: GreedySearch | None = None

    @property
    def state_search(self) -> GreedySearch:
        """Fast mode's greedy search over states, its relaxation built on first use."""
        if self._state_search is None:
            self._state_search = GreedySearch(self.system)
        return self._state_search

    def unrolling(self, mode: Mode, recovery: bool = False) -> Unrolling:
        """The encoding for a mode; `recovery` for start states guard extraction forbids."""
        found = self._unrollings.get((mode, recovery))
        if found is None:
            parallel = mode is Mode.FAST
            found = Unrolling(
                self.system, parallel=parallel, solver=self._solver, recovery=recovery
            )
            self._unrollings[(mode, recovery)] = found
        return found

    def prepare(self) -> None:
        """Build fast mode's relaxation and encoding (the runtime's) now, its first window of
        horizons included, so the first plan does not pay for them."""
        _ = self.state_search
        self.unrolling(Mode.FAST).ensure(min(WINDOW, self.model.defaults.max_steps))

    def close(self) -> None:
        """Free the solvers; call it once no `plan` runs any more."""
        for unrolling in self._unrollings.values():
            unrolling.delete()
        self._unrollings.clear()

    def plan(self, problem: PlanningProblem, cancel: CancelToken | None = None) -> PlanResult:
        token = cancel or CancelToken()
        started = time.monotonic()
        if token.cancelled:
            return self._unknown(problem, 0, started, token)
        deadline = started + problem.budget
        impossible = no_plan.impossible(self.system, problem)
        if impossible:
            return self._result(PlanStatus.NO_PLAN, problem, 0, started, True, reason=impossible)
        empty = replay(self.system, problem, [])
        if empty.ok:
            return self._found(problem, [], 0, started, proven=True)
        forbidden = self.system.forbidden
        unrolling = self.unrolling(
            problem.mode, recovery=forbidden is not None and bool(forbidden(problem.initial))
        )
        with unrolling.interruptible(token, deadline):
            if problem.mode is Mode.OPTIMAL:
                return self._deepen(unrolling, problem, started, deadline, token)
            return self._fast(unrolling, problem, started, deadline, token)

    # searches ----------------------------------------------------------------------------

    def _assumptions(self, unrolling: Unrolling, problem: PlanningProblem, k: int) -> list[int]:
        unrolling.ensure(k)
        return [
            *unrolling.taken(k),
            *unrolling.initial(problem.initial),
            *unrolling.switches(problem.disabled),
            *(unrolling.frozen(x) for x in sorted(problem.frozen)),
            unrolling.goal(problem.goal, k),
            *(unrolling.completion(t, k) for t in sorted(problem.completions)),
            *(unrolling.completion_choice(c, k) for c in problem.completion_choices),
        ]

    def _deepen(
        self,
        unrolling: Unrolling,
        problem: PlanningProblem,
        started: float,
        deadline: float,
        token: CancelToken,
    ) -> PlanResult:
        # no plan is shorter than the relaxation's LM-cut bound: nothing below it is refuted
        task = self.state_search.task  # the relaxation the greedy search uses too
        shortest = lower_bound(self.system, problem.initial, problem.goal, task) or 1
        known = self._upper_bound(problem, started, deadline, token)
        if known is not None and len(known) == shortest:
            return self._found(problem, known, shortest, started, proven=True)
        longest = problem.max_steps if known is None else len(known) - 1
        for k in range(shortest, longest + 1):
            if time.monotonic() >= deadline:  # easy refutations never reach the timer
                return self._unknown(problem, k, started, token)
            assumptions = self._assumptions(unrolling, problem, k)
            answer = unrolling.solve_until(assumptions, deadline, lambda: token.cancelled)
            if answer is None:
                return self._unknown(problem, k, started, token)
            if answer:
                true = set(unrolling.solver.get_model())
                steps = []
                for i in range(k):
                    (name,) = unrolling.decode_step(true, i)
                    steps.append(PlanStep(name, unrolling.decode_state(true, i + 1)))
                return self._found(problem, steps, k, started, proven=True)
        if known is not None:  # every shorter length refuted
            return self._found(problem, known, len(known), started, proven=True)
        return self._no_plan(problem, problem.max_steps, started, deadline)

    def _upper_bound(
        self, problem: PlanningProblem, started: float, deadline: float, token: CancelToken
    ) -> list[PlanStep] | None:
        """A plan of at most `max_steps` transitions from a short greedy search: optimal
        mode then refutes only the lengths below it, and none at all where it is as long
        as the lower bound (on the bolt cells, where SAT at the optimum is the hard call)."""
        until = min(deadline, started + UPPER_BOUND_SHARE * problem.budget)
        search = self.state_search.start(problem)
        found = search.run(until, lambda: token.cancelled, UPPER_BOUND_EXPANSIONS)
        if found.steps is None:
            return None
        steps = drop_unneeded(self.system, problem, found.steps)
        return steps if len(steps) <= problem.max_steps else None

    def _fast(
        self,
        unrolling: Unrolling,
        problem: PlanningProblem,
        started: float,
        deadline: float,
        token: CancelToken,
    ) -> PlanResult:
        """Fast mode: the search for the whole problem and, where several completions are
        required (operations executing side by side), the search for each in turn,
        taking turns slice by slice; the first plan wins. The joint search's answer
        without a plan is final (no plan within the bound is no plan for the parts'
        concatenation either); the parts' is not (one part's end may not suit the next)."""
        joint = self._parallel(unrolling, problem, started, deadline, token)
        if len(_required(problem)) < 2:
            return finish(joint)
        in_turn = self._in_turn(unrolling, problem, started, deadline, token)
        return first_plan(joint, in_turn, IN_TURN_AFTER)

    def _in_turn(
        self,
        unrolling: Unrolling,
        problem: PlanningProblem,
        started: float,
        deadline: float,
        token: CancelToken,
    ) -> Search:
        """The required completions one after another, each planned from where the plan
        before it ended (the goal after the last), the plans joined. A joint plan of two
        operations on the two-station cell took 26 s; the two in turn, 0.1 s and 3-7 s.
        Steps of different parts that do not wait for one another still run side by side:
        the joined plan's order is partial, as any plan's."""
        steps: list[PlanStep] = []
        required = _required(problem)
        parts = [(group, TRUE) for group in required] + [(frozenset[str](), problem.goal)]
        forbidden = self.system.forbidden
        for group, goal in parts:
            state = steps[-1].state if steps else problem.initial
            if any(step.transition in group for step in steps):
                continue  # fired on the way to an earlier one
            if not group and self.system.stable(compile_expr(goal), state, problem.disabled):
                continue  # the goal holds where the last part ended
            if forbidden is not None and forbidden(state):  # only recovery starts there
                why = "a part ends in a forbidden state"
                return self._result(PlanStatus.UNKNOWN, problem, 0, started, False, why)
            part = replace(
                problem,
                initial=state,
                goal=goal,
                completions=group if len(group) == 1 else frozenset(),
                completion_choices=() if len(group) < 2 else (group,),
            )
            answer = yield from self._parallel(unrolling, part, started, deadline, token)
            if answer.plan is None:
                return answer
            steps += answer.plan.steps
        steps = drop_unneeded(self.system, problem, steps)
        detail = f"{len(required)} completions in turn"
        found = self._found_in_rounds(problem, steps, started, detail)
        if isinstance(found, int):
            why = f"{found} rounds in turn, beyond the bound of {problem.max_steps}"
            return self._result(PlanStatus.UNKNOWN, problem, found, started, False, why)
        return found

    def _parallel(
        self,
        unrolling: Unrolling,
        problem: PlanningProblem,
        started: float,
        deadline: float,
        token: CancelToken,
    ) -> Search:
        """Algorithm B's passes, each after a slice of the greedy search that grows with
        the pass's effort: whichever suits the problem answers, in a few times its own
        time. Both budgets count work, not time, so the answer does not depend on the
        machine's speed. Yields after each slice and each pass (`_fast` takes turns)."""
        search: StateSearch | None = self.state_search.start(problem)
        longer: int | None = None  # the rounds of a greedy plan beyond the bound
        lowest = 1  # every shorter horizon is refuted
        effort = float(FIRST_BUDGET)
        while lowest <= problem.max_steps:
            if search is not None:
                slice_ = min(effort * EXPANSIONS_PER_CONFLICT, GREEDY_STATES - search.expanded)
                found = search.run(deadline, lambda: token.cancelled, slice_, GREEDY_STALL)
                while (  # on its way to the goal: no SAT pass before it gets there
                    found.steps is None
                    and not found.exhausted
                    and found.stalled < GREEDY_PAUSE
                    and search.expanded < GREEDY_STATES
                    and not token.cancelled
                    and time.monotonic() < deadline  # its short runs never look at the clock
                ):
                    found = search.run(deadline, lambda: token.cancelled, GREEDY_PAUSE)
                if found.steps is not None:
                    result = self._found_greedy(problem, found, started)
                    if isinstance(result, PlanResult):
                        return result
                    longer = result
                yield
                if (
                    found.steps is not None
                    or found.exhausted
                    or found.expanded >= GREEDY_STATES
                    or found.stalled >= GREEDY_STALL
                ):
                    search = None
                if token.cancelled or time.monotonic() >= deadline:
                    unknown = self._unknown(problem, lowest, started, token)
                    return self._beyond(unknown, problem, longer)
            answer = self._pass(unrolling, problem, lowest, effort, started, deadline, token)
            if isinstance(answer, PlanResult):
                return self._beyond(answer, problem, longer)
            lowest = answer
            effort = min(effort * 2, MAX_EFFORT)
            yield
        refuted = self._no_plan(problem, problem.max_steps, started, deadline)
        return self._beyond(refuted, problem, longer)

    def _pass(
        self,
        unrolling: Unrolling,
        problem: PlanningProblem,
        lowest: int,
        effort: float,
        started: float,
        deadline: float,
        token: CancelToken,
    ) -> PlanResult | int:
        """One pass over the window of horizons from `lowest`: a plan, `unknown` (out of
        time or cancelled), or the new lowest horizon not refuted."""
        for n in range(lowest, min(problem.max_steps, lowest + WINDOW - 1) + 1):
            if n < lowest:
                continue
            if token.cancelled or time.monotonic() >= deadline:  # an interrupt between
                return self._unknown(problem, n, started, token)  # two calls may be lost
            share = max(1, int(effort * GAMMA ** (n - lowest)))
            answer = unrolling.solve(self._assumptions(unrolling, problem, n), share)
            if answer is True:
                return self._found_rounds(unrolling, problem, n, started)
            if answer is False:
                lowest = n + 1  # monotone: rounds may be empty, so all shorter fail too
            elif token.cancelled or time.monotonic() >= deadline:
                return self._unknown(problem, n, started, token)
        return lowest

    def _found_greedy(
        self, problem: PlanningProblem, found: SearchResult, started: float
    ) -> PlanResult | int:
        """The greedy search's plan, shortened; if its rounds exceed the bound, how many
        they are (the passes go on, and a failure says what bound would take it)."""
        assert found.steps is not None
        steps = drop_unneeded(self.system, problem, found.steps)
        detail = f"greedy search over {found.expanded} states"
        return self._found_in_rounds(problem, steps, started, detail)

    def _found_in_rounds(
        self, problem: PlanningProblem, steps: list[PlanStep], started: float, detail: str
    ) -> PlanResult | int:
        """A plan found outside the unrolling (by the greedy search, or in turn), its
        horizon the rounds it takes; if those exceed the bound, how many they are."""
        result = self._found(problem, steps, 0, started, proven=False, detail=detail)
        assert result.plan is not None
        depth = rounds(result.plan.depends_on)
        if depth > problem.max_steps:
            return depth
        return replace(result, stats=replace(result.stats, horizon=depth))

    def _found_rounds(
        self, unrolling: Unrolling, problem: PlanningProblem, n: int, started: float
    ) -> PlanResult:
        true = set(unrolling.solver.get_model())
        rounds = [
            (unrolling.decode_step(true, i), unrolling.decode_state(true, i + 1)) for i in range(n)
        ]
        steps = linearize(self.system, problem.initial, rounds)
        steps = drop_unneeded(self.system, problem, steps)
        return self._found(problem, steps, n, started, proven=False)

    # results -----------------------------------------------------------------------------

    def _found(
        self,
        problem: PlanningProblem,
        steps: list[PlanStep],
        horizon: int,
        started: float,
        *,
        proven: bool,
        detail: str = "",
    ) -> PlanResult:
        verdict = replay(self.system, problem, steps)
        if not verdict.ok:  # the encoding disagrees with the semantics: a bug, never an answer
            raise AssertionError(
                f"plan does not replay at step {verdict.failed_step}: {verdict.reason}"
            )
        plan = Plan(
            problem.initial, tuple(steps), dependencies(self.system, [s.transition for s in steps])
        )
        stats = self._stats(problem, horizon, started, proven, detail)
        return PlanResult(PlanStatus.FOUND, stats, plan)

    def _stats(
        self, problem: PlanningProblem, horizon: int, started: float, proven: bool, detail: str = ""
    ) -> PlanStats:
        seconds = time.monotonic() - started
        return PlanStats(problem.mode, horizon, seconds, proven, self.name, detail)

    def _result(
        self,
        status: PlanStatus,
        problem: PlanningProblem,
        horizon: int,
        started: float,
        proven: bool,
        reason: str,
    ) -> PlanResult:
        return PlanResult(status, self._stats(problem, horizon, started, proven), None, reason)

    def _no_plan(
        self, problem: PlanningProblem, horizon: int, started: float, deadline: float
    ) -> PlanResult:
        unit = "transitions" if problem.mode is Mode.OPTIMAL else "rounds"
        refuted = f"no plan within {horizon} {unit}"
        why = refuted
        if self.explain:
            why = no_plan.beyond_the_bound(self.system, problem, refuted, deadline)
        return self._result(PlanStatus.NO_PLAN, problem, horizon, started, True, why)

    def _beyond(
        self, result: PlanResult, problem: PlanningProblem, rounds: int | None
    ) -> PlanResult:
        """A result without a plan says so when the greedy search found one beyond the bound
        (the command line's explanations of a refutation say it their own way)."""
        if (
            rounds is None
            or result.status is PlanStatus.FOUND
            or result.reason == "cancelled"
            or (result.status is PlanStatus.NO_PLAN and self.explain)
        ):
            return result
        found = f"a plan of {rounds} rounds exists, beyond the bound of {problem.max_steps}"
        return replace(result, reason=f"{result.reason}; {found}")

    def _unknown(
        self, problem: PlanningProblem, horizon: int, started: float, token: CancelToken
    ) -> PlanResult:
        why = (
            "cancelled"
            if token.cancelled
            else f"no answer within the budget of {problem.budget:g} s"
        )
        return self._result(PlanStatus.UNKNOWN, problem, horizon, started, False, why)


Search = Generator[None, None, PlanResult]
"""A search that yields after each slice of its work and returns its answer."""


def _advance(search: Search) -> PlanResult | None:
    """One slice of a search's work: its answer, or None while it goes on."""
    try:
        next(search)
    except StopIteration as stop:
        answer: PlanResult = stop.value
        return answer
    return None


def first_plan(joint: Search, in_turn: Search, head_start: int = 0) -> PlanResult:
    """`head_start` slices of `joint`; then a slice of `in_turn`, one of `joint`, and so on:
    `in_turn`'s plan if it comes first, else `joint`'s answer (`in_turn` without a plan
    only stops taking turns)."""
    for _ in range(head_start):
        answer = _advance(joint)
        if answer is not None:
            return answer
    other: Search | None = in_turn
    while True:
        answer = _advance(joint)
        if answer is not None:
            return answer
        if other is not None:
            answer = _advance(other)
            if answer is not None and answer.status is PlanStatus.FOUND:
                return answer
            if answer is not None:
                other = None


def finish(search: Search) -> PlanResult:
    """The search run to its answer."""
    while True:
        answer = _advance(search)
        if answer is not None:
            return answer


def _required(problem: PlanningProblem) -> list[frozenset[str]]:
    """The completions a plan must fire, each as the transitions any of which will do."""
    return [frozenset({name}) for name in sorted(problem.completions)] + [
        choice for choice in problem.completion_choices
    ]


goal_literals = no_plan.goal_literals
"""Kept here for the operation planner, which reads goals the same way."""
