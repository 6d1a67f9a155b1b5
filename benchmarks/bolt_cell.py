"""A scalable, symmetric bolt-tightening cell: the planning benchmark's model family.

`bolt_cell(robots, bolts)` builds a cell of k identical robots sharing m bolts arranged on a
ring (a flange), each robot carrying its own nutrunner:

- robot `rI` (a resource): goal `ref` and measured `act` over `{home, b1, ..., bm}`;
  controlled `to_home`, `to_bJ`: `act == ref / ref := X`; effect `reach: act != ref /
  act := ref`.
- nutrunner `tI`: goal `run` and `rev` (reverse), measured `running` and `reversed`;
  controlled `start`, `stop`, `reverse`, `forward`; effects `spin_up`, `spin_down`, `flip`
  (the direction follows `rev`), and per bolt `tighten_bJ` (running forwards at bolt J, which
  is not tight) and `loosen_bJ` (running in reverse at a tight bolt J).
- bolt `boltJ`: measured `tight` (the nutrunner's torque-OK signal), written only by the
  nutrunners' effects.

Resource specifications (all hold in the initial state, every robot at home, all still):
- `tI.at_bolt`: a nutrunner may run (commanded or spinning) only while its robot is at a bolt
  and is not heading home;
- `tI.steady_flip`: the direction changes only at standstill;
- `bJ_rA_rB` (per bolt and pair of robots): no two robots at, or heading to, the same bolt;
- `adjJ_rA_rB` (per neighbouring bolts J, J+1 on the ring and ordered pair of robots): robot A
  at or heading to bolt J and robot B at or heading to bolt J+1 would collide.

The cell is symmetric on purpose, as real cells are: any permutation of the robots, and any
rotation or reflection of the ring, maps a plan to a plan of the same length, which is what
makes refuting short horizons expensive for a sequential encoding.

Sizes (k robots, m bolts; A(m) neighbouring pairs on the ring: 0, 1, m for m = 1, 2, >= 3):
- variables 6k + m; transitions k(3m + 9); specifications 2k + m·k(k-1)/2 + A(m)·k(k-1).
- 3 robots × 6 bolts: 24 variables, 81 transitions, 60 specifications.

Shortest plan for "all bolts tight" (`expected_shortest`): 3m + 2 transitions. Every bolt
needs its own `tighten` (m), a robot whose `act` is that bolt, hence a `reach` (m) after a
`to_bJ` that set `ref` to it (m: each `to` sets `ref` to one bolt); and each robot that
tightens anything needs its `start` and `spin_up` (2 per robot used), which may not happen
at home. So at least 3m + 2·(robots used) >= 3m + 2, and one robot going round the ring with
its nutrunner spinning (moving while spinning is allowed, only not towards home) reaches it:
`to_b1, reach, start, spin_up, tighten_b1`, then `to_bJ, reach, tighten_bJ` for each other
bolt. A plan using all k robots in parallel takes 3m + 2k transitions, which is what a
parallel-step planner is tempted to return. With `home=True` (also every robot home with its
nutrunner stopped) each robot used costs 6 (start, spin_up, stop, spin_down, to_home,
reach), so the shortest plan has 3m + 6 transitions.

Run it for the sizes and a breadth-first check of the tiny ones:
`.venv/bin/python benchmarks/bolt_cell.py`.
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Iterator
from dataclasses import dataclass

from seqplan import Model, ModelBuilder
from seqplan.domains import Value
from seqplan.expr import Expr
from seqplan.model import Defaults, TransitionKind
from seqplan.system import CompiledTransition, Evaluator, State, System, compile_expr


def _neighbours(bolts: int) -> list[tuple[int, int]]:
    """Neighbouring bolts on the ring: (j, j+1), wrapping round from m to 1 when m >= 3."""
    if bolts < 2:
        return []
    if bolts == 2:
        return [(1, 2)]
    return [(j, j % bolts + 1) for j in range(1, bolts + 1)]


def _goal_text(robots: int, bolts: int, home: bool) -> str:
    parts = [f"bolt{j}.tight" for j in range(1, bolts + 1)]
    if home:
        for i in range(1, robots + 1):
            parts += [f"r{i}.act == home", f"r{i}.ref == home", f"!t{i}.run", f"!t{i}.running"]
    return " && ".join(parts)


def _builder(robots: int, bolts: int, home: bool) -> tuple[ModelBuilder, str]:
    if robots < 1 or bolts < 1:
        raise ValueError("a bolt cell needs at least one robot and one bolt")
    positions = ["home", *(f"b{j}" for j in range(1, bolts + 1))]
    # twice the shortest plan, as a modeller would bound it: the default 30 is below the
    # 32 transitions of the 6x10 cell's plans, all in one chain (one robot round the ring)
    bound = max(Defaults().max_steps, 2 * expected_shortest(robots, bolts, home))
    name = f"bolt_cell_{robots}x{bolts}" + ("_home" if home else "")
    cell = ModelBuilder(name, Defaults(max_steps=bound))

    for j in range(1, bolts + 1):
        bolt = cell.resource(f"bolt{j}", doc=f"bolt {j} of the flange")
        bolt.measured("tight", bool, False, doc="torque reached (the nutrunner's OK signal)")

    for i in range(1, robots + 1):
        robot = cell.resource(f"r{i}", doc=f"robot {i}")
        robot.goal("ref", positions, "home", doc="commanded position")
        robot.measured("act", positions, "home", doc="last position reached")
        for position in positions:
            robot.controlled(f"to_{position}", f"act == ref / ref := {position}")
        robot.effect("reach", "act != ref / act := ref")

        tool = cell.resource(f"t{i}", doc=f"the nutrunner on robot {i}")
        tool.goal("run", bool, False)
        tool.goal("rev", bool, False, doc="reverse (loosen)")
        tool.measured("running", bool, False)
        tool.measured("reversed", bool, False)
        tool.controlled("start", "!run / run := true")
        tool.controlled("stop", "run / run := false")
        tool.controlled("reverse", "!rev / rev := true")
        tool.controlled("forward", "rev / rev := false")
        tool.effect("spin_up", "run && !running / running := true")
        tool.effect("spin_down", "!run && running / running := false")
        tool.effect("flip", "rev != reversed / reversed := rev")
        for j in range(1, bolts + 1):
            at = f"r{i}.act == b{j} && r{i}.ref == b{j}"
            tool.effect(
                f"tighten_b{j}",
                f"run && running && !reversed && {at} && !bolt{j}.tight / bolt{j}.tight := true",
            )
            tool.effect(
                f"loosen_b{j}",
                f"run && running && reversed && {at} && bolt{j}.tight / bolt{j}.tight := false",
            )
        tool.spec(
            "at_bolt",
            f"(run || running) -> (r{i}.act != home && r{i}.ref != home)",
            doc="the nutrunner runs only at a bolt",
        )
        tool.spec("steady_flip", "!(running && rev != reversed)", doc="reverse only at rest")

    def near(i: int, j: int) -> str:
        return f"(r{i}.act == b{j} || r{i}.ref == b{j})"

    for j in range(1, bolts + 1):
        for a in range(1, robots + 1):
            for b in range(a + 1, robots + 1):
                cell.spec(f"b{j}_r{a}_r{b}", f"!({near(a, j)} && {near(b, j)})")
    for j, nxt in _neighbours(bolts):
        for a in range(1, robots + 1):
            for b in range(1, robots + 1):
                if a != b:
                    cell.spec(f"adj{j}_r{a}_r{b}", f"!({near(a, j)} && {near(b, nxt)})")
    return cell, _goal_text(robots, bolts, home)


def bolt_cell(robots: int, bolts: int, home: bool = False) -> tuple[Model, str]:
    """The cell with `robots` robots and `bolts` bolts, and the goal "every bolt tight"
    (with `home`, also every robot home with its nutrunner stopped) as predicate text."""
    cell, goal = _builder(robots, bolts, home)
    return cell.build(), goal


def goal_expr(model: Model, text: str) -> Expr:
    """The goal text resolved against `model` (by `seqplan.resolve_predicate` once it exists,
    until then as the predicate of an `invar` property on a copy of the model's builder)."""
    import seqplan

    resolve = getattr(seqplan, "resolve_predicate", None)
    if resolve is not None:
        resolved: Expr = resolve(model, text)
        return resolved
    robots, bolts, home = _size_of(model)
    cell, _ = _builder(robots, bolts, home)
    cell.verify("goal", invar=text)
    predicate = cell.build().properties[0].predicate
    assert predicate is not None
    return predicate


def _size_of(model: Model) -> tuple[int, int, bool]:
    names = {r.name for r in model.resources}
    robots = sum(1 for n in names if n.startswith("r") and n[1:].isdigit())
    bolts = sum(1 for n in names if n.startswith("bolt"))
    return robots, bolts, model.name.endswith("_home")


def expected_shortest(robots: int, bolts: int, home: bool = False) -> int:
    """The fewest transitions reaching the goal (see the module's docstring for why)."""
    return 3 * bolts + (6 if home else 2)


@dataclass(frozen=True)
class Size:
    variables: int
    transitions: int
    planning_transitions: int
    """Transitions the planners consider (no maintenance, no effect without a timeout)."""
    specs: int
    bits: int
    """Boolean variables of a binary encoding: the sum of ceil(log2 |domain|)."""
    log2_states: float


def size_of(model: Model) -> Size:
    domains = [v.domain.size() for v in model.variables.values()]
    return Size(
        variables=len(domains),
        transitions=len(model.all_transitions),
        planning_transitions=len(System(model).transitions),
        specs=len(model.all_specs),
        bits=sum(math.ceil(math.log2(d)) for d in domains),
        log2_states=math.log2(model.state_space_size()),
    )


# ---- a breadth-first check for tiny sizes (independent of any planner) -------------------

Key = tuple[Value, ...]


def _moves(system: System, state: State) -> Iterator[tuple[CompiledTransition, dict[str, Value]]]:
    """Steps allowed from `state`: automatic ones only where one is enabled (urgency), never
    into a state that violates a specification."""
    automatic = [t for t in system.transitions if t.kind is TransitionKind.AUTOMATIC]
    urgent = any(system.enabled(t, state) for t in automatic)
    for t in automatic if urgent else system.transitions:
        for after in system.successors(t, state):
            if not system.violated_specs(after):
                yield t, after


def _stable(system: System, goal: Evaluator, state: State) -> bool:
    """The goal holds and no enabled automatic or timed effect transition would falsify it."""
    if not goal(state):
        return False
    for t in system.transitions:
        timed = t.kind is TransitionKind.AUTOMATIC or (
            t.kind is TransitionKind.EFFECT and t.transition.timeout is not None
        )
        if timed and any(not goal(after) for after in system.successors(t, state)):
            return False
    return True


def bfs_plan(
    model: Model, goal: Expr, max_steps: int = 40
) -> list[tuple[str, dict[str, Value]]] | None:
    """A shortest plan (transition, state after) to a stable goal, or None within the bound."""
    system = System(model)
    evaluate = compile_expr(goal)
    names = system.variables
    start = model.initial_state()
    if system.violated_specs(start):
        return None
    key0: Key = tuple(start[n] for n in names)
    parent: dict[Key, tuple[Key, str] | None] = {key0: None}
    frontier: deque[tuple[Key, int]] = deque([(key0, 0)])
    while frontier:
        key, depth = frontier.popleft()
        state = dict(zip(names, key, strict=True))
        if _stable(system, evaluate, state):
            path: list[tuple[str, dict[str, Value]]] = []
            link = parent[key]
            while link is not None:
                previous, name = link
                path.append((name, dict(zip(names, key, strict=True))))
                key, link = previous, parent[previous]
            return path[::-1]
        if depth == max_steps:
            continue
        for t, after in _moves(system, state):
            nxt = tuple(after[n] for n in names)
            if nxt not in parent:
                parent[nxt] = (key, t.name)
                frontier.append((nxt, depth + 1))
    return None


TINY: tuple[tuple[int, int], ...] = ((1, 1), (1, 2), (2, 2))
"""Sizes small enough for the breadth-first check."""


def check_tiny(sizes: tuple[tuple[int, int], ...] = TINY, home: bool = False) -> bool:
    """Build each size, find a shortest plan by breadth-first search, replay it with
    `seqplan.planning.replay`, and compare its length with `expected_shortest`."""
    from seqplan.planning import PlanningProblem, PlanStep, replay

    ok = True
    for robots, bolts in sizes:
        model, text = bolt_cell(robots, bolts, home)
        goal = goal_expr(model, text)
        started = time.perf_counter()
        plan = bfs_plan(model, goal)
        seconds = time.perf_counter() - started
        expected = expected_shortest(robots, bolts, home)
        if plan is None:
            print(f"{robots}x{bolts}: NO PLAN (expected {expected})")
            ok = False
            continue
        problem = PlanningProblem(initial=model.initial_state(), goal=goal)
        verdict = replay(System(model), problem, [PlanStep(t, s) for t, s in plan])
        good = verdict.ok and len(plan) == expected
        ok = ok and good
        print(
            f"{robots}x{bolts}{' home' if home else ''}: shortest {len(plan)} "
            f"(expected {expected}), replay {'ok' if verdict.ok else verdict.reason}, "
            f"{seconds:.1f} s: {', '.join(t for t, _ in plan)}"
        )
    return ok


def main() -> int:
    for robots, bolts in ((1, 1), (1, 2), (2, 2), (2, 3), (3, 4), (3, 6), (4, 6), (4, 8)):
        size = size_of(bolt_cell(robots, bolts)[0])
        print(
            f"{robots}x{bolts}: {size.variables} variables, {size.transitions} transitions, "
            f"{size.specs} specs, {size.bits} bits, "
            f"shortest {expected_shortest(robots, bolts)}"
        )
    good = check_tiny() and check_tiny(((1, 1), (2, 1)), home=True)
    return 0 if good else 1


if __name__ == "__main__":
    raise SystemExit(main())
