"""The SAT operation planner (SEMANTICS §9): shortest operation plans by bounded model checking.

One incremental python-sat solver per model holds the unrolling, grown a layer at a time and
kept: state t has the decision variables (one-hot, a boolean one literal), whether each
operation is executing, and for each operation some `before` puts ahead of another whether
it has completed; step t takes exactly one start or completion, or a no-op (only after the
last real step), so a shorter plan fits an unrolling an earlier call built longer. Everything
a call brings (the start state, the operations in `error` or `held`, the intentions' states,
the completed operations and the goals) is assumed, not added, so a replan costs a solve,
not an encoding. A goal is a selector literal per expression and horizon, cached, so the
same goal on a replan adds no clause. Deepening k = 1, 2, … makes the first plan a shortest
one.

Two adjacent steps of operations that do not conflict (`conflicting_operations`) may be
swapped without changing anything (see `seqplan.operation_planning`), so the encoding allows
them only in model order: every plan length survives, and a refutation has fewer orders to
refute. Expressions are Tseitin gates of this module's own (the transition encoding's are
bound to its `System`'s variables).
"""

from __future__ import annotations

import itertools
import operator
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from pysat.card import CardEnc, EncType

from seqplan.backends.sat.encoding import SLICE
from seqplan.backends.sat.gates import Gates
from seqplan.backends.sat.planner import goal_literals
from seqplan.domains import BoolDomain, Domain, Value
from seqplan.expr import ARITH_OPS, Action, Binary, Const, Expr, Not, Var
from seqplan.model import INTENTION_STATES, Model, Operation
from seqplan.operation_planning import (
    OperationPlan,
    OperationProblem,
    OperationResult,
    OperationStep,
    OperationStepKind,
    activity_states,
    check_operation_problem,
    completed_everywhere,
    conflicting_operations,
    operation_dependencies,
    operation_invariants,
    planned_effects,
    predecessors,
    replay_operations,
    violated_invariant,
)
from seqplan.planning import PlanStatus
from seqplan.protocols import CancelToken

_ORDER: dict[str, Callable[[int, int], bool]] = {
    "<": operator.lt,
    "<=": operator.le,
    ">": operator.gt,
    ">=": operator.ge,
}


@dataclass(frozen=True)
class _Move:
    """What one step may do: start an operation, or complete it with one of its variants."""

    kind: OperationStepKind
    operation: Operation
    variant: int | None = None
    """The index of the variant a completion applies."""


class OperationUnrolling(Gates):
    """States 0..n of the operation level and the steps between them, on one solver."""

    def __init__(self, model: Model, solver: str = "glucose4") -> None:
        self.model = model
        self.solver = self._start_solver(solver)
        self.top = 0
        self.true = self._new()
        self.solver.add_clause([self.true])
        self.domains: dict[str, Domain] = {v.name: v.domain for v in model.decisions}
        self.operations = model.operations
        self.index = {op.name: i for i, op in enumerate(self.operations)}
        self.before = predecessors(model)
        self.latched = sorted(set().union(*self.before.values()), key=self.index.__getitem__)
        """Operations some `before` puts ahead of another: their completion is tracked."""
        self.conflicts = conflicting_operations(model)
        self.effects = {
            (op.name, i): planned_effects(model, v)
            for op in self.operations
            for i, v in enumerate(op.variants)
        }
        self.moves = [
            move
            for op in self.operations
            for move in (
                _Move(OperationStepKind.START, op),
                *(_Move(OperationStepKind.COMPLETE, op, i) for i in range(len(op.variants))),
            )
        ]
        self.blocked = {
            (op.name, state): self._new() for op in self.operations for state in ("error", "held")
        }
        """Static literals: the operation is in that state for the whole plan."""
        self.intention = {
            (i.name, state): self._new() for i in model.intentions for state in INTENTION_STATES
        }
        self.writers: dict[str, list[int]] = {x: [] for x in self.domains}
        """For each decision variable, the moves (by number) whose effects write it."""
        for m, move in enumerate(self.moves):
            if move.variant is not None:
                for action in self.effects[(move.operation.name, move.variant)]:
                    self.writers[action.target].append(m)
        self._vars: dict[tuple[str, Value, int], int] = {}
        self._executing: dict[tuple[str, int], int] = {}
        self._done: dict[tuple[str, int], int] = {}
        self._acts: dict[tuple[int, int], int] = {}
        self._noops: list[int] = []
        self._gates: dict[tuple[object, ...], int] = {}
        self._exprs: dict[tuple[Expr, int], int] = {}
        self._goals: dict[tuple[Expr, int], int] = {}
        self.states = 0
        self.steps = 0
        self.clauses = 0
        self.ensure(0)

    # literals and gates -------------------------------------------------------------------

    def lit(self, name: str, value: Value, t: int) -> int:
        """The literal `name == value` in state t."""
        if isinstance(self.domains[name], BoolDomain):
            base = self._vars[(name, True, t)]
            return base if value else -base
        return self._vars.get((name, value, t), -self.true)

    def executing(self, op: str, t: int) -> int:
        return self._executing[(op, t)]

    def done(self, op: str, t: int) -> int:
        """`op` has completed in every intention planned for, by state t (latched ops only)."""
        return self._done[(op, t)]

    def act(self, move: int, t: int) -> int:
        """Move number `move` is step t (from state t to t + 1)."""
        return self._acts[(move, t)]

    # expressions --------------------------------------------------------------------------

    def values(self, expr: Expr, t: int) -> dict[Value, int]:
        """For each value the expression can take in state t, the literal that it does."""
        if isinstance(expr, Const):
            return {expr.value: self.true}
        if isinstance(expr, Var):
            return self._var_values(expr.name, t)
        if isinstance(expr, Binary) and expr.op in ARITH_OPS:
            left, right = self.values(expr.left, t), self.values(expr.right, t)
            combined: dict[Value, list[int]] = {}
            for (a, la), (b, lb) in itertools.product(left.items(), right.items()):
                assert isinstance(a, int) and isinstance(b, int)
                value = a + b if expr.op == "+" else a - b
                combined.setdefault(value, []).append(self._and([la, lb]))
            return {v: self._or(ls) for v, ls in combined.items()}
        p = self.pred(expr, t)
        return {True: p, False: -p}

    def _var_values(self, name: str, t: int) -> dict[Value, int]:
        if name.startswith("op."):
            op = name[3:]
            error, held = self.blocked[(op, "error")], self.blocked[(op, "held")]
            executing = self.executing(op, t)
            return {
                "idle": self._and([-executing, -error, -held]),
                "executing": executing,
                "error": error,
                "held": held,
            }
        if name.startswith("intention."):
            intention = name[len("intention.") :]
            return {s: self.intention[(intention, s)] for s in INTENTION_STATES}
        return {v: self.lit(name, v, t) for v in self.domains[name].values()}

    def pred(self, expr: Expr, t: int) -> int:
        """The literal "the predicate holds in state t"."""
        key = (expr, t)
        found = self._exprs.get(key)
        if found is None:
            found = self._exprs[key] = self._pred(expr, t)
        return found

    def _pred(self, expr: Expr, t: int) -> int:
        if isinstance(expr, Const):
            return self.true if expr.value else -self.true
        if isinstance(expr, Var):
            return self.values(expr, t).get(True, -self.true)
        if isinstance(expr, Not):
            return -self.pred(expr.operand, t)
        assert isinstance(expr, Binary)
        op = expr.op
        if op in ("&&", "||", "->", "<->"):
            a, b = self.pred(expr.left, t), self.pred(expr.right, t)
            if op == "&&":
                return self._and([a, b])
            if op == "||":
                return self._or([a, b])
            if op == "->":
                return self._or([-a, b])
            return self._or([self._and([a, b]), self._and([-a, -b])])
        left, right = self.values(expr.left, t), self.values(expr.right, t)
        if op in ("==", "!="):
            equal = self._or(self._and([la, right[v]]) for v, la in left.items() if v in right)
            return equal if op == "==" else -equal
        test = _ORDER[op]
        return self._or(
            self._and([la, lb])
            for (a, la), (b, lb) in itertools.product(left.items(), right.items())
            if isinstance(a, int) and isinstance(b, int) and test(a, b)
        )

    # layers -------------------------------------------------------------------------------

    def ensure(self, horizon: int) -> None:
        """Encode states 0..horizon and the steps between them."""
        while self.states <= horizon:
            self._state(self.states)
            self.states += 1
        while self.steps < horizon:
            self._step(self.steps)
            self.steps += 1

    def _state(self, t: int) -> None:
        for name, domain in self.domains.items():
            if isinstance(domain, BoolDomain):
                self._vars[(name, True, t)] = self._new()
                continue
            lits = []
            for v in domain.values():
                self._vars[(name, v, t)] = lit = self._new()
                lits.append(lit)
            self._exactly_one(lits)
        for op in self.operations:
            self._executing[(op.name, t)] = self._new()
        for name in self.latched:
            self._done[(name, t)] = self._new()
        for invariant in operation_invariants(self.model):
            self._add([self.pred(invariant.predicate, t)])

    def _exactly_one(self, lits: Sequence[int]) -> None:
        self._add(list(lits))
        if len(lits) <= 5:
            for a, b in itertools.combinations(lits, 2):
                self._add([-a, -b])
            return
        encoded = CardEnc.atmost(list(lits), bound=1, top_id=self.top, encoding=EncType.seqcounter)
        self.top = max(self.top, int(encoded.nv))
        for clause in encoded.clauses:
            self._add(clause)

    def _step(self, t: int) -> None:
        acts = [self._new() for _ in self.moves]
        for m, a in enumerate(acts):
            self._acts[(m, t)] = a
        # the no-op lets a shorter plan fit an unrolling built longer, at its end only
        noop = self._new()
        self._noops.append(noop)
        if t > 0:
            self._add([-self._noops[t - 1], noop])
        self._exactly_one([*acts, noop])
        starts: dict[str, int] = {}
        completions: dict[str, list[int]] = {op.name: [] for op in self.operations}
        for move, a in zip(self.moves, acts, strict=True):
            op = move.operation.name
            ex_before, ex_after = self.executing(op, t), self.executing(op, t + 1)
            self._add([-a, self.pred(move.operation.pre, t)])
            if move.kind is OperationStepKind.START:
                starts[op] = a
                self._add([-a, -ex_before])
                self._add([-a, ex_after])
                self._add([-a, -self.blocked[(op, "error")]])
                self._add([-a, -self.blocked[(op, "held")]])
                for first in sorted(self.before[op]):
                    self._add([-a, self.done(first, t)])
                continue
            assert move.variant is not None
            completions[op].append(a)
            self._add([-a, ex_before])
            self._add([-a, -ex_after])
            for action in self.effects[(op, move.variant)]:
                self._effect(a, action, t)
        for name in self.index:
            ex_before, ex_after = self.executing(name, t), self.executing(name, t + 1)
            self._add([-ex_before, ex_after, *completions[name]])
            self._add([ex_before, -ex_after, starts[name]])
            if (name, t) in self._done:
                done_before, done_after = self.done(name, t), self.done(name, t + 1)
                self._add([-done_before, done_after])
                self._add([-done_after, done_before, *completions[name]])
                for a in completions[name]:
                    self._add([-a, done_after])
        self._frames(t, acts)
        self._in_model_order(t, acts)

    def _effect(self, a: int, action: Action, t: int) -> None:
        if action.value is None:
            return  # a free choice: any value, the frame does not hold the variable
        domain = self.domains[action.target]
        for v, lit in self.values(action.value, t).items():
            if domain.contains(v):
                self._add([-a, -lit, self.lit(action.target, v, t + 1)])
            else:
                self._add([-a, -lit])

    def _frames(self, t: int, acts: Sequence[int]) -> None:
        """A decision variable no step writes keeps its value."""
        for name, domain in self.domains.items():
            movers = [acts[m] for m in self.writers[name]]
            frame = (True,) if isinstance(domain, BoolDomain) else domain.values()
            for v in frame:
                before, after = self.lit(name, v, t), self.lit(name, v, t + 1)
                self._add([*movers, -before, after])
                if isinstance(domain, BoolDomain):
                    self._add([*movers, before, -after])

    def _in_model_order(self, t: int, acts: Sequence[int]) -> None:
        """Steps t - 1 and t of operations that do not conflict go in model order."""
        if t == 0:
            return
        previous = {op.name: self._new() for op in self.operations}
        for m, move in enumerate(self.moves):
            self._add([-self.act(m, t - 1), previous[move.operation.name]])
        for m, move in enumerate(self.moves):
            later = move.operation.name
            for earlier, flag in previous.items():
                if self.index[earlier] > self.index[later] and later not in self.conflicts[earlier]:
                    self._add([-flag, -acts[m]])

    # selectors for one problem ------------------------------------------------------------

    def goal(self, goal: Expr, k: int) -> int:
        """Assume this literal for: the goal holds in state k."""
        key = (goal, k)
        selector = self._goals.get(key)
        if selector is None:
            self.ensure(k)
            selector = self._goals[key] = self._new()
            self._add([-selector, self.pred(goal, k)])
        return selector

    def start(self, model: Model, problem: OperationProblem) -> list[int]:
        """The start state of the problem as assumptions."""
        activities = activity_states(model, problem)
        completed = completed_everywhere(problem)
        found = [self.lit(name, value, 0) for name, value in problem.decisions.items()]
        for op in self.operations:
            state = activities[f"op.{op.name}"]
            found.append(self.executing(op.name, 0) * (1 if state == "executing" else -1))
            for blocked in ("error", "held"):
                found.append(self.blocked[(op.name, blocked)] * (1 if state == blocked else -1))
        for (name, state), lit in self.intention.items():
            found.append(lit if activities[f"intention.{name}"] == state else -lit)
        found += [self.done(n, 0) * (1 if n in completed else -1) for n in self.latched]
        return found

    # solving and reading ------------------------------------------------------------------

    def solve_until(
        self, assumptions: list[int], deadline: float, cancel: CancelToken | None
    ) -> bool | None:
        """True or False, or None once cancelled or past the deadline.

        Solves in slices of `SLICE` conflicts, the interrupter's call released from the
        interpreter; an interrupt not meant for this call (a late cancel of an earlier one)
        is cleared and the search goes on.
        """
        while True:
            self.solver.conf_budget(SLICE)
            answer = self.solver.solve_limited(assumptions=assumptions, expect_interrupt=True)
            if answer is not None:
                return bool(answer)
            self.solver.clear_interrupt()
            if (cancel is not None and cancel.cancelled) or time.monotonic() >= deadline:
                return None

    def decode(self, k: int) -> list[OperationStep]:
        true = {lit for lit in self.solver.get_model() if lit > 0}
        steps = []
        for t in range(k):
            taken = [m for m in range(len(self.moves)) if self.act(m, t) in true]
            if not taken:
                break  # the no-ops at the end
            move = self.moves[taken[0]]
            variant = None if move.variant is None else move.operation.variants[move.variant].name
            steps.append(
                OperationStep(move.kind, move.operation.name, variant, self._decisions(true, t + 1))
            )
        return steps

    def _decisions(self, true: set[int], t: int) -> dict[str, Value]:
        found: dict[str, Value] = {}
        for name, domain in self.domains.items():
            if isinstance(domain, BoolDomain):
                found[name] = self._vars[(name, True, t)] in true
            else:
                found[name] = next(v for v in domain.values() if self._vars[(name, v, t)] in true)
        return found


class SatOperationPlanner:
    """Operation plans for one model; the unrolling is built once and kept for replans."""

    name = "sat"

    def __init__(self, model: Model, *, solver: str = "glucose4") -> None:
        self.model = model
        self._solver = solver
        self._unrolling: OperationUnrolling | None = None

    def prepare(self) -> None:
        self.unrolling()

    def close(self) -> None:
        if self._unrolling is not None:
            self._unrolling.solver.delete()
            self._unrolling = None

    def unrolling(self) -> OperationUnrolling:
        if self._unrolling is None:
            self._unrolling = OperationUnrolling(self.model, self._solver)
        return self._unrolling

    def plan(self, problem: OperationProblem, cancel: CancelToken | None = None) -> OperationResult:
        """Blocking (run it in an executor thread): the shortest plan, within the budget."""
        started = time.monotonic()
        if cancel is not None and cancel.cancelled:
            return OperationResult(PlanStatus.UNKNOWN, None, 0.0, "cancelled")
        check_operation_problem(self.model, problem)
        quick = self._precheck(problem, started)
        if quick is not None:
            return quick
        unrolling = self.unrolling()
        solver = unrolling.solver
        deadline = started + problem.budget
        solver.clear_interrupt()  # one that came after the last call had returned
        unregister = cancel.on_cancel(solver.interrupt) if cancel is not None else None
        timer = threading.Timer(max(0.0, deadline - time.monotonic()), solver.interrupt)
        timer.start()
        try:
            return self._deepen(unrolling, problem, started, deadline, cancel)
        finally:
            if unregister is not None:
                unregister()
            timer.cancel()
            timer.join()
            solver.clear_interrupt()

    def _deepen(
        self,
        unrolling: OperationUnrolling,
        problem: OperationProblem,
        started: float,
        deadline: float,
        cancel: CancelToken | None,
    ) -> OperationResult:
        start = unrolling.start(self.model, problem)
        for k in range(1, problem.max_steps + 1):
            if (cancel is not None and cancel.cancelled) or time.monotonic() >= deadline:
                return self._unknown(problem, started, cancel)
            goals = [unrolling.goal(g, k) for g in problem.goals.values()]
            answer = unrolling.solve_until([*start, *goals], deadline, cancel)
            if answer is None:
                return self._unknown(problem, started, cancel)
            if answer:
                return self._found(problem, unrolling.decode(k), started)
        return OperationResult(
            PlanStatus.NO_PLAN,
            None,
            time.monotonic() - started,
            f"no plan within {problem.max_steps} steps",
        )

    def _found(
        self, problem: OperationProblem, steps: list[OperationStep], started: float
    ) -> OperationResult:
        verdict = replay_operations(self.model, problem, steps)
        if not verdict.ok:  # the encoding disagrees with the rules: a bug, never an answer
            raise AssertionError(
                f"operation plan does not replay at step {verdict.failed_step}: {verdict.reason}"
            )
        plan = OperationPlan(tuple(steps), operation_dependencies(self.model, steps))
        return OperationResult(PlanStatus.FOUND, plan, time.monotonic() - started)

    @staticmethod
    def _unknown(
        problem: OperationProblem, started: float, cancel: CancelToken | None
    ) -> OperationResult:
        why = (
            "cancelled"
            if cancel is not None and cancel.cancelled
            else f"no answer within the budget of {problem.budget:g} s"
        )
        return OperationResult(PlanStatus.UNKNOWN, None, time.monotonic() - started, why)

    # without search -----------------------------------------------------------------------

    def _precheck(self, problem: OperationProblem, started: float) -> OperationResult | None:
        """The answers that need no search: a start state that violates an invariant, goals
        that hold already, a goal literal that no available operation can make true."""
        start = {**problem.decisions, **activity_states(self.model, problem)}
        violated = violated_invariant(self.model, start)
        if violated is not None:
            reason = f"the start state violates {violated}"
            return OperationResult(PlanStatus.NO_PLAN, None, time.monotonic() - started, reason)
        if replay_operations(self.model, problem, []).ok:
            return OperationResult(
                PlanStatus.FOUND, OperationPlan((), ()), time.monotonic() - started
            )
        for goal in problem.goals.values():
            for variable, value, text in goal_literals(goal):
                if problem.decisions[variable] == value or self._can_write(
                    problem, variable, value
                ):
                    continue
                reason = f"no operation can make {text}"
                return OperationResult(PlanStatus.NO_PLAN, None, time.monotonic() - started, reason)
        return None

    def _can_write(self, problem: OperationProblem, variable: str, value: Value) -> bool:
        """Some available operation has an effect that may set the variable to the value."""
        for op in self.model.operations:
            if problem.operation_states.get(op.name) in ("error", "held"):
                continue
            for variant in op.variants:
                for action in planned_effects(self.model, variant):
                    if action.target != variable:
                        continue
                    if isinstance(action.value, Const) and action.value.value != value:
                        continue
                    return True
        return False
