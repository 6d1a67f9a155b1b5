"""Declarations as written, before they are checked: what both loaders hand to the compiler.

The YAML loader and the Python API only take a model apart into these drafts (checking the
shape of the document, not its meaning); `seqplan.compile` gives every draft its meaning, so
the two ways of writing a model are checked by one piece of code and build equal models.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from seqplan.domains import Domain, Value
from seqplan.errors import Location
from seqplan.expr import Span
from seqplan.model import Defaults, PropertyKind, TransitionKind, VarKind


@dataclass(frozen=True)
class Segment:
    """A run of an expression's text that stands unbroken on one line of the file."""

    offset: int
    """Where the run starts in the expression's text."""
    length: int
    location: Location
    """Where the run starts in the file, with that line as the snippet."""


@dataclass(frozen=True)
class Src:
    """A piece of user text (an expression) and where it starts.

    With `segments` (a YAML scalar whose text could be found in the file, on one line or
    several), an offset into the text is located on its own line and column of the file.
    Without (Python API calls), the location is where the text was given and the snippet
    shown under a message is the text itself.
    """

    text: str
    location: Location
    segments: tuple[Segment, ...] = ()

    def locate(self, span: Span | None) -> Location:
        """The location of `span` (offsets into the text); the whole text when None."""
        start, end = span if span is not None else (0, len(self.text))
        for segment in reversed(self.segments):
            if segment.offset <= start:
                inside = start - segment.offset
                width = min(end - start, max(1, segment.length - inside))
                return segment.location.shifted(inside, width)
        return self.location.shifted(start, end - start, columns=False)


@dataclass(frozen=True)
class Named:
    """A name written in the document (a key, a list item) and where."""

    name: str
    location: Location


@dataclass
class DraftVariable:
    name: Named
    kind: VarKind
    domain: Domain
    initial: Value
    initial_location: Location
    path: str
    doc: str = ""


@dataclass
class DraftTransition:
    name: Named
    kind: TransitionKind
    body: Src
    path: str
    timeout: float | None = None
    timeout_given: bool = False
    timeout_location: Location | None = None
    doc: str = ""


@dataclass
class DraftSpec:
    name: Named
    predicate: Src
    path: str
    doc: str = ""


@dataclass
class DraftLostValue:
    """One entry of `controller_lost:`: a goal variable as written and the value it takes."""

    name: Named
    value: Value
    value_location: Location
    path: str


@dataclass
class DraftResource:
    name: Named
    path: str
    variables: list[DraftVariable] = field(default_factory=list)
    transitions: list[DraftTransition] = field(default_factory=list)
    specs: list[DraftSpec] = field(default_factory=list)
    doc: str = ""
    operator: bool = False
    controller_lost: list[DraftLostValue] = field(default_factory=list)


@dataclass
class DraftVariant:
    name: Named | None
    goal: Src | None
    path: str
    actions: Src | None = None
    effects: Src | None = None


@dataclass
class DraftOperation:
    name: Named
    path: str
    pre: Src | None
    variants: list[DraftVariant]
    doc: str = ""


@dataclass
class DraftIntention:
    name: Named
    path: str
    goal: Src | None
    pre: Src | None = None
    start: bool = False
    reset: list[Named] = field(default_factory=list)
    doc: str = ""


@dataclass
class DraftOperationSpec:
    """Either an invariant (`predicate`) or a precedence (`before`)."""

    name: Named
    path: str
    predicate: Src | None = None
    before: list[Named] | None = None
    before_location: Location | None = None


@dataclass
class DraftProperty:
    name: Named
    path: str
    kind: PropertyKind
    text: Src
    from_any: bool = False
    doc: str = ""


@dataclass
class DraftModel:
    name: str
    source: str | None = None
    defaults: Defaults = field(default_factory=Defaults)
    resources: list[DraftResource] = field(default_factory=list)
    decisions: list[DraftVariable] = field(default_factory=list)
    transitions: list[DraftTransition] = field(default_factory=list)
    specs: list[DraftSpec] = field(default_factory=list)
    operations: list[DraftOperation] = field(default_factory=list)
    intentions: list[DraftIntention] = field(default_factory=list)
    operation_specs: list[DraftOperationSpec] = field(default_factory=list)
    properties: list[DraftProperty] = field(default_factory=list)
    fairness: list[tuple[Src, str]] = field(default_factory=list)
    broken_variables: set[str] = field(default_factory=set)
    """Variables whose declaration was wrong (and reported): uses of them are not errors too."""
