"""Solvers behind one planner/checker protocol.

Owns the SAT backend (python-sat, incremental bounded model checking), the
NuSMV backend (pynusmv in a worker process, or a ``NuSMV``/``nuXmv`` executable
when one is on PATH) and BDD guard extraction; their encoders must agree with
the language's one meaning of "enabled" and "apply".
"""

from __future__ import annotations

from dataclasses import replace

from seqplan.expr import Const
from seqplan.model import Model


def with_guards(model: Model) -> Model:
    """The model as the planners and the runner use it: with the forbidden set of guard
    extraction (`seqplan.backends.guards.guarded`). Without specifications nothing is
    forbidden, and the BDD package (a tenth of a second to import) is not loaded."""
    if not model.all_specs:
        return replace(model, forbidden=Const(False))
    from seqplan.backends.guards import guarded

    return guarded(model)
