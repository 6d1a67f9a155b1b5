"""A brute-force, explicit-state evaluator of CTL and LTL formulas: the oracle for model checkers.

Written from textbook algorithms, independently of any model checker backend: the only things
borrowed from seqplan are `System` (what a transition does, the resource specifications, which
automatic transitions are enabled) and `compile_expr` (what a state predicate means).

The rules, the contract the NuSMV translation follows:
- Kripke structure (`kripke`): the start states are the initial state, or with `from_any` every
  state of the variables' domains in which every resource specification holds, and the states
  reachable from them. A move is a successor of a transition that satisfies every
  specification; where some automatic transition is enabled only automatic transitions move
  (urgency). A state without any move (a deadlock) moves to itself: every path is infinite.
- Fairness (NuSMV JUSTICE): a path is fair when each of the model's `fairness` predicates holds
  infinitely often on it; with none every path is fair.
- CTL (`ctl_holds`), fair CTL as in NuSMV (Clarke, Grumberg, Peled, *Model Checking*, §6.5):
  `fair` = the states with a fair path; EX φ = EX (φ ∧ fair); E[φ U ψ] = E[φ U (ψ ∧ fair)];
  fair EG φ by strongly connected components (a path inside the φ-states into a nontrivial
  component of the φ-restricted graph that meets every fairness predicate); the A operators by
  duality. A property holds when every fair start state satisfies it.
- LTL (`ltl_holds`): every fair path from every start state satisfies the formula. Checked with
  the tableau of Clarke, Grumberg, Peled §6.7 for the negated formula: a product of the Kripke
  structure with sets of elementary `X` formulas, in which a fair path (each `U` fulfilled
  infinitely often, each fairness predicate infinitely often) from a start is a counterexample.

It is meant to be obviously right, not fast: models of a few hundred states, formulas with a
handful of temporal operators.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from functools import cached_property

from hypothesis import strategies as st

from seqplan import Model
from seqplan.domains import BoolDomain, EnumDomain, Value
from seqplan.expr import TRUE, Binary, Const, Expr, Var
from seqplan.model import TransitionKind
from seqplan.system import System, compile_expr
from seqplan.temporal import (
    CTL_UNARY,
    LTL_UNARY,
    FBinary,
    FNot,
    Formula,
    Unary,
    Until,
    connect,
    negate,
)

Key = tuple[Value, ...]
"""A state as a tuple of values in `Kripke.variables` order."""
States = frozenset[int]
"""A set of states (or product nodes) by index."""
FALSE = Const(False)


# graphs ---------------------------------------------------------------------------------------


def predecessors(successors: Sequence[Sequence[int]]) -> tuple[tuple[int, ...], ...]:
    """The reversed edges of a graph whose nodes are 0 .. len(successors) - 1."""
    found: list[list[int]] = [[] for _ in successors]
    for node, targets in enumerate(successors):
        for target in targets:
            found[target].append(node)
    return tuple(tuple(p) for p in found)


def components(successors: Sequence[Sequence[int]], within: States) -> list[States]:
    """The strongly connected components of the graph restricted to `within` (Kosaraju).

    First a depth-first search records the nodes in the order they finish; then, in reverse
    finishing order, each node not yet placed collects what reaches it backwards inside
    `within`: exactly its component.
    """
    finished: list[int] = []
    seen: set[int] = set()
    for root in sorted(within):
        if root in seen:
            continue
        seen.add(root)
        stack: list[tuple[int, Iterator[int]]] = [(root, iter(successors[root]))]
        while stack:
            node, pending = stack[-1]
            for target in pending:
                if target in within and target not in seen:
                    seen.add(target)
                    stack.append((target, iter(successors[target])))
                    break
            else:  # every successor explored: the node finishes
                stack.pop()
                finished.append(node)
    reverse = predecessors(successors)
    placed: set[int] = set()
    found: list[States] = []
    for root in reversed(finished):
        if root in placed:
            continue
        placed.add(root)
        component, todo = [root], [root]
        while todo:
            node = todo.pop()
            for source in reverse[node]:
                if source in within and source not in placed:
                    placed.add(source)
                    component.append(source)
                    todo.append(source)
        found.append(frozenset(component))
    return found


def backward_closure(
    successors: Sequence[Sequence[int]], targets: States, within: States
) -> States:
    """The nodes of `within` with a path inside `within` to one of `targets` (least fixpoint
    of Z = targets ∪ (within ∩ pre(Z)); `targets` themselves are included)."""
    reverse = predecessors(successors)
    found = set(targets)
    todo = list(targets)
    while todo:
        node = todo.pop()
        for source in reverse[node]:
            if source in within and source not in found:
                found.add(source)
                todo.append(source)
    return frozenset(found)


def fair_eg(successors: Sequence[Sequence[int]], phi: States, fairness: Sequence[States]) -> States:
    """The nodes with an infinite path inside `phi` that visits each set of `fairness`
    infinitely often: those with a path inside `phi` into a nontrivial strongly connected
    component of the `phi`-restricted graph (more than one node, or a node with a self-loop)
    that meets every fairness set."""
    good: set[int] = set()
    for component in components(successors, phi):
        nontrivial = len(component) > 1 or any(n in successors[n] for n in component)
        if nontrivial and all(component & f for f in fairness):
            good |= component
    return backward_closure(successors, frozenset(good), phi)


# the Kripke structure -------------------------------------------------------------------------


@dataclass(frozen=True)
class Kripke:
    """An explicit transition system: states by index, each with at least one successor."""

    variables: tuple[str, ...]
    states: tuple[Key, ...]
    successors: tuple[tuple[int, ...], ...]
    starts: frozenset[int]
    deadlocks: frozenset[int] = frozenset()
    """States without any move of the model, given a self-loop."""
    _labels: dict[Expr, States] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        assert len(self.states) == len(self.successors)
        assert all(self.successors), "every state needs a successor"
        assert all(0 <= t < len(self.states) for ts in self.successors for t in ts)
        assert all(0 <= s < len(self.states) for s in self.starts)

    @property
    def all(self) -> States:
        return frozenset(range(len(self.states)))

    def state(self, index: int) -> dict[str, Value]:
        return dict(zip(self.variables, self.states[index], strict=True))

    @cached_property
    def index(self) -> dict[Key, int]:
        return {key: i for i, key in enumerate(self.states)}

    def label(self, predicate: Expr) -> States:
        """The states in which a state predicate holds."""
        found = self._labels.get(predicate)
        if found is None:
            holds = compile_expr(predicate)
            found = frozenset(i for i in range(len(self.states)) if holds(self.state(i)))
            self._labels[predicate] = found
        return found


def _moves(system: System, state: dict[str, Value]) -> Iterator[dict[str, Value]]:
    """As `System.moves` (written again, so the oracle stays independent): urgency of
    automatic transitions, specifications kept."""
    urgent = bool(system.enabled_automatic(state))
    for t in system.transitions:
        if urgent and t.kind is not TransitionKind.AUTOMATIC:
            continue
        for after in system.successors(t, state):
            if system.specs_hold(after):
                yield after


def _start_states(system: System, model: Model, from_any: bool) -> Iterator[dict[str, Value]]:
    if not from_any:
        yield model.initial_state()
        return
    domains = [system.domains[name].values() for name in system.variables]
    for values in itertools.product(*domains):
        state = dict(zip(system.variables, values, strict=True))
        if system.specs_hold(state):
            yield state


def kripke(model: Model, *, from_any: bool = False, max_states: int = 100_000) -> Kripke:
    """The reachable part of the model's open-loop transition system (see the module doc)."""
    system = System(model, spontaneous=True)
    names = system.variables
    keys: list[Key] = []
    index: dict[Key, int] = {}

    def number(state: dict[str, Value]) -> int:
        key = tuple(state[name] for name in names)
        if key not in index:
            if len(keys) >= max_states:
                raise ValueError(f"more than {max_states} reachable states")
            index[key] = len(keys)
            keys.append(key)
        return index[key]

    starts = frozenset(number(state) for state in _start_states(system, model, from_any))
    successors: list[tuple[int, ...]] = []
    deadlocks: set[int] = set()
    while len(successors) < len(keys):  # keys grows as new states are met: breadth first
        current = len(successors)
        state = dict(zip(names, keys[current], strict=True))
        targets = sorted({number(after) for after in _moves(system, state)})
        if not targets:
            deadlocks.add(current)
            targets = [current]
        successors.append(tuple(targets))
    return Kripke(names, tuple(keys), tuple(successors), starts, frozenset(deadlocks))


# CTL ------------------------------------------------------------------------------------------


class FairCtl:
    """Fair CTL on a Kripke structure: `states(formula)` is where the formula holds."""

    def __init__(self, structure: Kripke, fairness: Sequence[Expr] = ()) -> None:
        self.k = structure
        self.fairness = [structure.label(f) for f in fairness]
        self.fair = self.eg(structure.all)
        """The states with at least one fair path."""

    def ex(self, phi: States) -> States:
        """EX φ: some successor satisfies φ and is fair."""
        target = phi & self.fair
        return frozenset(
            s for s, succ in enumerate(self.k.successors) if any(t in target for t in succ)
        )

    def eu(self, phi: States, psi: States) -> States:
        """E[φ U ψ]: a path through φ-states into a fair ψ-state."""
        return backward_closure(self.k.successors, psi & self.fair, phi)

    def eg(self, phi: States) -> States:
        """EG φ: a fair path inside the φ-states."""
        return fair_eg(self.k.successors, phi, self.fairness)

    def states(self, formula: Formula) -> States:
        everything = self.k.all
        if isinstance(formula, FNot):
            return everything - self.states(formula.operand)
        if isinstance(formula, FBinary):
            left, right = self.states(formula.left), self.states(formula.right)
            if formula.op == "&&":
                return left & right
            if formula.op == "||":
                return left | right
            if formula.op == "->":
                return (everything - left) | right
            if formula.op == "<->":
                return (left & right) | ((everything - left) & (everything - right))
            raise ValueError(f"unknown connective {formula.op!r}")
        if isinstance(formula, Unary):
            phi = self.states(formula.operand)
            match formula.op:
                case "EX":
                    return self.ex(phi)
                case "EF":
                    return self.eu(everything, phi)
                case "EG":
                    return self.eg(phi)
                case "AX":
                    return everything - self.ex(everything - phi)
                case "AF":
                    return everything - self.eg(everything - phi)
                case "AG":
                    return everything - self.eu(everything, everything - phi)
            raise ValueError(f"{formula.op!r} is not a CTL operator")
        if isinstance(formula, Until):
            if formula.op != "U" or formula.quantifier not in ("A", "E"):
                raise ValueError(f"not a CTL until: {formula.quantifier} {formula.op}")
            phi, psi = self.states(formula.left), self.states(formula.right)
            if formula.quantifier == "E":
                return self.eu(phi, psi)
            # A[φ U ψ] = !(E[!ψ U (!φ && !ψ)] || EG !ψ)
            not_phi, not_psi = everything - phi, everything - psi
            return everything - (self.eu(not_psi, not_phi & not_psi) | self.eg(not_psi))
        return self.k.label(formula)  # a state predicate

    def holds(self, formula: Formula) -> bool:
        """Every fair start state satisfies the formula."""
        return self.k.starts & self.fair <= self.states(formula)


def ctl_check(structure: Kripke, formula: Formula, fairness: Sequence[Expr] = ()) -> bool:
    return FairCtl(structure, fairness).holds(formula)


def ctl_holds(model: Model, formula: Formula, *, from_any: bool = False) -> bool:
    """Whether the CTL formula holds in the model (fair CTL, the model's fairness)."""
    return ctl_check(kripke(model, from_any=from_any), formula, model.fairness)


# LTL ------------------------------------------------------------------------------------------
# The tableau works on a small core: atoms, !, &&, ||, X and U; everything else is rewritten.


@dataclass(frozen=True)
class Atom:
    predicate: Expr


@dataclass(frozen=True)
class LNot:
    operand: Ltl


@dataclass(frozen=True)
class LAnd:
    left: Ltl
    right: Ltl


@dataclass(frozen=True)
class LOr:
    left: Ltl
    right: Ltl


@dataclass(frozen=True)
class LNext:
    operand: Ltl


@dataclass(frozen=True)
class LUntil:
    left: Ltl
    right: Ltl


Ltl = Atom | LNot | LAnd | LOr | LNext | LUntil


def core(formula: Formula) -> Ltl:
    """The LTL formula over the core operators: F φ = true U φ, G φ = !F !φ,
    φ R ψ = !(!φ U !ψ), φ -> ψ = !φ || ψ, φ <-> ψ = (φ && ψ) || (!φ && !ψ)."""
    if isinstance(formula, FNot):
        return LNot(core(formula.operand))
    if isinstance(formula, FBinary):
        left, right = core(formula.left), core(formula.right)
        if formula.op == "&&":
            return LAnd(left, right)
        if formula.op == "||":
            return LOr(left, right)
        if formula.op == "->":
            return LOr(LNot(left), right)
        if formula.op == "<->":
            return LOr(LAnd(left, right), LAnd(LNot(left), LNot(right)))
        raise ValueError(f"unknown connective {formula.op!r}")
    if isinstance(formula, Unary):
        operand = core(formula.operand)
        match formula.op:
            case "X":
                return LNext(operand)
            case "F":
                return LUntil(Atom(TRUE), operand)
            case "G":
                return LNot(LUntil(Atom(TRUE), LNot(operand)))
        raise ValueError(f"{formula.op!r} is not an LTL operator")
    if isinstance(formula, Until):
        if formula.quantifier is not None:
            raise ValueError(f"'{formula.quantifier} [...]' is not LTL")
        left, right = core(formula.left), core(formula.right)
        if formula.op == "U":
            return LUntil(left, right)
        if formula.op == "R":
            return LNot(LUntil(LNot(left), LNot(right)))
        raise ValueError(f"unknown until operator {formula.op!r}")
    return Atom(formula)  # a state predicate


def subformulas(formula: Ltl) -> list[Ltl]:
    """Every subformula, each once, operands before the formulas above them."""
    found: list[Ltl] = []

    def visit(node: Ltl) -> None:
        if isinstance(node, LNot | LNext):
            visit(node.operand)
        elif isinstance(node, LAnd | LOr | LUntil):
            visit(node.left)
            visit(node.right)
        if node not in found:
            found.append(node)

    visit(formula)
    return found


def elementary(formula: Ltl) -> list[LNext]:
    """The elementary formulas apart from atoms: each `X φ` below, and `X (φ U ψ)` for each
    `φ U ψ` below (Clarke, Grumberg, Peled §6.7)."""
    found: list[LNext] = []
    for node in subformulas(formula):
        if isinstance(node, LUntil):
            node = LNext(node)
        if isinstance(node, LNext) and node not in found:
            found.append(node)
    return found


Node = tuple[int, tuple[bool, ...]]
"""A tableau product node: a Kripke state and, per elementary X formula, whether it is in the
set (claimed true)."""


class Tableau:
    """The product of a Kripke structure with the tableau of one LTL formula (in core form).

    A node (s, T) claims the elementary formulas in T. What it claims of any subformula follows
    locally: atoms from s, X φ from T, and φ U ψ = ψ || (φ && X (φ U ψ)). There is an edge
    (s, T) -> (s', T') for every move s -> s' where T claims exactly what holds at (s', T'):
    for each elementary X φ, X φ ∈ T iff (s', T') claims φ. A path of nodes on which every
    φ U ψ is infinitely often false or ψ true really satisfies what its first node claims, and
    every path of the Kripke structure is such a path (label each position with the X
    formulas true there).
    """

    def __init__(self, structure: Kripke, formula: Ltl) -> None:
        self.k = structure
        self.formula = formula
        self.elementary = elementary(formula)
        self.position = {x: i for i, x in enumerate(self.elementary)}
        self.claims = list(itertools.product((False, True), repeat=len(self.elementary)))

    def holds(self, node: Ltl, state: int, claim: tuple[bool, ...]) -> bool:
        """Whether the product node (state, claim) claims `node`."""
        if isinstance(node, Atom):
            return state in self.k.label(node.predicate)
        if isinstance(node, LNot):
            return not self.holds(node.operand, state, claim)
        if isinstance(node, LAnd):
            return self.holds(node.left, state, claim) and self.holds(node.right, state, claim)
        if isinstance(node, LOr):
            return self.holds(node.left, state, claim) or self.holds(node.right, state, claim)
        if isinstance(node, LNext):
            return claim[self.position[node]]
        return self.holds(node.right, state, claim) or (
            self.holds(node.left, state, claim) and claim[self.position[LNext(node)]]
        )

    def demands(self, state: int, claim: tuple[bool, ...]) -> tuple[bool, ...]:
        """Per elementary X φ, whether (state, claim) claims φ: what a predecessor must claim."""
        return tuple(self.holds(x.operand, state, claim) for x in self.elementary)

    @cached_property
    def _entering(self) -> dict[tuple[int, tuple[bool, ...]], list[tuple[bool, ...]]]:
        """Per (state, claim of its predecessor), the claims the state may have."""
        found: dict[tuple[int, tuple[bool, ...]], list[tuple[bool, ...]]] = {}
        for state in range(len(self.k.states)):
            for claim in self.claims:
                found.setdefault((state, self.demands(state, claim)), []).append(claim)
        return found

    def next_nodes(self, node: Node) -> list[Node]:
        state, claim = node
        return [
            (after, next_claim)
            for after in self.k.successors[state]
            for next_claim in self._entering.get((after, claim), [])
        ]

    def counterexample_exists(self, fairness: Sequence[Expr]) -> bool:
        """Whether some fair path of the product starts at a start state claiming the formula.

        Builds the product reachable from those nodes, then looks for a fair EG true in it
        with the fairness sets: per φ U ψ, the nodes not claiming it or claiming ψ; per
        fairness predicate, the nodes whose state satisfies it.
        """
        nodes: list[Node] = []
        number: dict[Node, int] = {}

        def add(node: Node) -> int:
            if node not in number:
                number[node] = len(nodes)
                nodes.append(node)
            return number[node]

        first = {
            add((s, claim))
            for s in sorted(self.k.starts)
            for claim in self.claims
            if self.holds(self.formula, s, claim)
        }
        edges: list[tuple[int, ...]] = []
        while len(edges) < len(nodes):
            edges.append(tuple(sorted({add(n) for n in self.next_nodes(nodes[len(edges)])})))
        sets: list[States] = []
        for sub in subformulas(self.formula):
            if isinstance(sub, LUntil):
                sets.append(
                    frozenset(
                        i
                        for i, (s, claim) in enumerate(nodes)
                        if not self.holds(sub, s, claim) or self.holds(sub.right, s, claim)
                    )
                )
        for predicate in fairness:
            label = self.k.label(predicate)
            sets.append(frozenset(i for i, (s, _) in enumerate(nodes) if s in label))
        return bool(fair_eg(edges, frozenset(range(len(nodes))), sets) & first)


def ltl_check(structure: Kripke, formula: Formula, fairness: Sequence[Expr] = ()) -> bool:
    """Every fair path from every start state satisfies the formula: no fair path of the
    tableau of its negation starts at a start state."""
    return not Tableau(structure, LNot(core(formula))).counterexample_exists(fairness)


def ltl_holds(model: Model, formula: Formula, *, from_any: bool = False) -> bool:
    """Whether the LTL formula holds on every fair path of the model."""
    return ltl_check(kripke(model, from_any=from_any), formula, model.fairness)


# random formulas ------------------------------------------------------------------------------


def temporal_operators(formula: Formula) -> Iterable[str]:
    """The operators of a formula, outermost first: AG, U, E U, R, !, &&, ... (a `Not` or
    `Binary` inside a state predicate is not listed)."""
    if isinstance(formula, FNot):
        yield "!"
        yield from temporal_operators(formula.operand)
    elif isinstance(formula, Unary):
        yield formula.op
        yield from temporal_operators(formula.operand)
    elif isinstance(formula, FBinary | Until):
        if isinstance(formula, FBinary):
            yield formula.op
        else:
            yield f"{formula.quantifier} {formula.op}" if formula.quantifier else formula.op
        yield from temporal_operators(formula.left)
        yield from temporal_operators(formula.right)


def _odds(k: int, draw: st.DrawFn) -> bool:
    """True with probability 2**-k."""
    return all(draw(st.booleans()) for _ in range(k))


@st.composite
def formulas(draw: st.DrawFn, atoms: list[Expr], logic: str, depth: int) -> Formula:
    """A random CTL (`logic` "ctl") or LTL ("ltl") formula over the atoms, with at most `depth`
    nested operators: every temporal operator of the logic, negation and the connectives.

    Built with `negate` and `connect`, so where both operands are state predicates the result
    is one plain expression, as the parser would produce it.
    """
    if logic not in ("ctl", "ltl"):
        raise ValueError(f"logic is 'ctl' or 'ltl', not {logic!r}")
    # coin flips, not `st.integers`: hypothesis leans strongly towards small integers
    if depth <= 0 or _odds(3, draw):
        leaf: Expr = draw(st.sampled_from(atoms))
        if _odds(3, draw):  # now and then a constant: AX false, p U true, ...
            leaf = draw(st.sampled_from([FALSE, TRUE]))
        return negate(leaf) if draw(st.booleans()) else leaf
    below = formulas(atoms, logic, depth - 1)
    shape = draw(st.sampled_from(["unary", "until", "binary", "not", "unary"]))
    if shape == "unary":
        op = draw(st.sampled_from(CTL_UNARY if logic == "ctl" else LTL_UNARY))
        return Unary(op, draw(below))
    if shape == "until":
        left, right = draw(below), draw(below)
        if logic == "ctl":
            return Until(draw(st.sampled_from(["A", "E"])), "U", left, right)
        return Until(None, draw(st.sampled_from(["U", "R"])), left, right)
    if shape == "binary":
        op = draw(st.sampled_from(["&&", "||", "->", "<->"]))
        return connect(op, draw(below), draw(below))
    return negate(draw(below))


def model_atoms(model: Model) -> list[Expr]:
    """Simple predicates over the model's variables: `x`, `x == v`, `x <= v`, `x != v`."""
    found: list[Expr] = []
    for name, variable in model.variables.items():
        domain = variable.domain
        if isinstance(domain, BoolDomain):
            found.append(Var(name))
        elif isinstance(domain, EnumDomain):
            values = domain.values()
            found += [
                Binary("==", Var(name), Const(values[0])),
                Binary("!=", Var(name), Const(values[-1])),
            ]
        else:
            values = domain.values()
            found += [
                Binary("<=", Var(name), Const(values[1])),
                Binary("==", Var(name), Const(values[0])),
                Binary(">=", Var(name), Const(values[-2])),
            ]
    return found
