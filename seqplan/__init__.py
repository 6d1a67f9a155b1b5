"""seqplan: a goal-oriented control runtime for automation cells (the Sequence Planner).

The modelling language lives here: build a `Model` with `ModelBuilder` or read one with
`load_model`; both check it the same way and raise `ModelErrors` with located messages.
"""

import pkgutil

from seqplan.api import ModelBuilder, ResourceBuilder
from seqplan.domains import BoolDomain, Domain, EnumDomain, RangeDomain, Value
from seqplan.errors import Location, ModelError, ModelErrors, SeqplanError
from seqplan.loader import load_model, load_model_text
from seqplan.model import (
    Defaults,
    Intention,
    Model,
    Operation,
    Property,
    PropertyKind,
    Resource,
    Spec,
    Transition,
    TransitionKind,
    Variable,
    VarKind,
)
from seqplan.writer import dump_model

# The subpackages (seqplan.runtime, seqplan.tui, ...) live in top-level folders mapped by the
# installed package; this lets them be found when the source folder shadows the installed one.
__path__ = pkgutil.extend_path(__path__, __name__)

__all__ = [
    "BoolDomain",
    "Defaults",
    "Domain",
    "EnumDomain",
    "Intention",
    "Location",
    "Model",
    "ModelBuilder",
    "ModelError",
    "ModelErrors",
    "Operation",
    "Property",
    "PropertyKind",
    "RangeDomain",
    "Resource",
    "ResourceBuilder",
    "SeqplanError",
    "Spec",
    "Transition",
    "TransitionKind",
    "Value",
    "VarKind",
    "Variable",
    "dump_model",
    "load_model",
    "load_model_text",
]
