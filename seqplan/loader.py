"""Read a model file (MODEL-FORMAT.md): YAML 1.2, safely, keeping every line and column.

The loader checks the document's shape (known keys, the right kind of value where each key
is) and turns it into drafts with their locations; `seqplan.compile` checks the meaning. Every
error of the file is collected and raised together as one `ModelErrors`.
"""

from __future__ import annotations

import bisect
import difflib
import re
import unicodedata
import warnings
from collections.abc import Callable, Iterable
from functools import partial
from pathlib import Path
from typing import Any

from ruamel.yaml import YAML
from ruamel.yaml.comments import CommentedMap, CommentedSeq, TaggedScalar
from ruamel.yaml.error import MarkedYAMLError, MarkedYAMLFutureWarning, YAMLError
from ruamel.yaml.events import (
    AliasEvent,
    CollectionEndEvent,
    CollectionStartEvent,
    Event,
    NodeEvent,
    ScalarEvent,
    SequenceStartEvent,
)
from ruamel.yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode
from ruamel.yaml.reader import ReaderError
from ruamel.yaml.scalarstring import (
    DoubleQuotedScalarString,
    FoldedScalarString,
    LiteralScalarString,
    SingleQuotedScalarString,
)

from seqplan.compile import compile_model
from seqplan.domains import MAX_INTEGER, BoolDomain, Domain, EnumDomain, RangeDomain, Value
from seqplan.draft import (
    DraftIntention,
    DraftLostValue,
    DraftModel,
    DraftOperation,
    DraftOperationSpec,
    DraftProperty,
    DraftResource,
    DraftSpec,
    DraftTransition,
    DraftVariable,
    DraftVariant,
    Named,
    Segment,
    Src,
)
from seqplan.durations import LONGEST, DurationError, parse_duration
from seqplan.errors import ErrorSink, Location, ModelError, ModelErrors
from seqplan.model import MAX_STEPS, Defaults, Model, PropertyKind, TransitionKind, VarKind
from seqplan.parser import ExprSyntaxError, parse_declaration

TOP_KEYS = (
    "model",
    "doc",
    "defaults",
    "resources",
    "decisions",
    "controlled",
    "automatic",
    "effects",
    "maintenance",
    "specs",
    "operations",
    "intentions",
    "operation_specs",
    "verify",
    "fairness",
)
VARIABLE_SECTIONS = {
    "measured": VarKind.MEASURED,
    "goal": VarKind.GOAL,
    "estimated": VarKind.ESTIMATED,
}
TRANSITION_SECTIONS = {
    "controlled": TransitionKind.CONTROLLED,
    "automatic": TransitionKind.AUTOMATIC,
    "effects": TransitionKind.EFFECT,
    "maintenance": TransitionKind.MAINTENANCE,
}
RESOURCE_KEYS = (
    *VARIABLE_SECTIONS,
    *TRANSITION_SECTIONS,
    "specs",
    "operator",
    "controller_lost",
    "doc",
)
DURATION_DEFAULTS = (
    "effect_timeout",
    "tick_period",
    "recheck_period",
    "availability_timeout",
    "plan_budget",
)
COUNT_DEFAULTS = ("max_steps", "livelock_bound")

_ReadEntry = Callable[[CommentedMap, Any, str], None]
"""Reads one entry of a section: the mapping, the entry's key and its document path."""

_YAML_INDICATORS = {
    "{": "a mapping",
    "[": "a list",
    "!": "a tag",
    "&": "an anchor",
    "*": "an alias",
    "|": "a block scalar",
    ">": "a block scalar",
    "@": "a reserved character",
    "`": "a reserved character",
}

MAX_YAML_DEPTH = 50
"""How deeply lists and mappings may nest; a model needs about six levels. Deeper documents
would exhaust the stack of ruamel.yaml's composer and of the reader."""

MAX_ALIAS_VALUES = 100_000
"""How many values aliases may add to a document when expanded: enough for any sharing a model
needs, far below what makes an alias bomb (each level repeating the last) take minutes."""

_CORE_TAGS = frozenset(
    {None, "!"}
    | {f"tag:yaml.org,2002:{t}" for t in ("str", "int", "float", "bool", "null", "map", "seq")}
)
"""The tags a model may carry: YAML 1.2's core schema. Any other tag (`!!omap`, `!!set`,
`!!binary`, `!!python/...`) would build a value the reader has no meaning for."""

_BAD_CHARACTERS = re.compile(
    "[\x00-\x08\x0b\x0c\x0e-\x1f\x7f-\x9f\u2028\u2029\u202a-\u202e\u2066-\u2069"
    "\ufffe\uffff\ud800-\udfff]"
)
"""Characters a model file may not contain: the ones YAML forbids (control characters), the
ones ruamel.yaml takes for line breaks where editors do not (U+0085, U+2028, U+2029), which
would shift every line number after them, and the bidirectional overrides and isolates that
make a text display differently from what it says."""

_LINE_BREAK = re.compile("\r\n|\r|\n")

_QUOTE_HINT = "quote it: YAML reads an unquoted {what} as {reading}"


def load_model(path: str | Path) -> Model:
    """Read and check a model file; raises `ModelErrors` with every mistake in it."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ModelErrors([ModelError("no such file", Location(str(path)))]) from None
    except IsADirectoryError:
        raise ModelErrors(
            [ModelError("is a directory, not a model file", Location(str(path)))]
        ) from None
    except UnicodeDecodeError as error:
        data = error.object
        line = data.count(b"\n", 0, error.start) + 1
        column = error.start - (data.rfind(b"\n", 0, error.start) + 1) + 1
        message = f"not a text file: the byte 0x{data[error.start]:02x} is not UTF-8"
        raise ModelErrors([ModelError(message, Location(str(path), line, column))]) from None
    except OSError as error:
        raise ModelErrors([ModelError(error.strerror or str(error), Location(str(path)))]) from None
    return load_model_text(text, str(path))


def load_model_text(text: str, file: str = "<string>") -> Model:
    """Read and check a model from YAML text; `file` names it in messages.

    The parts of the document that have the right shape are checked for their meaning even
    when other parts do not, so that one run reports every mistake of the file.
    """
    reader = _Reader(text, file)
    draft = reader.read()
    if draft is None:
        reader.sink.raise_if_any()
    assert draft is not None
    try:
        model = compile_model(draft)
    except ModelErrors as errors:
        raise ModelErrors([*reader.sink.errors, *errors]) from None
    reader.sink.raise_if_any()
    return model


def _yaml() -> YAML:
    yaml = YAML(typ="rt", pure=True)
    yaml.preserve_quotes = True
    yaml.version = (1, 2)
    return yaml


class _Reader:
    def __init__(self, text: str, file: str) -> None:
        self.text = text
        self.file = file
        self.lines = _LINE_BREAK.split(text)  # YAML's line breaks, once U+2028 & co are out
        self.line_starts = [0, *(m.end() for m in _LINE_BREAK.finditer(text))]
        self.sink = ErrorSink()
        self.broken: set[str] = set()
        self.complex_keys = False

    # locations ---------------------------------------------------------------------------

    def at(self, line: int, column: int, width: int = 1) -> Location:
        """A location from ruamel's 0-based line and column."""
        snippet = self.lines[line] if 0 <= line < len(self.lines) else None
        return Location(
            self.file, line + 1, column + 1, snippet, column + 1 if snippet else None, width
        )

    def at_index(self, index: int, width: int = 1) -> Location:
        """The location of the character at `index` in the text."""
        line = bisect.bisect_right(self.line_starts, index) - 1
        return self.at(line, index - self.line_starts[line], width)

    def key_at(self, mapping: CommentedMap, key: Any) -> Location:
        found = _position(mapping, key, "key")
        if found is None:  # a key merged in with `<<:` stands where the mapping does
            return self.at(mapping.lc.line, mapping.lc.col)
        return self.at(found[0], found[1], len(str(key)))

    def value_at(self, mapping: CommentedMap, key: Any) -> Location:
        value = mapping[key]
        found = _position(mapping, key, "value")
        if found is None:  # merged in with `<<:`
            return self.at(mapping.lc.line, mapping.lc.col)
        line, column = found
        if value is None:  # `key:` with nothing after it: point just after the colon
            key_line, key_column = _position(mapping, key, "key") or found
            return self.at(key_line, key_column + len(_name(key)) + 1)
        plain = isinstance(value, int | float) or type(value) is str
        width = len(_plain(value)) if plain and "\n" not in _plain(value) else 1
        return self.at(line, column, width)

    def item_at(self, seq: CommentedSeq, index: int) -> Location:
        line, column = seq.lc.item(index)
        return self.at(line, column)

    def src(self, value: str, where: Location) -> Src:
        """An expression and where each of its characters stands in the file.

        The text of a scalar is found again in the file, line by line (a quoted, plain or
        block scalar may span several), so a message points at the very characters; where
        that fails (escapes), the message shows the text under the scalar's first line.
        """
        text = str(value)
        line, column = (where.line or 1) - 1, (where.column or 1) - 1
        segments = self.segments(value, line, column)
        if segments:
            return Src(text, segments[0].location, segments)
        snippet = " ".join(text.split("\n")).strip()
        return Src(text, Location(self.file, line + 1, column + 1, snippet, 1))

    def segments(self, value: str, line: int, column: int) -> tuple[Segment, ...]:
        text = str(value)
        block = isinstance(value, LiteralScalarString | FoldedScalarString)
        quoted = isinstance(value, DoubleQuotedScalarString | SingleQuotedScalarString)
        end = len(text.rstrip())
        if end == 0:
            first_column = column + (1 if quoted else 0)
            return () if block else (Segment(0, 0, self.at(line, first_column)),)
        found: list[Segment] = []
        cursor = 0
        number = line + 1 if block else line
        while number < len(self.lines) and cursor < end:
            raw = self.lines[number]
            first = number == line
            start = column + (1 if quoted else 0) if first else len(raw) - len(raw.lstrip())
            piece = raw[start:].rstrip()
            while cursor < len(text) and text[cursor] in " \n":
                cursor += 1
            length = 0
            while (
                length < len(piece)
                and cursor + length < len(text)
                and piece[length] == text[cursor + length]
            ):
                length += 1
            if piece and length == 0:
                return ()
            if length:
                found.append(Segment(cursor, length, self.at(number, start)))
            cursor += length
            number += 1
        return tuple(found) if cursor >= end else ()

    # shapes ------------------------------------------------------------------------------

    def error(self, message: str, location: Location | None, path: str) -> None:
        self.sink.add(message, location, path)

    def mapping(self, value: Any, where: Location, path: str, what: str) -> CommentedMap | None:
        if isinstance(value, CommentedMap):
            return value
        if value is None:
            return CommentedMap()
        self.error(
            f"expected {what} (a mapping of names to values), found {_kind(value)}", where, path
        )
        return None

    def keys(self, mapping: CommentedMap, allowed: tuple[str, ...], path: str) -> None:
        for key in mapping:
            if str(key) not in allowed:
                close = difflib.get_close_matches(str(key), allowed, n=1)
                hint = (
                    f"; did you mean '{close[0]}'?"
                    if close
                    else f"; expected one of {', '.join(allowed)}"
                )
                self.error(
                    f"unknown key '{key}'{hint}", self.key_at(mapping, key), _join(path, key)
                )

    def named(self, mapping: CommentedMap, key: Any) -> Named:
        return Named(_name(key), self.key_at(mapping, key))

    def string(self, value: Any, where: Location, path: str, what: str) -> str | None:
        """A string scalar, or an error that says how YAML misread the user's text."""
        if isinstance(value, str):
            return value
        if isinstance(value, TaggedScalar):
            written, start = _written_value(where)
            self.error(
                f"expected {what}; "
                + _QUOTE_HINT.format(what="'!' at the start", reading="a tag, not as negation")
                + f": write '{written}'",
                start,
                path,
            )
            return None
        if isinstance(value, CommentedMap):
            self.error(
                f"expected {what}, found a mapping; "
                + _QUOTE_HINT.format(what="'{' at the start", reading="a mapping"),
                where,
                path,
            )
            return None
        if isinstance(value, CommentedSeq):
            self.error(
                f"expected {what}, found a list; "
                + _QUOTE_HINT.format(what="'[' at the start", reading="a list"),
                where,
                path,
            )
            return None
        self.error(f"expected {what}, found {_kind(value)}", where, path)
        return None

    def expression(self, mapping: CommentedMap, key: Any, path: str, what: str) -> Src | None:
        where = self.value_at(mapping, key)
        text = self.string(mapping[key], where, path, what)
        return None if text is None else self.src(mapping[key], where)

    def each(self, mapping: CommentedMap, path: str, read: _ReadEntry) -> None:
        for key in mapping:
            read(mapping, key, _join(path, key))

    # the document ------------------------------------------------------------------------

    def document(self) -> tuple[bool, Any]:
        """The YAML document, read through every pass before it (characters, events,
        duplicate keys): (True, the document, None for an empty file), or (False, None)
        after a mistake, which is in the sink. Fault and command scripts read theirs so."""
        if not self.characters() or not self.events():
            return False, None
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error", MarkedYAMLFutureWarning)
                yaml = _yaml()
                yaml.allow_duplicate_keys = True  # reported here, every one of them
                node = yaml.compose(self.text)
                self.duplicate_keys(node, "")
                if self.complex_keys:  # ruamel.yaml cannot build such a mapping
                    return False, None
                # built from the nodes composed once (`load` would parse the text again)
                return True, None if node is None else yaml.constructor.construct_document(node)
        except (YAMLError, MarkedYAMLFutureWarning) as error:
            self.yaml_error(error)
        except (IndexError, ValueError):  # ruamel.yaml fails on some "numbers" (`-_`, `._`)
            self.bad_number(_yaml().compose(self.text))
        return False, None

    def read(self) -> DraftModel | None:
        ok, root = self.document()
        if not ok:
            return None
        if root is None:
            self.error(
                "the file is empty: a model needs at least 'resources:' and usually 'model: NAME'",
                Location(self.file, 1, 1),
                "",
            )
            return None
        if not isinstance(root, CommentedMap):
            self.error(
                "a model file is a mapping with keys like 'model:' and 'resources:',"
                f" found {_kind(root)}",
                Location(self.file, 1, 1),
                "",
            )
            return None
        self.keys(root, TOP_KEYS, "")
        draft = DraftModel(
            name=self.model_name(root), source=self.file, broken_variables=self.broken
        )
        if "defaults" in root:
            draft.defaults = self.defaults(root)
        self.section(root, "resources", partial(self.resource, draft=draft))
        self.section(
            root, "decisions", partial(self.variable, kind=VarKind.DECISION, out=draft.decisions)
        )
        for section, kind in TRANSITION_SECTIONS.items():
            self.section(root, section, partial(self.transition, kind=kind, out=draft.transitions))
        self.section(root, "specs", partial(self.spec, out=draft.specs))
        self.section(root, "operations", partial(self.operation, draft=draft))
        self.section(root, "intentions", partial(self.intention, draft=draft))
        self.section(root, "operation_specs", partial(self.operation_spec, draft=draft))
        self.section(root, "verify", partial(self.property, draft=draft))
        if "fairness" in root:
            self.fairness(root, draft)
        return draft

    def characters(self) -> bool:
        """Whether the text is free of the characters a model may not contain (each reported)."""
        for found, match in enumerate(_BAD_CHARACTERS.finditer(self.text)):
            if found == 20:  # a binary file: the first ones tell enough
                break
            char = match.group()
            code = f"U+{ord(char):04X}"
            name = unicodedata.name(char, "")
            described = f"{code} ({name})" if name else f"{code} (a control character)"
            if char in "\x85\u2028\u2029":
                why = "YAML readers disagree on whether it ends a line; use a plain line break"
            elif "\u202a" <= char <= "\u202e" or "\u2066" <= char <= "\u2069":
                why = "it makes the text display differently from what it says; remove it"
            else:
                why = "YAML allows only tabs, line breaks and printable characters; remove it"
            message = f"the character {described} is not allowed in a model file: {why}"
            self.error(message, self.at_index(match.start()), "")
        return not self.sink.errors

    def events(self) -> bool:
        """Whether the document is safe to compose: not nested too deeply, no recursive alias,
        no alias bomb, no anchor defined twice, no tag outside the core schema.

        ruamel.yaml's parser reads events without recursion, so this pass bounds the work
        that the recursive composer, the reader and every walk over the document do later.
        """
        try:
            scanner = YAML(typ="safe", pure=True)  # the same events, without gathering comments
            scanner.version = (1, 2)
            return self.scan(scanner.parse(self.text))
        except (YAMLError, MarkedYAMLFutureWarning) as error:
            self.yaml_error(error)
            return False

    def scan(self, events: Iterable[Event]) -> bool:
        open_sizes: list[int] = [0]  # the values in each open collection, aliases expanded
        open_anchors: list[str | None] = []
        anchors: dict[str, tuple[int, int, int | None]] = {}  # line, column, size when closed
        written = added = 0
        for event in events:
            mark = event.start_mark
            if (
                isinstance(event, NodeEvent)
                and not isinstance(event, AliasEvent)
                and event.anchor is not None
            ):
                first = anchors.get(event.anchor)
                if first is not None:
                    self.error(
                        f"the anchor '&{event.anchor}' is defined twice (first at line"
                        f" {first[0] + 1}, column {first[1] + 1}); give each anchor its own name",
                        self.at(mark.line, mark.column, len(event.anchor) + 1),
                        "",
                    )
                    return False
            if isinstance(event, ScalarEvent | CollectionStartEvent):
                tag = event.tag
                if tag not in _CORE_TAGS and not (
                    isinstance(event, ScalarEvent) and str(tag).startswith("!")
                ):  # a local tag on a scalar is usually `!x` written unquoted: reported later
                    shown = str(tag).replace("tag:yaml.org,2002:", "!!")
                    kind = (
                        "a list"
                        if isinstance(event, SequenceStartEvent)
                        else "a mapping"
                        if isinstance(event, CollectionStartEvent)
                        else "text"
                    )
                    self.error(
                        f"the tag '{shown}' has no meaning in a model file; write {kind}"
                        " without it (an expression that starts with '!' must be quoted)",
                        self.at(mark.line, mark.column),
                        "",
                    )
                    return False
                written += 1
                open_sizes[-1] += 1
            if isinstance(event, ScalarEvent) and event.anchor is not None:
                anchors[event.anchor] = (mark.line, mark.column, 1)
            elif isinstance(event, CollectionStartEvent):
                if len(open_sizes) > MAX_YAML_DEPTH:
                    self.error(
                        f"nested too deeply: more than {MAX_YAML_DEPTH} levels of lists and"
                        " mappings (a model needs about six)",
                        self.at(mark.line, mark.column),
                        "",
                    )
                    return False
                if event.anchor is not None:
                    anchors[event.anchor] = (mark.line, mark.column, None)
                open_sizes.append(0)
                open_anchors.append(event.anchor)
            elif isinstance(event, CollectionEndEvent) and len(open_sizes) > 1:
                size = open_sizes.pop()
                open_sizes[-1] += size
                anchor = open_anchors.pop()
                if anchor is not None:
                    line, column, _ = anchors[anchor]
                    anchors[anchor] = (line, column, size + 1)
            elif isinstance(event, AliasEvent):
                known = anchors.get(str(event.anchor))
                where = self.at(mark.line, mark.column, len(str(event.anchor)) + 1)
                if known is None:
                    continue  # the composer reports an undefined alias, located
                if known[2] is None:
                    self.error(
                        f"the alias '*{event.anchor}' stands inside the value it refers to,"
                        " which would make that value contain itself; copy the part it needs",
                        where,
                        "",
                    )
                    return False
                open_sizes[-1] += known[2]
                added += known[2]
                if added > MAX_ALIAS_VALUES:
                    self.error(
                        f"aliases expand this document to more than {MAX_ALIAS_VALUES} values"
                        f" beyond the {written} written; use fewer aliases, or aliases of"
                        " smaller parts",
                        where,
                        "",
                    )
                    return False
        return True

    def duplicate_keys(self, node: Node | None, path: str) -> None:
        """Every key written twice in one mapping, with where it was first written."""
        if isinstance(node, MappingNode):
            seen: dict[str, int] = {}
            for key, value in node.value:
                name = str(key.value) if isinstance(key, ScalarNode) else "?"
                mark = key.start_mark
                if not isinstance(key, ScalarNode):  # `? ` before a mapping or a list
                    self.complex_keys = True
                    self.error(
                        "a key must be a name, not a mapping or a list (a '?' at the start"
                        " of a line makes one)",
                        self.at(mark.line, mark.column),
                        path,
                    )
                elif name in seen:
                    self.error(
                        f"duplicate key '{name}' (first written at line {seen[name]}); every"
                        " name may appear once in its section",
                        self.at(mark.line, mark.column, len(name)),
                        _join(path, name),
                    )
                else:
                    seen[name] = mark.line + 1
                self.duplicate_keys(value, _join(path, name))
        elif isinstance(node, SequenceNode):
            for index, item in enumerate(node.value):
                self.duplicate_keys(item, f"{path}[{index}]")

    def bad_number(self, node: Node | None) -> None:
        """The plain scalar that YAML 1.2 reads as a number but ruamel.yaml cannot convert."""
        stack = [node] if node is not None else []
        while stack:
            current = stack.pop()
            if isinstance(current.value, list):
                for item in reversed(current.value):
                    stack.extend(reversed(item) if isinstance(item, tuple) else [item])
                continue
            tag = str(current.tag)
            if not tag.endswith((":int", ":float")) or not isinstance(current.value, str):
                continue
            text = current.value
            digits = text.replace("_", "").lstrip("+-0")
            if len(digits) > 4000:  # past Python's limit for converting a decimal string
                mark = current.start_mark
                self.error(
                    f"the number {text[:12]}...({len(text)} characters) is too large:"
                    f" integers are between {-MAX_INTEGER} and {MAX_INTEGER}",
                    self.at(mark.line, mark.column, len(text)),
                    "",
                )
                return
            if not _is_number(text.replace("_", "")):
                mark = current.start_mark
                self.error(
                    f"'{text}' reads as a number in YAML but is not one; quote it if it is text",
                    self.at(mark.line, mark.column, len(text)),
                    "",
                )
                return
        self.error("not valid YAML: a value could not be read", Location(self.file, 1, 1), "")

    def yaml_error(self, error: YAMLError | MarkedYAMLFutureWarning) -> None:
        """Any error of ruamel.yaml's as a located message: the one mapping from its marks
        (and a reader error's character offset) to the file's lines and columns."""
        if isinstance(error, ReaderError):
            index = max(0, min(int(error.position), len(self.text)))
            self.error(f"not valid YAML: {error.reason}", self.at_index(index), "")
            return
        if not isinstance(error, MarkedYAMLError | MarkedYAMLFutureWarning):
            first = str(error).strip().splitlines()[0] if str(error).strip() else "not valid YAML"
            self.error(f"not valid YAML: {first}", Location(self.file, 1, 1), "")
            return
        mark = error.problem_mark or error.context_mark
        problem = error.problem or error.context or "not valid YAML"
        location = Location(self.file, 1, 1) if mark is None else self.at(mark.line, mark.column)
        line = self.lines[mark.line] if mark is not None and mark.line < len(self.lines) else ""
        hint = ""
        value = line.split(": ", 1)[1].lstrip() if ": " in line else line.lstrip("- ")
        if "\t" in line:
            hint = "; YAML does not allow tabs for indentation"
        elif value.startswith("{") and "=" in value.split("}", 1)[-1]:
            hint = '; a variable declaration with a domain in braces must be quoted: "{a, b} = a"'
        elif value[:1] in _YAML_INDICATORS:
            reading = _YAML_INDICATORS[value[0]]
            hint = (
                f"; an expression that starts with '{value[0]}' must be quoted"
                f" (YAML reads {reading})"
            )
        self.error(f"not valid YAML: {problem}{hint}", location, "")

    def model_name(self, root: CommentedMap) -> str:
        if "model" not in root:
            return Path(self.file).stem
        name = self.string(root["model"], self.value_at(root, "model"), "model", "the model's name")
        return name if name is not None else Path(self.file).stem

    def section(self, root: CommentedMap, key: str, read: _ReadEntry) -> None:
        self.subsection(root, key, "", f"'{key}'", read)

    def subsection(
        self, mapping: CommentedMap, key: str, path: str, what: str, read: _ReadEntry
    ) -> None:
        """Read each entry of `mapping[key]`, if present, with `read`."""
        if key not in mapping:
            return
        inner = self.mapping(mapping[key], self.value_at(mapping, key), _join(path, key), what)
        if inner is not None:
            self.each(inner, _join(path, key), read)

    def defaults(self, root: CommentedMap) -> Defaults:
        mapping = self.mapping(
            root["defaults"], self.value_at(root, "defaults"), "defaults", "'defaults'"
        )
        if mapping is None:
            return Defaults()
        self.keys(mapping, DURATION_DEFAULTS + COUNT_DEFAULTS, "defaults")
        values: dict[str, Any] = {}
        for key in mapping:
            path, where, value = f"defaults.{key}", self.value_at(mapping, key), mapping[key]
            if key in DURATION_DEFAULTS:
                seconds = self.duration(value, where, path, allow_none=key == "effect_timeout")
                if seconds is not _BAD:
                    values[str(key)] = seconds
            elif key in COUNT_DEFAULTS:
                if isinstance(value, int) and not isinstance(value, bool) and value > 0:
                    if key == "max_steps" and value > MAX_STEPS:
                        self.error(
                            f"at most {MAX_STEPS} (the bound of --max-steps), found {value}",
                            where,
                            path,
                        )
                    else:
                        values[str(key)] = value
                else:
                    self.error(
                        f"expected a positive whole number, found {_kind(value)}", where, path
                    )
        return Defaults(**values)

    def duration(self, value: Any, where: Location, path: str, *, allow_none: bool) -> Any:
        if value is None and allow_none:
            return None
        text = value if isinstance(value, str) else _plain(value)
        try:
            return parse_duration(text, allow_none=allow_none, longest=LONGEST)
        except DurationError as error:
            self.error(str(error), where, path)
            return _BAD

    # resources and variables -------------------------------------------------------------

    def resource(self, parent: CommentedMap, key: Any, path: str, draft: DraftModel) -> None:
        mapping = self.mapping(parent[key], self.value_at(parent, key), path, "a resource")
        if mapping is None:
            return
        self.keys(mapping, RESOURCE_KEYS, path)
        resource = DraftResource(self.named(parent, key), path)
        name = resource.name.name
        for section, kind in VARIABLE_SECTIONS.items():
            read = partial(self.variable, kind=kind, out=resource.variables, resource=name)
            self.subsection(mapping, section, path, "variables", read)
        for section, tkind in TRANSITION_SECTIONS.items():
            read_t = partial(self.transition, kind=tkind, out=resource.transitions)
            self.subsection(mapping, section, path, "transitions", read_t)
        read_s = partial(self.spec, out=resource.specs)
        self.subsection(mapping, "specs", path, "specifications", read_s)
        if "operator" in mapping:
            operator = mapping["operator"]
            if isinstance(operator, bool):
                resource.operator = operator
            else:
                self.error(
                    f"expected true or false, found {_kind(operator)}",
                    self.value_at(mapping, "operator"),
                    _join(path, "operator"),
                )
        read_l = partial(self.lost_value, out=resource.controller_lost)
        self.subsection(mapping, "controller_lost", path, "goal variables and values", read_l)
        if "doc" in mapping:
            resource.doc = self.doc(mapping, path)
        draft.resources.append(resource)

    def lost_value(
        self, parent: CommentedMap, key: Any, path: str, out: list[DraftLostValue]
    ) -> None:
        """One `controller_lost:` entry; what it means is checked by the compiler."""
        value, where = parent[key], self.value_at(parent, key)
        plain: Value | None = None
        if isinstance(value, bool):
            plain = value
        elif isinstance(value, int):
            plain = int(value)
        elif isinstance(value, str):
            plain = str(value)
        if plain is not None:
            out.append(DraftLostValue(self.named(parent, key), plain, where, path))
        else:
            self.error(
                f"expected a value of the variable's domain (true, 3 or a name), found"
                f" {_kind(value)}",
                where,
                path,
            )

    def variable(
        self,
        parent: CommentedMap,
        key: Any,
        path: str,
        kind: VarKind,
        out: list[DraftVariable],
        resource: str | None = None,
    ) -> None:
        """Draft one variable; a variable that could not be drafted is remembered as broken."""
        before = len(out)
        self.declaration(parent, key, path, kind, out)
        if len(out) == before:
            self.broken.add(f"{resource}.{_name(key)}" if resource else _name(key))

    def declaration(
        self, parent: CommentedMap, key: Any, path: str, kind: VarKind, out: list[DraftVariable]
    ) -> None:
        value, where = parent[key], self.value_at(parent, key)
        name = self.named(parent, key)
        if isinstance(value, CommentedMap) and set(map(str, value)) <= {"domain", "initial", "doc"}:
            self.long_variable(value, name, path, kind, out)
            return
        text = self.string(value, where, path, "a declaration like 'bool = false' or '{a, b} = a'")
        if text is None:
            return
        src = self.src(value, where)
        try:
            declaration = parse_declaration(text)
        except ExprSyntaxError as error:
            self.error(
                f"{error.message} (a declaration is DOMAIN = INITIAL:"
                " bool = false, {a, b} = a, 0..9 = 0)",
                src.locate((error.offset, error.offset + error.width)),
                path,
            )
            return
        if declaration.initial is None:
            example = _example_initial(declaration.domain)
            self.error(
                f"missing initial value: write '{name.name}: {text.strip()} = {example}'",
                src.locate((len(text.rstrip()), len(text.rstrip()) + 1)),
                path,
            )
            return
        out.append(
            DraftVariable(
                name,
                kind,
                declaration.domain,
                declaration.initial,
                src.locate(declaration.initial_span),
                path,
            )
        )

    def long_variable(
        self, mapping: CommentedMap, name: Named, path: str, kind: VarKind, out: list[DraftVariable]
    ) -> None:
        if "domain" not in mapping:
            self.error("missing 'domain' (bool, [a, b, c] or LOW..HIGH)", name.location, path)
            return
        domain = self.domain(
            mapping["domain"], self.value_at(mapping, "domain"), _join(path, "domain")
        )
        if "initial" not in mapping:
            example = _example_initial(domain) if domain is not None else "..."
            self.error(f"missing initial value: add 'initial: {example}'", name.location, path)
            return
        initial = self.initial(mapping["initial"], domain)
        doc = self.doc(mapping, path) if "doc" in mapping else ""
        if domain is not None and initial is not None:
            out.append(
                DraftVariable(
                    name, kind, domain, initial, self.value_at(mapping, "initial"), path, doc
                )
            )
        elif domain is not None:
            self.error(
                f"expected an initial value of the domain {domain},"
                f" found {_kind(mapping['initial'])}",
                self.value_at(mapping, "initial"),
                _join(path, "initial"),
            )

    def domain(self, value: Any, where: Location, path: str) -> Domain | None:
        if isinstance(value, CommentedSeq):
            names = [item for item in value]
            if not names or not all(isinstance(n, str) for n in names):
                self.error("an enumeration domain lists one or more names: [a, b, c]", where, path)
                return None
            text = "{" + ", ".join(names) + "}"
        elif isinstance(value, str):
            text = value
        else:
            self.error(
                f"expected a domain (bool, [a, b, c] or LOW..HIGH), found {_kind(value)}",
                where,
                path,
            )
            return None
        try:
            declaration = parse_declaration(text)
        except ExprSyntaxError as error:
            self.error(f"{error.message} (a domain is bool, [a, b, c] or LOW..HIGH)", where, path)
            return None
        if declaration.initial is not None:
            self.error("write the initial value under 'initial:', not in 'domain:'", where, path)
        return declaration.domain

    def initial(self, value: Any, domain: Domain | None) -> Value | None:
        if isinstance(value, bool):
            return value
        if isinstance(value, int):
            return int(value)
        if isinstance(value, str):
            if isinstance(domain, RangeDomain):
                try:
                    return int(value)
                except ValueError:
                    return value
            if isinstance(domain, BoolDomain) and value in ("true", "false"):
                return value == "true"
            return str(value)
        return None

    # transitions and specifications ------------------------------------------------------

    def transition(
        self,
        parent: CommentedMap,
        key: Any,
        path: str,
        kind: TransitionKind,
        out: list[DraftTransition],
    ) -> None:
        value = parent[key]
        draft = DraftTransition(
            self.named(parent, key), kind, Src("", self.value_at(parent, key)), path
        )
        if isinstance(value, CommentedMap) and "do" in value:
            self.keys(value, ("do", "timeout", "doc"), path)
            body = self.expression(value, "do", _join(path, "do"), "a transition 'GUARD / ACTIONS'")
            if "timeout" in value:
                draft.timeout_given = True
                draft.timeout_location = self.value_at(value, "timeout")
                seconds = self.duration(
                    value["timeout"],
                    draft.timeout_location,
                    _join(path, "timeout"),
                    allow_none=True,
                )
                if seconds is _BAD:
                    return
                draft.timeout = seconds
            if "doc" in value:
                draft.doc = self.doc(value, path)
        elif isinstance(value, CommentedMap):
            self.error(
                "a transition in mapping form needs 'do: \"GUARD / ACTIONS\"'",
                self.value_at(parent, key),
                path,
            )
            return
        else:
            body = self.expression(parent, key, path, "a transition 'GUARD / ACTIONS'")
        if body is None:
            return
        draft.body = body
        out.append(draft)

    def spec(self, parent: CommentedMap, key: Any, path: str, out: list[DraftSpec]) -> None:
        value = parent[key]
        doc = ""
        if isinstance(value, CommentedMap) and "invariant" in value:
            self.keys(value, ("invariant", "doc"), path)
            src = self.expression(value, "invariant", _join(path, "invariant"), "an invariant")
            doc = self.doc(value, path) if "doc" in value else ""
        else:
            src = self.expression(parent, key, path, "an invariant (a predicate)")
        if src is not None:
            out.append(DraftSpec(self.named(parent, key), src, path, doc))

    # operations, intentions and their specifications -------------------------------------

    def operation(self, parent: CommentedMap, key: Any, path: str, draft: DraftModel) -> None:
        mapping = self.mapping(parent[key], self.value_at(parent, key), path, "an operation")
        if mapping is None:
            return
        self.keys(mapping, ("pre", "goal", "actions", "effects", "variants", "doc"), path)
        name = self.named(parent, key)
        pre = self.optional(mapping, "pre", path, "a precondition")
        variants: list[DraftVariant] = []
        if "variants" in mapping:
            for clash in ("goal", "actions", "effects"):
                if clash in mapping:
                    self.error(
                        f"with 'variants', '{clash}' belongs to each variant",
                        self.key_at(mapping, clash),
                        _join(path, clash),
                    )
            inner = self.mapping(
                mapping["variants"],
                self.value_at(mapping, "variants"),
                _join(path, "variants"),
                "variants",
            )
            if inner is None:
                return
            if not inner:
                self.error(
                    "'variants' is empty: list at least one",
                    self.key_at(mapping, "variants"),
                    _join(path, "variants"),
                )
            for vkey in inner:
                vpath = _join(path, "variants", vkey)
                vmap = self.mapping(inner[vkey], self.value_at(inner, vkey), vpath, "a variant")
                if vmap is None:
                    continue
                self.keys(vmap, ("goal", "actions", "effects"), vpath)
                variants.append(self.variant(vmap, self.named(inner, vkey), vpath))
        else:
            variants.append(self.variant(mapping, None, path))
        doc = self.doc(mapping, path) if "doc" in mapping else ""
        draft.operations.append(DraftOperation(name, path, pre, variants, doc))

    def variant(self, mapping: CommentedMap, name: Named | None, path: str) -> DraftVariant:
        return DraftVariant(
            name=name,
            goal=self.optional(mapping, "goal", path, "a goal (a predicate)"),
            path=path,
            actions=self.optional(mapping, "actions", path, "actions 'x := v, y := w'"),
            effects=self.optional(mapping, "effects", path, "effects 'x := v, y := w'"),
        )

    def optional(self, mapping: CommentedMap, key: str, path: str, what: str) -> Src | None:
        return self.expression(mapping, key, _join(path, key), what) if key in mapping else None

    def intention(self, parent: CommentedMap, key: Any, path: str, draft: DraftModel) -> None:
        mapping = self.mapping(parent[key], self.value_at(parent, key), path, "an intention")
        if mapping is None:
            return
        self.keys(mapping, ("goal", "pre", "start", "reset", "doc"), path)
        intention = DraftIntention(
            self.named(parent, key),
            path,
            self.optional(mapping, "goal", path, "a goal (a predicate)"),
            self.optional(mapping, "pre", path, "a precondition"),
        )
        if "start" in mapping:
            start = mapping["start"]
            if isinstance(start, bool):
                intention.start = start
            else:
                self.error(
                    f"expected true or false, found {_kind(start)}",
                    self.value_at(mapping, "start"),
                    _join(path, "start"),
                )
        if "reset" in mapping:
            intention.reset = (
                self.name_list(mapping, "reset", _join(path, "reset"), "decision variables") or []
            )
        if "doc" in mapping:
            intention.doc = self.doc(mapping, path)
        draft.intentions.append(intention)

    def name_list(
        self, mapping: CommentedMap, key: str, path: str, what: str
    ) -> list[Named] | None:
        value = mapping[key]
        if not isinstance(value, CommentedSeq):
            self.error(f"expected a list of {what}: [a, b]", self.value_at(mapping, key), path)
            return None
        names = []
        for index, item in enumerate(value):
            if isinstance(item, str):
                line, column = value.lc.item(index)
                names.append(Named(item, self.at(line, column, len(item))))
            else:
                self.error(
                    f"expected a name, found {_kind(item)}", self.item_at(value, index), path
                )
        return names

    def operation_spec(self, parent: CommentedMap, key: Any, path: str, draft: DraftModel) -> None:
        value = parent[key]
        spec = DraftOperationSpec(self.named(parent, key), path)
        if isinstance(value, CommentedMap) and "before" in value:
            self.keys(value, ("before",), path)
            spec.before = self.name_list(value, "before", _join(path, "before"), "operations")
            spec.before_location = self.value_at(value, "before")
            if spec.before is None:
                return
        else:
            spec.predicate = self.expression(parent, key, path, "an invariant or {before: [a, b]}")
            if spec.predicate is None:
                return
        draft.operation_specs.append(spec)

    def property(self, parent: CommentedMap, key: Any, path: str, draft: DraftModel) -> None:
        mapping = self.mapping(
            parent[key],
            self.value_at(parent, key),
            path,
            "a property ({ctl: ...}, {ltl: ...} or {invar: ...})",
        )
        if mapping is None:
            return
        self.keys(mapping, ("ctl", "ltl", "invar", "from", "doc"), path)
        kinds = [k for k in ("ctl", "ltl", "invar") if k in mapping]
        if len(kinds) != 1:
            found = "none" if not kinds else ", ".join(kinds)
            self.error(
                f"a property has exactly one of ctl, ltl, invar (found {found})",
                self.key_at(parent, key),
                path,
            )
            return
        kind = kinds[0]
        src = self.expression(
            mapping,
            kind,
            _join(path, kind),
            f"a{'n' if kind == 'invar' else ''} {kind.upper()} formula",
        )
        from_any = False
        if "from" in mapping:
            origin = mapping["from"]
            if origin in ("any", "initial"):
                from_any = origin == "any"
            else:
                self.error(
                    f"'from' is 'any' or 'initial', found {_kind(origin)}",
                    self.value_at(mapping, "from"),
                    _join(path, "from"),
                )
        doc = self.doc(mapping, path) if "doc" in mapping else ""
        if src is not None:
            draft.properties.append(
                DraftProperty(self.named(parent, key), path, PropertyKind(kind), src, from_any, doc)
            )

    def fairness(self, root: CommentedMap, draft: DraftModel) -> None:
        value = root["fairness"]
        if not isinstance(value, CommentedSeq):
            self.error("expected a list of predicates", self.value_at(root, "fairness"), "fairness")
            return
        for index, item in enumerate(value):
            where, path = self.item_at(value, index), f"fairness[{index}]"
            if self.string(item, where, path, "a predicate") is not None:
                draft.fairness.append((self.src(item, where), path))

    def doc(self, mapping: CommentedMap, path: str) -> str:
        text = self.string(
            mapping["doc"], self.value_at(mapping, "doc"), _join(path, "doc"), "a text"
        )
        return text or ""


class _Bad:
    """Marks a value that was reported as wrong."""


_BAD = _Bad()


def _is_number(text: str) -> bool:
    for convert in (lambda t: int(t, 0), float):
        try:
            convert(text)
        except ValueError:
            continue
        return True
    return text.lower().lstrip("+-") in (".inf", ".nan")


def _join(path: str, *keys: Any) -> str:
    parts = [path] if path else []
    parts.extend(_name(k) for k in keys)
    return ".".join(parts)


def _name(key: Any) -> str:
    if key is None:
        return "null"
    if isinstance(key, bool):
        return "true" if key else "false"
    return str(key)


def _plain(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return "" if value is None else str(value)


def _written_value(where: Location) -> tuple[str, Location]:
    """The value as written on its line (after `key:` or `- `) and where it starts."""
    line = where.snippet or ""
    column = (where.column or 1) - 1
    colon = line.rfind(": ", 0, column + 1)
    dash = line.rfind("- ", 0, column + 1)
    start = max(colon, dash) + 2 if max(colon, dash) >= 0 else column
    written = line[start:].split(" #", 1)[0].rstrip()
    at = Location(where.file, where.line, start + 1, line, start + 1, max(1, len(written)))
    return written, at


def _kind(value: Any) -> str:
    if value is None:
        return "nothing"
    if isinstance(value, bool):
        return f"the boolean {_plain(value)}"
    if isinstance(value, int):
        return f"the number {value}"
    if isinstance(value, float):
        return f"the number {value}"
    if isinstance(value, str):
        return f"'{value}'"
    if isinstance(value, CommentedMap):
        return "a mapping"
    if isinstance(value, CommentedSeq):
        return "a list"
    return type(value).__name__


def _example_initial(domain: Domain) -> str:
    if isinstance(domain, BoolDomain):
        return "false"
    if isinstance(domain, EnumDomain):
        return domain.names[0]
    return str(domain.low)


def _position(mapping: CommentedMap, key: Any, which: str) -> tuple[int, int] | None:
    """Where ruamel.yaml recorded `key`'s key or value (line, column), or None for a key
    merged in with `<<:`, for which it records nothing (a KeyError) or None."""
    try:
        found = mapping.lc.key(key) if which == "key" else mapping.lc.value(key)
    except KeyError:
        return None
    return None if found is None else (int(found[0]), int(found[1]))
