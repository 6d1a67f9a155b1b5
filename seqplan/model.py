"""The immutable `Model`: what the loaders build and every other part of seqplan reads.

All expressions in it are resolved (variables by full name, enumeration literals as values)
and type checked; source locations ride along for messages but take no part in equality, so a
model built in Python equals the same model loaded from YAML.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum
from functools import cached_property

from seqplan.domains import Domain, Value
from seqplan.errors import Location
from seqplan.expr import Action, Binary, Expr
from seqplan.temporal import Formula


class VarKind(Enum):
    """Who writes a variable (SEMANTICS §1)."""

    MEASURED = "measured"
    """Written by the world, read by the controller."""
    GOAL = "goal"
    """Written by the controller and sent to a resource."""
    ESTIMATED = "estimated"
    """Controller memory inside a resource, never measured."""
    DECISION = "decision"
    """Controller memory at model level: an item of interest that operations change."""


class TransitionKind(Enum):
    """Who takes a transition (SEMANTICS §3)."""

    CONTROLLED = "controlled"
    """Taken by the runner when its guard holds and the plan allows it."""
    AUTOMATIC = "automatic"
    """Taken by the runner whenever it is enabled, before anything else."""
    EFFECT = "effect"
    """What the world will do: planned with and watched, never taken by the runner."""
    MAINTENANCE = "maintenance"
    """What an operator can do by hand; only used when planning a recovery."""


SECTION_OF_KIND = {
    TransitionKind.CONTROLLED: "controlled",
    TransitionKind.AUTOMATIC: "automatic",
    TransitionKind.EFFECT: "effects",
    TransitionKind.MAINTENANCE: "maintenance",
}


@dataclass(frozen=True)
class Variable:
    name: str
    """Full name: `resource.variable`, or a bare name for a decision variable."""
    domain: Domain
    kind: VarKind
    initial: Value
    resource: str | None = None
    doc: str = ""
    location: Location | None = field(default=None, compare=False, repr=False)

    @property
    def local_name(self) -> str:
        return self.name.rsplit(".", 1)[-1] if self.resource else self.name


@dataclass(frozen=True)
class Transition:
    name: str
    """Full name: `resource.transition`, or a bare name at model level."""
    kind: TransitionKind
    guard: Expr
    actions: tuple[Action, ...]
    timeout: float | None = None
    """Seconds an effect may take once the plan waits for it; None: never timed."""
    resource: str | None = None
    doc: str = ""
    location: Location | None = field(default=None, compare=False, repr=False)

    @property
    def local_name(self) -> str:
        return self.name.rsplit(".", 1)[-1] if self.resource else self.name

    @cached_property
    def writes(self) -> frozenset[str]:
        return frozenset(a.target for a in self.actions)


@dataclass(frozen=True)
class Spec:
    """A resource specification: an invariant enforced by guard extraction."""

    name: str
    predicate: Expr
    resource: str | None = None
    doc: str = ""
    location: Location | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class Resource:
    name: str
    variables: tuple[Variable, ...]
    transitions: tuple[Transition, ...]
    specs: tuple[Spec, ...]
    doc: str = ""
    operator: bool = False
    """A person (SEMANTICS §7): goal variables are instructions, effects the person's work."""
    controller_lost: tuple[tuple[str, Value], ...] = ()
    """Goal values (full names, in declaration order) the device takes by itself when the
    controller is lost (SEMANTICS §9, "Stopping"); its driver applies them."""


@dataclass(frozen=True)
class Variant:
    """One outcome of an operation; a plain operation has one variant named None."""

    name: str | None
    goal: Expr
    actions: tuple[Action, ...] = ()
    effects: tuple[Action, ...] = ()


@dataclass(frozen=True)
class Operation:
    name: str
    pre: Expr
    variants: tuple[Variant, ...]
    doc: str = ""
    location: Location | None = field(default=None, compare=False, repr=False)

    @property
    def has_variants(self) -> bool:
        return not (len(self.variants) == 1 and self.variants[0].name is None)

    def transitions(self) -> tuple[Transition, ...]:
        """Each variant as the automatic transition `pre && goal / actions, effects` (§7)."""
        result = []
        for variant in self.variants:
            name = f"op.{self.name}" + (f".{variant.name}" if variant.name else "")
            result.append(
                Transition(
                    name=name,
                    kind=TransitionKind.AUTOMATIC,
                    guard=Binary("&&", self.pre, variant.goal),
                    actions=variant.actions + variant.effects,
                    location=self.location,
                )
            )
        return tuple(result)


@dataclass(frozen=True)
class Intention:
    name: str
    goal: Expr
    pre: Expr | None = None
    start: bool = False
    reset: tuple[str, ...] = ()
    doc: str = ""
    location: Location | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class Precedence:
    """`{before: [a, b, c]}`: in an intention, each operation completes before the next starts."""

    name: str
    order: tuple[str, ...]
    location: Location | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class OperationInvariant:
    """An invariant over decision variables and operation states (`op.NAME`)."""

    name: str
    predicate: Expr
    location: Location | None = field(default=None, compare=False, repr=False)


OperationSpec = Precedence | OperationInvariant


class PropertyKind(Enum):
    CTL = "ctl"
    LTL = "ltl"
    INVAR = "invar"


@dataclass(frozen=True)
class Property:
    """A verification property: an invariant, or a CTL or LTL formula (`text` as written)."""

    name: str
    kind: PropertyKind
    text: str
    predicate: Expr | None = None
    """The parsed invariant, for `invar` properties."""
    formula: Formula | None = None
    """The parsed formula, for `ctl` and `ltl` properties."""
    from_any: bool = False
    """Check from every state instead of the initial one."""
    doc: str = ""
    location: Location | None = field(default=None, compare=False, repr=False)


OPERATION_STATES = ("idle", "executing", "error", "held")
INTENTION_STATES = ("waiting", "executing", "done", "error", "cancelled")


MAX_STEPS = 1000
"""The largest bound a search may have (`--max-steps`, `--depth`, `defaults: max_steps`):
ten times the longest plan of the examples' cells, and well past what a search within a
budget of seconds unrolls; NuSMV's BMC and the SAT encodings both grow with it."""


@dataclass(frozen=True)
class Defaults:
    """The `defaults:` of a model; durations in seconds."""

    effect_timeout: float | None = 10.0
    max_steps: int = 30
    tick_period: float = 0.1
    recheck_period: float = 2.0
    availability_timeout: float = 5.0
    livelock_bound: int = 100
    plan_budget: float = 2.0


@dataclass(frozen=True)
class Model:
    name: str
    resources: tuple[Resource, ...] = ()
    decisions: tuple[Variable, ...] = ()
    transitions: tuple[Transition, ...] = ()
    """Model-level transitions (written at the top of the file, bare names)."""
    specs: tuple[Spec, ...] = ()
    """Model-level resource specifications."""
    operations: tuple[Operation, ...] = ()
    intentions: tuple[Intention, ...] = ()
    operation_specs: tuple[OperationSpec, ...] = ()
    properties: tuple[Property, ...] = ()
    fairness: tuple[Expr, ...] = ()
    defaults: Defaults = field(default_factory=Defaults)
    forbidden: Expr | None = None
    """Set by guard extraction: the states no controlled step may enter (SEMANTICS §6)."""
    source: str | None = field(default=None, compare=False, repr=False)
    """The file the model was read from, if any."""

    @cached_property
    def variables(self) -> dict[str, Variable]:
        """Every variable by full name: resource variables first, then decision variables."""
        found = [v for r in self.resources for v in r.variables] + list(self.decisions)
        return {v.name: v for v in found}

    @cached_property
    def all_transitions(self) -> tuple[Transition, ...]:
        """Resource transitions, then model-level ones (operations' transitions not included)."""
        return tuple(t for r in self.resources for t in r.transitions) + self.transitions

    @cached_property
    def all_specs(self) -> tuple[Spec, ...]:
        return tuple(s for r in self.resources for s in r.specs) + self.specs

    def transition(self, name: str) -> Transition:
        for t in self.all_transitions:
            if t.name == name:
                return t
        raise KeyError(name)

    def operation(self, name: str) -> Operation:
        for op in self.operations:
            if op.name == name:
                return op
        raise KeyError(name)

    def initial_state(self) -> dict[str, Value]:
        return {name: v.initial for name, v in self.variables.items()}

    def state_space_size(self) -> int:
        """How many states the variables span (the product of their domain sizes)."""
        return math.prod(v.domain.size() for v in self.variables.values())
