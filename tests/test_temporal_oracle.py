"""The CTL/LTL oracle of `tests/temporal_oracle.py`: hand-made models with known answers, and
random cross-checks of its independent parts against each other.

- each CTL operator holding and failing, deadlocks (a self-loop), urgency, specifications,
  `from: any`, fairness (fair CTL and fair paths), and LTL G, F, X, U, R and `F G p` against
  `AF AG p`;
- strongly connected components against the Emerson–Lei fixpoint, CTL A[p U q] (by duality)
  against its least fixpoint, the LTL tableau against CTL on structures with a single path, and CTL
  against LTL on the fragment where they mean the same, on random models.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest
from hypothesis import HealthCheck, find, given, settings
from hypothesis import strategies as st
from planning_models import planning_cases
from temporal_oracle import (
    FairCtl,
    Kripke,
    States,
    backward_closure,
    components,
    ctl_check,
    ctl_holds,
    fair_eg,
    formulas,
    kripke,
    ltl_check,
    ltl_holds,
    model_atoms,
    temporal_operators,
)

from seqplan import Model, PropertyKind, load_model, load_model_text
from seqplan.backends.explicit import ExplicitChecker
from seqplan.expr import TRUE, Binary, Const, Expr, Not, Var
from seqplan.temporal import (
    CTL_UNARY,
    LTL_UNARY,
    FBinary,
    FNot,
    Formula,
    Unary,
    Until,
    connect,
    logic_errors,
    negate,
)

RANDOM = settings(
    max_examples=100, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck)
)


def verdicts(model: Model) -> dict[str, bool]:
    """Every CTL and LTL property of the model by name: whether the oracle says it holds."""
    found = {}
    for prop in model.properties:
        if prop.formula is None:  # an invariant
            continue
        check = ctl_holds if prop.kind is PropertyKind.CTL else ltl_holds
        found[prop.name] = check(model, prop.formula, from_any=prop.from_any)
    return found


# hand-made models ----------------------------------------------------------------------------

# home -> left, home -> right, left -> home; right has no move (a deadlock: it stays there)
BRANCH = """
model: branch
resources:
  r:
    goal: {x: "{home, left, right} = home"}
    controlled:
      go_left: "x == home / x := left"
      go_right: "x == home / x := right"
      back: "x == left / x := home"
verify:
"""


def branch(verify: str, fairness: str = "") -> Model:
    return load_model_text(BRANCH + verify + fairness)


def test_branch_structure() -> None:
    k = kripke(branch(""))
    names = {k.states[i]: i for i in range(len(k.states))}
    home, left, right = names[("home",)], names[("left",)], names[("right",)]
    assert k.starts == {home}
    assert set(k.successors[home]) == {left, right}
    assert k.successors[left] == (home,)
    assert k.successors[right] == (right,)
    assert k.deadlocks == {right}


def test_ctl_operators_hold_and_fail() -> None:
    model = branch("""
  ag_holds: {ctl: "AG (r.x == right -> AX r.x == right)"}
  ag_fails: {ctl: "AG r.x != right"}
  ef_holds: {ctl: "EF r.x == right"}
  ef_fails: {ctl: "EF (r.x == left && EX r.x == right)"}
  af_holds: {ctl: "AF r.x != home"}
  af_fails: {ctl: "AF r.x == right"}
  eg_holds: {ctl: "EG r.x != right"}
  eg_fails: {ctl: "EG r.x == home"}
  ax_holds: {ctl: "AX r.x != home"}
  ax_fails: {ctl: "AX r.x == left"}
  ex_holds: {ctl: "EX r.x == left"}
  ex_fails: {ctl: "EX r.x == home"}
  au_holds: {ctl: "A [r.x == home U r.x != home]"}
  au_fails: {ctl: "A [r.x != right U r.x == left]"}
  eu_holds: {ctl: "E [r.x != left U r.x == right]"}
  eu_fails: {ctl: "E [r.x == left U r.x == right]"}
  nested_holds: {ctl: "AG (r.x == left -> EF r.x == right)"}
  nested_fails: {ctl: "AG EF r.x == home"}
  negated: {ctl: "!EF r.x == right"}
  equivalence: {ctl: "EX r.x == right <-> AF r.x == right"}
""")
    assert verdicts(model) == {
        "ag_holds": True,
        "ag_fails": False,
        "ef_holds": True,
        "ef_fails": False,
        "af_holds": True,
        "af_fails": False,
        "eg_holds": True,
        "eg_fails": False,
        "ax_holds": True,
        "ax_fails": False,
        "ex_holds": True,
        "ex_fails": False,
        "au_holds": True,
        "au_fails": False,
        "eu_holds": True,
        "eu_fails": False,
        "nested_holds": True,
        "nested_fails": False,
        "negated": False,
        "equivalence": False,
    }


def test_deadlock_stays_forever() -> None:
    model = branch("""
  af_missed_by_deadlock: {ctl: "AF r.x == left"}
  ax_false: {ctl: "AX false"}
  ax_false_anywhere: {ctl: "AX false", from: any}
  always_a_successor: {ctl: "AG EX true", from: any}
  stays: {ctl: "AG (r.x == right -> AG r.x == right)"}
  eg_in_deadlock: {ctl: "AG (r.x == right -> EG r.x == right)"}
  ltl_stays: {ltl: "G (r.x == right -> X r.x == right)"}
  ltl_missed_by_deadlock: {ltl: "F r.x == left"}
  ltl_x_false: {ltl: "X false"}
""")
    assert verdicts(model) == {
        "af_missed_by_deadlock": False,
        "ax_false": False,
        "ax_false_anywhere": False,
        "always_a_successor": True,
        "stays": True,
        "eg_in_deadlock": True,
        "ltl_stays": True,
        "ltl_missed_by_deadlock": False,
        "ltl_x_false": False,
    }


def test_ltl_operators_hold_and_fail() -> None:
    model = branch("""
  g_holds: {ltl: "G (r.x == right -> X r.x == right)"}
  g_fails: {ltl: "G r.x != right"}
  f_holds: {ltl: "F r.x != home"}
  f_fails: {ltl: "F r.x == right"}
  x_holds: {ltl: "X r.x != home"}
  x_fails: {ltl: "X r.x == left"}
  xx_holds: {ltl: "X X r.x != left"}
  u_holds: {ltl: "r.x == home U r.x != home"}
  u_fails: {ltl: "r.x != right U r.x == left"}
  gf_fails: {ltl: "G F r.x == home"}
  fg_or_gf: {ltl: "F G r.x == right || G F r.x == left"}
  not_fg: {ltl: "!F G r.x == right"}
""")
    assert verdicts(model) == {
        "g_holds": True,
        "g_fails": False,
        "f_holds": True,
        "f_fails": False,
        "x_holds": True,
        "x_fails": False,
        "xx_holds": True,
        "u_holds": True,
        "u_fails": False,
        "gf_fails": False,
        "fg_or_gf": True,
        "not_fg": False,
    }


# 0 -> 1 -> 2 -> 3, then 3 forever
CHAIN = """
model: chain
resources:
  c:
    goal: {n: "0..3 = 0"}
    controlled:
      inc: "n < 3 / n := n + 1"
verify:
  release_holds: {ltl: "c.n == 2 R c.n <= 2"}
  release_fails: {ltl: "c.n == 3 R c.n <= 2"}
  release_never: {ltl: "false R c.n <= 3"}
  release_now: {ltl: "c.n == 0 R c.n == 0"}
  until_holds: {ltl: "c.n < 3 U c.n == 3"}
  until_fails: {ltl: "c.n < 2 U c.n == 3"}
  gf_holds: {ltl: "G F c.n == 3"}
  x_nested: {ltl: "X (c.n == 1 && X (c.n == 2 U c.n == 3))"}
  af_holds: {ctl: "AF c.n == 3"}
  ag_fails: {ctl: "AG c.n < 3"}
  au_nested: {ctl: "A [c.n < 2 U (c.n == 2 && AX c.n == 3)]"}
  eg_fails: {ctl: "EG c.n < 3"}
"""


def test_release_and_until_on_a_chain() -> None:
    model = load_model_text(CHAIN)
    k = kripke(model)
    assert [k.state(i) for i in range(len(k.states))] == [{"c.n": n} for n in range(4)]
    assert k.successors == ((1,), (2,), (3,), (3,))
    assert verdicts(model) == {
        "release_holds": True,
        "release_fails": False,
        "release_never": True,
        "release_now": True,
        "until_holds": True,
        "until_fails": False,
        "gf_holds": True,
        "x_nested": True,
        "af_holds": True,
        "ag_fails": False,
        "au_nested": True,
        "eg_fails": False,
    }


URGENCY = """
model: urgency
resources:
  r:
    goal: {a: bool = false, b: bool = false}
    controlled:
      set_a: "!a / a := true"
    KIND:
      set_b: "!b / b := true"
verify:
  ax_b: {ctl: "AX r.b"}
  ex_a: {ctl: "EX r.a"}
  ef_a: {ctl: "EF r.a"}
  x_b: {ltl: "X r.b"}
  b_before_a: {ltl: "!r.a U r.b"}
"""


def test_an_automatic_transition_preempts_a_controlled_one() -> None:
    urgent = load_model_text(URGENCY.replace("KIND", "automatic"))
    assert verdicts(urgent) == {
        "ax_b": True,
        "ex_a": False,
        "ef_a": True,
        "x_b": True,
        "b_before_a": True,
    }
    # the same step, controlled: nothing pre-empts
    plain = load_model_text(URGENCY.replace("    KIND:\n", ""))
    assert verdicts(plain) == {
        "ax_b": False,
        "ex_a": True,
        "ef_a": True,
        "x_b": False,
        "b_before_a": False,
    }


SPECS = """
model: specs
resources:
  r:
    goal: {a: bool = false, b: bool = false}
    controlled:
      set_a: "!a / a := true"
      set_b: "!b / b := true"
    specs:
      apart: "SPEC"
verify:
  never_both: {ctl: "AG !(r.a && r.b)"}
  both_reachable: {ctl: "EF (r.a && r.b)"}
  a_stays: {ctl: "AG (r.a -> AX r.a)"}
  ltl_never_both: {ltl: "G !(r.a && r.b)"}
  some_set: {ltl: "F (r.a || r.b)"}
"""


def test_a_state_violating_a_specification_is_never_entered() -> None:
    guarded = load_model_text(SPECS.replace("SPEC", "!(a && b)"))
    assert verdicts(guarded) == {
        "never_both": True,
        "both_reachable": False,
        "a_stays": True,  # after set_a, set_b would break the specification: a deadlock
        "ltl_never_both": True,
        "some_set": True,
    }
    assert len(kripke(guarded).deadlocks) == 2
    free = load_model_text(SPECS.replace("SPEC", "true"))
    assert verdicts(free) == {
        "never_both": False,
        "both_reachable": True,
        "a_stays": True,
        "ltl_never_both": False,
        "some_set": True,
    }


def test_from_any_state() -> None:
    model = load_model_text("""
model: any
resources:
  r:
    goal: {a: bool = false, b: bool = false}
    controlled:
      set_a: "!a / a := true"
    specs:
      apart: "!(a && b)"
verify:
  b_never: {ctl: "AG !r.b"}
  b_never_any: {ctl: "AG !r.b", from: any}
  a_soon: {ctl: "AF r.a"}
  a_soon_any: {ctl: "AF r.a", from: any}
  apart_any: {ctl: "AG !(r.a && r.b)", from: any}
  ltl_b_never_any: {ltl: "G !r.b", from: any}
  ltl_a_soon_any: {ltl: "F r.a", from: any}
  ltl_a_soon: {ltl: "F r.a"}
  ltl_apart_any: {ltl: "G !(r.a && r.b)", from: any}
""")
    assert verdicts(model) == {
        "b_never": True,
        "b_never_any": False,
        "a_soon": True,
        "a_soon_any": False,  # from b: set_a would break the specification
        "apart_any": True,  # states that violate it are no start states
        "ltl_b_never_any": False,
        "ltl_a_soon_any": False,
        "ltl_a_soon": True,
        "ltl_apart_any": True,
    }
    k = kripke(model, from_any=True)
    assert {k.states[s] for s in k.starts} == {(False, False), (True, False), (False, True)}


def test_ltl_f_g_is_not_ctl_af_ag() -> None:
    """The classic pair: m == 0 may stay (t flips) or leave through m == 1 to m == 2 for ever.
    Every path ends in states with m != 1, but from m == 0 one can always still leave."""
    model = load_model_text("""
model: fg
resources:
  r:
    goal: {m: "0..2 = 0", t: bool = false}
    controlled:
      flip: "m == 0 / t := !t"
      leave: "m == 0 / m := 1"
      go: "m == 1 / m := 2"
verify:
  ltl_fg: {ltl: "F G r.m != 1"}
  ctl_af_ag: {ctl: "AF AG r.m != 1"}
  ctl_af_eg: {ctl: "AF EG r.m != 1"}
  ltl_fg_two: {ltl: "F G r.m == 2"}
""")
    assert verdicts(model) == {
        "ltl_fg": True,
        "ctl_af_ag": False,
        "ctl_af_eg": True,
        "ltl_fg_two": False,
    }


WORK = """
model: work
resources:
  r:
    goal: {busy: bool = false, done: bool = false}
    controlled:
      work: "!busy / busy := true"
      rest: "busy / busy := false"
      finish: "busy && !done / done := true"
verify:
  af_done: {ctl: "AF r.done"}
  ag_ef_done: {ctl: "AG EF r.done"}
  eg_not_done: {ctl: "EG !r.done"}
  f_done: {ltl: "F r.done"}
  gf_done: {ltl: "G F r.done"}
  gf_busy: {ltl: "G F r.busy"}
"""


def test_fairness_makes_liveness_hold() -> None:
    """Without fairness the work may go on for ever without finishing."""
    unfair = load_model_text(WORK)
    assert verdicts(unfair) == {
        "af_done": False,
        "ag_ef_done": True,
        "eg_not_done": True,
        "f_done": False,
        "gf_done": False,
        "gf_busy": True,
    }
    fair = load_model_text(WORK + 'fairness:\n  - "r.done"\n')
    assert verdicts(fair) == {
        "af_done": True,
        "ag_ef_done": True,
        "eg_not_done": False,
        "f_done": True,
        "gf_done": True,
        "gf_busy": True,
    }


def test_fair_ctl_ignores_unfair_states() -> None:
    """Fairness `x == left`: the deadlock `right` has no fair path, so it does not count."""
    model = branch(
        """
  ef_right: {ctl: "EF r.x == right"}
  ex_right: {ctl: "EX r.x == right"}
  ax_left: {ctl: "AX r.x == left"}
  af_left: {ctl: "AF r.x == left"}
  ag_not_right: {ctl: "AG r.x != right"}
  eu_right: {ctl: "E [r.x == home U r.x == right]"}
  right_unfair: {ctl: "AG (r.x == right -> AX false)", from: any}
  f_left: {ltl: "F r.x == left"}
  gf_home: {ltl: "G F r.x == home"}
  g_not_right: {ltl: "G r.x != right"}
""",
        'fairness:\n  - "r.x == left"\n',
    )
    assert verdicts(model) == {
        "ef_right": False,
        "ex_right": False,
        "ax_left": True,
        "af_left": True,
        "ag_not_right": True,
        "eu_right": False,
        "right_unfair": True,
        "f_left": True,
        "gf_home": True,
        "g_not_right": True,
    }
    assert verdicts(branch(BRANCH_UNFAIR_CHECKS)) == {
        "ef_right": True,
        "ax_left": False,
        "g_not_right": False,
    }


BRANCH_UNFAIR_CHECKS = """
  ef_right: {ctl: "EF r.x == right"}
  ax_left: {ctl: "AX r.x == left"}
  g_not_right: {ltl: "G r.x != right"}
"""


def test_without_any_fair_path_everything_holds() -> None:
    model = branch(
        """
  ax_false: {ctl: "AX false"}
  ef_false: {ctl: "EF false"}
  f_false: {ltl: "F false"}
  x_false_any: {ltl: "X false", from: any}
""",
        'fairness:\n  - "r.x == left"\n  - "r.x == right"\n',
    )
    assert verdicts(model) == {
        "ax_false": True,
        "ef_false": True,
        "f_false": True,
        "x_false_any": True,
    }


def test_two_fairness_predicates_are_both_needed() -> None:
    """Justice x == left and x == home together: still the home/left loop; each alone too."""
    text = 'fairness:\n  - "r.x == left"\n  - "r.x == home"\n'
    model = branch('  af_left: {ctl: "AF r.x == left"}\n  f_left: {ltl: "F r.x == left"}\n', text)
    assert verdicts(model) == {"af_left": True, "f_left": True}


@pytest.mark.parametrize("from_any", [False, True])
@pytest.mark.parametrize(
    "text",
    [BRANCH, CHAIN, URGENCY.replace("KIND", "automatic"), SPECS.replace("SPEC", "!(a && b)"), WORK],
)
def test_reachable_states_are_the_explicit_checkers(text: str, from_any: bool) -> None:
    model = load_model_text(text)
    result = ExplicitChecker(model).check_invariant(TRUE, from_any=from_any)
    assert result.bound == len(kripke(model, from_any=from_any).states)


def test_conveyor_robot_example() -> None:
    model = load_model(Path(__file__).parent.parent / "examples" / "conveyor_robot.yaml")
    assert verdicts(model) == {"motor_safe": True, "delivers": True, "settles": True}
    assert len(kripke(model).states) == ExplicitChecker(model).check_invariant(TRUE).bound


# random structures ---------------------------------------------------------------------------

ATOMS: list[Expr] = [
    Var("p"),
    Var("q"),
    Binary("==", Var("i"), Const(0)),
    Binary("<=", Var("i"), Const(2)),
]


@st.composite
def structures(draw: st.DrawFn, single_path: bool = False) -> tuple[Kripke, list[Expr]]:
    """A random Kripke structure over `i` (the state's number), `p` and `q`, each state with one
    successor (`single_path`, from state 0) or several; and 0–2 fairness predicates."""
    size = draw(st.integers(1, 7))
    labels = [(i, draw(st.booleans()), draw(st.booleans())) for i in range(size)]
    states = st.integers(0, size - 1)
    successors: tuple[tuple[int, ...], ...]
    if single_path:
        successors = tuple((draw(states),) for _ in range(size))
        starts = frozenset({0})
    else:
        successors = tuple(
            tuple(sorted(draw(st.sets(states, min_size=1, max_size=3)))) for _ in range(size)
        )
        starts = frozenset(draw(st.sets(states, min_size=1, max_size=2)))
    fairness = draw(st.lists(st.sampled_from(ATOMS), max_size=2))
    return Kripke(("i", "p", "q"), tuple(labels), successors, starts), fairness


def emerson_lei(
    successors: tuple[tuple[int, ...], ...], phi: States, fairness: list[States]
) -> States:
    """Fair EG φ as the greatest fixpoint νZ. φ ∧ ⋀_F EX E[φ U (Z ∧ F)]."""
    everything = frozenset(range(len(successors)))
    z = phi
    while True:
        new = phi
        for f in fairness or [everything]:
            reach = backward_closure(successors, z & f, phi)
            new = new & frozenset(
                s for s, succ in enumerate(successors) if any(t in reach for t in succ)
            )
        if new == z:
            return z
        z = new


@RANDOM
@given(st.data())
def test_components_and_fair_eg_agree_with_fixpoints(data: st.DataObject) -> None:
    size = data.draw(st.integers(1, 9))
    nodes = st.integers(0, size - 1)
    successors = tuple(tuple(data.draw(st.sets(nodes, max_size=3))) for _ in range(size))
    phi = frozenset(data.draw(st.sets(nodes)))
    fairness = [frozenset(data.draw(st.sets(nodes))) for _ in range(data.draw(st.integers(0, 2)))]
    # a component: mutual reachability inside phi
    found = components(successors, phi)
    assert sorted(n for c in found for n in c) == sorted(phi)
    for component in found:
        for node in component:
            reaches = backward_closure(successors, frozenset({node}), phi)
            assert component == reaches & _forward(successors, node, phi)
    assert fair_eg(successors, phi, fairness) == emerson_lei(successors, phi, fairness)


def _forward(successors: tuple[tuple[int, ...], ...], node: int, within: States) -> States:
    found, todo = {node}, [node]
    while todo:
        for t in successors[todo.pop()]:
            if t in within and t not in found:
                found.add(t)
                todo.append(t)
    return frozenset(found)


@RANDOM
@given(structures(), st.sampled_from(ATOMS), st.sampled_from(ATOMS))
def test_a_until_agrees_with_its_least_fixpoint(
    case: tuple[Kripke, list[Expr]], p: Expr, q: Expr
) -> None:
    """Without fairness A[p U q] = μZ. q ∨ (p ∧ AX Z), AF q = μZ. q ∨ AX Z (no duality)."""
    k, _ = case
    ctl = FairCtl(k)
    sp, sq = k.label(p), k.label(q)

    def lfp(step: States) -> States:
        z: States = frozenset()
        while True:
            ax = frozenset(s for s in k.all if all(t in z for t in k.successors[s]))
            new = sq | (step & ax)
            if new == z:
                return z
            z = new

    assert ctl.states(Until("A", "U", p, q)) == lfp(sp)
    assert ctl.states(Unary("AF", q)) == lfp(k.all)
    assert ctl.states(Unary("EF", q)) == backward_closure(k.successors, sq, k.all)


def quantified(formula: Formula, quantifiers: list[str]) -> Formula:
    """The LTL formula as CTL, each operator given the next quantifier of the list (A or E;
    `φ R ψ` as `!Q[!φ U !ψ]`). On a structure with a single path both mean the same."""
    if isinstance(formula, FNot):
        return FNot(quantified(formula.operand, quantifiers))
    if isinstance(formula, Unary):
        return Unary(quantifiers.pop() + formula.op, quantified(formula.operand, quantifiers))
    if isinstance(formula, Until):
        left = quantified(formula.left, quantifiers)
        right = quantified(formula.right, quantifiers)
        if formula.op == "R":
            return FNot(Until(quantifiers.pop(), "U", negate(left), negate(right)))
        return Until(quantifiers.pop(), "U", left, right)
    if isinstance(formula, FBinary):
        left = quantified(formula.left, quantifiers)
        return FBinary(formula.op, left, quantified(formula.right, quantifiers))
    return formula


@RANDOM
@given(structures(single_path=True), formulas(ATOMS, "ltl", 4), st.data())
def test_ltl_agrees_with_ctl_on_a_single_path(
    case: tuple[Kripke, list[Expr]], formula: Formula, data: st.DataObject
) -> None:
    """Every LTL operator, nested: the tableau against fair CTL, two different algorithms."""
    k, fairness = case
    quantifiers = data.draw(st.lists(st.sampled_from("AE"), min_size=32, max_size=32))
    ctl = quantified(formula, quantifiers)
    assert not logic_errors(ctl, "ctl")
    assert ltl_check(k, formula, fairness) == ctl_check(k, ctl, fairness)


@st.composite
def common(draw: st.DrawFn, atoms: list[Expr], depth: int) -> tuple[Formula, Formula]:
    """A CTL formula and an LTL formula that mean the same on every model, fairness or not.

    From the fragment of ACTL that is also LTL (Maidl 2000): state predicates, conjunction,
    disjunction and implication with a state predicate on one side, AX, AG, AF and A[p U q]
    of state predicates, A[p U (!p && φ)]; and the same written with negated E operators.
    """

    def predicate() -> Expr:
        atom = draw(st.sampled_from(atoms))
        shape = draw(st.sampled_from(["atom", "not", "and", "or"]))
        if shape == "not":
            return Not(atom)
        if shape in ("and", "or"):
            return Binary("&&" if shape == "and" else "||", atom, draw(st.sampled_from(atoms)))
        return atom

    if depth <= 0 or all(draw(st.booleans()) for _ in range(2)):
        p = predicate()
        return p, p
    shape = draw(
        st.sampled_from(
            ["AG", "AX", "AF", "AU", "AU nested", "and", "->", "||", "!EF", "!EX", "!EG", "!EU"]
        )
    )
    below = common(atoms, depth - 1)
    if shape in ("AG", "AX"):
        c, ltl = draw(below)
        return Unary(shape, c), Unary(shape[1], ltl)
    if shape in ("!EF", "!EX"):
        c, ltl = draw(below)
        return FNot(Unary(shape[1:], negate(c))), Unary("G" if shape == "!EF" else "X", ltl)
    if shape == "AF":
        p = predicate()
        return Unary("AF", p), Unary("F", p)
    if shape == "!EG":
        p = predicate()
        return FNot(Unary("EG", Not(p))), Unary("F", p)
    if shape == "AU":
        p, q = predicate(), predicate()
        return Until("A", "U", p, q), Until(None, "U", p, q)
    if shape == "!EU":  # !E[!p U !q] = A[p R q]
        p, q = predicate(), predicate()
        return FNot(Until("E", "U", Not(p), Not(q))), Until(None, "R", p, q)
    if shape == "AU nested":
        p = predicate()
        c, ltl = draw(below)
        return (
            Until("A", "U", p, connect("&&", Not(p), c)),
            Until(None, "U", p, connect("&&", Not(p), ltl)),
        )
    if shape == "and":
        (c1, l1), (c2, l2) = draw(below), draw(below)
        return connect("&&", c1, c2), connect("&&", l1, l2)
    p = predicate()
    c, ltl = draw(below)
    return connect(shape, p, c), connect(shape, p, ltl)


@RANDOM
@given(structures(), st.data())
def test_ctl_agrees_with_ltl_on_their_common_fragment(
    case: tuple[Kripke, list[Expr]], data: st.DataObject
) -> None:
    k, fairness = case
    ctl, ltl = data.draw(common(ATOMS, 3))
    assert not logic_errors(ctl, "ctl") and not logic_errors(ltl, "ltl")
    assert ctl_check(k, ctl, fairness) == ltl_check(k, ltl, fairness)


@RANDOM
@given(planning_cases(), st.data())
def test_ctl_agrees_with_ltl_on_random_models(
    case: tuple[Model, object], data: st.DataObject
) -> None:
    model, _ = case
    atoms = model_atoms(model)
    fairness = tuple(data.draw(st.lists(st.sampled_from(atoms), max_size=2)))
    model = replace(model, fairness=fairness)
    from_any = data.draw(st.booleans())
    ctl, ltl = data.draw(common(atoms, 3))
    assert ctl_holds(model, ctl, from_any=from_any) == ltl_holds(model, ltl, from_any=from_any)


# the formula strategy ------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("logic", "operator"),
    [("ctl", op) for op in (*CTL_UNARY, "A U", "E U", "!", "&&", "||", "->", "<->")]
    + [("ltl", op) for op in (*LTL_UNARY, "U", "R", "!", "&&", "||", "->", "<->")],
)
def test_formulas_cover_every_operator(logic: str, operator: str) -> None:
    def nested(formula: Formula) -> bool:
        """The operator somewhere below a temporal operator."""
        if isinstance(formula, Unary):
            return operator in temporal_operators(formula.operand)
        if isinstance(formula, Until):
            below = (*temporal_operators(formula.left), *temporal_operators(formula.right))
            return operator in below
        return any(nested(part) for part in _parts(formula))

    found = find(
        formulas(ATOMS, logic, 3),
        nested,
        settings=settings(database=None, max_examples=5000, derandomize=True),
    )
    assert not logic_errors(found, logic)


def _parts(formula: Formula) -> list[Formula]:
    if isinstance(formula, FNot | Unary):
        return [formula.operand]
    if isinstance(formula, FBinary | Until):
        return [formula.left, formula.right]
    return []


@RANDOM
@given(
    st.sampled_from(["ctl", "ltl"]).flatmap(
        lambda logic: st.tuples(st.just(logic), formulas(ATOMS, logic, 4))
    )
)
def test_formulas_belong_to_their_logic(case: tuple[str, Formula]) -> None:
    logic, formula = case
    assert not logic_errors(formula, logic)
