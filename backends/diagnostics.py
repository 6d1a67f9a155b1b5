"""Warnings about a model that loads but cannot do what it seems to (issue 14, class 7).

`seqplan show` prints them, so the mistakes that would later surface as "no plan within 30
rounds" are named at once: automatic transitions that can fire for ever (a livelock,
reachable from the initial state), specifications that allow only the initial state or
forbid every move from it, and operation goals that no allowed state satisfies. The sets of
states are BDDs on guard extraction's encoding, and a goal is checked by a SAT call on one
state's clauses; none of this is an error, since a model may be loaded to be fixed or to be
looked at.
"""

from __future__ import annotations

from collections.abc import Iterator

from seqplan.backends.bdd import Encoding, Function, bdd_and, bdd_or
from seqplan.backends.sat.encoding import Unrolling
from seqplan.errors import Location, ModelError
from seqplan.expr import variables_of
from seqplan.model import Model, Transition, TransitionKind
from seqplan.system import System

GOAL_CONFLICTS = 100_000
"""The most a goal's check may take; a goal that still has no answer gets no warning."""


def model_warnings(model: Model, guarded: Model) -> list[ModelError]:
    """The warnings for a model (`guarded`: with its extracted guards), in file order."""
    enc = Encoding(model)
    allowed = enc.valid & bdd_and(enc.bdd, (enc.pred(s.predicate) for s in model.all_specs))
    found = [*_livelock(model, enc, allowed), *_frozen_start(model, guarded, enc, allowed)]
    found += _impossible_goals(model, enc)
    return sorted(found, key=_order)


def _order(warning: ModelError) -> tuple[str, int, int]:
    loc = warning.location
    return ("", 0, 0) if loc is None else (loc.file, loc.line or 0, loc.column or 0)


def _fires(enc: Encoding, t: Transition) -> Function:
    """Where t is enabled and would change the state (SEMANTICS §2)."""
    return enc.enabled(t) & enc.changes(t)


def _livelock(model: Model, enc: Encoding, allowed: Function) -> Iterator[ModelError]:
    automatic = [t for t in model.all_transitions if t.kind is TransitionKind.AUTOMATIC]
    if not automatic:
        return
    fires = {t.name: _fires(enc, t) for t in automatic}
    looping = allowed  # greatest fixed point: an automatic step that stays in the set
    while True:
        kept = allowed & bdd_or(enc.bdd, (fires[t.name] & enc.after(t, looping) for t in automatic))
        if kept == looping:
            break
        looping = kept
    if looping == enc.bdd.false:
        return
    moving = [t for t in model.all_transitions if t.kind is not TransitionKind.MAINTENANCE]
    reach = looping  # least fixed point: the states from which some path gets there
    while True:
        grown = reach | (
            allowed
            & bdd_or(enc.bdd, (_fires(enc, t) & enc.after(t, reach & allowed) for t in moving))
        )
        if grown == reach:
            break
        reach = grown
    if not enc.holds(reach, model.initial_state()):
        return
    names = [
        t for t in automatic if fires[t.name] & looping & enc.after(t, looping) != enc.bdd.false
    ]
    listed = ", ".join(t.name for t in names)
    which = "transition" if len(names) == 1 else "transitions"
    yield ModelError(
        f"warning: the automatic {which} {listed} can fire for ever (a livelock reachable"
        f" from the initial state): no plan passes through those states, and the runner stops"
        f" after livelock_bound = {model.defaults.livelock_bound} rounds",
        names[0].location if names else None,
    )


def _frozen_start(
    model: Model, guarded: Model, enc: Encoding, allowed: Function
) -> Iterator[ModelError]:
    if not model.all_specs:
        return
    first = model.all_specs[0].location
    if _one_state(enc, allowed):
        yield ModelError(
            "warning: the specifications allow only the initial state: nothing may ever change",
            first,
        )
        return
    start = model.initial_state()
    everything = System(model, spontaneous=True)
    wanted = [t for t in everything.transitions if everything.enabled(t, start)]
    if wanted and next(System(guarded, spontaneous=True).moves(start), None) is None:
        listed = ", ".join(t.name for t in wanted)
        yield ModelError(
            f"warning: the specifications forbid every move from the initial state ({listed}"
            " would lead into a violation, or where the world could reach one)",
            first,
        )


def _one_state(enc: Encoding, u: Function) -> bool:
    """Whether `u` holds in exactly one state: one path to `true`, fixing every state bit."""
    bdd, fixed = enc.bdd, 0
    while u != bdd.true:
        if u == bdd.false:
            return False
        low, high = bdd.let({u.var: bdd.false}, u), bdd.let({u.var: bdd.true}, u)
        if low != bdd.false and high != bdd.false:
            return False
        u = high if low == bdd.false else low
        fixed += 1
    return fixed == sum(len(bits) for bits in enc.bits.values())


def _impossible_goals(model: Model, enc: Encoding) -> Iterator[ModelError]:
    """Operation goals that no state within the specifications satisfies: a SAT call each on
    one state's clauses (intersecting each goal with the conjunction of every specification
    as a BDD took 2 s on the two-station cell, this 0.1 s)."""
    goals = [
        (op, variant)
        for op in model.operations
        for variant in op.variants
        if variables_of(variant.goal) <= model.variables.keys()  # not an operation's state
    ]
    if not goals:
        return
    state = Unrolling(System(model), parallel=False)
    try:
        state.ensure(0)  # one state, every specification asserted on it
        for op, variant in goals:
            if state.solve([state.pred(variant.goal, 0)], GOAL_CONFLICTS) is not False:
                continue  # satisfiable, or too hard to tell: no warning
            which = f"variant {variant.name} of " if variant.name else ""
            possible = enc.pred(variant.goal) & enc.valid != enc.bdd.false
            within = " within the specifications" if possible else ""
            yield ModelError(
                f"warning: the goal of {which}operation {op.name} can never hold{within}",
                op.location or Location(model.source or model.name),
            )
    finally:
        state.delete()
