"""The SAT encoding's assertions of a whole formula (`Unrolling._assert`), against brute force.

Specifications and the forbidden set are stated per state as clauses made for the formula's
top instead of a unit clause on its Tseitin gate; the states the solver then allows must be
exactly those where the formula holds (or, asserted false, where it does not).
"""

from __future__ import annotations

import itertools

from hypothesis import given, settings
from hypothesis import strategies as st
from model_strategies import Var_, predicates

from seqplan import Model, ModelBuilder
from seqplan.backends.sat.encoding import Unrolling
from seqplan.domains import BoolDomain, EnumDomain, RangeDomain, Value
from seqplan.expr import Expr
from seqplan.model import VarKind
from seqplan.system import System, compile_expr

VARIABLES = [
    Var_("r.x", BoolDomain(), VarKind.GOAL, False),
    Var_("r.y", BoolDomain(), VarKind.GOAL, False),
    Var_("r.m", EnumDomain(("home", "bin", "red")), VarKind.GOAL, "home"),
    Var_("r.k", RangeDomain(0, 3), VarKind.GOAL, 0),
]


def model() -> Model:
    builder = ModelBuilder("assertions")
    resource = builder.resource("r")
    resource.goal("x", "bool", False)
    resource.goal("y", "bool", False)
    resource.goal("m", ["home", "bin", "red"], "home")
    resource.goal("k", "0..3", 0)
    return builder.build()


SYSTEM = System(model())


def allowed_states(expr: Expr, holds: bool) -> set[tuple[Value, ...]]:
    """Every state 0 the solver admits once `expr` is asserted (blocking each one found)."""
    unrolling = Unrolling(SYSTEM, parallel=True)
    unrolling.ensure(0)
    unrolling._assert(expr, 0, holds)
    found: set[tuple[Value, ...]] = set()
    names = [v.name for v in VARIABLES]
    solver = unrolling.solver
    while solver.solve():
        model = set(solver.get_model())
        state = tuple(
            next(
                value
                for value in SYSTEM.domains[name].values()
                if unrolling.lit(name, value, 0) in model
            )
            for name in names
        )
        found.add(state)
        solver.add_clause([-unrolling.lit(n, v, 0) for n, v in zip(names, state, strict=True)])
    solver.delete()
    return found


@settings(max_examples=300, deadline=None, derandomize=True)
@given(predicates(VARIABLES, 3), st.booleans())
def test_the_asserted_states_are_where_the_formula_has_that_value(expr: Expr, holds: bool) -> None:
    check = compile_expr(expr)
    names = [v.name for v in VARIABLES]
    expected = {
        values
        for values in itertools.product(*(SYSTEM.domains[n].values() for n in names))
        if bool(check(dict(zip(names, values, strict=True)))) is holds
    }
    assert allowed_states(expr, holds) == expected
