"""What the engine's YAML scripts (fault scripts, command scripts) share: reading the file,
locating each mistake like a model's (file, line, column), durations and conditions."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from ruamel.yaml.comments import CommentedMap

from seqplan.domains import Value
from seqplan.durations import DurationError, parse_duration
from seqplan.errors import ErrorSink, Location, ModelErrors
from seqplan.expr import Expr
from seqplan.loader import _Reader as _ModelReader
from seqplan.model import Model, VarKind
from seqplan.query import parse_assignment, resolve_predicate

_ZERO = re.compile(r"\s*0+(\.0*)?\s*(ms|s|min)?\s*\Z")
"""`at: 0`, `0s`, `0ms`: something that happens at the start (other durations must be > 0)."""


def read_script(path: str | Path, what: str) -> str:
    """The file's text; `ModelErrors` (located at the file) where it cannot be read."""
    file = str(path)
    try:
        return Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ModelErrors.single("no such file", Location(file)) from None
    except IsADirectoryError:
        raise ModelErrors.single(f"is a directory, not {what}", Location(file)) from None
    except UnicodeDecodeError as error:
        message = f"not a text file: the byte 0x{error.object[error.start]:02x} is not UTF-8"
        raise ModelErrors.single(message, Location(file)) from None
    except OSError as error:
        message = f"cannot read {what}: {error.strerror or error}"
        raise ModelErrors.single(message, Location(file)) from None


def parse_script(reader: ScriptReader) -> Any:
    """The script's YAML document (round trip, so every node keeps its line and column), or
    None.

    It is read through the model loader's passes, so that a script meets the same limits as
    a model file and every mistake is located the same way: characters YAML forbids or that
    move lines, nesting depth, recursive aliases and alias bombs, tags outside the core
    schema, duplicate keys, numbers ruamel.yaml cannot convert. Mistakes go to `reader`'s
    sink; the document is None after one.
    """
    locator = reader.locator
    _, root = locator.document()
    for error in locator.sink.errors:  # the loader's words name the model file
        message = error.message.replace("a model file", reader.what)
        reader.sink.add(message, error.location, error.path)
    locator.sink.errors.clear()
    return None if reader.sink.errors else root


class ScriptReader:
    """Where a script's nodes stand in its file, its errors, and the values every script
    has: durations and conditions over the model's variables."""

    what = "a script"
    """What the file is, in messages ("a fault script")."""

    def __init__(self, text: str, file: str, model: Model) -> None:
        self.file = file
        self.model = model
        self.sink = ErrorSink()
        self.locator = _ModelReader(text, file)
        """The model loader's reader: the YAML passes, and where a node or an expression's
        characters stand in the file (YAML's line breaks, keys merged in with `<<:`)."""

    def at(self, line: int, column: int, width: int = 1) -> Location:
        return self.locator.at(line, column, width)

    def key_at(self, mapping: CommentedMap, key: str) -> Location:
        if _merged(mapping, key):
            return self.at(mapping.lc.line, mapping.lc.col)
        return self.locator.key_at(mapping, key)

    def value_at(self, mapping: CommentedMap, key: str) -> Location:
        if _merged(mapping, key):
            return self.at(mapping.lc.line, mapping.lc.col)
        return self.locator.value_at(mapping, key)

    def error(self, message: str, where: Location, path: str) -> None:
        self.sink.add(message, where, path)

    def one_action(
        self,
        item: CommentedMap,
        path: str,
        noun: str,
        actions: tuple[str, ...],
        optional: tuple[str, ...] = (),
        *,
        mention: bool = False,
    ) -> str | None:
        """The one action an entry of a script names (a fault, a command), with every unknown
        key reported (`optional`: the other keys it may have, named in the message with
        `mention`); None (reported) without exactly one action, or without exactly one of
        `at` (a time) and `when` (a condition)."""
        where = self.at(item.lc.line, item.lc.col)
        listed = ", ".join(actions)
        extra = f", and may have {' and '.join(optional)}" if mention and optional else ""
        for key in item:
            if key not in (*actions, "at", "when", *optional):
                self.error(
                    f"unknown key '{key}' (a {noun} has at or when, and one of {listed}{extra})",
                    self.key_at(item, str(key)),
                    path,
                )
        found = [str(k) for k in item if k in actions]
        if len(found) != 1:
            self.error(f"a {noun} needs exactly one of {listed}", where, path)
            return None
        if ("at" in item) == ("when" in item):
            self.error(
                f"a {noun} needs exactly one of at (a time) or when (a condition)", where, path
            )
            return None
        return found[0]

    def duration(self, mapping: CommentedMap, key: str, path: str) -> float | None:
        if key == "at" and _ZERO.match(str(mapping[key])):
            return 0.0  # a fault may fire at the start
        try:
            return parse_duration(str(mapping[key]))
        except DurationError as error:
            self.error(str(error), self.value_at(mapping, key), path)
            return None

    def condition(self, item: CommentedMap, path: str) -> Expr | None:
        value = item["when"]
        where = self.value_at(item, "when")
        if isinstance(value, bool):  # `when: true` is YAML's boolean
            value = "true" if value else "false"
        elif not isinstance(value, str):
            self.error(
                'a condition is an expression over the model\'s variables, like "conveyor.s2"',
                where,
                path,
            )
            return None
        text = str(value)
        try:
            return resolve_predicate(self.model, text, self.file)
        except ModelErrors as errors:
            src = self.locator.src(value, where)  # each character where it stands in the file
            for error in errors:
                loc = error.location
                if loc is None or loc.caret is None:
                    self.error(error.message, where, path)
                    continue
                start = loc.caret - 1
                self.error(error.message, src.locate((start, start + loc.width)), path)
            return None

    def assignments(
        self, item: CommentedMap, key: str, path: str, kinds: tuple[VarKind, ...], rule: str
    ) -> dict[str, Value]:
        """`key:`'s mapping of variables (of one of `kinds`, else an error saying `rule`)
        to values in their domains."""
        node = item[key]
        kind_names = " or ".join(k.value for k in kinds)
        if not isinstance(node, CommentedMap):
            self.error(
                f"`{key}:` maps {kind_names} variables to values, like {{x: 1}}",
                self.value_at(item, key),
                f"{path}.{key}",
            )
            return {}
        found: dict[str, Value] = {}
        for name_key in node:
            raw = node[name_key]
            text = f"{name_key}={'true' if raw is True else 'false' if raw is False else raw}"
            where = self.key_at(node, str(name_key))
            try:
                name, value = parse_assignment(self.model, text, key)
            except ModelErrors as errors:
                for error in errors:
                    loc = error.location
                    on_value = loc is not None and (loc.caret or 1) > len(str(name_key)) + 1
                    at = self.value_at(node, name_key) if on_value else where
                    self.error(error.message, at, f"{path}.{key}.{name_key}")
                continue
            kind = self.model.variables[name].kind
            if kind not in kinds:
                self.error(
                    f"{name} is a {kind.value} variable: {rule}", where, f"{path}.{key}.{name_key}"
                )
                continue
            found[name] = value
        return found


def _merged(mapping: CommentedMap, key: str) -> bool:
    """Whether `key` came into `mapping` with `<<:` and has no place of its own: ruamel.yaml
    records none (or None) for it, and the mistake is then shown where the mapping starts."""
    return (getattr(mapping.lc, "data", None) or {}).get(key) is None
